"""granheat reproduce: study files, synthetic sweeps, and the quick study's report.

The quick study runs once for the module (about 1-3 minutes on 2 cores: two small DEM
runs). The test opens the HTML, checks that every figure and table is there, and re-derives
each verdict from the CSV file the report links beside it.
"""

import html.parser
import math
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from granheat.errors import ConfigError
from granheat.mpr.forward import surface_temperature_phasor
from granheat.mpr.presets import paper_case
from granheat.study import claims as claims_mod
from granheat.study.config import preset_study, quick_version, read_study
from granheat.study.measurements import synthetic_sweep
from granheat.study.runner import StudyRun

EXAMPLE = Path(__file__).parent.parent / "docs" / "examples" / "study" / "hsp-quick.toml"


def test_example_study_file_is_the_quick_preset():
    study = read_study(EXAMPLE)
    quick = preset_study("quick")
    assert study.particles == quick.particles
    assert study.mpr.velocities == quick.mpr.velocities
    assert study.dem == quick.dem
    assert np.allclose(study.mpr.temperatures, quick.mpr.temperatures)


def test_paper_matrix_example_is_the_paper_study_with_the_demo_channel():
    study = read_study(EXAMPLE.with_name("paper-demo-dem.toml"))
    paper = preset_study("paper")
    assert study.particles == paper.particles
    assert study.mpr == paper.mpr and study.conduction.temperatures == pytest.approx(
        paper.conduction.temperatures)
    assert study.dem.velocities == pytest.approx(paper.dem.velocities)
    assert study.dem.preset == "demo"


def test_short_channel_example_is_the_paper_study_on_a_changed_channel():
    """docs/examples/study/paper-short-channel.toml: the paper's matrix, and its DEM cases
    are the paper channel with only the [dem.channel] changes (height, stiffness, blocks,
    sampling); the particles, velocities and the stopped U = 0 case stay the study's."""
    from granheat.study.plan import dem_recipe
    from granheat.study.runner import fingerprint

    study = read_study(EXAMPLE.with_name("paper-short-channel.toml"))
    paper = preset_study("paper")
    assert study.particles == paper.particles and study.mpr == paper.mpr
    assert study.dem.velocities == pytest.approx(paper.dem.velocities)
    assert fingerprint(study) != fingerprint(paper)
    for p in study.particles:
        for u in (0.005, 0.035):
            short, full = dem_recipe(study, p, u), dem_recipe(paper, p, u)
            assert short.particles == full.particles and short.flow == full.flow
            assert short.geometry == replace(full.geometry, height_dp=40.0)
            assert short.stiffness == replace(full.stiffness, modulus_factor=1e-5)
            assert short.sampling == replace(full.sampling, block_time=0.05, window=5,
                                             max_transient_time=2.0, frames=20)
        still = dem_recipe(study, p, 0.0)
        assert still.flow.stop and still.flow.velocity == 0.005
        assert still.geometry.height_dp == 40.0 and still.sampling.frames == 3


def test_a_study_without_channel_changes_hashes_as_before():
    """The paper study's fingerprint (recorded with its steps since the second session)
    must not change when [dem.channel] is added to the code but not to the study, or its
    finished steps would run again."""
    from granheat.study.runner import fingerprint

    assert preset_study("paper").dem.channel == ()
    assert fingerprint(preset_study("paper")).startswith("f8fba60c")


def test_quick_version_of_the_paper_study_has_a_common_velocity():
    q = quick_version(preset_study("paper"))
    assert q.particles == ("hsp-40-70",) and q.dem.preset == "demo"
    assert set(q.mpr.velocities) == set(q.dem.velocities) == {0.0, 0.015}


@pytest.mark.parametrize("edit, message", [
    (("[dem]", "[dem]\nbogus = 1"), "dem.bogus: unknown key"),
    (('velocities = ["0 mm/s", "10 mm/s"]\nreplicates', 'velocities = ["10 mm/s"]\nreplicates'),
     "including 0"),
    (('particles = ["hsp-40-70"]', 'particles = ["sand"]'), "unknown 'sand'"),
    (("[dem]", "[dem.channel]\nparticles = { material = 'x' }\n[dem]"),
     "dem.channel.particles: unknown key"),
    (("[dem]", "[dem.channel]\nflow = { velocity = '1 m/s' }\n[dem]"),
     "dem.channel.flow.velocity: the study sets it"),
    (("[dem]", "[dem.channel]\ngeometry = { height_dp = -4 }\n[dem]"),
     "dem.channel.geometry.height_dp"),
    (("[dem]", "[dem.channel]\nsampling = { frame = 3 }\n[dem]"),
     "dem.channel.sampling.frame: unknown key"),
    (("[dem]", "[dem.channel]\nstiffness = 3\n[dem]"), "dem.channel.stiffness: expected a table"),
])
def test_bad_study_files_are_rejected(tmp_path, edit, message):
    text = EXAMPLE.read_text().replace(*edit)
    path = tmp_path / "study.toml"
    path.write_text(text)
    with pytest.raises(ConfigError, match=message):
        read_study(path)


def test_synthetic_sweep_follows_its_noise_model():
    """Noise-free it is the forward model; with noise the normalised amplitude residuals
    have unit standard deviation (chi-square with 200 x 10 degrees of freedom: +-5 %)."""
    rng = np.random.default_rng(1)
    freqs = (0.03, 0.1, 0.3, 1, 3, 10, 20, 0.05, 0.5, 5)
    clean = synthetic_sweep("hsp-40-70", 573.15, 0.01, freqs, 1e-12, rng)
    truth = surface_temperature_phasor(replace(paper_case("hsp-40-70", 573.15, 0.01),
                                               frequencies=freqs))
    np.testing.assert_allclose(clean.amplitude, np.abs(truth), rtol=1e-9)
    z = [(s.amplitude - np.abs(truth)) / s.amplitude_std for s in
         (synthetic_sweep("hsp-40-70", 573.15, 0.01, freqs, 0.01, rng) for _ in range(200))]
    assert np.std(z) == pytest.approx(1.0, abs=0.05)
    assert "SYNTHETIC" in clean.metadata.notes


class _Report(html.parser.HTMLParser):
    def __init__(self):
        super().__init__()
        self.figures, self.images, self.links, self.claims = [], 0, set(), []
        self._row, self._cell, self._in_claims = None, None, False

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        if tag == "figure":
            self.figures.append(a.get("id"))
        if tag == "img" and a.get("src", "").startswith("data:image/png;base64,"):
            self.images += 1
        if tag == "a":
            self.links.add(a["href"])
        if tag == "tr" and "data-key" in a:
            self._row = {"key": a["data-key"], "cells": []}
        if tag == "td" and self._row is not None:
            self._cell = ""

    def handle_data(self, data):
        if self._cell is not None:
            self._cell += data

    def handle_endtag(self, tag):
        if tag == "td" and self._row is not None:
            self._row["cells"].append(self._cell)
            self._cell = None
        if tag == "tr" and self._row is not None:
            self.claims.append(self._row)
            self._row = None


@pytest.fixture(scope="module")
def quick_study(tmp_path_factory):
    folder = tmp_path_factory.mktemp("quick-study")
    run = StudyRun(preset_study("quick"), folder, progress=False).run(log=lambda *_: None)
    return run


