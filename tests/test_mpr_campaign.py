"""Campaigns: manifest, per-dataset fits, tidy table, summary, Fig. 2 and global fits.

The datasets are synthetic sweeps of the 1D (wide-beam) version of the paper's stack so
that eight fits take well under a second; the campaign machinery does not depend on it.
"""

import csv
import dataclasses
import math

import numpy as np
import pytest

from granheat.errors import ConfigError
from granheat.mpr.campaign import read_manifest, run_campaign, write_outputs
from granheat.mpr.case import case_to_toml
from granheat.mpr.fit import model_phasor
from granheat.mpr.presets import paper_case
from granheat.mpr.sweep_data import SweepMetadata, sweep_from_phasor, write_sweep

F = (0.03, 0.05, 0.1, 0.2, 0.5, 1.0, 2.0, 5.0, 10.0, 20.0)
TRUTH_K = {(573.15, 0.0): 0.30, (573.15, 0.01): 0.26, (923.15, 0.0): 0.36,
           (923.15, 0.01): 0.31}
TRUTH_D = {0.0: 20.5e-6, 0.01: 31e-6}


def base_case():
    c = paper_case("hsp-40-70", 573.15, 0.0)
    return dataclasses.replace(c, source=dataclasses.replace(c.source, beam_width=math.inf))


def make_campaign(tmp_path, shared=False, workers=1):
    case = base_case()
    (tmp_path / "case.toml").write_text(case_to_toml(case))
    rng = np.random.default_rng(0)
    entries = []
    for (t, u), k in TRUTH_K.items():
        truth = dataclasses.replace(case, bed=dataclasses.replace(case.bed, conductivity=k))
        truth = truth.with_layer("air_gap", thickness=TRUTH_D[u])
        theta = np.abs(model_phasor(truth, F, 1e-6))
        for rep in (1, 2):
            amp = theta * (1 + 0.01 * rng.standard_normal(len(F)))
            meta = SweepMetadata("hsp-40-70", t, u, rep)
            name = f"s_{t:.0f}_{u * 1e3:.0f}_{rep}.csv"
            write_sweep(tmp_path / name, sweep_from_phasor(F, amp, amplitude_std=0.01 * theta,
                                                           metadata=meta))
            entries.append(f'[[dataset]]\nfile = "{name}"\n')
    text = (f'[campaign]\ncase = "case.toml"\nworkers = {workers}\noutput = "out"\n'
            + ('[global]\nshared = ["d_air"]\ngroup_by = ["velocity"]\n' if shared else "")
            + "".join(entries))
    (tmp_path / "m.toml").write_text(text)
    return tmp_path / "m.toml"


def test_campaign_fits_summary_and_figure(tmp_path):
    camp = read_manifest(make_campaign(tmp_path))
    assert len(camp.datasets) == 8 and camp.datasets[0].temperature == 573.15  # from headers
    outcome = run_campaign(camp, progress=False)
    assert not outcome["failures"]
    rows = outcome["rows"]
    assert len(rows) == 16 and all(r["converged"] for r in rows)
    for r in rows:
        truth = (TRUTH_K[(r["temperature_K"], r["velocity_m_s"])] if r["parameter"] == "k_eff"
                 else TRUTH_D[r["velocity_m_s"]])
        assert abs(r["value"] - truth) < 3.5 * r["stderr"]  # 16 draws: 3.5 sigma
    paths = write_outputs(camp, outcome)
    with open(paths["summary"]) as fh:
        summary = list(csv.DictReader(fh))
    assert len(summary) == 8 and all(s["n"] == "2" for s in summary)
    assert paths["figure"].stat().st_size > 1000


def test_global_fit_shares_d_air_per_velocity(tmp_path):
    camp = read_manifest(make_campaign(tmp_path, shared=True))
    outcome = run_campaign(camp, progress=False)
    glob = [r for r in outcome["rows"] if r["fit"].startswith("global")]
    assert len(glob) == 16
    for u in TRUTH_D:
        d = {r["value"] for r in glob if r["parameter"] == "d_air" and r["velocity_m_s"] == u}
        assert len(d) == 1  # one D_air for all temperatures at one velocity
        row = next(r for r in glob if r["parameter"] == "d_air" and r["velocity_m_s"] == u)
        assert abs(row["value"] - TRUTH_D[u]) < 3 * row["stderr"]
        indiv = [r for r in outcome["rows"] if r["fit"] == "individual"
                 and r["parameter"] == "d_air" and r["velocity_m_s"] == u]
        # four datasets share it: its error is about half of one dataset's
        assert row["stderr"] < 0.7 * min(r["stderr"] for r in indiv)


def test_manifest_errors(tmp_path):
    (tmp_path / "m.toml").write_text('[campaign]\nworkers = 0\n[[dataset]]\nfile = "x.csv"\n')
    with pytest.raises(ConfigError, match="workers"):
        read_manifest(tmp_path / "m.toml")
    (tmp_path / "m.toml").write_text('[campaign]\ncolour = 1\n')
    with pytest.raises(ConfigError, match="unknown key"):
        read_manifest(tmp_path / "m.toml")


