"""A batch of DEM cases, each in its own run folder: :class:`DemJob` and
:func:`~granheat.dem.run_batch`.

The cases run one after another in this process, or side by side in spawned worker
processes (each loads its own LAMMPS). A stationary case forked from a flowing one
(:func:`granheat.dem.run.fork_stopped`) runs after its source: right after it, one after
the other; side by side, as soon as it is done. Every case resumes from its folder's
checkpoints, so a batch run again continues where it stopped. The progress of cases side by
side is read from their folders (:class:`CaseWatch`); what the whole batch has left is
told by the caller, through a callback.
"""

import time
from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass
from pathlib import Path

from granheat.dem.recipe import Recipe
from granheat.errors import ConfigError, EngineError, GranheatError

#: How often [s] the cases side by side are read from their folders for the display.
WATCH_SECONDS = 30.0


@dataclass(frozen=True)
class DemJob:
    """One DEM case of a batch.

    Attributes
    ----------
    recipe : Recipe
        What the case runs.
    folder : Path
        Its run folder (new, or holding the case's own run to resume).
    source : Path or None
        For a stationary case, the run folder of the flowing case it is forked from (one of
        the same batch, or one already done); None for a case of its own.
    fork_sampling : Mapping or None
        How a forked case samples its bed at rest (the ``sampling`` of
        :func:`granheat.dem.run.fork_stopped`); only with ``source``.
    ranks : int
        MPI ranks of the case.
    """

    recipe: Recipe
    folder: Path
    source: Path | None = None
    fork_sampling: Mapping | None = None
    ranks: int = 1

    def __post_init__(self):
        if self.fork_sampling is not None and self.source is None:
            raise ConfigError(f"{self.folder}: fork_sampling is for a case forked from a "
                              "source; this one has none")
        if self.ranks < 1:
            raise ConfigError(f"{self.folder}: expected at least 1 rank, got {self.ranks}")


def prepare_case(job: DemJob) -> None:
    """Make ``job.folder`` ready to run (or resume) its case: a folder with a state is kept
    as it is (its run resumes from its checkpoint); otherwise the folder is set up anew,
    from the job's recipe or, for a stationary case with a source, forked from the source's
    last checkpoint (which must be done). A folder holding a run of another recipe (made by
    an older granheat, or by hand) is refused, not mixed in. The folder's lock file
    (:mod:`granheat.locks`), held by the caller, is kept."""
    from granheat.dem.folder import RECIPE, STATE
    from granheat.dem.recipe import load_recipe, recipe_to_data
    from granheat.dem.run import fork_stopped, prepare_run
    from granheat.locks import LOCK

    folder, recipe = job.folder, job.recipe
    if (folder / STATE).exists():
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
    if job.source is None:
        prepare_run(recipe, folder)
    else:
        fork_stopped(job.source, folder, None if job.fork_sampling is None
                     else dict(job.fork_sampling))


def run_case(job: DemJob, progress: bool = True) -> str:
    """Run (or resume from its checkpoints) one DEM case (:func:`prepare_case`); returns its
    folder name. A top-level function so that it can run in a worker process. The case's
    folder is locked meanwhile (another process running it is refused,
    :mod:`granheat.locks`)."""
    from granheat.dem.run import resume_run
    from granheat.locks import folder_lock

    with folder_lock(job.folder):
        prepare_case(job)
        resume_run(job.folder, np=job.ranks, progress=progress)
    return job.folder.name


def run_batch(jobs: Iterable[DemJob], *, workers: int = 1, progress: bool = True,
              time_left: Callable[[], float] | None = None) -> None:
    """Run ``jobs`` to their end, a forked case after its source.

    With one rank each and ``workers`` > 1, up to ``workers`` of them run side by side in
    spawned worker processes (:func:`~granheat.dem.batch.side_by_side`, with a progress bar over
    the cases); otherwise one after another, each source followed by its forks. Side by side, a
    case that fails stops only itself and its forks; the others run on.

    Parameters
    ----------
    jobs : iterable of DemJob
        The cases.
    workers : int, optional
        Cases run side by side at most.
    progress : bool, optional
        Show the progress.
    time_left : callable, optional
        Returns the seconds the batch has left, shown on the progress bar.

    Raises
    ------
    EngineError
        Naming every case that did not finish (side by side).
    """
    jobs = list(jobs)
    own = [job for job in jobs if job.source is None]
    forks = [job for job in jobs if job.source is not None]
    parallel = min(workers, len(own)) if all(job.ranks == 1 for job in jobs) else 1
    if parallel <= 1:
        for job in own:
            run_case(job, progress)
            for fork in forks:
                if fork.source == job.folder:
                    run_case(fork, progress)
        return
    import multiprocessing
    from concurrent.futures import ProcessPoolExecutor

    from granheat.progress import progress as progress_bar

    context = multiprocessing.get_context("spawn")
    with ProcessPoolExecutor(parallel, mp_context=context) as pool, progress_bar(
            "{task.fields[left]}", enabled=progress) as bar:
        failed = side_by_side(pool, own + forks,
                              CaseWatch(bar, len(jobs), time_left, show=progress))
    raise_failed(failed, len(jobs))


