"""The study's DEM cases on a cluster through Parsl (``reproduce --executor parsl --config
CLUSTER.toml``).

Each DEM case is one Parsl task (a ``bash_app``) that prepares its run folder under the
study folder (on the shared file system) and runs the case's MPI ranks under the launcher
(``mpirun -np R`` or ``srun --nodes N --ntasks R``): the rank entry point
``python -m granheat.dem.run RUN --quiet``, what ``granheat dem run/resume --np R`` starts.
The folder decides what that does: a new case starts from its recipe, a folder with a
checkpoint resumes from it, so a task that dies (a walltime kill, a lost node) is retried
by Parsl and continues where its last checkpoint stands. A stationary case (forked from its
flowing source, :func:`granheat.dem.batch.prepare_case`) depends on its source's task and
starts when that finishes. Cases whose folder says ``done`` are not submitted at all.

Every value that reaches a command line is validated here (numbers, enumerations, names)
and quoted with :func:`shlex.quote`; the lines of ``worker_init`` are split into words and
each word quoted, so that no shell syntax in the file is interpreted.
"""

import math
import re
import shlex
import sys
import time
from dataclasses import dataclass
from pathlib import Path

from granheat.errors import ConfigError, EngineError, GranheatError
from granheat.tomlconfig import Table, load_toml

#: Where a study's cases run: this machine or a batch scheduler
PROVIDERS = ("local", "slurm", "pbs")
#: How a case's MPI ranks are started
LAUNCHERS = ("mpirun", "srun")
#: exit code of the rank entry point on a case's own error (bad recipe, a run that blew up):
#: retrying would fail the same way, so such a task is not retried
CASE_ERROR_EXIT = 2
_WALLTIME = re.compile(r"\d{1,3}:[0-5]\d:[0-5]\d")
_NAME = re.compile(r"[A-Za-z0-9][A-Za-z0-9_.+-]{0,63}")  # a partition, queue or account


