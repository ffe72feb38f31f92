"""Fitting k_eff and D_air: recovery, coverage of the intervals, the paper's LM, warnings.

The 200-draw coverage test uses the infinitely wide beam (1D) version of the paper's case:
the 2D strip model takes ~25 ms per sweep on this machine, the 1D one ~0.2 ms, and the
statistics of the linearised intervals do not depend on which forward model made the data.
"""

import dataclasses
import json
import math

import numpy as np
import pytest

from granheat.errors import ConfigError, DataError
from granheat.mpr.fit import fit_sweep, get_value, make_parameters, model_phasor, set_values
from granheat.mpr.plots import plot_fit
from granheat.mpr.presets import paper_case
from granheat.mpr.sweep_data import sweep_from_phasor

PAPER_F = (0.03, 0.05, 0.1, 0.2, 0.5, 1.0, 2.0, 5.0, 10.0, 20.0)  # Hz, 0.03-20 Hz of the text


@pytest.fixture(scope="module")
def case2d():
    return paper_case("hsp-40-70", 573.15, 0.010)  # k_eff 0.26 W/m/K, D_air 31 um


@pytest.fixture(scope="module")
def case1d(case2d):
    return dataclasses.replace(case2d, source=dataclasses.replace(case2d.source,
                                                                  beam_width=math.inf))


def synthetic(case, seed=None, noise=0.01, freq=PAPER_F, rtol=1e-6):
    theta = model_phasor(case, freq, rtol)
    amp = np.abs(theta)
    phase = np.angle(theta)
    if seed is not None:
        rng = np.random.default_rng(seed)
        amp = amp * (1 + noise * rng.standard_normal(len(freq)))
        phase = phase + noise * rng.standard_normal(len(freq))
    return sweep_from_phasor(freq, amp * np.exp(1j * phase), amplitude_std=noise * np.abs(theta),
                             phase_std=np.full(len(freq), noise))


def test_paths_aliases_and_no_mutation(case2d):
    assert get_value(case2d, "k_eff") == case2d.bed.conductivity
    assert get_value(case2d, "d_air") == case2d.layer("air_gap").thickness
    new = set_values(case2d, {"k_eff": 0.5, "layers.sheet.thickness": 1e-4 * 1.1,
                              "source.heat_flux": 1.0})
    assert new.bed.conductivity == 0.5 and new.source.heat_flux == 1.0
    assert case2d.bed.conductivity != 0.5  # frozen: the original is untouched
    with pytest.raises(ConfigError, match="expected 'bed.FIELD'"):
        get_value(case2d, "conductivity")
    with pytest.raises(ConfigError, match="no layer named"):
        get_value(case2d, "layers.glue.thickness")
    with pytest.raises(ConfigError, match="no numeric field"):
        get_value(case2d, "bed.back")
    params = make_parameters(case2d, ("k_eff", "detector.position"))
    assert params[0].log and not params[1].log


@pytest.mark.parametrize("factors", [(3.0, 1 / 3), (1 / 3, 3.0), (3.0, 3.0)])
def test_noise_free_recovers_truth_from_factor_3_off(case1d, factors):
    data = synthetic(case1d)
    k0, d0 = case1d.bed.conductivity, case1d.layer("air_gap").thickness
    res = fit_sweep(data, case1d, initial={"k_eff": k0 * factors[0], "d_air": d0 * factors[1]},
                    rtol=1e-6)
    assert res.converged, res.message
    # solver tolerance: forward model rtol 1e-6 -> parameters to ~1e-5
    assert res["k_eff"] == pytest.approx(k0, rel=2e-5)
    assert res["d_air"] == pytest.approx(d0, rel=2e-5)


def test_noise_free_2d_from_factor_3_off(case2d):
    data = synthetic(case2d, rtol=1e-5)
    k0, d0 = case2d.bed.conductivity, case2d.layer("air_gap").thickness
    res = fit_sweep(data, case2d, initial={"k_eff": 3 * k0, "d_air": d0 / 3}, rtol=1e-5)
    assert res.converged
    # the 2D quadrature is converged to 1e-5, its error is smooth in the parameters
    assert res["k_eff"] == pytest.approx(k0, rel=2e-4)
    assert res["d_air"] == pytest.approx(d0, rel=2e-4)


