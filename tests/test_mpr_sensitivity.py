"""Eq. S9 sensitivities, predicted errors and D-optimal frequency selection."""

import dataclasses
import itertools
import math

import numpy as np
import pytest

from granheat.errors import ConfigError
from granheat.mpr.calibration import reference_case
from granheat.mpr.fit import fit_sweep, model_phasor
from granheat.mpr.presets import paper_case
from granheat.mpr.sensitivity import (
    case_parameters,
    d_optimal_frequencies,
    design_from_result,
    measurement_time,
    plot_sensitivity,
    predicted_errors,
    sensitivities,
)
from granheat.mpr.sweep_data import sweep_from_phasor
from granheat.outputs import csv_text

PAPER_F = (0.03, 0.05, 0.1, 0.2, 0.5, 1.0, 2.0, 5.0, 10.0, 20.0)  # Hz


def test_semi_infinite_solid_closed_form():
    # |theta| = q0/(sqrt(k rho c) sqrt(omega)): S = -1/2 for k, rho, c and +1 for q0; the phase
    # is -45 deg whatever the values, so its sensitivities vanish
    case = reference_case(coating_thickness=0.0, emissivity=0.0, heat_flux=100.0)
    s = sensitivities(case, None, [0.1, 1.0, 10.0], rtol=1e-8)
    assert set(s.paths) == {"bed.conductivity", "bed.density", "bed.specific_heat",
                            "source.heat_flux"}
    expected = {"bed.conductivity": -0.5, "bed.density": -0.5, "bed.specific_heat": -0.5,
                "source.heat_flux": 1.0}
    for j, p in enumerate(s.paths):
        # central 1 % step on a power law x^(-1/2): error (3/8) step^2 / ... < 1e-4
        np.testing.assert_allclose(s.amplitude[:, j], expected[p], atol=1e-4)
        np.testing.assert_allclose(s.phase[:, j], 0.0, atol=1e-6)
    fwd = sensitivities(case, ["k_eff"], [1.0], scheme="forward", rtol=1e-8)
    # one-sided 1 % step of the paper: (1.01^-0.5 - 1)/0.01 = -0.4963
    assert fwd.amplitude[0, 0] == pytest.approx((1.01 ** -0.5 - 1) / 0.01, rel=1e-5)


def test_fig_s9_claims_for_flowing_cp_40_100():
    # S6 (II): for CP 40/100 at U = 10 mm/s, |S| > 0.2 for both k_eff and D_air only below
    # about 0.1 Hz, and both sensitivities are close to zero at high frequency (10 Hz)
    case = paper_case("cp-40-100", 623.15, 0.010)
    s = sensitivities(case, ["k_eff", "d_air"], [0.03, 10.0], rtol=1e-5)
    assert np.all(np.abs(s.amplitude[0]) > 0.2)
    assert np.all(np.abs(s.amplitude[1]) < 0.05)
    assert s.column("k_eff")[0] < 0 < s.column("d_air")[0]


def test_predicted_errors_match_fit_covariance():
    case = paper_case("hsp-40-70", 573.15, 0.010)
    case = dataclasses.replace(case, source=dataclasses.replace(case.source,
                                                                beam_width=math.inf))
    f = np.array(case.frequencies)
    pred = predicted_errors(case, f, noise=0.01, rtol=1e-7)
    theta = model_phasor(case, f, 1e-7)
    data = sweep_from_phasor(f, theta, amplitude_std=0.01 * np.abs(theta))
    res = fit_sweep(data, case, rtol=1e-7)
    for name in ("k_eff", "d_air"):
        # two routes to the same Fisher matrix (1 % central steps vs 1e-3 steps in the fit)
        assert pred["relative_stderr"][name] == pytest.approx(
            res.stderr_of(name) / res[name], rel=0.01)
    assert pred["correlation"][0][1] == pytest.approx(res.correlation[0, 1], abs=0.01)


def test_d_optimal_exchange_finds_the_brute_force_optimum():
    case = paper_case("hsp-40-70", 573.15, 0.0)
    case = dataclasses.replace(case, source=dataclasses.replace(case.source,
                                                                beam_width=math.inf))
    out = d_optimal_frequencies(case, 3, 0.03, 20.0, candidates=9, rtol=1e-6)
    grid = np.geomspace(0.03, 20.0, 9)
    best = max(itertools.combinations(range(9), 3), key=lambda idx: predicted_errors(
        case, grid[list(idx)], rtol=1e-6)["log_det"])
    np.testing.assert_allclose(out["optimal"]["frequencies"], grid[list(best)], rtol=1e-12)
    assert out["optimal"]["log_det"] >= out["log_spaced"]["log_det"]
    with pytest.raises(ConfigError):
        d_optimal_frequencies(case, 1)


def test_case_parameters_table_and_figure():
    case = paper_case("hsp-40-70", 573.15, 0.010)
    paths = case_parameters(case)
    assert "bed.velocity" in paths and "layers.air_gap.thickness" in paths
    s = sensitivities(case, ["k_eff", "d_air"], [0.03, 1.0], rtol=1e-4)
    assert s.report().splitlines()[1].startswith("k_eff")
    assert csv_text(s.table()).splitlines()[0].startswith("frequency_Hz,S_amplitude[k_eff]")
    ax = plot_sensitivity(s)
    assert len(ax.lines) >= 2