@dataclass(frozen=True)
class Cluster:
    """Where and how the DEM cases run (a CLUSTER.toml, :func:`read_cluster`).

    Parameters
    ----------
    source : str
        The file's path.
    provider : str
        One of :data:`~granheat.study.cluster.PROVIDERS`.
    partition : str or None
        The scheduler's partition (queue).
    account : str or None
        The scheduler's account.
    walltime : str
        The scheduler's "HH:MM:SS" of one block (one case's job).
    nodes_per_case : int
        Nodes of one case.
    ranks_per_case : int
        MPI ranks of one case.
    launcher : str
        One of :data:`~granheat.study.cluster.LAUNCHERS`.
    worker_init : tuple of tuple of str
        The commands (each a tuple of words) run before a worker starts.
    max_retries : int
        Retries of a failed case.
    parallel_cases : int
        Blocks (cases side by side) at most.
    python : str
        The interpreter of the granheat install on the compute nodes.
    """

    source: str
    provider: str
    partition: str | None
    account: str | None
    walltime: str
    nodes_per_case: int
    ranks_per_case: int
    launcher: str
    worker_init: tuple[tuple[str, ...], ...]
    max_retries: int
    parallel_cases: int
    python: str

    def worker_init_text(self) -> str:
        """The shell lines run before a worker starts: ``python``'s folder first on
        ``PATH`` (Parsl's worker pool is installed there), then ``worker_init``, every word
        quoted."""
        bindir = shlex.quote(str(Path(self.python).parent))
        lines = [f'export PATH={bindir}:"$PATH"']
        lines += [" ".join(shlex.quote(word) for word in cmd) for cmd in self.worker_init]
        return "\n".join(lines)

    def launch_words(self) -> list[str]:
        """The launcher and its options for one case's ranks."""
        if self.launcher == "srun":
            return ["srun", "--nodes", str(self.nodes_per_case), "--ntasks",
                    str(self.ranks_per_case)]
        beside = Path(self.python).parent / "mpirun"  # the mpich wheel of lammps[mpi]
        return [str(beside) if beside.exists() else "mpirun", "-np", str(self.ranks_per_case)]

    def provider_object(self):
        """The Parsl execution provider: one block (a scheduler job of ``nodes_per_case``
        nodes) runs one case at a time; ``parallel_cases`` blocks at most. The local one is
        a single block on this machine with that many workers."""
        from parsl.launchers import SimpleLauncher

        init = self.worker_init_text()
        if self.provider == "local":
            from parsl.providers import LocalProvider

            return LocalProvider(init_blocks=1, min_blocks=1, max_blocks=1, worker_init=init)
        common = {"nodes_per_block": self.nodes_per_case, "init_blocks": 0, "min_blocks": 0,
                  "max_blocks": self.parallel_cases, "walltime": self.walltime,
                  "worker_init": init, "launcher": SimpleLauncher()}
        if self.provider == "slurm":
            from parsl.providers import SlurmProvider

            return SlurmProvider(partition=self.partition, account=self.account,
                                 exclusive=True, **common)
        from parsl.providers import PBSProProvider

        return PBSProProvider(queue=self.partition, account=self.account,
                              cpus_per_node=math.ceil(self.ranks_per_case / self.nodes_per_case),
                              **common)

    def parsl_config(self, run_dir: Path):
        """The Parsl configuration: a HighThroughputExecutor on :meth:`provider_object`, with
        ``max_retries`` retries of a task that dies (not of a case's own error).

        Parameters
        ----------
        run_dir : pathlib.Path
            Where Parsl keeps its run information.

        Returns
        -------
        parsl.config.Config
            The configuration.
        """
        from parsl.config import Config
        from parsl.executors import HighThroughputExecutor

        local = self.provider == "local"
        interchange = Path(sys.executable).parent / "interchange.py"
        executor = HighThroughputExecutor(
            label="granheat-dem", provider=self.provider_object(),
            max_workers_per_node=self.parallel_cases if local else 1,
            cores_per_worker=1e-6,  # a worker only waits for its case's launcher
            address="127.0.0.1" if local else None,
            interchange_launch_cmd=[sys.executable, str(interchange)]
            if interchange.exists() else None,
            worker_logdir_root=str(run_dir))
        return Config(executors=[executor], retries=self.max_retries,
                      retry_handler=_retry_cost, run_dir=str(run_dir), strategy="simple")


def _retry_cost(exc, task_record) -> float:
    """What a failed try costs against ``max_retries``: 1 for a task that died, more than
    any budget for a case's own error (a :class:`~granheat.errors.GranheatError` while preparing
    it, or the rank entry point's exit code 2), which a retry would only repeat."""
    from parsl.app.errors import BashExitFailure

    if isinstance(exc, GranheatError) or (isinstance(exc, BashExitFailure)
                                          and exc.exitcode == CASE_ERROR_EXIT):
        return math.inf
    return 1.0