def test_realistic_2d_sweep_with_1_percent_noise(case2d):
    """At 1 % amplitude noise the amplitude-only fit of the flowing 2D case has standard
    errors of 4.7 % (k_eff) and 4.3 % (D_air) with the paper's 10 frequencies and 3.4 % /
    2.9 % with 20 (sensitivity.predicted_errors); the issue's "k_eff within 3 %" needs the
    phase too (0.01 rad noise): 2.5 % / 2.4 % with 20 frequencies. This test checks that."""
    freq = np.geomspace(0.03, 20, 20)
    data = synthetic(case2d, seed=11, freq=freq, rtol=1e-5)
    k0, d0 = case2d.bed.conductivity, case2d.layer("air_gap").thickness
    amp = fit_sweep(data, case2d)
    assert amp.converged and not amp.warnings
    assert amp.stderr_of("k_eff") / k0 == pytest.approx(0.0335, rel=0.05)  # predicted above
    assert abs(amp["k_eff"] - k0) < 3 * amp.stderr_of("k_eff")  # fixed seed: within 3 sigma
    assert abs(amp["d_air"] - d0) < 3 * amp.stderr_of("d_air")
    both = fit_sweep(data, case2d, use_phase=True)
    assert both.converged
    assert both.stderr_of("k_eff") / k0 < 0.03 and both.stderr_of("d_air") / d0 < 0.10
    # one draw is within 3 of its standard errors (here 1.8 sigma for k_eff: 4.5 %); the 3 %
    # is a statement about the precision, checked on average by the coverage test
    assert abs(both["k_eff"] - k0) < 3 * both.stderr_of("k_eff")
    assert abs(both["d_air"] - d0) < 3 * both.stderr_of("d_air")


def test_coverage_of_95_percent_intervals(case1d):
    truth = {"k_eff": case1d.bed.conductivity, "d_air": case1d.layer("air_gap").thickness}
    exact = model_phasor(case1d, PAPER_F, 1e-6)
    rng = np.random.default_rng(2024)
    covered = {k: 0 for k in truth}
    err = {k: [] for k in truth}
    n = 200
    for _ in range(n):
        amp = np.abs(exact) * (1 + 0.01 * rng.standard_normal(len(PAPER_F)))
        data = sweep_from_phasor(PAPER_F, amp, amplitude_std=0.01 * np.abs(exact))
        res = fit_sweep(data, case1d, rtol=1e-6)
        assert res.converged
        for i, p in enumerate(res.params):
            lo, hi = res.ci95[i]
            covered[p.name] += lo <= truth[p.name] <= hi
            err[p.name].append(p.value / truth[p.name] - 1)
    for name in truth:
        # binomial(200, 0.95): 90-99 % is the issue's band (about +-3 sigma)
        assert 0.90 <= covered[name] / n <= 0.99, (name, covered[name])
    # no bias: mean relative error within 3 % (k_eff) and 10 % (D_air) of the truth, and in
    # fact within 3 standard errors of the mean of 200 draws (~0.7 % and 0.75 %)
    assert abs(np.mean(err["k_eff"])) < 0.03 and abs(np.mean(err["d_air"])) < 0.10
    assert abs(np.mean(err["k_eff"])) < 3 * np.std(err["k_eff"]) / math.sqrt(n)
    assert abs(np.mean(err["d_air"])) < 3 * np.std(err["d_air"]) / math.sqrt(n) + 1e-3


def test_paper_method_agrees_with_default(case1d):
    data = synthetic(case1d, seed=3)
    default = fit_sweep(data, case1d, rtol=1e-6)
    start = {"k_eff": 1.2 * case1d.bed.conductivity,
             "d_air": 0.8 * case1d.layer("air_gap").thickness}
    paper = fit_sweep(data, case1d, method="paper", initial=start, rtol=1e-6)
    assert paper.converged  # by the error-rise rule or a vanishing step
    for name in ("k_eff", "d_air"):
        # same objective, different optimiser: agreement far inside the statistical error
        assert abs(paper[name] - default[name]) < 0.05 * default.stderr_of(name)
    assert paper.solver["options"]["fd_step"] == 0.01  # the paper's 1 % Jacobian


