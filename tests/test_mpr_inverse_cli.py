"""The inverse-analysis commands end to end, through granheat's entry point."""

import dataclasses
import json
import math

import numpy as np
import pytest

from granheat.cli import main
from granheat.errors import DataError
from granheat.mpr.calibration import reference_case
from granheat.mpr.case import case_to_toml, read_case
from granheat.mpr.fit import model_phasor
from granheat.mpr.presets import paper_case
from granheat.mpr.sweep_data import sweep_from_phasor, write_sweep

F = (0.03, 0.05, 0.1, 0.2, 0.5, 1.0, 2.0, 5.0, 10.0, 20.0)


def run(argv):
    """Exit code of ``granheat ARGV`` (0 when main returns normally)."""
    try:
        main(argv)
    except SystemExit as exc:
        return exc.code
    return 0


@pytest.fixture()
def files(tmp_path):
    c = paper_case("hsp-40-70", 573.15, 0.010)
    c = dataclasses.replace(c, source=dataclasses.replace(c.source, beam_width=math.inf))
    (tmp_path / "case.toml").write_text(case_to_toml(c))
    theta = model_phasor(c, F, 1e-6)
    rng = np.random.default_rng(1)
    amp = np.abs(theta) * (1 + 0.01 * rng.standard_normal(len(F)))
    write_sweep(tmp_path / "sweep.csv", sweep_from_phasor(F, amp,
                                                          amplitude_std=0.01 * np.abs(theta)))
    return tmp_path, c


def test_fit_command_writes_json_and_plot(files, capsys):
    tmp, case = files
    code = run(["mpr", "fit", str(tmp / "sweep.csv"), "--case", str(tmp / "case.toml"),
                "--out", str(tmp / "r.json"), "--plot", str(tmp / "fit.png"),
                "--initial", "k_eff=0.8,d_air=10 um", "--no-budget"])
    assert code == 0
    res = json.loads((tmp / "r.json").read_text())
    assert "budget" not in res
    # traceable: the inputs' hashes, granheat's version, the fitted case
    import hashlib
    assert res["inputs"] == {str(tmp / name): hashlib.sha256((tmp / name).read_bytes())
                             .hexdigest() for name in ("sweep.csv", "sweep.csv.json",
                                                       "case.toml")}
    assert res["granheat_version"] and "bed" in res["cases"][0]
    assert res["converged"] and res["parameters"]["k_eff"]["unit"] == "W/m/K"
    k = res["parameters"]["k_eff"]
    assert abs(k["value"] - case.bed.conductivity) < 3 * k["stderr"]
    assert (tmp / "fit.png").stat().st_size > 1000
    assert "[[Parameters]]" in capsys.readouterr().out


def test_nonconverged_fit_exits_nonzero(files, capsys):
    tmp, _ = files
    code = run(["mpr", "fit", str(tmp / "sweep.csv"), "--case", str(tmp / "case.toml"),
                "--initial", "k_eff=1.0", "--max-nfev", "2", "--out", str(tmp / "r.json")])
    assert code == 1
    assert "no uncertainty budget: the fit did not converge" in capsys.readouterr().err
    assert json.loads((tmp / "r.json").read_text())["converged"] is False


def test_bad_data_is_one_line_exit_2(files, capsys):
    tmp, _ = files
    (tmp / "bad.csv").write_text("frequency_Hz,amplitude_K\n0.1,1\n0.2,-3\n")
    code = run(["mpr", "fit", str(tmp / "bad.csv"), "--case", str(tmp / "case.toml")])
    err = capsys.readouterr().err.strip()
    assert code == 2 and len(err.splitlines()) == 1
    assert "bad.csv: line 3: amplitude_K must be positive" in err