def read_cluster(path) -> Cluster:
    """Read and check a CLUSTER.toml (keys in docs/reproduce.md, "On a cluster (Parsl)").

    Parameters
    ----------
    path : str or path-like
        The cluster file.

    Returns
    -------
    Cluster
        The cluster.

    Raises
    ------
    ConfigError
        If a key is unknown, missing or invalid, naming the file and key.
    """
    path = Path(path)
    t = Table(load_toml(path), str(path))
    provider = t.choice("provider", PROVIDERS)
    partition = _name(t, "partition")
    account = _name(t, "account")
    walltime = t.string("walltime", "24:00:00")
    if not _WALLTIME.fullmatch(walltime):
        raise ConfigError(f"{t.where('walltime')}: expected HH:MM:SS, got {walltime!r}")
    nodes = t.integer("nodes_per_case", 1, minimum=1, maximum=1024)
    ranks = t.integer("ranks_per_case", 1, minimum=1, maximum=4096)
    if ranks < nodes:
        raise ConfigError(f"{t.where('ranks_per_case')}: {ranks} ranks cannot fill "
                          f"{nodes} nodes (nodes_per_case); give at least one rank a node")
    launcher = t.choice("launcher", LAUNCHERS, "srun" if provider == "slurm" else "mpirun")
    if provider == "local" and (nodes > 1 or launcher == "srun"):
        raise ConfigError(f"{t.where('nodes_per_case' if nodes > 1 else 'launcher')}: the "
                          "local provider runs on this one machine (1 node, mpirun)")
    init = tuple(_command(t, i, line) for i, line in
                 enumerate(t.strings("worker_init") if t.has("worker_init") else []))
    retries = t.integer("max_retries", 3, minimum=0, maximum=100)
    parallel = t.integer("parallel_cases", 10, minimum=1, maximum=1000)
    python = t.string("python", sys.executable)
    if not Path(python).is_absolute() or any(c in python for c in "\0\n"):
        raise ConfigError(f"{t.where('python')}: expected an absolute path, got {python!r}")
    if provider == "local" and not Path(python).is_file():
        raise ConfigError(f"{t.where('python')}: {python} does not exist")
    t.finish()
    return Cluster(str(path), provider, partition, account, walltime, nodes, ranks, launcher,
                   init, retries, parallel, python)


def _name(t: Table, key: str) -> str | None:
    value = t.string(key, None)
    if value is not None and not _NAME.fullmatch(value):
        raise ConfigError(f"{t.where(key)}: expected a name of letters, digits and _.+- "
                          f"(at most 64), got {value!r}")
    return value


def _command(t: Table, i: int, line: str) -> tuple[str, ...]:
    """One ``worker_init`` line as its words (quoted again when the line is written)."""
    try:
        words = tuple(shlex.split(line))
    except ValueError as exc:
        raise ConfigError(f"{t.where('worker_init')}[{i}]: {exc}") from exc
    if not words or any("\0" in w or "\n" in w for w in words):
        raise ConfigError(f"{t.where('worker_init')}[{i}]: expected one command with its "
                          f"arguments, got {line!r}")
    return words


def case_command(job, launch: list[str], python: str, inputs=(), stdout=None,
                 stderr=None) -> str:
    """The body of a case's Parsl task, run on the worker: prepare the run folder of ``job``
    (:class:`granheat.dem.batch.DemJob`; :func:`granheat.dem.batch.prepare_case`: new,
    resumed or forked from its source) and return the command line that runs its ranks.
    ``inputs`` holds the source's future for a fork (Parsl starts the task when it is
    done). The ranks run under ``flock`` on the folder's lock file (:mod:`granheat.locks`,
    the same flock(2) lock): a task resubmitted by a restarted driver while the old job
    still runs the case waits for it, then finds the run done; a ``granheat dem resume``
    meanwhile is refused."""
    from granheat.dem.batch import prepare_case
    from granheat.dem.engine import library_path
    from granheat.locks import LOCK

    prepare_case(job)
    words = ["flock", str(job.folder / LOCK), "env", f"LD_LIBRARY_PATH={library_path()}",
             *launch, python, "-m", "granheat.dem.run", str(job.folder), "--quiet"]
    return " ".join(shlex.quote(word) for word in words)


