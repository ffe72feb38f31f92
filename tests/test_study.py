"""granheat reproduce: the quick study's report, end to end.

The quick study runs once for the module (about 1-3 minutes on 2 cores: two small DEM
runs). The test opens the HTML, checks that every figure and table is there, and re-derives
each verdict from the CSV file the report links beside it; the study resumes, reports in
the interim and says where it stands.
"""

import html.parser
import math
from pathlib import Path

import numpy as np
import pytest

from granheat.study import claims as claims_mod
from granheat.study.config import preset_study
from granheat.study.runner import StudyRun
from granheat.study.tables import TABLES, read_table

EXAMPLE = Path(__file__).parent.parent / "docs" / "examples" / "study" / "hsp-quick.toml"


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
    rows = read_table(folder, TABLES["keff_T.csv"])
    temps = {float(t) for t in (573.15, 923.15)}
    by_source: dict = {}
    for r in rows:
        by_source.setdefault(r["source"], {})[float(r["temperature_K"])] = float(r["k_eff"])
    assert set(by_source) >= {"MPR fit", "DEM bulk", "DEM near_wall", "DEM mpr_view"}
    assert all(set(v) == temps for v in by_source.values())
    fits = {float(r["temperature_K"]): float(r["mean"])
            for r in read_table(folder, TABLES["mpr/summary.csv"])
            if r["fit"] == "individual" and r["parameter"] == "k_eff"
            and float(r["velocity_m_s"]) == 0.0}
    assert by_source["MPR fit"] == pytest.approx(fits, rel=1e-9)
    keff = read_table(folder, TABLES["conduction/keff.csv"])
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
    rows = read_table(folder, TABLES["dem_run_times.csv"])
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
    rows = read_table(quick_study.folder, TABLES["conduction/keff.csv"])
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
    walls = read_table(folder, TABLES["conduction/wall_resistance.csv"])
    keff = read_table(folder, TABLES["conduction/keff.csv"])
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
    fig3c = read_table(folder, TABLES["fig3c.csv"])
    assert any(r["source"] == "DEM first_1.3Dp" for r in fig3c)
    # the packings through the MPR model: the last frame, every temperature, both walls
    view = read_table(folder, TABLES["conduction/mpr_view.csv"])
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
    # errors, the errors of the means the campaign's combined ones)
    rows = read_table(folder, TABLES[shown["keff_reduction"][1]])
    k = {(r["temperature_K"], float(r["velocity_m_s"])):
         (float(r["mean"]), float(r["stderr"])) for r in rows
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
    runs = {r["run"] for r in read_table(interim, TABLES["conduction/keff.csv"])}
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
