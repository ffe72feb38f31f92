"""Numerical edge cases are one line and exit 2, not a traceback (issue 23, class 8).

A detector calibration over equal readings (a singular matrix), lock-in records whose time
runs backwards or stands still, a single sample, a flat reference or detector, and
``mpr fit --max-nfev 0``.
"""

import numpy as np
import pytest

from granheat.errors import DataError
from granheat.mpr.calibration import calibrate_detector
from granheat.mpr.lockin import lockin


def _one_line_exit_2(code, err):
    assert code == 2, err
    assert len(err.strip().splitlines()) == 1 and "Traceback" not in err


T = np.linspace(0.0, 10.0, 400)
DET = 0.2 * np.cos(2 * np.pi * T - 0.4)
REF = np.cos(2 * np.pi * T)

RECORDS = {
    "reversed time": (T[::-1], DET, REF),
    "constant time": (np.zeros_like(T), DET, REF),
    "one sample": (T[:1], DET[:1], REF[:1]),
    "flat reference": (T, DET, np.full_like(T, 0.7)),
    "flat detector": (T, np.zeros_like(T), REF),
}


@pytest.mark.parametrize("name", RECORDS)
def test_bad_lockin_records_are_data_errors(name):
    t, det, ref = RECORDS[name]
    with pytest.raises(DataError):
        lockin(t, det, ref)


@pytest.mark.parametrize("name", RECORDS)
def test_bad_lockin_records_on_the_command_line(cli, tmp_path, name):
    t, det, ref = RECORDS[name]
    path = tmp_path / "rec.csv"
    path.write_text("time_s,detector_V,reference_V\n" + "".join(
        f"{a!r},{b!r},{c!r}\n" for a, b, c in zip(t, det, ref, strict=True)))
    code, _, err = cli("mpr", "lockin", path, "--out", tmp_path / "s.csv")
    _one_line_exit_2(code, err)
    assert not (tmp_path / "s.csv").exists()


@pytest.mark.parametrize("v, through_origin", [([1.0, 1.0, 1.0, 1.0], False),
                                               ([0.0, 0.0, 0.0], True)])
def test_a_detector_calibration_over_equal_readings_is_a_data_error(cli, tmp_path, v,
                                                                    through_origin):
    theta = [300.0 + i for i in range(len(v))]
    with pytest.raises(DataError, match="V_rms"):
        calibrate_detector(v, theta, through_origin=through_origin)
    path = tmp_path / "pairs.csv"
    path.write_text("detector_V_rms,pyrometer_K\n" + "".join(
        f"{a},{b}\n" for a, b in zip(v, theta, strict=True)))
    args = ["--through-origin"] if through_origin else []
    code, _, err = cli("mpr", "calibrate-detector", path, *args, "--out", tmp_path / "c.json")
    _one_line_exit_2(code, err)
    assert not (tmp_path / "c.json").exists()


def test_zero_pyrometer_sigmas_are_a_data_error():
    with pytest.raises(DataError, match="standard deviations"):
        calibrate_detector([1.0, 2.0, 3.0, 4.0], [2.0, 3.0, 4.0, 5.0], [0.0, 1.0, 1.0, 1.0])


def test_max_nfev_zero_is_a_usage_error(cli, tmp_path):
    from granheat.mpr.case import case_to_toml
    from granheat.mpr.fit import model_phasor
    from granheat.mpr.presets import paper_case
    from granheat.mpr.sweep_data import sweep_from_phasor, write_sweep

    case = paper_case("hsp-40-70", 573.15, 0.010)
    (tmp_path / "case.toml").write_text(case_to_toml(case))
    f = np.geomspace(0.1, 10, 6)
    write_sweep(tmp_path / "sweep.csv", sweep_from_phasor(f, np.abs(model_phasor(case, f,
                                                                                 1e-6))))
    code, _, err = cli("mpr", "fit", tmp_path / "sweep.csv", "--case", tmp_path / "case.toml",
                       "--max-nfev", "0", "--out", tmp_path / "r.json")
    _one_line_exit_2(code, err)
    assert "--max-nfev" in err and not (tmp_path / "r.json").exists()