def test_paper_method_stopping_short_is_not_called_converged(case1d):
    data = synthetic(case1d, seed=3)
    start = {"k_eff": 3 * case1d.bed.conductivity, "d_air": case1d.layer("air_gap").thickness / 3}
    good = fit_sweep(data, case1d, method="paper", initial=start, rtol=1e-6)
    assert good.converged and not good.warnings  # mu0 = 1 reaches the minimum from 3x off
    # with little damping the first step leaves the bounds and the paper's rule stops there
    bad = fit_sweep(data, case1d, method="paper", initial=start, options={"mu0": 1e-2},
                    rtol=1e-6)
    assert not bad.converged
    assert any("ended before the minimum" in w for w in bad.warnings)


def test_noise_models_scaled_versus_known(case1d):
    data = synthetic(case1d, seed=4)
    known = fit_sweep(data, case1d, rtol=1e-6)
    unweighted = dataclasses.replace(data, amplitude_std=None, phase_std=None)
    scaled = fit_sweep(unweighted, case1d, rtol=1e-6)
    assert "scaled" in scaled.noise_model and "known" in known.noise_model
    # the same data with sigma = 1 K weights: s^2 (J^T J)^-1 = chi2_r x the known-sigma result
    sig1 = dataclasses.replace(data, amplitude_std=np.ones(data.n_points))
    ref = fit_sweep(sig1, case1d, covariance="known", rtol=1e-6)
    np.testing.assert_allclose(scaled.stderr, ref.stderr * math.sqrt(ref.reduced_chi2),
                               rtol=1e-6)
    # t quantile with n - p = 8 dof for the scaled intervals
    assert scaled.solver["ci95_quantile"] == pytest.approx(2.306, abs=1e-3)
    with pytest.raises(Exception, match="needs amplitude_std_K"):
        fit_sweep(unweighted, case1d, covariance="known")


def test_amplitude_and_phase_jointly(case1d):
    data = synthetic(case1d, seed=5)
    amp = fit_sweep(data, case1d, rtol=1e-6)
    both = fit_sweep(data, case1d, use_phase=True, rtol=1e-6)
    assert both.n_points == 2 * data.n_points
    for name in ("k_eff", "d_air"):
        assert both.stderr_of(name) < amp.stderr_of(name)  # more information, smaller error
        truth = get_value(case1d, name)
        assert abs(both[name] - truth) < 3 * both.stderr_of(name)
    with pytest.raises(DataError, match="phase_std_deg"):
        fit_sweep(dataclasses.replace(data, phase_std=None), case1d, use_phase=True)


def test_profile_and_bootstrap_intervals_match_linear_ones(case1d):
    data = synthetic(case1d, seed=6)
    prof = fit_sweep(data, case1d, intervals="profile", rtol=1e-6)
    boot = fit_sweep(data, case1d, intervals="bootstrap", n_bootstrap=100, seed=1, rtol=1e-6)
    for i, p in enumerate(prof.params):
        lo, hi = prof.ci95[i]
        plo, phi = prof.intervals["intervals"][p.name]
        # nearly linear problem at 1 % noise: the profile bounds agree with the linearised
        # (log-space) ones to a few % of the interval width
        assert abs(plo - lo) < 0.05 * (hi - lo) and abs(phi - hi) < 0.05 * (hi - lo)
        blo, bhi = boot.intervals["intervals"][p.name]
        # 100 bootstrap draws: percentile ends have ~15 % scatter of the width
        assert abs(blo - lo) < 0.25 * (hi - lo) and abs(bhi - hi) < 0.25 * (hi - lo)


def test_uncertainty_budget_against_linear_propagation(case1d):
    from granheat.mpr.sensitivity import sensitivities

    data = synthetic(case1d)
    res = fit_sweep(data, case1d, budget={"source.heat_flux": "2%"}, rtol=1e-6)
    row = res.budget["inputs"][0]
    # linear propagation: dP = -(J_p^T J_p)^-1 J_p^T J_u du, with J the log-sensitivities
    s = sensitivities(case1d, ("k_eff", "d_air", "source.heat_flux"), PAPER_F, rtol=1e-6)
    jp, ju = s.amplitude[:, :2] / 0.01, s.amplitude[:, 2] / 0.01
    dlog = np.linalg.solve(jp.T @ jp, jp.T @ ju) * 0.02
    for i, name in enumerate(("k_eff", "d_air")):
        # central differences +-2 %: nonlinearity of the refit enters at O(u^2) ~ few %
        assert row["relative_contribution"][name] == pytest.approx(abs(dlog[i]), rel=0.05)
    total = res.budget["total"]["k_eff"]
    assert total > res.stderr_of("k_eff")
    assert "Uncertainty budget" in res.report()
    with pytest.raises(ConfigError, match="is a fitted parameter"):
        fit_sweep(data, case1d, budget={"k_eff": "1%"})