def raise_failed(failed: Mapping[Path, str], n_cases: int) -> None:
    """The one error of a batch whose cases ``failed`` ({folder: why}) did not finish."""
    if failed:
        raise EngineError(f"{len(failed)} of {n_cases} DEM cases did not finish (the "
                          "others did; fix and run the study again to resume): "
                          + "; ".join(f"{f.name}: {m}" for f, m in failed.items()))


def side_by_side(pool, jobs: list[DemJob], watch: "CaseWatch") -> dict:
    """Run ``jobs`` in ``pool`` (:func:`run_case` without its own bar), ``watch`` showing
    them; returns {folder: why} of the cases that did not finish. A job with a source (a
    stationary case forked from a flowing one, which must be among the jobs) is submitted
    as soon as its source has finished, so that no worker waits for the last flowing case.
    A case's own error (:class:`~granheat.errors.GranheatError`) stops that case and the fork of
    it, not the others. A worker process that dies (a crash of the engine, memory) breaks the
    pool: the cases it held are reported, the ones not yet started are not run."""
    from concurrent.futures import FIRST_COMPLETED, wait
    from concurrent.futures.process import BrokenProcessPool

    failed: dict = {}
    broken = False
    waiting = [job for job in jobs if job.source is not None]
    pending = {pool.submit(run_case, job, False): job.folder
               for job in jobs if job.source is None}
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
        for job in [job for job in waiting if job.source in finished or job.source in failed
                    or (broken and not pending)]:
            waiting.remove(job)
            if job.source in failed or broken:
                failed[job.folder] = (f"not run: its source {job.source.name} failed"
                                      if job.source in failed
                                      else "not run: a worker process died")
                watch.finished(job.folder, failed[job.folder])
            else:
                pending[pool.submit(run_case, job, False)] = job.folder
        watch.update(pending.values())
    return failed


class CaseWatch:
    """The progress of DEM cases running elsewhere (worker processes, cluster tasks, whose
    own bars are off), read from their run folders: on ``bar`` (a progress display of
    :func:`granheat.progress.progress` with a ``left`` field) a bar over the ``n_cases``
    with the time the batch has left (``time_left()`` [s], or nothing without it), and one
    bar per running case over its steps (:func:`granheat.dem.status.steps_left`), named
    with its phase and frames. A case that changes phase or finishes also prints a line
    (with ``show``), which is what a log file keeps."""

    def __init__(self, bar, n_cases: int, time_left: Callable[[], float] | None = None,
                 show: bool = True):
        self.bar, self.time_left, self.show = bar, time_left, show
        self.total = bar.add_task("DEM cases", total=n_cases, left=self._left())
        self.cases: dict = {}   # folder -> (task, last phase)

    def say(self, text: str) -> None:
        if self.show:
            self.bar.console.print(text)

    def update(self, folders) -> None:
        from granheat.dem.folder import STATE
        from granheat.dem.status import run_status, steps_left

        for folder in folders:
            if not (folder / STATE).is_file():  # queued, or set up but before its first state
                continue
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
        if self.time_left is None:
            return ""
        try:
            seconds = self.time_left()
        except (ConfigError, OSError):  # a case folder being set up: no estimate this time
            return "time left not known yet"
        left = f"{seconds / 3600:.1f} h" if seconds >= 7200 else f"{seconds / 60:.0f} min"
        return f"about {left} left (estimate)"

    def finished(self, folder: Path, outcome: str = "done") -> None:
        if folder in self.cases:
            self.bar.remove_task(self.cases.pop(folder)[0])
        self.bar.advance(self.total)
        self.say(f"{time.strftime('%H:%M')} {folder.name}: {outcome}")