def test_quick_study_report_has_every_figure_and_table(quick_study):
    folder = quick_study.folder
    parser = _Report()
    parser.feed((folder / "report.html").read_text())
    expected = {"fig1d_hsp-40-70_300C", "fig1d_hsp-40-70_650C", "fig2", "figS9", "fig3c",
                "fig4d", "fig3d_solid_fraction", "fig3e_coordination",
                "fig4ab_fluctuation_diffusivity", "fig4c_first_layer_diffusivity",
                "fig5_p_center", "figS5_velocity", "figS11_kinetic_energy", "wall_gap",
                "keff_T"}
    assert expected <= {f.removeprefix("fig-") for f in parser.figures}
    assert parser.images == len(parser.figures)
    for link in parser.links:           # every linked data file exists and is CSV
        assert (folder / link).is_file() and link.endswith(".csv"), link
    for table in ("mpr/summary.csv", "micromechanics/summary.csv", "conduction/keff.csv",
                  "conduction/wall_resistance.csv", "fig4d.csv", "wall_gap.csv",
                  "dem_run_times.csv"):
        assert table in parser.links


def test_quick_study_report_passes_a_look_in_a_browser(quick_study, browser):
    """In headless Chromium every figure of the report loads at its PNG's size and shows at
    the report's width, no number of its tables breaks over two lines, and the figures'
    band of the page is not blank (a report of two blank figures inks 0.2 % of it)."""
    look = browser(quick_study.folder / "report.html")
    assert len(look["images"]) >= 15 and all(i["loaded"] for i in look["images"])
    assert [(i["width"], i["height"]) for i in look["images"]] == look["decoded"]
    assert all(i["shown"] > 300 for i in look["images"])
    assert look["numbers"] > 1000 and look["wrapped"] == []
    assert look["figure_ink"] > 0.01


def test_keff_temperature_figure_is_the_stationary_bed_beside_the_fits_at_rest(quick_study):
    """keff_T.csv: per source a point at each temperature; the MPR rows are the fits at
    U = 0 of mpr/summary.csv, and the DEM rows are the stationary run's means (the bulk
    cube's here equals the mean of keff.csv's bulk rows of that run, one position)."""
    folder = quick_study.folder
    rows = claims_mod.read_csv(folder / "keff_T.csv")
    temps = {float(t) for t in (573.15, 923.15)}
    by_source: dict = {}
    for r in rows:
        by_source.setdefault(r["source"], {})[float(r["temperature_K"])] = float(r["k_eff"])
    assert set(by_source) >= {"MPR fit", "DEM bulk", "DEM near_wall", "DEM mpr_view"}
    assert all(set(v) == temps for v in by_source.values())
    fits = {float(r["temperature_K"]): float(r["mean"])
            for r in claims_mod.read_csv(folder / "mpr" / "summary.csv")
            if r["fit"] == "individual" and r["parameter"] == "k_eff"
            and float(r["velocity_m_s"]) == 0.0}
    assert by_source["MPR fit"] == pytest.approx(fits, rel=1e-9)
    keff = claims_mod.read_csv(folder / "conduction" / "keff.csv")
    for t in temps:
        bulk = [float(r["k_eff"]) for r in keff if r["sample"] == "bulk"
                and float(r["U_target_m_s"]) == 0.0 and float(r["temperature_K"]) == t]
        assert by_source["DEM bulk"][t] == pytest.approx(np.mean(bulk), rel=1e-9)


def test_dem_run_times_are_the_cases_own_counts_over_all_sessions(quick_study):
    """A resumed study's dem step times only its last session, so the report also sums the
    wall time each case's state.json has counted over every session (dem_run_times.csv):
    one row per DEM case, its steps as the case's state records them, and the sum in the
    Run times table. The forked stationary case names its source."""
    import json

    from granheat.study.steps.report import DEM_TOTAL

    folder = quick_study.folder
    rows = claims_mod.read_csv(folder / "dem_run_times.csv")
    assert sorted(r["case"] for r in rows) == sorted(c[2] for c in quick_study.dem_cases)
    for r in rows:
        state = json.loads((folder / "dem" / r["case"] / "state.json").read_text())
        assert float(r["wall_s"]) == pytest.approx(state["wall_seconds"], rel=1e-9)
        assert int(r["steps"]) == state["step"] and r["phase"] == "done"
        assert 0 < int(r["counted_steps"]) <= int(r["steps"])
    assert [r["forked_from"] != "" for r in rows].count(True) == 1
    report = (folder / "report.html").read_text()
    total = sum(float(r["wall_s"]) for r in rows)
    assert f"{DEM_TOTAL}</td><td>{total:.1f}</td>" in report


def test_mpr_depth_slabs_are_the_near_wall_slabs_made_deeper(quick_study):
    """The beyond-the-paper samples: the same 10 x 8 face as the paper's 1.3 D_p slab, 3 D_p
    deep or 0.45 of the wall gap where that is less (the demo channel: 6 D_p, so 2.7), cut
    from the same frames and walls, so each holds more particles than its 1.3 D_p twin."""
    rows = claims_mod.read_csv(quick_study.folder / "conduction" / "keff.csv")
    slabs = {(r["run"], r["frame"], r["position"], r["wall"], r["temperature_K"], r["sample"]): r
             for r in rows if r["sample"] in ("near_wall", "mpr_depth")}
    deep = [k for k in slabs if k[-1] == "mpr_depth"]
    assert deep and len(deep) == len(slabs) // 2
    for key in deep:
        thin = slabs[key[:-1] + ("near_wall",)]
        assert slabs[key]["size_Dp"].split("x")[:2] == thin["size_Dp"].split("x")[:2]
        assert float(slabs[key]["size_Dp"].split("x")[2]) == pytest.approx(2.7)
        assert int(slabs[key]["n_particles"]) > int(thin["n_particles"])


def test_wall_resistance_rows_cover_both_walls_of_every_frame(quick_study):
    """The wall-to-wall slabs: one row per wall, frame, run and temperature, each with a
    positive resistance (the first layer conducts worse than the interior), an air gap in
    the range that the paper and the literature report, 0.01-0.5 D_p (paper: 0.05-0.11 D_p;
    D_p/10 in its refs. 1, 14, 16, 36), and an interior k in the range of Fig. 2 and 3c,
    0.2-1 W/m/K. (The demo's 4.8 D_p "bulk" cube is no reference here: in its 6 D_p gap the
    cube's held faces lie in the layered zone next to the walls.)"""
    folder = quick_study.folder
    walls = claims_mod.read_csv(folder / "conduction" / "wall_resistance.csv")
    keff = claims_mod.read_csv(folder / "conduction" / "keff.csv")
    frames = {(r["run"], r["frame"], r["position"], r["temperature_K"]) for r in keff
              if r["sample"] == "bulk"}
    assert {(r["run"], r["frame"], r["position"], r["temperature_K"]) for r in walls} == frames
    assert len(walls) == 2 * len(frames)
    d_p = 404e-6
    for r in walls:
        assert float(r["R_NW_m2K_W"]) > 0
        assert 0.01 < float(r["D_air_m"]) / d_p < 0.5
        assert 0.2 < float(r["k_interior"]) < 1.0
        # with a positive jump the first 1.3 D_p conduct less than the interior
        assert 0 < float(r["k_first_1.3Dp"]) < float(r["k_interior"])
    fig3c = claims_mod.read_csv(folder / "fig3c.csv")
    assert any(r["source"] == "DEM first_1.3Dp" for r in fig3c)
    # the packings through the MPR model: the last frame, every temperature, both walls
    view = claims_mod.read_csv(folder / "conduction" / "mpr_view.csv")
    runs = {r["run"] for r in walls}
    temps = {float(r["temperature_K"]) for r in walls}
    assert {float(r["temperature_K"]) for r in view} == temps and len(temps) == 2
    # per temperature, each run at rest and the flowing one also moving at its U:
    # 2 walls x (1 + 1) + 2
    assert len(view) == len(temps) * (2 * len(runs) + 2)
    assert {r["run"] for r in view} == runs
    assert {float(r["seen_at_m_s"]) for r in view} == {0.0, 0.01}
    for r in view:
        assert 0.1 < float(r["k_eff"]) < 1.0 and 0 < float(r["D_air_m"]) / d_p < 0.5
        assert float(r["rms_misfit"]) < 0.2  # the gap model roughly fits (docs: 1-8 %)
    assert any(r["source"] == "DEM mpr_view" for r in fig3c)