def test_sensitivity_dataframe_matches_its_csv():
    import io

    pandas = pytest.importorskip("pandas")
    case = paper_case("hsp-40-70", 573.15, 0.010)
    case = dataclasses.replace(case, source=dataclasses.replace(case.source,
                                                                beam_width=math.inf))
    sens = sensitivities(case, ("k_eff", "d_air"), (0.1, 1.0, 10.0))
    df = sens.to_dataframe()
    from_csv = pandas.read_csv(io.StringIO(csv_text(sens.table())), index_col="frequency_Hz")
    assert list(df.columns) == list(from_csv.columns)
    np.testing.assert_allclose(df.to_numpy(), from_csv.to_numpy(), rtol=1e-7)
    np.testing.assert_array_equal(df["S_amplitude[k_eff]"].to_numpy(), sens.amplitude[:, 0])


@pytest.mark.parametrize("n, ratio, max_time", [
    (4, 2.0, None), (4, 2.0, 400.0), (4, 1.0, 150.0), (3, 3.5, 200.0), (5, 1.8, 300.0)])
def test_constrained_design_finds_the_brute_force_optimum(n, ratio, max_time):
    """Minimum log spacing and a measurement-time limit: the exchange (one- and two-point
    moves, restarts) against every admissible subset of a 13-point grid."""
    case = paper_case("hsp-40-70", 573.15, 0.0)
    case = dataclasses.replace(case, source=dataclasses.replace(case.source,
                                                                beam_width=math.inf))
    grid = np.geomspace(0.03, 20.0, 13)
    out = d_optimal_frequencies(case, n, 0.03, 20.0, candidates=13, min_ratio=ratio,
                                max_time=max_time, rtol=1e-6)
    best, value = None, -math.inf
    for idx in itertools.combinations(range(13), n):
        f = grid[list(idx)]
        if np.any(f[1:] < f[:-1] * ratio * (1 - 1e-12)):
            continue
        if max_time is not None and measurement_time(f, 10.0) > max_time:
            continue
        v = predicted_errors(case, f, rtol=1e-6)["log_det"]
        if v > value:
            best, value = f, v
    np.testing.assert_allclose(out["optimal"]["frequencies"], best, rtol=1e-12)
    f = np.array(out["optimal"]["frequencies"])
    assert np.all(f[1:] / f[:-1] >= ratio * (1 - 1e-9))
    assert out["optimal"]["time_s"] == pytest.approx(np.sum(10.0 / f))
    if max_time is not None:
        assert out["optimal"]["time_s"] <= max_time


def test_design_spacing_time_and_refusals():
    assert measurement_time([0.05, 1.0, 10.0], periods=5) == pytest.approx(100 + 5 + 0.5)
    case = paper_case("cp-40-100", 623.15, 0.010)
    case = dataclasses.replace(case, source=dataclasses.replace(case.source,
                                                                beam_width=math.inf))
    loose = d_optimal_frequencies(case, 8, min_ratio=1.0, rtol=1e-6)["optimal"]
    f = np.array(loose["frequencies"])
    assert np.min(f[1:] / f[:-1]) < 1.2  # unconstrained: near-duplicates (the case)
    spaced = d_optimal_frequencies(case, 8, rtol=1e-6)["optimal"]
    f = np.array(spaced["frequencies"])
    assert np.min(f[1:] / f[:-1]) >= 1.25 * (1 - 1e-9)
    with pytest.raises(ConfigError, match="no 8 frequencies in .* spaced by a ratio of 3"):
        d_optimal_frequencies(case, 8, min_ratio=3.0)
    with pytest.raises(ConfigError, match="and 5 s"):
        d_optimal_frequencies(case, 8, max_time=5.0)


def test_design_from_a_fit_result_is_at_its_fitted_values_and_noise():
    case = paper_case("hsp-40-70", 573.15, 0.010)
    case = dataclasses.replace(case, source=dataclasses.replace(case.source,
                                                                beam_width=math.inf))
    truth = dataclasses.replace(case, bed=dataclasses.replace(case.bed, conductivity=0.4))
    theta = model_phasor(truth, PAPER_F, 1e-6)
    data = sweep_from_phasor(PAPER_F, theta * (1 + 0.02 * np.sin(np.arange(10))),
                             amplitude_std=0.02 * np.abs(theta))
    res = fit_sweep(data, case, rtol=1e-6)
    out = design_from_result(res, 4, candidates=21, rtol=1e-6)
    assert out["from_result"]["k_eff"] == res["k_eff"] and abs(res["k_eff"] - 0.4) < 0.05
    noise = float(np.median(data.amplitude_std / data.amplitude))
    assert out["noise"] == pytest.approx(noise)
    at_fit = d_optimal_frequencies(res.case, 4, params=("k_eff", "d_air"), noise=noise,
                                   candidates=21, rtol=1e-6)
    assert out["optimal"] == at_fit["optimal"]
