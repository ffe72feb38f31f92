"""The study's steps (:mod:`granheat.study.steps`): the DEM step's display and failures,
and the conduction step's group means."""

from dataclasses import replace

import pytest

from granheat.study.config import preset_study
from granheat.study.runner import StudyRun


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