def test_frames_of_one_sample_count_once_in_the_errors():
    """Three frames of one stopped packing are one sample: their mean enters once, so two
    positions give two values and a standard error from those two (here 0.01/sqrt(2) over
    0.20 and 0.21), not from six nearly equal rows."""
    rows = [{"run": "a", "particles": "p", "U_target_m_s": "0.0", "temperature_K": "573.15",
             "sample": "bulk", "frame": str(f), "position": str(pos), "wall": "-1",
             "k_eff": str(k + 1e-4 * f)} for pos, k in ((0, 0.20), (1, 0.21)) for f in range(3)]
    from granheat.study.steps.conduction import group_means

    (mean, err, n), = group_means(rows, "k_eff").values()
    assert n == 2 and mean == pytest.approx(0.2051) and err == pytest.approx(0.005)
    # a keff.csv of an older study has no position column: one position, as it was cut
    for r in rows:
        del r["position"]
    (mean, err, n), = group_means(rows, "k_eff").values()
    assert n == 1 and mean == pytest.approx(0.2051)


def test_verdicts_are_computed_from_the_linked_csv(quick_study):
    folder = quick_study.folder
    parser = _Report()
    parser.feed((folder / "report.html").read_text())
    shown = {row["key"]: (row["cells"][2], row["cells"][3]) for row in parser.claims}
    assert len(shown) == 20
    recomputed = {c.key: c for c in claims_mod.all_claims(folder)}
    for key, (verdict, source) in shown.items():
        assert verdict in claims_mod.VERDICTS
        assert recomputed[key].verdict == verdict and recomputed[key].source == source
    # one verdict re-derived here by hand from the linked table, independently of claims.py
    # (the fall's distance inside the range scaled to 10 mm/s, decided at 2 standard
    # errors, the errors of the means from the replicates' scatter)
    rows = claims_mod.read_csv(folder / shown["keff_reduction"][1])
    k = {(r["temperature_K"], float(r["velocity_m_s"])):
         (float(r["mean"]), float(r["std"]) / math.sqrt(float(r["n"]))) for r in rows
         if r["parameter"] == "k_eff" and r["fit"] == "individual"}
    outcomes = set()
    for t in {t for t, u in k if u == 0.0}:
        (k0, e0), (k1, e1) = k[(t, 0.0)], k[(t, 0.01)]
        fall, err = 1 - k1 / k0, k1 / k0 * math.sqrt((e0 / k0) ** 2 + (e1 / k1) ** 2)
        margin = min(fall - 0.14 * 10 / 15, 0.26 * 10 / 15 - fall)
        outcomes.add("holds" if margin > 2 * err else
                     "does not hold" if margin < -2 * err else "inconclusive")
    expected = ("does not hold" if "does not hold" in outcomes else
                "inconclusive" if "inconclusive" in outcomes else "holds")
    assert shown["keff_reduction"][0] == expected
    # what the quick study (one particle type) cannot test, it says; its frames, 20 ms
    # apart, reach D_p/U = 40 ms, so the MSD claim is decided
    untestable = {k for k, (v, _) in shown.items() if v == claims_mod.NOT_TESTABLE}
    assert untestable == {"cross_particle"}
    assert "two particle types" in recomputed["cross_particle"].found
    assert shown["ld_msd_vs_dair"][0] in (claims_mod.HOLDS, claims_mod.FAILS,
                                          claims_mod.INCONCLUSIVE)
    page = (folder / "report.html").read_text()
    assert "What this study shows" in page and "Pipeline checks" in page


def test_study_resumes_without_redoing_steps(quick_study):
    again = StudyRun(quick_study.study, quick_study.folder, progress=False)
    log = []
    again.run(log=log.append)
    assert sum("skipped" in line for line in log) == len(StudyRun.STEPS)
    assert math.isclose(again.total_seconds, quick_study.total_seconds)


def test_interim_report_covers_the_finished_dem_cases_only(quick_study, tmp_path, capsys):
    """A study whose flowing DEM case is still running: --interim reports on the finished
    stationary bed (its folder linked), says which case is missing, and the claims that need
    the flowing case read "not testable here"; with no case finished it exits 2 in one line."""
    import json
    import shutil

    from granheat.cli import main

    folder = tmp_path / "study"
    shutil.copytree(quick_study.folder, folder, symlinks=True)
    state = folder / "dem" / "hsp-40-70_10mm_s" / "state.json"
    data = json.loads(state.read_text())
    state.write_text(json.dumps({**data, "phase": "sample"}))
    main(["reproduce", "--preset", "quick", "--out", str(folder), "--interim"])
    interim = folder / "interim"
    assert sorted(p.name for p in (interim / "dem").iterdir()) == ["hsp-40-70_0mm_s"]
    assert (interim / "dem" / "hsp-40-70_0mm_s").is_symlink()
    page = (interim / "report.html").read_text()
    assert "(INTERIM)" in page and "not yet: hsp-40-70_10mm_s" in page
    runs = {r["run"] for r in claims_mod.read_csv(interim / "conduction" / "keff.csv")}
    assert runs == {"hsp-40-70_0mm_s"}
    verdicts = {c.key: c.verdict for c in claims_mod.all_claims(interim)}
    for key in ("p_center", "p_center_flow", "vy_peak", "energy_exchange",
                "energy_exchange_fluct", "coordination_falls", "dem_keff_falls",
                "dem_keff_falls_mpr_depth", "ld_vs_dair", "ld_msd_vs_dair", "cross_particle"):
        assert verdicts[key] == claims_mod.NOT_TESTABLE, key
    assert verdicts["keff_reduction"] != claims_mod.NOT_TESTABLE   # the MPR claims need no DEM
    assert (folder / "report.html").read_text() != page   # the full report is untouched
    assert not (folder / ".interim.tmp").exists()
    state.write_text(json.dumps({**data, "phase": "transient"}))
    bed = folder / "dem" / "hsp-40-70_0mm_s" / "state.json"
    bed.write_text(json.dumps({**json.loads(bed.read_text()), "phase": "sample"}))
    capsys.readouterr()
    with pytest.raises(SystemExit) as exc:
        main(["reproduce", "--preset", "quick", "--out", str(folder), "--interim"])
    assert exc.value.code == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "no DEM case has finished" in err[0]


def test_reproduce_command_needs_a_study_or_a_preset(tmp_path, capsys):
    from granheat.cli import main

    for argv in (["reproduce", "--out", str(tmp_path)],
                 ["reproduce", str(EXAMPLE), "--preset", "quick", "--out", str(tmp_path)],
                 ["reproduce", "--preset", "nonsense", "--out", str(tmp_path)]):
        with pytest.raises(SystemExit) as exc:
            main(argv)
        assert exc.value.code == 2
        assert len(capsys.readouterr().err.strip().splitlines()) == 1