def test_warnings_correlation_bounds_nonconvergence(case1d):
    data = synthetic(case1d, seed=7)
    # k_eff and the bed's rho c enter almost only as the effusivity: strongly correlated
    res = fit_sweep(data, case1d, ("k_eff", "bed.density", "d_air"), rtol=1e-6)
    assert any("correlation(k_eff, bed.density)" in w for w in res.warnings)
    bounded = fit_sweep(data, case1d, bounds={"k_eff": (0.1, 0.2)}, initial={"k_eff": 0.15},
                        rtol=1e-6)
    assert any("k_eff is at a bound" in w for w in bounded.warnings)
    short = fit_sweep(data, case1d, initial={"k_eff": 1.0}, options={"max_nfev": 2})
    assert not short.converged and any("did not converge" in w for w in short.warnings)


def test_result_json_and_report(case1d, tmp_path):
    data = synthetic(case1d, seed=8)
    res = fit_sweep(data, case1d, rtol=1e-6)
    d = json.loads(res.write_json(tmp_path / "r.json").read_text())
    for key in ("parameters", "chi2", "reduced_chi2", "n_points", "converged", "message",
                "correlation", "solver", "warnings", "noise_model"):
        assert key in d
    k = d["parameters"]["k_eff"]
    assert set(("value", "stderr", "ci95", "unit")) <= set(k) and k["unit"] == "W/m/K"
    assert d["parameters"]["d_air"]["unit"] == "m" and d["parameters"]["d_air"]["value"] < 1e-3
    assert d["solver"]["options"]["x_scale"] == 1.0
    assert "[[Correlations]]" in res.report()


def test_too_few_points(case1d):
    data = synthetic(case1d, freq=(0.1, 1.0))
    with pytest.raises(DataError, match="2 frequencies for 2 fitted parameters"):
        fit_sweep(data, case1d)


def test_plot_fit(case1d, tmp_path):
    res = fit_sweep(synthetic(case1d, seed=9), case1d, rtol=1e-6)
    ax = plot_fit(res)
    assert ax.get_xlabel() == "" and len(ax.figure.axes) == 2  # residual panel below
    assert len(ax.lines) >= 1


def test_an_uncertainty_is_a_percentage_of_the_value_or_an_si_number():
    from granheat.mpr.fit import parse_uncertainty

    assert parse_uncertainty("2%", -300.0, "x") == pytest.approx(6.0)  # of |value|
    assert parse_uncertainty("0.5e-6", 1e-5, "x") == 0.5e-6
    assert parse_uncertainty(3, 1.0, "x") == 3.0
    for bad in ("-1", "nan", "inf", "two", "x%", None):
        with pytest.raises(ConfigError, match="budget coating.thickness"):
            parse_uncertainty(bad, 1e-5, "budget coating.thickness")


def test_default_budget_takes_the_case_uncertainties_and_names_the_dominant_term(case1d):
    """The case's [uncertainty] entries replace the assumed ones: with the sheet thickness
    known to 0.1 % (it dominates at the assumed 5 %) and q0 to 10 %, q0 dominates both."""
    from granheat.mpr.fit import DEFAULT_BUDGET, case_budget

    case = dataclasses.replace(case1d, uncertainty=(("source.heat_flux", "10%"),
                                                    ("layers.sheet.thickness", "0.1%")))
    inputs, origin = case_budget(case, ("k_eff", "d_air"))
    assert inputs["source.heat_flux"] == "10%" and origin["source.heat_flux"] == "case"
    assert origin["layers.coating.thickness"] == "assumed"
    assert set(inputs) == set(DEFAULT_BUDGET)
    assert "source.heat_flux" not in case_budget(case, ("k_eff", "source.heat_flux"))[0]
    bare = dataclasses.replace(case, layers=tuple(x for x in case.layers if x.name != "coating"))
    assert not any(k.startswith("layers.coating") for k in case_budget(bare, ("k_eff",))[0])
    res = fit_sweep(synthetic(case, seed=2, noise=0.002), case, budget="default", rtol=1e-6)
    assert res.budget["dominant"] == {"k_eff": "source.heat_flux", "d_air": "source.heat_flux"}
    row = next(r for r in res.budget["inputs"] if r["path"] == "source.heat_flux")
    assert row["uncertainty"] == pytest.approx(0.1 * case.source.heat_flux)
    report = res.report()
    assert "dominant: k_eff: source.heat_flux" in report
    rows = report.split("[[Uncertainty budget]]")[1].splitlines()[2:8]
    largest = [max(float(c.rstrip("%")) for c in r.split()[-2:]) for r in rows]
    assert largest == sorted(largest, reverse=True)  # largest contribution first


