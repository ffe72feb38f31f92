"""The study's steps (:mod:`granheat.study.steps`): the DEM step's display and failures,
and the conduction step's samples and group means."""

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


def _jittered_run(folder, cells, section_dp):
    """A jittered FCC channel between walls (periodic across and, here, not along the flow)
    as a run folder with a measurement section of ``section_dp`` (lo, hi) [D_p] along z."""
    import numpy as np

    from granheat.micromechanics.synthetic import lattice_flow
    from granheat.testing import fcc
    from granheat.trajectory import write_frames

    r = 2e-4
    p = fcc(cells, r, wall_axis=1)
    rng = np.random.default_rng(5)
    frames = []
    for f in lattice_flow(p, 2, mean=(0.0, 0.0, -0.01), std=(1e-3,) * 3, dt=2e-4, seed=3):
        x = f.positions + rng.normal(0.0, 0.05 * r, f.positions.shape)
        x[:, 1] = np.clip(x[:, 1], r, p.hi[1] - r)
        frames.append(replace(f, positions=x, periodic=np.array([True, False, False])))
    walls = [{"axis": 1, "position": w.position, "normal": w.normal} for w in p.walls]
    limits = [v * 2 * r for v in section_dp]
    folder.mkdir()
    write_frames(folder / "frames.h5", frames, {
        "walls": walls, "wall_axis": 1, "flow_axis": 2,
        "measurement_section": {"axis": 2, "limits": limits}})
    return folder


def test_the_cli_and_the_study_cut_the_same_samples(tmp_path):
    """`granheat analyze --samples` (cut_samples) and the study's conduction step
    (samples_of) size and place the samples by one rule (sample_plan): asked for one
    position, the study's samples of the last frame are the command line's, sphere for
    sphere, here in a channel narrower than the paper's slab (5.7 D_p period across, each
    default edge reduced with its margin); with more positions they do not overlap."""
    import numpy as np

    from granheat.micromechanics.pipeline import AnalysisOptions, cut_samples
    from granheat.study.steps.conduction import samples_of

    run = _jittered_run(tmp_path / "run", (4, 6, 30), (3, 40))
    cli = cut_samples(run, AnalysisOptions())
    study = {(s, w): (packing, size) for s, f, pos, w, packing, size
             in samples_of(run, n_frames=1, positions=1) if f == 1 and pos == 0}
    for name, key in (("near_wall_slab", ("near_wall", 0)), ("bulk_cube", ("bulk", -1)),
                      ("wall_to_wall_slab", ("wall_to_wall", -1))):
        packing, _ = study[key]
        assert cli[name].n > 0
        np.testing.assert_array_equal(np.sort(cli[name].ids), np.sort(packing.ids))
        np.testing.assert_array_equal(cli[name].lo, packing.lo)
        np.testing.assert_array_equal(cli[name].hi, packing.hi)
    assert study[("near_wall", 0)][1] == "10x5.65x1.3" and study[("bulk", -1)][1] == "5"
    # the study's several positions along the 37 D_p section: three 10 D_p slabs, apart
    slabs = [p for s, f, pos, w, p, _ in samples_of(run, n_frames=1)
             if s == "near_wall" and w == 0]
    assert len(slabs) == 3
    for a, b in zip(slabs[:-1], slabs[1:], strict=True):
        assert a.hi[2] <= b.lo[2] and not set(a.ids) & set(b.ids)


def test_side_by_side_dem_cases_show_their_progress_from_their_folders(tmp_path):
    """The side-by-side DEM step's display (its workers' own bars are off): one bar per
    started case over its steps (done + steps_left), named with its phase and frames; a
    line when a case changes phase or finishes (what a log keeps); a case not started yet
    (no folder, or a folder set up without a state yet, as a queued case's folder left by
    an earlier try) is skipped, not an error; the bar over the cases carries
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
    (p, u, name), (_, _, name2), (p3, u3, name3) = [c for c in run.dem_cases if c[1] > 0][:3]
    folder = prepare_run(dem_recipe(study, p, u), tmp_path / "dem" / name)
    queued = prepare_run(dem_recipe(study, p3, u3), tmp_path / "dem" / name3)
    (folder / "state.json").write_text(json.dumps(
        {"phase": "transient", "step": 400_000, "frames": 0, "blocks": []}))
    missing = tmp_path / "dem" / name2
    out = io.StringIO()
    with Progress(console=Console(file=out, width=200)) as bar:
        watch = CaseWatch(bar, 2, lambda: time_left(run.context()))
        before = bar.tasks[0].fields["left"]
        watch.update([folder, missing, queued])
        assert not any(name3 in t.description for t in bar.tasks)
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