def _layers(run, layout, values, errors=None):
    """layers.csv rows of ``run`` in ``layout`` ("paper" or "half-from-wall") for the
    layers at 0.5, 1.0, 1.5 D_p: ``values`` {column: (v(0.5), v(1.0), v(1.5))}, ``errors``
    the same for the standard errors (default 0)."""
    rows = []
    for i, y in enumerate((0.5, 1.0, 1.5)):
        lo = y - 0.25 if layout == "paper" else y
        row = {"run": run, "layout": layout, "layer_lo_Dp": str(lo),
               "layer_hi_Dp": str(lo + 0.5)}
        for c, v in values.items():
            row[c] = str(v[i])
            row[f"{c}_err"] = str((errors or {}).get(c, (0.0,) * 3)[i])
        rows.append(row)
    return rows


DEM_RUNS = [{"run": "r", "particles": "hsp-40-70", "U_target_m_s": "0.01"},
            {"run": "s", "particles": "hsp-40-70", "U_target_m_s": "0.0"}]


@pytest.mark.parametrize("paper, other, err, verdict", [
    ((1.0, 1.5, 1.2), (1.0, 1.5, 1.2), 0.05, "holds"),
    ((1.5, 1.0, 0.8), (1.5, 1.0, 0.8), 0.05, "does not hold"),
    ((1.0, 1.05, 0.9), (1.0, 1.05, 0.9), 0.05, "inconclusive"),  # 0.05 against 2 x 0.071
    ((1.0, 1.5, 1.2), (1.5, 1.0, 0.8), 0.05, "inconclusive"),    # flips between layouts
])
def test_fluctuation_peak_rule_wants_the_second_layer(paper, other, err, verdict):
    """Fig. 4a-b on the paper's layers: v'_y [mm/s] at 0.5, 1.0, 1.5 D_p, each layer with a
    standard error of 0.05 mm/s (combined 0.071 for a difference). The second layer must
    exceed both neighbours by 2 combined errors; within them the verdict is inconclusive,
    and so it is when the 0.5 D_p layers with edges at the wall ('half-from-wall') decide
    the other way. Without layers, or without a flowing run, it is not testable."""
    rows = (_layers("r", "paper", {"v_fluct_y": [v * 1e-3 for v in paper]},
                    {"v_fluct_y": (err * 1e-3,) * 3})
            + _layers("r", "half-from-wall", {"v_fluct_y": [v * 1e-3 for v in other]},
                      {"v_fluct_y": (err * 1e-3,) * 3}))
    claim = claims_mod.fluctuation_peak(rows, DEM_RUNS)
    assert claim.verdict == verdict
    assert "layout paper" in claim.rule
    if paper != other:
        assert "half-from-wall: does not hold" in claim.alternatives
    assert claims_mod.fluctuation_peak([], DEM_RUNS).verdict == claims_mod.NOT_TESTABLE
    assert claims_mod.fluctuation_peak(rows, DEM_RUNS[1:]).verdict == claims_mod.NOT_TESTABLE


def test_p_center_is_tested_against_the_bed_at_rest():
    """The issue's numbers: a stopped HSP bed reads 0.551 +- 0.030 in its first layer. A
    flowing first layer at 0.560 +- 0.010 is above 0.5 by 6 errors (holds), but not above
    the bed at rest (0.009 against 2 x 0.032: inconclusive); at 0.66 +- 0.01 it is (holds).
    Without the stationary run the flow test is not testable."""
    def rows(p, e):
        return (_layers("r", "paper", {"P_center": (p, 0.5, 0.5)}, {"P_center": (e, 0, 0)})
                + _layers("s", "paper", {"P_center": (0.551, 0.5, 0.5)},
                          {"P_center": (0.030, 0, 0)}))

    assert claims_mod.p_center_above_half(rows(0.56, 0.01), DEM_RUNS).verdict == "holds"
    assert claims_mod.p_center_above_rest(rows(0.56, 0.01), DEM_RUNS).verdict == "inconclusive"
    assert claims_mod.p_center_above_rest(rows(0.66, 0.01), DEM_RUNS).verdict == "holds"
    alone = claims_mod.p_center_above_rest(rows(0.66, 0.01), DEM_RUNS[:1])
    assert alone.verdict == claims_mod.NOT_TESTABLE and "stationary" in alone.found


def _fig4d(ld_hsp, ld_cp, d_hsp=10.5e-6, d_cp=16.8e-6, notes=""):
    return [{"particles": p, "U_m_s": "0.01", "L_D_m": str(ld), "L_D_m_err": "0",
             "L_D_msd_m": "nan", "L_D_msd_m_err": "nan", "dD_air_m": str(dd),
             "dD_air_m_err": "0.5e-6", "notes": notes}
            for p, ld, dd in (("hsp-40-70", ld_hsp, d_hsp), ("cp-40-100", ld_cp, d_cp))]


def _readings(values):
    """readings.csv rows: {(T, nu source): (L_D HSP, L_D CP)} at 10 mm/s."""
    return [{"particles": p, "U_target_m_s": "0.01", "temperature": t,
             "solid_fraction_source": nu, "L_D_m": str(ld[i]), "L_D_m_err": "0"}
            for (t, nu), ld in values.items() for i, p in enumerate(("hsp-40-70", "cp-40-100"))]


def test_diffusion_length_rule_is_decided_under_every_reading():
    """L_D against ΔD_air (HSP 10.5 um, CP 16.8 um, the paper's increments; errors 0.5 um):
    L_D = 12 and 10.5 um hold on the default reading; if another reading of Eq. 4 gives
    47 um (4.5 x, the issue's least favourable case) the verdict flips and is inconclusive.
    The cross-particle test: L_D(CP)/L_D(HSP) = 0.875 against ΔD_air(CP)/ΔD_air(HSP) =
    1.6 +- 0.09 (first-order from the 0.5 um errors) is 0.55 +- 0.03 of it (inconclusive,
    within 2 s.e. of 1/2); 7 um for CP gives 0.58/1.6 = 0.36 +- 0.02 (does not hold) on
    every reading that keeps the two types' ratio."""
    fig4d = _fig4d(12e-6, 10.5e-6)
    default = {("transverse", "first-layer"): (12e-6, 10.5e-6)}
    agree = _readings({**default, ("isotropic", "bulk"): (11e-6, 9.625e-6)})
    flips = _readings({**default, ("isotropic", "bulk"): (47e-6, 41e-6)})
    assert claims_mod.diffusion_explains_air_gap(fig4d, agree).verdict == "holds"
    claim = claims_mod.diffusion_explains_air_gap(fig4d, flips)
    assert claim.verdict == "inconclusive"
    assert "T isotropic, nu bulk: does not hold" in claim.alternatives
    cross = claims_mod.cross_particle_ratio(fig4d, agree)
    assert cross.verdict == "inconclusive" and "L_D ratio 0.87" in cross.found
    slow = _fig4d(12e-6, 7e-6)
    apart = _readings({**{k: (12e-6, 7e-6) for k in default},
                       ("isotropic", "bulk"): (11e-6, 6.4e-6)})
    assert claims_mod.cross_particle_ratio(slow, apart).verdict == "does not hold"
    assert claims_mod.cross_particle_ratio(fig4d[:1], agree).verdict == claims_mod.NOT_TESTABLE