class ParslCases:
    """The DEM cases of one study run as Parsl tasks on ``cluster``, Parsl's run
    information under ``run_dir`` and each task's output in ``run_dir/<case>.out|.err``.
    ``poll`` [s]: how often the waiting loop reads the cases' folders for the display."""

    def __init__(self, cluster: Cluster, run_dir, poll: float = 30.0):
        self.cluster = cluster
        self.run_dir = Path(run_dir)
        self.poll = poll

    def run(self, cases, watch=None) -> dict:
        """Run ``cases`` (:class:`granheat.dem.batch.DemJob`, sources before the cases
        forked from them) to the end; ``watch`` (:class:`granheat.dem.batch.CaseWatch` or
        None) shows them. Returns {folder: why} of the cases that did not finish."""
        from granheat.dem.batch import prepare_case
        from granheat.dem.folder import STATE
        from granheat.dem.status import run_phase

        todo, failed = [], {}
        for job in cases:
            folder = job.folder
            if job.source in failed:
                failed[folder] = "not run: its source failed"
            elif (folder / STATE).is_file() and run_phase(folder) == "done":
                try:  # a finished folder is only checked to hold this case's recipe
                    prepare_case(job)
                except GranheatError as exc:
                    failed[folder] = str(exc)
            else:
                todo.append(job)
                continue
            if watch is not None:
                watch.finished(folder, f"FAILED: {failed[folder]}" if folder in failed
                               else "done earlier")
        if not todo:  # nothing to submit: no Parsl, no job
            return failed
        import parsl
        from parsl.app.app import bash_app

        self.run_dir.mkdir(parents=True, exist_ok=True)
        dfk = parsl.load(self.cluster.parsl_config(self.run_dir))
        try:
            app = bash_app(case_command, executors=["granheat-dem"])
            futures = {}
            for job in todo:
                dep = futures.get(job.source)
                name = str(self.run_dir / job.folder.name)
                futures[job.folder] = app(job, self.cluster.launch_words(),
                                          self.cluster.python,
                                          inputs=[dep] if dep is not None else [],
                                          stdout=name + ".out", stderr=name + ".err")
            return {**failed, **self._wait(futures, watch)}
        finally:
            dfk.cleanup()
            parsl.clear()

    def _wait(self, futures: dict, watch) -> dict:
        from concurrent.futures import FIRST_COMPLETED, wait

        failed = {}
        pending = {future: folder for folder, future in futures.items()}
        while pending:
            done, _ = wait(pending, timeout=self.poll, return_when=FIRST_COMPLETED)
            for future in done:
                folder = pending.pop(future)
                try:
                    future.result()
                except Exception as exc:  # noqa: BLE001 - every way a task fails is reported
                    failed[folder] = self._why(folder, exc)
                if watch is not None:
                    watch.finished(folder, f"FAILED: {failed[folder]}" if folder in failed
                                   else "done")
            if watch is not None:
                watch.update(pending.values())
        return failed

    def _why(self, folder: Path, exc: Exception) -> str:
        from parsl.app.errors import BashExitFailure
        from parsl.dataflow.errors import DependencyError

        if isinstance(exc, DependencyError):
            return "not run: its source failed"
        if isinstance(exc, GranheatError):
            return str(exc)
        if isinstance(exc, BashExitFailure):
            err = self.run_dir / f"{folder.name}.err"
            lines = [ln for ln in err.read_text(errors="replace").splitlines() if ln.strip()] \
                if err.is_file() else []
            tries = ("" if exc.exitcode == CASE_ERROR_EXIT else
                     f" in each of {1 + self.cluster.max_retries} tries")
            return (f"exit code {exc.exitcode}{tries}: {lines[-1] if lines else 'no output'} "
                    f"(all of it in {err})")
        return f"{type(exc).__name__}: {exc}"


def wait_message(cluster: Cluster) -> str:
    """The line printed when the DEM step hands its cases to Parsl."""
    return (f"{time.strftime('%H:%M')} DEM cases to Parsl ({cluster.provider}, "
            f"{_count(cluster.ranks_per_case, 'rank')} on "
            f"{_count(cluster.nodes_per_case, 'node')} each, {cluster.parallel_cases} at a "
            f"time, {_count(cluster.max_retries, 'retry', 'retries')})")


def _count(n: int, one: str, many: str | None = None) -> str:
    return f"{n} {one if n == 1 else many or one + 's'}"


def parsl_missing() -> EngineError:
    """The error of ``--executor parsl`` without Parsl installed."""
    return EngineError("--executor parsl needs Parsl: pip install 'granheat[cluster]'")