def test_calibrate_writes_q0_into_case(files, capsys):
    tmp, _ = files
    ref = reference_case(heat_flux=4321.0)
    f = np.array([0.5, 1.0, 1.5, 2.0, 3.0])
    write_sweep(tmp / "ref.csv", sweep_from_phasor(f, model_phasor(ref, f, 1e-6)))
    code = run(["mpr", "calibrate", str(tmp / "ref.csv"), "--reference", "borosilicate",
                "--case", str(tmp / "case.toml"), "--write-case", str(tmp / "cal.toml"),
                "--out", str(tmp / "cal.json")])
    assert code == 0
    out = capsys.readouterr().out
    assert "slope rule vs full fit" in out
    # the full fit is exact on its own model; 1e-5 from the forward tolerance
    assert read_case(tmp / "cal.toml").source.heat_flux == pytest.approx(4321.0, rel=1e-5)
    cal = json.loads((tmp / "cal.json").read_text())
    # noise-free: the uncertainty is the effusivity's (27/1422 = 1.9 %), slightly diluted in
    # the full fit because the coating carries part of the response (1.77 % here)
    slope, full = cal["calibrations"]
    assert slope["heat_flux_std"] / slope["heat_flux"] == pytest.approx(27 / 1422, rel=0.01)
    assert 0.85 * 27 / 1422 < full["heat_flux_std"] / full["heat_flux"] < 27 / 1422
    # q0's uncertainty is data in the written case, and the fit's default budget uses it
    calibrated = read_case(tmp / "cal.toml")
    assert calibrated.uncertainties == {"source.heat_flux": full["heat_flux_std"]}
    assert '"source.heat_flux" = ' in (tmp / "cal.toml").read_text()
    capsys.readouterr()
    assert run(["mpr", "fit", str(tmp / "sweep.csv"), "--case", str(tmp / "cal.toml"),
                "--out", str(tmp / "r.json")]) in (0, 1)
    report = capsys.readouterr().out
    assert "[[Uncertainty budget]]" in report and "dominant:" in report
    budget = json.loads((tmp / "r.json").read_text())["budget"]
    row = next(r for r in budget["inputs"] if r["path"] == "source.heat_flux")
    assert row["origin"] == "case" and row["uncertainty"] == full["heat_flux_std"]


def test_detector_lockin_and_sensitivity_commands(files, capsys):
    tmp, _ = files
    (tmp / "pairs.csv").write_text("detector_V_rms,pyrometer_K\n0.1,1.02\n0.2,2.01\n"
                                   "0.3,2.99\n0.4,4.02\n")
    assert run(["mpr", "calibrate-detector", str(tmp / "pairs.csv"), "--out",
                str(tmp / "det.json")]) == 0
    t = np.arange(0, 40.0, 0.01)
    v = 0.3 * math.sqrt(2) * np.cos(2 * math.pi * 0.5 * t - 1.0)
    ref = np.cos(2 * math.pi * 0.5 * t)
    (tmp / "rec.csv").write_text("# frequency_Hz = 0.5\ntime_s,detector_V,reference_V\n" +
                                 "".join(f"{a},{b},{c}\n" for a, b, c in zip(t, v, ref,
                                                                             strict=True)))
    assert run(["mpr", "lockin", str(tmp / "rec.csv"), "--out", str(tmp / "sw.csv"),
                "--detector-calibration", str(tmp / "det.json")]) == 0
    line = (tmp / "sw.csv").read_text().splitlines()[1].split(",")
    det = json.loads((tmp / "det.json").read_text())
    # noise-free: V_rms = 0.3 exactly, phase -1 rad
    assert float(line[1]) == pytest.approx(det["gain_K_per_V"] * 0.3 + det["offset_K"])
    assert float(line[3]) == pytest.approx(math.degrees(-1.0), abs=1e-6)
    # without the calibration the sweep is labelled in volts, and the fit applies it
    assert run(["mpr", "lockin", str(tmp / "rec.csv"), "--out", str(tmp / "swv.csv")]) == 0
    assert (tmp / "swv.csv").read_text().startswith("frequency_Hz,amplitude (V),")
    from granheat.mpr.calibration import DetectorCalibration
    from granheat.mpr.sweep_data import read_sweep
    with pytest.raises(DataError, match="in volts"):
        read_sweep(tmp / "swv.csv")
    later = read_sweep(tmp / "swv.csv",
                       detector_calibration=DetectorCalibration.read_json(tmp / "det.json"))
    assert later.amplitude[0] == pytest.approx(float(line[1]), rel=1e-9)
    assert run(["mpr", "sensitivity", str(tmp / "case.toml"), "--params", "k_eff,d_air",
                "--design", "4", "--plot", str(tmp / "s.png")]) == 0
    out = capsys.readouterr().out
    assert "optimal" in out and (tmp / "s.png").exists()