def test_diffusion_length_claims_say_why_they_cannot_be_tested():
    """A run without L_D (its notes give the reason) makes the claim not testable, with the
    reason in the found text; so does a table without flowing rows."""
    fig4d = _fig4d("nan", "nan", notes="no L_D, predicted D_air or MSD diffusivity: U not "
                   "resolved: 1 frame(s) give no error of U")
    claim = claims_mod.diffusion_explains_air_gap(fig4d)
    assert claim.verdict == claims_mod.NOT_TESTABLE and "U not resolved" in claim.found
    assert claims_mod.trajectory_diffusion_explains_air_gap([]).verdict == \
        claims_mod.NOT_TESTABLE


def test_estimate_follows_how_the_dem_runs_are_spread():
    """One rank: the sum of the runs' estimates; N ranks each: that sum over N; enough
    side-by-side workers: the longest run."""
    from granheat.dem.presets import estimate_run_time, estimated_steps
    from granheat.study.plan import dem_recipe, dem_runs, estimate_seconds

    study = preset_study("paper")
    # the stationary cases are forked from their finished flowing source: they only come
    # to rest and sample, a small part of a whole channel run
    runs = [estimate_run_time(r, steps=estimated_steps(r, forked=u == 0.0))
            for r, u in ((dem_recipe(study, p, u), u) for p, u, _ in dem_runs(study))]
    whole = estimate_run_time(dem_recipe(study, "hsp-40-70", 0.0))
    assert 0 < runs[0] < 0.1 * whole
    assert estimate_seconds(study)["dem"] == pytest.approx(sum(runs))
    assert estimate_seconds(study, ranks=2)["dem"] == pytest.approx(sum(runs) / 2)
    assert estimate_seconds(study, workers=100)["dem"] == pytest.approx(max(runs))
    assert estimate_seconds(study)["fits"] == 2 * 3 * 4 * 3


def test_side_by_side_dem_cases_show_their_progress_from_their_folders(tmp_path):
    """The side-by-side DEM step's display (its workers' own bars are off): one bar per
    started case over its steps (done + steps_left), named with its phase and frames; a
    line when a case changes phase or finishes (what a log keeps); a case not started yet
    (no folder) or being set up is skipped, not an error; the bar over the cases carries
    the study's estimated DEM time left, which falls when a case is done."""
    import io
    import json

    from rich.console import Console
    from rich.progress import Progress

    from granheat.dem.batch import CaseWatch
    from granheat.dem.run import prepare_run
    from granheat.dem.status import steps_left
    from granheat.study.plan import dem_recipe
    from granheat.study.steps.dem import time_left

    study = preset_study("paper")
    run = StudyRun(study, tmp_path, progress=True)
    (p, u, name), (_, _, name2) = [c for c in run.dem_cases if c[1] > 0][:2]
    folder = prepare_run(dem_recipe(study, p, u), tmp_path / "dem" / name)
    (folder / "state.json").write_text(json.dumps(
        {"phase": "transient", "step": 400_000, "frames": 0, "blocks": []}))
    missing = tmp_path / "dem" / name2
    out = io.StringIO()
    with Progress(console=Console(file=out, width=200)) as bar:
        watch = CaseWatch(bar, 2, lambda: time_left(run.context()))
        before = bar.tasks[0].fields["left"]
        watch.update([folder, missing])
        task = next(t for t in bar.tasks if name in t.description)
        done, left = steps_left(folder)
        assert (task.completed, task.total) == (400_000, 400_000 + left)
        assert "transient, frames 0/50" in task.description
        watch.update([folder, missing])           # same phase: no second line
        (folder / "state.json").write_text(json.dumps(
            {"phase": "done", "step": 1_000_000, "frames": 50, "blocks": []}))
        watch.finished(folder)
        assert len(bar.tasks) == 1 and bar.tasks[0].completed == 1
        watch.update([missing])
        hours = [float(s.split()[1]) for s in (before, bar.tasks[0].fields["left"])]
        assert hours[1] < hours[0]
    lines = [line for line in out.getvalue().splitlines() if name in line]
    assert len(lines) == 2 and "transient, step 400000" in lines[0] and "done" in lines[1]
    assert before.startswith("about ") and before.endswith(" h left (estimate)")  # days


def test_a_failing_case_side_by_side_stops_only_itself_and_its_fork(tmp_path):
    """Side by side, a case that fails (here its folder holds another recipe) does not stop
    the others: the 20 mm/s channel runs to its end, the stationary case forked from the
    failed 10 mm/s one is not started, and the step then raises one error naming both."""
    import json

    from granheat.dem.run import prepare_run
    from granheat.dem.status import run_phase
    from granheat.errors import EngineError
    from granheat.study.plan import dem_recipe
    from granheat.study.steps import STEPS

    quick = preset_study("quick")
    study = replace(quick, dem=replace(quick.dem, velocities=(0.0, 0.010, 0.020)))
    run = StudyRun(study, tmp_path, workers=2, progress=False)
    bad = prepare_run(dem_recipe(study, "hsp-40-70", 0.020), tmp_path / "dem" /
                      "hsp-40-70_10mm_s")
    (bad / "state.json").write_text(json.dumps(
        {"phase": "settle", "step": 0, "frames": 0, "blocks": []}))
    with pytest.raises(EngineError) as exc:
        STEPS["dem"](run.context())
    message = str(exc.value)
    assert message.startswith("2 of 3 DEM cases did not finish")
    assert "hsp-40-70_10mm_s: " in message and "another recipe" in message
    assert "hsp-40-70_0mm_s: not run: its source hsp-40-70_10mm_s failed" in message
    assert run_phase(tmp_path / "dem" / "hsp-40-70_20mm_s") == "done"
    assert not (tmp_path / "dem" / "hsp-40-70_0mm_s").exists()


def test_a_dead_worker_process_is_reported_and_stops_the_cases_not_yet_started(tmp_path):
    """A worker process that dies (an engine crash) breaks the pool: its case is reported
    as such, the case beside it still finishes, and the forks not yet started are not run;
    a fork whose source finished would have run. A fake pool stands in for the processes
    (the crash is not reproducible on purpose)."""
    from concurrent.futures import Future
    from concurrent.futures.process import BrokenProcessPool

    from rich.progress import Progress

    from granheat.dem.batch import CaseWatch, DemJob, side_by_side

    class Pool:
        def __init__(self):
            self.ran = []

        def submit(self, fn, job, progress):
            self.ran.append(job.folder.name)
            future = Future()
            if "crash" in job.folder.name:
                future.set_exception(BrokenProcessPool("a process terminated abruptly"))
            else:
                future.set_result(job.folder.name)
            return future

    def job(name, source=None):
        return DemJob(None, tmp_path / name, None if source is None else tmp_path / source)

    pool = Pool()
    with Progress(disable=True) as bar:
        failed = side_by_side(pool, [job("crash"), job("fine"), job("fork-of-fine", "fine")],
                              CaseWatch(bar, 3, show=False))
    assert pool.ran == ["crash", "fine"]
    assert {f.name for f in failed} == {"crash", "fork-of-fine"}
    assert "worker process died" in failed[tmp_path / "crash"]
    assert failed[tmp_path / "fork-of-fine"] == "not run: a worker process died"