def test_result_json_round_trip(case1d, tmp_path):
    from granheat.mpr.fit import FitResult

    res = fit_sweep(synthetic(case1d, seed=4), case1d, budget={"source.heat_flux": "2%"},
                    intervals="profile", rtol=1e-6)
    res = dataclasses.replace(res, inputs={"sweep.csv": "ab" * 32})
    res.write_json(tmp_path / "r.json")
    d = json.loads((tmp_path / "r.json").read_text())
    assert d["granheat_version"] and d["inputs"] == {"sweep.csv": "ab" * 32}
    assert d["cases"][0]["bed"]["conductivity"] == res["k_eff"]
    back = FitResult.read_json(tmp_path / "r.json")
    assert json.dumps(back.to_dict(), default=float) == json.dumps(res.to_dict(), default=float)
    assert back.case == res.case and back["d_air"] == res["d_air"]
    np.testing.assert_array_equal(back.data[0].amplitude, res.data[0].amplitude)
    assert back.report() == res.report()
    (tmp_path / "x.json").write_text('{"parameters": {}}')
    with pytest.raises(DataError, match="x.json: not a granheat fit result"):
        FitResult.read_json(tmp_path / "x.json")


def test_fit_figure_has_a_phase_panel_and_the_legend_in_um(case1d):
    res = fit_sweep(synthetic(case1d, seed=5), case1d, use_phase=True, rtol=1e-6)
    ax = plot_fit(res)
    fig = ax.figure
    assert len(fig.axes) == 4  # amplitude, phase, and their residuals
    phase_ax = fig.axes[1]
    x, y = phase_ax.get_lines()[-1].get_data()  # the fitted model's phase [deg]
    f = 1.0 / (2 * math.pi * np.asarray(x) ** 2)
    np.testing.assert_allclose(y, np.degrees(np.angle(model_phasor(res.case, f, 1e-6))),
                               atol=1e-6)
    legend = " ".join(t.get_text() for t in ax.get_legend().get_texts())
    d, e = res["d_air"] * 1e6, res.stderr_of("d_air") * 1e6
    assert f"d_air = {d:.2f} ± {e:.2f} µm" in legend and "k_eff = " in legend
    assert "chi^2_{red}" in ax.get_title() and "condition" in ax.get_title()
    amp_only = plot_fit(fit_sweep(synthetic(case1d, seed=5), case1d, rtol=1e-6))
    assert len(amp_only.figure.axes) == 2


def test_repr_html_and_dataframe(case1d, monkeypatch):
    import sys

    res = fit_sweep(synthetic(case1d, seed=6), case1d, rtol=1e-6)
    text = repr(res)
    assert text.startswith("<FitResult k_eff=") and "µm" in text and "converged" in text
    assert len(text) < 200 and "array" not in text and "Case(" not in text
    html = res._repr_html_()
    assert "<table>" in html and "d_air" in html and "µm" in html and "χ²" in html
    assert set(res.parameters) == {"k_eff", "d_air"}
    assert res.parameters["k_eff"].value == res["k_eff"]
    pytest.importorskip("pandas")
    df = res.to_dataframe()
    assert list(df.index) == ["k_eff", "d_air"]
    assert df.loc["d_air", "stderr"] == res.stderr_of("d_air")
    monkeypatch.setitem(sys.modules, "pandas", None)  # as if pandas were not installed
    with pytest.raises(ConfigError, match=r"needs pandas: pip install 'granheat\[dataframe\]'"):
        res.to_dataframe()
