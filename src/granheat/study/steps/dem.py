"""The DEM step: one run folder per case, ``dem/<particles>_<U>mm_s/`` (``frames.h5``);
with ``--executor parsl``, ``parsl/``: Parsl's run information and each case's output."""

import time
from pathlib import Path

from granheat.errors import ConfigError, EngineError, GranheatError
from granheat.study.plan import STOPPED_SAMPLING, dem_recipe, estimate_seconds, stop_source
from granheat.study.steps.context import StepContext


def prepare_case(recipe, folder: Path, source: Path | None) -> None:
    """Make ``folder`` ready to run (or resume) one DEM case of a study: a folder with a
    state is kept as it is (its run resumes from its checkpoint); otherwise the folder is
    set up anew, from ``recipe`` or, for a stationary case with a ``source`` folder, forked
    from the source's last checkpoint (which must be done). A folder holding a run of
    another recipe (made by an older granheat, or by hand) is refused, not mixed in. The
    folder's lock file (:mod:`granheat.locks`), held by the caller, is kept."""
    from granheat.dem.recipe import load_recipe, recipe_to_data
    from granheat.dem.run import RECIPE, fork_stopped, prepare_run
    from granheat.locks import LOCK

    if (folder / "state.json").exists():
        if recipe_to_data(load_recipe(folder / RECIPE)) != recipe_to_data(recipe):
            raise ConfigError(f"{folder}: holds a DEM run of another recipe than this study's "
                              f"{recipe.name}; move the folder away to run the study's case")
        return
    if folder.exists():
        import shutil

        for left in folder.iterdir():  # a folder without state holds nothing to resume
            if left.is_dir() and not left.is_symlink():
                shutil.rmtree(left)
            elif left.name != LOCK:
                left.unlink()
    if source is None:
        prepare_run(recipe, folder)
    else:
        fork_stopped(source, folder, STOPPED_SAMPLING)


def _dem_case(job) -> str:
    """Run (or resume from its checkpoints) one DEM case (:func:`prepare_case`); returns its
    folder name. A top-level function so that it can run in a worker process. The case's
    folder is locked meanwhile (another process running it is refused,
    :mod:`granheat.locks`)."""
    from granheat.dem.run import resume_run
    from granheat.locks import folder_lock

    recipe, folder, ranks, progress, source = job
    with folder_lock(folder):
        prepare_case(recipe, folder, source)
        resume_run(folder, np=ranks, progress=progress)
    return folder.name


def run(ctx: StepContext) -> None:
    """One DEM run per (particles, velocity). The stationary case of each particle type is
    forked from its flowing source once that is done (:func:`stop_source`): one after the
    other, it runs right after its source; with one MPI rank per run and several
    ``workers`` side by side in worker processes (spawned, so each loads its own LAMMPS,
    with a progress bar over the cases), as soon as its source is done."""
    dem = ctx.folder / "dem"
    jobs, forks = [], []
    for p, u, name in ctx.dem_cases:
        source = stop_source(ctx.study, p) if u == 0.0 else None
        job = (dem_recipe(ctx.study, p, u), dem / name, ctx.ranks, ctx.progress,
               None if source is None else dem / source)
        (forks if source is not None else jobs).append(job)
    if ctx.cluster is not None:
        _on_cluster(ctx, jobs + forks)
        return
    parallel = min(ctx.workers, len(jobs)) if ctx.ranks == 1 else 1
    if parallel <= 1:
        after = {fork[4]: fork for fork in forks}  # source folder -> its stationary case
        for job in jobs:
            _dem_case(job)
            if job[1] in after:
                _dem_case(after[job[1]])
        return
    import multiprocessing
    from concurrent.futures import ProcessPoolExecutor

    from granheat.progress import progress

    context = multiprocessing.get_context("spawn")
    with ProcessPoolExecutor(parallel, mp_context=context) as pool, progress(
            "{task.fields[left]}", enabled=ctx.progress) as bar:
        failed = _side_by_side(pool, jobs + forks, _CaseWatch(ctx, bar, len(jobs) + len(forks)))
    if failed:
        raise EngineError(f"{len(failed)} of {len(jobs) + len(forks)} DEM cases did not "
                          "finish (the others did; fix and run the study again to resume): "
                          + "; ".join(f"{f.name}: {m}" for f, m in failed.items()))


def _on_cluster(ctx, jobs) -> None:
    """The DEM cases as Parsl tasks on ``ctx.cluster``
    (:class:`granheat.study.cluster.ParslCases`, Parsl's files in ``parsl/``), shown as
    the side-by-side cases are."""
    from granheat.progress import progress
    from granheat.study.cluster import ParslCases, wait_message

    cases = [(job[0], job[1], job[4]) for job in jobs]
    with progress("{task.fields[left]}", enabled=ctx.progress) as bar:
        watch = _CaseWatch(ctx, bar, len(cases))
        watch.say(wait_message(ctx.cluster))
        failed = ParslCases(ctx.cluster, ctx.folder / "parsl", WATCH_SECONDS).run(
            cases, watch)
    if failed:
        raise EngineError(f"{len(failed)} of {len(cases)} DEM cases did not finish (the "
                          "others did; fix and run the study again to resume): "
                          + "; ".join(f"{f.name}: {m}" for f, m in failed.items()))