def test_a_fork_starts_as_soon_as_its_source_is_done(tmp_path, monkeypatch):
    """The stationary case forked from a flowing one is submitted when that one finishes,
    while another flowing case is still running (before, it waited for all of them and a
    worker sat idle). A fake pool stands in for the processes: the slow case finishes once
    the fork has been submitted, or after 1 s (so that a scheduler that waits for it fails
    the test rather than hanging)."""
    import threading
    from concurrent.futures import Future

    from rich.progress import Progress

    from granheat.dem import batch
    from granheat.dem.batch import CaseWatch, DemJob, side_by_side

    monkeypatch.setattr(batch, "WATCH_SECONDS", 0.05)

    class Pool:
        def __init__(self):
            self.ran, self.slow, self.slow_running_at_fork = [], Future(), None

        def submit(self, fn, job, progress):
            self.ran.append(job.folder.name)
            if job.folder.name == "slow":
                threading.Timer(1.0, self.finish_slow).start()
                return self.slow
            if job.folder.name == "fork-of-fast":
                self.slow_running_at_fork = not self.slow.done()
                self.finish_slow()
            future = Future()
            future.set_result(job.folder.name)
            return future

        def finish_slow(self):
            if not self.slow.done():
                self.slow.set_result("slow")

    def job(name, source=None):
        return DemJob(None, tmp_path / name, None if source is None else tmp_path / source)

    pool = Pool()
    with Progress(disable=True) as bar:
        failed = side_by_side(pool, [job("fork-of-fast", "fast"), job("slow"), job("fast")],
                              CaseWatch(bar, 3, show=False))
    assert failed == {}
    assert pool.ran == ["slow", "fast", "fork-of-fast"] and pool.slow_running_at_fork


def test_estimate_of_a_resumed_study_counts_only_what_is_left(tmp_path):
    """With the study's folder, a finished DEM run counts 0 and a started one its
    remaining_run_time; the others their whole estimate. The printed line says "left"."""
    import json

    from granheat.dem.presets import estimate_run_time, estimated_steps
    from granheat.dem.run import prepare_run
    from granheat.dem.status import remaining_run_time
    from granheat.study.plan import dem_recipe, dem_runs, estimate_seconds, estimate_text

    study = preset_study("paper")
    cases = dem_runs(study)
    folders = [prepare_run(dem_recipe(study, p, u), tmp_path / "dem" / name)
               for p, u, name in cases[:2]]
    (folders[0] / "state.json").write_text(json.dumps(
        {"phase": "done", "step": 36839, "frames": 3, "blocks": []}))
    (folders[1] / "state.json").write_text(json.dumps(
        {"phase": "transient", "step": 400_000, "frames": 0, "blocks": []}))
    left = remaining_run_time(folders[1])
    assert 0 < left < estimate_run_time(dem_recipe(study, *cases[1][:2]))
    rest = sum(estimate_run_time(r, steps=estimated_steps(r, forked=u == 0.0))
               for r, u in ((dem_recipe(study, p, u), u) for p, u, _ in cases[2:]))
    e = estimate_seconds(study, folder=tmp_path)
    assert e["serial"] == pytest.approx(left + rest)
    assert e["dem_done"] == 1
    assert "estimated run time left:" in estimate_text(study, folder=tmp_path)
    assert "1 done" in estimate_text(study, folder=tmp_path)
    assert "left" not in estimate_text(study)
    # and the wall-clock time it would end at, from now
    import time
    before = time.strftime("%Y-%m-%d %H:%M", time.localtime(time.time() + e["total"]))
    text = estimate_text(study, folder=tmp_path)
    after = time.strftime("%Y-%m-%d %H:%M", time.localtime(time.time() + e["total"]))
    assert f"done about {before}" in text or f"done about {after}" in text  # a minute turning


def test_the_stationary_case_is_the_channel_stopped_after_its_slowest_flow():
    """U = 0 is the study's channel with ``flow.stop``, flowing first at the slowest DEM
    velocity of the study; the flowing cases are the same channel at their velocity."""
    from granheat.study.plan import dem_recipe

    study = preset_study("paper")
    still, flowing = dem_recipe(study, "hsp-40-70", 0.0), dem_recipe(study, "hsp-40-70", 0.005)
    assert still.kind == "channel" and still.flow.stop
    assert still.flow.velocity == min(u for u in study.dem.velocities if u > 0) == 0.005
    assert not flowing.flow.stop
    assert still.geometry == flowing.geometry
    # sampled as a bed at rest (3 frames); what shaped the flow is the flowing case's
    assert (still.sampling.frames, still.sampling.interval) == (3, 0.005)
    for key in ("settle_energy", "block_time", "window", "tolerance"):
        assert getattr(still.sampling, key) == getattr(flowing.sampling, key)


def test_a_dem_folder_of_another_recipe_is_refused_not_resumed(tmp_path):
    """A study resumes its DEM cases from their folders; one that holds a run of another
    recipe (an older preset, an edited file) stops the study with a clear error."""
    import json

    from granheat.dem.batch import DemJob, run_case
    from granheat.dem.run import prepare_run
    from granheat.study.plan import dem_recipe

    study = preset_study("paper")
    old = dem_recipe(study, "hsp-40-70", 0.005)
    folder = prepare_run(old, tmp_path / "hsp-40-70_0mm_s")
    (folder / "state.json").write_text(json.dumps(
        {"phase": "done", "step": 1, "frames": 1, "blocks": []}))
    with pytest.raises(ConfigError, match="another recipe"):
        run_case(DemJob(dem_recipe(study, "hsp-40-70", 0.0), folder), progress=False)
    run_case(DemJob(old, folder), progress=False)  # its own recipe: resumed (here: already done)



@pytest.mark.parametrize("flowing, std, n, verdict", [
    (31.0e-6, 1.0e-6, 3, "inconclusive"),    # +51 +- 5 %, the paper's HSP values: at 50 %
    (29.0e-6, 1.0e-6, 3, "inconclusive"),    # +41.5 +- 4.9 %: within 2 s.e. of 50 %
    (27.0e-6, 1.0e-6, 3, "does not hold"),   # +31.7 +- 4.7 %: 3.9 s.e. below
    (40.0e-6, 1.0e-6, 3, "holds"),           # +95 +- 6 %: 7 s.e. above
    (29.0e-6, float("nan"), 1, "does not hold"),  # one replicate: no scatter, strict
])
def test_dair_rise_rule_decides_at_two_standard_errors(flowing, std, n, verdict):
    """The D_air rise against the paper's "more than 50 %": stationary 20.5 um, flowing
    ``flowing``, each the mean of ``n`` replicate fits of sample s.d. ``std``. The rise's
    standard error, by first-order propagation of the two means' (std/sqrt(3) = 0.577 um
    each), is (1 + r) sqrt((0.577/20.5)^2 + (0.577/D)^2): 4.9 % at 29 um, 4.7 % at 27 um
    (worked here by hand). Beyond 2 s.e. of 50 % decides; within them it is inconclusive.
    The k_eff rule uses the same errors: a 20 +- 1.5 % fall is 6 % inside 14-26 % (holds),
    a 40 % fall is 14 % outside (does not hold)."""
    def row(parameter, u, mean, sd):
        return {"fit": "individual", "material": "hsp-40-70", "temperature_K": "573.15",
                "velocity_m_s": str(u), "parameter": parameter, "mean": str(mean),
                "std": str(sd), "n": str(n)}

    rows = [row("d_air", 0.0, 20.5e-6, std), row("d_air", 0.015, flowing, std)]
    assert claims_mod.dair_increase(rows).verdict == verdict
    k = [row("k_eff", 0.0, 0.30, 0.006), row("k_eff", 0.015, 0.24, 0.006)]
    assert claims_mod.keff_reduction(k).verdict == "holds"
    k[1] = row("k_eff", 0.015, 0.18, 0.006)
    assert claims_mod.keff_reduction(k).verdict == "does not hold"
    assert claims_mod.dair_increase(rows[:1]).verdict == claims_mod.NOT_TESTABLE
    # a flowing fit at zero is a fall of 100 %, not a division by zero
    zero = [rows[0], row("d_air", 0.015, 0.0, std)]
    assert claims_mod.dair_increase(zero).verdict == "does not hold"


