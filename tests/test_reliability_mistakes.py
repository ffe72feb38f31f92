"""Mistakes that used to pass with exit 0 (issue 23, class 7).

A negative coating thickness, a noise <= 0 or negative, a packing with a sphere far outside
its box are one line and exit 2 with nothing written; a fit the data cannot constrain says
"not identifiable" and exits non-zero instead of reporting "converged".
"""

import dataclasses
import math

import numpy as np
import pytest

from granheat.errors import ConfigError
from granheat.mpr.calibration import reference_case
from granheat.mpr.case import case_to_toml
from granheat.mpr.fit import fit_sweep, model_phasor, parse_uncertainty
from granheat.mpr.presets import paper_case
from granheat.mpr.sweep_data import sweep_from_phasor, write_sweep
from granheat.packing import Packing, write_packing
from granheat.testing import simple_cubic


def _one_line_exit_2(code, err):
    assert code == 2, err
    assert len(err.strip().splitlines()) == 1 and "Traceback" not in err


def _case():
    c = paper_case("hsp-40-70", 573.15, 0.010)
    return dataclasses.replace(c, source=dataclasses.replace(c.source, beam_width=math.inf))


@pytest.fixture()
def inputs(tmp_path):
    c = _case()
    (tmp_path / "case.toml").write_text(case_to_toml(c))
    f = np.array([0.5, 1.0, 1.5, 2.0, 3.0])
    write_sweep(tmp_path / "ref.csv", sweep_from_phasor(f, np.abs(
        model_phasor(reference_case(), f, 1e-6))))
    return tmp_path


def _listing(folder):
    return sorted(p.name for p in folder.iterdir())


@pytest.mark.parametrize("thickness", ["-10 um", "-1e-5", "nan um"])
def test_a_negative_coating_thickness_is_refused(cli, inputs, thickness):
    before = _listing(inputs)
    code, _, err = cli("mpr", "calibrate", inputs / "ref.csv", "--method", "full",
                       "--coating-thickness", thickness, "--out", inputs / "cal.json")
    _one_line_exit_2(code, err)
    assert "--coating-thickness" in err and _listing(inputs) == before
    with pytest.raises(ConfigError, match="coating thickness"):
        reference_case(coating_thickness=-1e-5)


@pytest.mark.parametrize("noise", ["-1%", "0", "0%", "-0.01", "nan%"])
def test_a_noise_that_is_not_positive_is_refused(cli, inputs, noise):
    before = _listing(inputs)
    code, out, err = cli("mpr", "sensitivity", inputs / "case.toml", "--noise", noise,
                         "--out", inputs / "s.csv")
    _one_line_exit_2(code, err)
    assert "--noise" in err and out == "" and _listing(inputs) == before


def test_a_negative_percentage_is_not_an_uncertainty():
    with pytest.raises(ConfigError):
        parse_uncertainty("-2%", 10.0, "--budget")


def test_a_sphere_far_outside_its_box_is_refused(cli, tmp_path):
    good = simple_cubic(3, 0.5e-3, wall_axis=1)
    centres = np.array(good.centres)
    centres[4] += (0.5, 0.0, 0.0)
    bad = Packing(centres, good.radii, good.lo, good.hi, good.periodic, good.walls)
    for name in ("bed.npz", "bed.csv"):
        write_packing(tmp_path / name, bad)
        code, _, err = cli("keff", tmp_path / name, "--table", tmp_path / "k.csv")
        _one_line_exit_2(code, err)
        assert "outside the box" in err and not (tmp_path / "k.csv").exists()


def _sweep(f, noise=0.01, seed=1):
    c = _case()
    amp = np.abs(model_phasor(c, f, 1e-6))
    rng = np.random.default_rng(seed)
    return c, sweep_from_phasor(f, amp * (1 + noise * rng.standard_normal(len(f))),
                                amplitude_std=noise * amp)


def test_a_fit_the_data_cannot_constrain_is_not_identifiable(cli, tmp_path):
    c, data = _sweep(np.array([0.3, 1.0, 3.0]))
    result = fit_sweep(data, c)
    assert not result.identifiable and not result.converged
    assert "not identifiable" in result.report()
    assert "3 points for 2 parameters" in result.message
    assert result.to_dict()["identifiable"] is False

    (tmp_path / "case.toml").write_text(case_to_toml(c))
    write_sweep(tmp_path / "sweep.csv", data)
    code, out, err = cli("mpr", "fit", tmp_path / "sweep.csv", "--case", tmp_path / "case.toml")
    assert code != 0 and "not identifiable" in out + err and "Traceback" not in err


def test_a_well_constrained_fit_is_identifiable():
    c, data = _sweep(np.geomspace(0.03, 10, 12))
    result = fit_sweep(data, c)
    assert result.identifiable and result.converged, result.message


def test_an_empty_velocity_for_a_dem_preset_is_refused(tmp_path, cli):
    """``dem run demo --velocity ""`` ran the preset at its own velocity (an empty string
    read as no option)."""
    code, _, err = cli("dem", "run", "demo", "--velocity", "", "--out", tmp_path / "run")
    _one_line_exit_2(code, err)
    assert "--velocity" in err and not (tmp_path / "run").exists()


@pytest.mark.parametrize("command", [["keff", "-T", "300 degC", "--model", "zbs"],
                                     ["wall-gap", "-T", "300 degC", "--direction", "y"]])
def test_a_packing_without_spheres_is_refused_at_reading(tmp_path, cli, command):
    """A packing file with its header and no rows gave 'ZBS: porosity 1.0' (keff) or numpy
    warnings and 'interior (nan, nan)' (wall-gap); found by
    tests/test_reliability_properties.py."""
    path = tmp_path / "bed.csv"
    write_packing(path, simple_cubic(3, 1e-3, 1e-5, wall_axis=1))
    lines = path.read_text().splitlines()
    path.write_text(lines[0] + "\n")  # the header row; the box stays in bed.csv.json
    code, _, err = cli(command[0], path, *command[1:])
    _one_line_exit_2(code, err)
    assert "bed.csv: no spheres" in err


@pytest.mark.parametrize("name, edit, message", [
    ("bed.csv", lambda text: text.replace(",0.001\n", ",1e300\n", 1),
     "radius_m: 1e+300 is outside"),
    ("bed.csv", lambda text: text.replace(",0.001\n", ",0.05\n", 1), "is wider than its box"),
    ("bed.csv.json", lambda text: text.replace("0.00597,", "1e300,", 1),
     "the box reaches 1e+300 m"),
])
def test_a_packing_with_an_absurd_sphere_or_box_is_refused(tmp_path, cli, name, edit,
                                                           message):
    """A sphere of radius 1e300 m passed the reader (its reach kept it 'inside' the box);
    found by tests/test_reliability_properties.py."""
    path = tmp_path / "bed.csv"
    write_packing(path, simple_cubic(3, 1e-3, 1e-5, wall_axis=1))
    edited = tmp_path / name
    text = edited.read_text()
    assert edit(text) != text
    edited.write_text(edit(text))
    code, _, err = cli("keff", path, "-T", "300 degC", "--model", "zbs")
    _one_line_exit_2(code, err)
    assert message in err