def test_fit_reads_a_lockin_log_through_a_column_map_and_detector_calibration(files, capsys):
    """A rig with a hardware lock-in: a semicolon log with decimal commas, R in uV rms,
    its own column names, and the detector calibration of calibrate-detector."""
    tmp, case = files
    gain, offset = 2.0e5, 0.002                         # K/V, K
    v_true = np.linspace(1e-6, 2e-5, 6)
    pairs = "detector_V_rms,pyrometer_K\n" + "".join(
        f"{float(v)!r},{float(gain * v + offset)!r}\n" for v in v_true)
    (tmp / "pairs.csv").write_text(pairs)
    assert run(["mpr", "calibrate-detector", str(tmp / "pairs.csv"),
                "--out", str(tmp / "det.json")]) == 0
    theta = np.abs(model_phasor(case, F, 1e-6))
    rng = np.random.default_rng(3)
    amp = theta * (1 + 0.01 * rng.standard_normal(len(F)))
    rows = "".join(f"{f};{(a - offset) / gain * 1e6:.8f};{0.01 * t / gain * 1e6:.8f}\n"
                   .replace(".", ",") for f, a, t in zip(F, amp, theta, strict=True))
    (tmp / "log.txt").write_text("Freq;Lockin R [uV];Rsd [uV]\n" + rows)
    argv = ["mpr", "fit", str(tmp / "log.txt"), "--case", str(tmp / "case.toml"),
            "--initial", "k_eff=0.8,d_air=10 um", "--out", str(tmp / "r.json"),
            "--columns", "frequency=Freq (Hz),amplitude=Lockin R,amplitude_std=Rsd",
            "--no-budget"]
    assert run(argv) == 2  # volts without the calibration
    err = capsys.readouterr().err.strip()
    assert "log.txt: amplitude, amplitude_std in volts" in err and len(err.splitlines()) == 1
    assert run(argv + ["--detector-calibration", str(tmp / "det.json")]) == 0
    k = json.loads((tmp / "r.json").read_text())["parameters"]["k_eff"]
    assert abs(k["value"] - case.bed.conductivity) < 3 * k["stderr"]


def test_design_from_a_previous_fit_with_time_limit(files, capsys):
    tmp, _ = files
    assert run(["mpr", "fit", str(tmp / "sweep.csv"), "--case", str(tmp / "case.toml"),
                "--out", str(tmp / "r.json"), "--no-budget"]) == 0
    capsys.readouterr()
    assert run(["mpr", "sensitivity", "--from-result", str(tmp / "r.json"), "--design", "4",
                "--max-time", "15 min", "--params", "k_eff,d_air"]) == 0
    out = capsys.readouterr().out
    assert "design at the fitted values: k_eff = " in out
    line = next(ln for ln in out.splitlines() if ln.startswith("optimal"))
    minutes = float(line.split(";")[-1].split()[0])
    assert minutes <= 15 and "at 10 periods" in line
    freqs = [float(f) for f in line.split(":")[1].split("Hz")[0].split(",")]
    assert all(b / a >= 1.25 * 0.999 for a, b in zip(freqs, freqs[1:], strict=False))
    assert run(["mpr", "sensitivity", str(tmp / "case.toml"), "--from-result",
                str(tmp / "r.json")]) == 2
    assert "not both" in capsys.readouterr().err


def test_calibrate_reads_an_instrument_file_with_a_column_map(files):
    tmp, _ = files
    ref = reference_case(heat_flux=4321.0)
    f = np.array([0.5, 1.0, 1.5, 2.0, 3.0])
    amp = np.abs(model_phasor(ref, f, 1e-6))
    write_sweep(tmp / "ref.csv", sweep_from_phasor(f, amp))
    (tmp / "ref.txt").write_text("Hz;T amplitude\n" + "".join(
        f"{x};{a * 1e3:.12f}\n".replace(".", ",") for x, a in zip(f, amp, strict=True)))
    q = []
    for name, extra in (("ref.csv", []),
                        ("ref.txt", ["--columns", "frequency=Hz [Hz],amplitude=T amplitude (mK)"])):
        assert run(["mpr", "calibrate", str(tmp / name), "--method", "slope",
                    "--out", str(tmp / f"{name}.json"), *extra]) == 0
        q.append(json.loads((tmp / f"{name}.json").read_text())["heat_flux"])
    assert q[1] == pytest.approx(q[0], rel=1e-9)