@pytest.mark.parametrize("flowing, verdict", [((0.15, 0.16, 0.14), "holds"),
                                              ((0.195, 0.205, 0.185), "inconclusive"),
                                              ((0.21, 0.22, 0.20), "inconclusive"),
                                              ((0.25, 0.26, 0.24), "does not hold"),
                                              ((), "not testable here")])
def test_dem_keff_rule_wants_a_fall_beyond_the_scatter(flowing, verdict):
    """Fig. 3c from the packings: the fastest run's near-wall slabs must conduct less than
    the stationary run's by more than the combined standard error of the two means. The
    stationary slabs 0.20, 0.19, 0.21 (mean 0.200, s.e. 0.0058; combined s.e. with three
    flowing slabs of the same spread 0.0082): a flowing mean of 0.150 lies 6 s.e. below
    (holds), 0.195 and 0.210 within 2 s.e. (inconclusive), 0.250 6 s.e. above (does not
    hold); without a flowing run there is nothing to compare. Bulk cubes and other runs'
    slower velocities are ignored."""
    def row(u, sample, k, position=0):
        return {"particles": "hsp-40-70", "temperature_K": "573.15", "U_target_m_s": str(u),
                "sample": sample, "k_eff": str(k), "position": str(position), "wall": "0"}

    rows = [row(0.0, "near_wall", k, i) for i, k in enumerate((0.20, 0.19, 0.21))]
    rows += [row(0.0, "bulk", 0.30), row(0.005, "near_wall", 0.30), row(0.01, "bulk", 0.01)]
    rows += [row(0.01, "near_wall", k, i) for i, k in enumerate(flowing)]
    if not flowing:
        rows = [r for r in rows if r["U_target_m_s"] == "0.0"]
    assert claims_mod.dem_keff_falls(rows).verdict == verdict
    # the same rule on the 3 D_p slabs reads only those rows (none here)
    assert claims_mod.dem_keff_falls(rows, "mpr_depth").verdict == claims_mod.NOT_TESTABLE


@pytest.mark.parametrize("flowing, verdict", [((0.905, 0.900, 0.910), "holds"),
                                              ((0.85, 0.84, 0.86), "does not hold"),
                                              ((0.905,), "not testable here"),
                                              ((), "not testable here")])
def test_network_voxel_rule_pairs_the_slabs(flowing, verdict):
    """The ratio network/voxel of the stationary slabs 0.91, 0.915, 0.905 (mean 0.910, s.e.
    0.0029); with three flowing slabs of the same spread the combined s.e. is 0.0041. A
    flowing mean of 0.905 is within two of it (holds); 0.850 is 15 s.e. lower, the network
    falling faster than the voxel (does not hold). One flowing slab has no error, and
    without a flowing run there is nothing to compare (not testable here). Slower runs are
    ignored."""
    def row(u, ratio, position):
        return {"particles": "hsp-40-70", "U_target_m_s": str(u), "ratio": str(ratio),
                "position": str(position), "wall": "0"}

    rows = [row(0.0, r, i) for i, r in enumerate((0.91, 0.915, 0.905))]
    rows += [row(0.005, 0.5, 0)] if flowing else []
    rows += [row(0.01, r, i) for i, r in enumerate(flowing)]
    assert claims_mod.network_tracks_voxel(rows).verdict == verdict


@pytest.mark.parametrize("gap, verdict", [(15, "holds"), (6, "holds"), (None, "holds"),
                                          (9, "does not hold")])
def test_near_wall_rule_takes_the_interior_k_where_the_cube_is_not_bulk(gap, verdict):
    """Near-wall slabs at 0.20 W/m/K against a 5 D_p cube at 0.30 and a wall-to-wall interior
    k of 0.45 (both hold). The cube's faces lie (gap - 5)/2 from the walls: 5 D_p in the
    15 D_p channel (the cube is bulk), 0.5 D_p in a 6 D_p one and 2 D_p in a 9 D_p one. The
    rule takes the interior k only where that distance is below 2 D_p (the 6 D_p channel),
    and the cube without wall-to-wall rows. A cube at 0.15 in the 9 D_p channel is still
    the bulk, so the slabs (0.20) conduct more than it and the claim does not hold."""
    cube = 0.15 if gap == 9 else 0.30
    keff = [{"run": "r", "temperature_K": "573.15", "sample": s, "k_eff": str(k),
             "size_Dp": size} for s, k, size in (("near_wall", 0.20, "10x8x1.3"),
                                                 ("bulk", cube, "5"))]
    walls = [] if gap is None else [
        {"run": "r", "temperature_K": "573.15", "size_Dp": f"10x8x{gap}", "k_interior": "0.45"}]
    claim = claims_mod.near_wall_below_bulk(keff, walls)
    assert claim.verdict == verdict
    ratio = 0.20 / (0.45 if gap == 6 else cube)
    assert f"from {ratio:.2f} to {ratio:.2f}" in claim.found
    assert ("interior k in 1" in claim.found) == (gap == 6)


@pytest.mark.parametrize("packing, verdict", [(37e-6, "holds"), (45e-6, "does not hold"),
                                              (9e-6, "does not hold"), (None, "not testable here")])
def test_stationary_gap_rule_compares_the_packing_with_the_fit_at_rest(packing, verdict):
    """The stationary D_air of the packing's wall resistance against the MPR fit at U = 0
    (20.5 um, the paper's HSP value): within a factor of 2 holds (37 um, the paper-size
    result), beyond it (45 um, 9 um) does not; the flowing rows are ignored, and without a
    stationary packing there is nothing to compare."""
    rows = [{"particles": "hsp-40-70", "source": "MPR fit", "U_m_s": "0.0",
             "D_air_m": "2.05e-05"},
            {"particles": "hsp-40-70", "source": "DEM packing", "U_m_s": "0.005",
             "D_air_m": "2.0e-05"}]
    if packing is not None:
        rows.append({"particles": "hsp-40-70", "source": "DEM packing", "U_m_s": "0.0",
                     "D_air_m": str(packing)})
    assert claims_mod.stationary_gap_is_the_packing(rows).verdict == verdict


@pytest.mark.parametrize("increment, verdict", [(6.6e-6, "holds"), (4e-6, "does not hold"),
                                                ("nan", "not testable here")])
def test_packing_increment_rule_reads_its_own_column(increment, verdict):
    """The packing's ΔD_air against the measured ΔD_air (10.5 um): 6.6 um (the paper-size
    result at 5 mm/s) is within a factor of 2, 4 um is not; the L_D columns beside it do
    not enter."""
    rows = [{"particles": "hsp-40-70", "U_m_s": "0.005", "L_D_m": "1e-3", "L_D_msd_m": "1e-3",
             "dD_air_m": "1.05e-05", "dD_air_packing_m": str(increment)}]
    assert claims_mod.packing_increment_explains_air_gap(rows).verdict == verdict


@pytest.mark.parametrize("k_650, d_650, verdict", [(0.39, 22e-6, "holds"),
                                                  (0.42, 22e-6, "does not hold"),
                                                  (0.39, 9e-6, "does not hold")])
