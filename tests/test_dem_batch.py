"""A batch of DEM cases (:mod:`granheat.dem.batch`): side by side, forks after their
sources, a dead worker, a folder of another recipe."""

import pytest

from granheat.errors import ConfigError
from granheat.study.config import preset_study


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