def test_fit_campaign_command_in_two_processes(tmp_path, capsys):
    from granheat.cli import main

    manifest = make_campaign(tmp_path, workers=2)
    main(["--quiet", "mpr", "fit-campaign", str(manifest)])
    out = capsys.readouterr().out
    assert "wrote results" in out and "wrote figure" in out
    with open(tmp_path / "out" / "results.csv") as fh:
        rows = list(csv.DictReader(fh))
    assert len(rows) == 16 and all(r["converged"] == "True" for r in rows)


def test_preset_cases_from_metadata(tmp_path):
    # no case file: the paper's preset for the metadata, with its reported values as start
    truth = paper_case("hsp-40-70", 573.15, 0.005)
    theta = np.abs(model_phasor(truth, F, 1e-5))
    write_sweep(tmp_path / "a.csv", sweep_from_phasor(
        F, theta, amplitude_std=0.01 * theta,
        metadata=SweepMetadata("hsp-40-70", 573.15, 0.005, 1)))
    (tmp_path / "m.toml").write_text('[[dataset]]\nfile = "a.csv"\n')
    outcome = run_campaign(read_manifest(tmp_path / "m.toml"), progress=False)
    k = next(r for r in outcome["rows"] if r["parameter"] == "k_eff")
    # noise-free 2D data of the preset itself: the start is the truth, the fit stays there
    assert k["value"] == pytest.approx(truth.bed.conductivity, rel=1e-3)
    (tmp_path / "m.toml").write_text('[[dataset]]\nfile = "a.csv"\nvelocity = "nan"\n')
    with pytest.raises(ConfigError):
        read_manifest(tmp_path / "m.toml")


def test_summary_error_bars_combine_fit_errors_and_replicate_scatter():
    from granheat.mpr.campaign import summarise

    def row(u, value, stderr, t=573.15):
        return {"fit": "individual", "material": "m", "temperature_K": t, "velocity_m_s": u,
                "parameter": "d_air", "value": value, "stderr": stderr, "converged": True}

    rows = [row(0.0, 1.0, 0.01), row(0.0, 1.2, 0.01),        # scatter >> fit errors
            row(0.01, 1.0, 0.05), row(0.01, 1.001, 0.05),    # fit errors >> scatter
            row(0.02, 2.0, 0.3)]                              # one replicate
    s = {r["velocity_m_s"]: r for r in summarise(rows)}
    assert s[0.0]["stderr_scatter"] == pytest.approx(0.1)          # std 0.1414 / sqrt 2
    assert s[0.0]["stderr_fit"] == pytest.approx(math.sqrt(2) * 0.01 / 2)
    assert s[0.0]["stderr"] == pytest.approx(0.1)
    assert s[0.01]["stderr"] == pytest.approx(0.05 / math.sqrt(2))  # the fits' own errors
    assert s[0.02]["stderr"] == 0.3 and math.isnan(s[0.02]["stderr_scatter"])


def test_campaign_reads_lockin_logs_with_a_column_map_and_detector_calibration(tmp_path):
    import json

    case = base_case()
    (tmp_path / "case.toml").write_text(case_to_toml(case))
    gain, offset = 1.0e5, 0.0
    (tmp_path / "det.json").write_text(json.dumps({
        "gain_K_per_V": gain, "offset_K": offset, "covariance": [[0, 0], [0, 0]],
        "residual_std_K": 0.0, "n_points": 5, "noise_model": "known sigma"}))
    theta = np.abs(model_phasor(case, F, 1e-6))
    rng = np.random.default_rng(7)
    entries = []
    for rep in (1, 2):
        v = theta * (1 + 0.01 * rng.standard_normal(len(F))) / gain
        rows = "".join(f"{f}\t{x * 1e3:.9g}\t{0.01 * t / gain * 1e3:.9g}\n"
                       for f, x, t in zip(F, v, theta, strict=True))
        (tmp_path / f"log{rep}.txt").write_text("nu\tsig\tdsig\n" + rows)
        entries.append(f'[[dataset]]\nfile = "log{rep}.txt"\nmaterial = "hsp-40-70"\n'
                       f'temperature = "300 degC"\nvelocity = 0.0\nreplicate = {rep}\n'
                       'columns = {frequency = "nu (Hz)", amplitude = "sig (mV)", '
                       'amplitude_std = "dsig (mV)"}\n')
    (tmp_path / "m.toml").write_text('[campaign]\ncase = "case.toml"\noutput = "out"\n'
                                     'detector_calibration = "det.json"\n' + "".join(entries))
    camp = read_manifest(tmp_path / "m.toml")
    outcome = run_campaign(camp, progress=False)
    assert not outcome["failures"]
    for r in outcome["rows"]:
        truth = case.bed.conductivity if r["parameter"] == "k_eff" else \
            case.layer("air_gap").thickness
        assert r["converged"] and abs(r["value"] - truth) < 3.5 * r["stderr"]


def test_a_written_manifest_reads_back_to_its_campaign(tmp_path):
    """write_manifest: the campaign as a manifest TOML, which read_manifest reads back."""
    from granheat.mpr.campaign import write_manifest

    camp = read_manifest(make_campaign(tmp_path, shared=True))
    path = write_manifest(camp, tmp_path / "again.toml")
    assert read_manifest(path) == dataclasses.replace(camp, source=str(path))