def _side_by_side(pool, jobs, watch) -> dict:
    """Run the DEM jobs in ``pool``, ``watch`` (:class:`_CaseWatch`) showing them; returns
    {folder: why} of the cases that did not finish. A job with a source (a stationary case
    forked from a flowing one, which must be among the jobs) is submitted as soon as its
    source has finished, so that no worker waits for the last flowing case. A case's own
    error (:class:`GranheatError`) stops that case and the fork of it, not the others. A
    worker process that dies (a crash of the engine, memory) breaks the pool: the cases it
    held are reported, the ones not yet started are not run."""
    from concurrent.futures import FIRST_COMPLETED, wait
    from concurrent.futures.process import BrokenProcessPool

    failed: dict = {}
    broken = False
    waiting = [job for job in jobs if job[4] is not None]
    pending = {pool.submit(_dem_case, job[:3] + (False,) + job[4:]): job[1]
               for job in jobs if job[4] is None}
    while pending:
        done, _ = wait(pending, timeout=WATCH_SECONDS, return_when=FIRST_COMPLETED)
        finished = []
        for future in done:
            folder = pending.pop(future)
            try:
                future.result()
            except (GranheatError, BrokenProcessPool) as exc:
                broken |= isinstance(exc, BrokenProcessPool)
                failed[folder] = (str(exc) if isinstance(exc, GranheatError) else
                                  f"its worker process died ({exc}); the run resumes "
                                  "from its last checkpoint")
                watch.finished(folder, f"FAILED: {failed[folder]}")
            else:
                finished.append(folder)
                watch.finished(folder)
        for job in [job for job in waiting if job[4] in finished or job[4] in failed
                    or (broken and not pending)]:
            waiting.remove(job)
            if job[4] in failed or broken:
                failed[job[1]] = (f"not run: its source {job[4].name} failed"
                                  if job[4] in failed else "not run: a worker process died")
                watch.finished(job[1], failed[job[1]])
            else:
                pending[pool.submit(_dem_case, job[:3] + (False,) + job[4:])] = job[1]
        watch.update(pending.values())
    return failed


WATCH_SECONDS = 30.0  # how often the side-by-side DEM step reads its cases' state files


class _CaseWatch:
    """The progress of DEM cases running side by side in worker processes (whose own bars
    are off), read from their run folders: a bar over the cases with the study's estimated
    DEM time left (:func:`estimate_seconds`), and one bar per running case over its steps
    (:func:`granheat.dem.status.steps_left`), named with its phase and frames. A case that
    changes phase or finishes also prints a line, which is what a log file keeps."""

    def __init__(self, ctx: StepContext, bar, n_cases: int):
        self.ctx, self.bar = ctx, bar
        self.total = bar.add_task("DEM cases", total=n_cases, left=self._left())
        self.cases: dict = {}   # folder -> (task, last phase)

    def say(self, text: str) -> None:
        if self.ctx.progress:
            self.bar.console.print(text)

    def update(self, folders) -> None:
        from granheat.dem.status import run_status, steps_left

        for folder in folders:
            try:
                st = run_status(folder)
                done, left = steps_left(folder)
            except (ConfigError, OSError):  # not started, or being set up: next time
                continue
            name = f"  {folder.name}: {st['phase']}, frames {st['frames']}/{st['frames_wanted']}"
            if folder not in self.cases:
                self.cases[folder] = (self.bar.add_task(name, total=done + left, left=""), None)
            task, phase = self.cases[folder]
            self.bar.update(task, description=name, completed=done, total=done + left)
            if st["phase"] != phase:
                self.say(f"{time.strftime('%H:%M')} {folder.name}: {st['phase']}, step "
                          f"{done}, frames {st['frames']}/{st['frames_wanted']}; DEM "
                          f"{self._left()}")
                self.cases[folder] = (task, st["phase"])
        self.bar.update(self.total, left=self._left())

    def _left(self) -> str:
        try:
            dem = estimate_seconds(self.ctx.study, self.ctx.ranks, self.ctx.workers,
                                   self.ctx.folder, self.ctx.cluster)["dem"]
        except (ConfigError, OSError):  # a case folder being set up: no estimate this time
            return "time left not known yet"
        left = f"{dem / 3600:.1f} h" if dem >= 7200 else f"{dem / 60:.0f} min"
        return f"about {left} left (estimate)"

    def finished(self, folder, outcome: str = "done") -> None:
        if folder in self.cases:
            self.bar.remove_task(self.cases.pop(folder)[0])
        self.bar.advance(self.total)
        self.say(f"{time.strftime('%H:%M')} {folder.name}: {outcome}")