def test_stationary_view_rule_wants_the_fits_at_rest_at_every_temperature(k_650, d_650,
                                                                         verdict):
    """The stationary bed seen at rest through the MPR model against the MPR fits at U = 0
    (0.298 and 0.370 W/m/K, 20.9 and 21.2 um: the paper-size values at 300 and 650 degC):
    0.302/16.4 um at 300 degC passes (+1 %, 0.78 x); at 650 degC 0.39 W/m/K (+5 %) with
    22 um passes, 0.42 (+13.5 %) fails the 10 % and 9 um (0.42 x) the factor of 2. Flowing
    runs and views of a moving bed are ignored."""
    def view(u, t, k, d, seen=0.0, wall=0):
        return {"particles": "hsp-40-70", "U_target_m_s": str(u), "temperature_K": t,
                "position": "0", "wall": str(wall), "k_eff": str(k), "D_air_m": str(d),
                "seen_at_m_s": str(seen)}

    def fit(t, parameter, mean):
        return {"fit": "individual", "material": "hsp-40-70", "temperature_K": t,
                "velocity_m_s": "0.0", "parameter": parameter, "mean": str(mean)}

    rows = [view(0.0, "573.15", 0.302, 16.4e-6), view(0.0, "923.15", k_650, d_650),
            view(0.01, "573.15", 0.9, 1e-3), view(0.0, "573.15", 0.9, 1e-3, seen=0.01)]
    mpr = [fit("573.15", "k_eff", 0.298), fit("573.15", "d_air", 20.9e-6),
           fit("923.15", "k_eff", 0.370), fit("923.15", "d_air", 21.2e-6)]
    claim = claims_mod.mpr_view_stationary(rows, mpr)
    assert claim.verdict == verdict
    assert "300 °C: k_eff 0.302 vs 0.298" in claim.found
    assert claims_mod.mpr_view_stationary(rows, []).verdict == claims_mod.NOT_TESTABLE


@pytest.mark.parametrize("flowing_k, flowing_d, k_verdict, d_verdict", [
    ((0.25, 0.26), (31e-6, 32e-6), "holds", "holds"),
    ((0.30, 0.31), (17e-6, 18e-6), "inconclusive", "does not hold"),
    ((0.35, 0.36), (31e-6, 32e-6), "does not hold", "holds")])
def test_mpr_view_rules_compare_the_fastest_run_with_the_stationary(flowing_k, flowing_d,
                                                                    k_verdict, d_verdict):
    """The packings through the MPR model: k_eff must fall and D_air rise by more than 50 %,
    decided at 2 combined standard errors of two walls each (stationary 0.30 ± 0.005 and
    20 ± 0.5 um; combined 0.0071 and 0.71 um): 0.255 (6.4 s.e. lower) and 31.5 um (2.1 s.e.
    above 30) hold; 0.305 is within the errors (inconclusive), 0.355 and 17.5 um are beyond
    them on the wrong side (do not hold). A 5 mm/s run in between
    and the 650 °C rows are ignored (the fastest run, the lowest temperature), and so are
    the rows that see a packing moving (the rule compares structures)."""
    def row(u, wall, k, d, t="573.15", seen=0.0):
        return {"particles": "hsp-40-70", "U_target_m_s": str(u), "temperature_K": t,
                "position": "0", "wall": str(wall), "k_eff": str(k), "D_air_m": str(d),
                "seen_at_m_s": str(seen)}

    rows = [row(0.0, 0, 0.295, 19.5e-6), row(0.0, 1, 0.305, 20.5e-6),
            row(0.005, 0, 0.9, 1e-6), row(0.015, 0, 0.1, 1e-3, "923.15"),
            row(0.015, 0, 0.9, 1e-9, seen=0.015)]   # seen moving: not the structure alone
    rows += [row(0.015, w, k, d) for w, (k, d) in enumerate(zip(flowing_k, flowing_d, strict=True))]
    assert claims_mod.mpr_view_keff_falls(rows).verdict == k_verdict
    assert claims_mod.mpr_view_dair_rises(rows).verdict == d_verdict
    assert claims_mod.mpr_view_keff_falls([]).verdict == claims_mod.NOT_TESTABLE


@pytest.mark.parametrize("rot_fluct, err, verdicts", [
    ((3e-13, 2e-13), 0.0, ("does not hold", "holds")),
    ((3e-13, 2e-13), 0.3e-13, ("does not hold", "holds")),
    ((3e-13, 2e-13), 0.5e-13, ("does not hold", "inconclusive")),
    ((3e-13, 4e-13), 0.0, ("does not hold",) * 2),
    (None, 0.0, ("does not hold", "not testable here"))])
def test_energy_exchange_rule_in_both_readings(rot_fluct, err, verdicts):
    """The paper's E_rot falls from layer 1 to 2 (4 -> 3e-13 J) but its E_trans, swollen by
    the streamwise scatter, falls too (9 -> 8e-12 J): the paper's reading does not hold. In
    the x-y fluctuations E_trans rises (3 -> 7e-13 J); the fluctuation reading holds where
    E_rot_fluct falls beyond 2 combined errors, is inconclusive within them, does not hold
    where it rises, and is not testable on a table without its columns. With a layer error
    ``err`` the combined error is err sqrt(2): a fall of 1e-13 J holds at err = 0.3e-13 J
    (2 x 0.42e-13) and is inconclusive at 0.5e-13 J (2 x 0.71e-13)."""
    values = {"E_trans": (9e-12, 8e-12, 8e-12), "E_rot": (4e-13, 3e-13, 3e-13)}
    errors = {}
    if rot_fluct is not None:
        values.update({"E_trans_fluct_xy": (3e-13, 7e-13, 7e-13),
                       "E_rot_fluct": rot_fluct + (rot_fluct[1],)})
        errors = {"E_rot_fluct": (err,) * 3}
    rows = _layers("r", "paper", values, errors)
    claims = (claims_mod.energy_exchange(rows, DEM_RUNS),
              claims_mod.energy_exchange(rows, DEM_RUNS, "fluct"))
    assert tuple(c.verdict for c in claims) == verdicts
    assert "first layer E_r/E_t 0.04" in claims[0].found


def test_status_says_where_a_study_stands_and_writes_nothing(quick_study, tmp_path, capsys):
    """--status on the finished quick study: every step done, both DEM cases done, no time
    left but the fits'; on a folder never run: nothing done, each case "not started", and
    the folder is not created. With --interim as well it is a one-line usage error."""
    from granheat.cli import main

    main(["reproduce", "--preset", "quick", "--out", str(quick_study.folder), "--status"])
    out = capsys.readouterr().out
    for step in StudyRun.STEPS:
        assert f"  {step}: done (" in out
    for _, _, name in quick_study.dem_cases:
        assert f"{name}: phase done" in out
    assert "DEM runs, 2 done" in out
    fresh = tmp_path / "never-run"
    main(["reproduce", "--preset", "quick", "--out", str(fresh), "--status"])
    out = capsys.readouterr().out
    assert out.count(": not done") == len(StudyRun.STEPS)
    assert out.count(": not started") == len(quick_study.dem_cases)
    assert not fresh.exists()
    with pytest.raises(SystemExit) as exc:
        main(["reproduce", "--preset", "quick", "--out", str(fresh), "--status", "--interim"])
    assert exc.value.code == 2
    assert len(capsys.readouterr().err.strip().splitlines()) == 1
