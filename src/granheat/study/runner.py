"""Running a study step by step, with checkpoints: ``granheat reproduce``.

Each step writes its outputs into the study folder and then a ``steps/<name>.json`` record
(outputs, seconds, a fingerprint of the study). A re-run skips the steps whose record
matches the current study, so an interrupted study resumes where it stopped. DEM runs resume
from their own checkpoints.
"""

import hashlib
import json
import logging
import math
import os
import shutil
import time
from dataclasses import asdict
from pathlib import Path

from granheat.errors import ConfigError
from granheat.outputs import write_text
from granheat.study.config import Study
from granheat.study.plan import DemCase, dem_runs, estimate_text
from granheat.study.steps import STEPS, StepContext

INTERIM = "interim"

log = logging.getLogger(__name__)


def fingerprint(study: Study) -> str:
    """A hash of everything in the study that changes its results: its parsed values and
    the contents (not the paths) of its own particle files."""
    data = asdict(study)
    data.pop("source", None)
    data.pop("material_files")
    if not study.mpr.expected:  # (a study without them hashes as before they existed)
        data["mpr"].pop("expected")
    if not study.dem.channel:  # (likewise)
        data["dem"].pop("channel")
    if study.material_files:
        data["material_files"] = [(name, hashlib.sha256(Path(path).read_bytes()).hexdigest())
                                  for name, path in study.material_files]
    return hashlib.sha256(json.dumps(data, sort_keys=True, default=str).encode()).hexdigest()


def _find_own_materials(files) -> None:
    """Put the folders of a study's own particle files (name, path) first in
    ``GRANHEAT_MATERIALS``, and check that each name finds its own file there: with files
    in several folders, a same-named file in an earlier one would be read instead."""
    from granheat.materials import add_user_material_dirs, user_material_file

    add_user_material_dirs(Path(path).parent for _, path in files)
    for name, path in files:
        first = user_material_file(name)
        if first.resolve() != Path(path).resolve():
            raise ConfigError(f"{path}: the study finds its particles {name!r} by name, and "
                              f"{first}, in the folder of another of its files, comes first; "
                              "rename one of the two")


class StudyRun:
    """A study being run into ``folder``: ``run()`` executes the steps not yet done and returns
    self; ``timings`` holds the seconds each step took (from its record).

    Parameters
    ----------
    study : Study
        The study.
    folder : str or path-like
        The output folder.
    workers : int, optional
        Parallel processes that fit the sweeps.
    ranks : int, optional
        MPI ranks of each DEM run.
    progress : bool, optional
        Show the progress.
    inputs_text : str, optional
        The text of the inputs recorded in ``inputs.txt``; None records the study as JSON.
    cluster : Cluster, optional
        With a cluster (:class:`granheat.study.cluster.Cluster`), each DEM run is a Parsl
        task there.
    """

    STEPS = tuple(STEPS)

    def __init__(self, study: Study, folder, *, workers: int = 2, ranks: int = 1,
                 progress: bool = True, inputs_text: str | None = None, cluster=None):
        self.study = study
        self.folder = Path(folder)
        if study.material_files:  # found by name here and in the processes the steps start
            _find_own_materials(study.material_files)
        self.workers = workers
        self.ranks = ranks
        self.cluster = cluster
        self.progress = progress
        self.inputs_text = inputs_text or json.dumps(asdict(study), indent=2, default=str)
        self.key = fingerprint(study)
        self.timings: dict[str, float] = {}
        #: (particles, U [m/s], folder name) of the DEM cases the steps use
        self.dem_cases = dem_runs(study)
        #: set on an interim run (:meth:`interim`): says which cases the report lacks
        self.interim_note = ""

    def context(self) -> StepContext:
        """What the steps are given: this run's study, folder, DEM cases and options, and
        the seconds of the steps done so far."""
        return StepContext(study=self.study, folder=self.folder,
                           dem_cases=tuple(self.dem_cases), workers=self.workers,
                           ranks=self.ranks, cluster=self.cluster, progress=self.progress,
                           inputs_text=self.inputs_text, timings=dict(self.timings),
                           interim_note=self.interim_note)

    def _record_path(self, step: str) -> Path:
        return self.folder / "steps" / f"{step}.json"

    def done(self, step: str) -> bool:
        """Whether ``step`` is done: its record exists and holds this study's fingerprint.

        Parameters
        ----------
        step : str
            The step's name (a key of :data:`~granheat.study.steps.STEPS`).

        Returns
        -------
        bool
            True if the step need not run again.
        """
        path = self._record_path(step)
        if not path.exists():
            return False
        record = json.loads(path.read_text())
        if record.get("fingerprint") != self.key:
            log.debug("%s: fingerprint %s is not this study's %s: the step runs again", path,
                      record.get("fingerprint"), self.key)
            return False
        self.timings[step] = record["seconds"]
        return True

    def run(self, log=print) -> "StudyRun":
        """Run the steps not yet done, holding the study folder's lock
        (:func:`granheat.locks.folder_lock`: a second study on it is refused).

        Parameters
        ----------
        log : callable, optional
            Where each line goes; ``print`` by default.

        Returns
        -------
        StudyRun
            self, with ``timings``.
        """
        from granheat.locks import folder_lock

        with folder_lock(self.folder):
            write_text(self.folder / "inputs.txt", self.inputs_text)
            log(f"study {self.study.name!r} -> {self.folder}")
            log(estimate_text(self.study, self.ranks, self.workers, self.folder, self.cluster))
            for step in self.STEPS:
                self._step(step, log)
        return self

    def _step(self, step: str, log) -> None:
        """Run ``step`` unless its record says it is done, then write the record."""
        if self.done(step):
            log(f"  {step}: done earlier ({self.timings[step]:.1f} s), skipped")
            return
        log(f"  {step}: running")
        start = time.perf_counter()
        STEPS[step](self.context())
        seconds = time.perf_counter() - start
        self.timings[step] = seconds
        write_text(self._record_path(step), json.dumps(
            {"fingerprint": self.key, "seconds": seconds,
             "finished": time.strftime("%Y-%m-%d %H:%M:%S")}))
        log(f"  {step}: {seconds:.1f} s")

    def status(self, log=print) -> None:
        """Where the study stands, without running or writing anything: each step done or not
        (with its seconds), the estimated time left, and for each DEM case its run's status
        (:func:`granheat.dem.status.status_text`) or "not started".

        Parameters
        ----------
        log : callable, optional
            Where each line goes; ``print`` by default.
        """
        from granheat.dem.folder import RECIPE
        from granheat.dem.status import status_text

        log(f"study {self.study.name!r} in {self.folder}")
        for step in self.STEPS:
            log(f"  {step}: " + (f"done ({self.timings[step]:.1f} s)" if self.done(step)
                                 else "not done"))
        log(estimate_text(self.study, self.ranks, self.workers, self.folder, self.cluster))
        for case in self.dem_cases:
            folder = self.folder / "dem" / case.name
            log(status_text(folder) if (folder / RECIPE).is_file()
                else f"{folder}: not started")

    def finished_dem_cases(self) -> list[DemCase]:
        """The DEM cases whose run folder says ``phase = "done"``."""
        from granheat.dem.status import run_phase

        folders = [(case, self.folder / "dem" / case.name) for case in self.dem_cases]
        return [case for case, folder in folders
                if folder.is_dir() and run_phase(folder) == "done"]

    def interim(self, log=print) -> Path:
        """A report of the study as far as its DEM cases have finished, in ``folder/interim/``.

        The folder is replaced as a whole; the study itself may be running meanwhile. Every step
        but the DEM runs runs on the finished cases only, whose run folders are linked, not
        copied (the MPR fits are redone there, seconds). Claims that need the other cases read
        "not tested"; a note in the report lists them.

        Parameters
        ----------
        log : callable, optional
            Where each line goes; ``print`` by default.

        Returns
        -------
        pathlib.Path
            The interim folder.

        Raises
        ------
        ConfigError
            If no DEM case has finished yet.
        """
        finished = self.finished_dem_cases()
        if not finished:
            raise ConfigError(f"{self.folder}: no DEM case has finished yet, so there is "
                              "nothing to report (`--status` with the same study says "
                              "where its cases stand)")
        target = self.folder / INTERIM
        tmp = self.folder / f".{INTERIM}.tmp"
        shutil.rmtree(tmp, ignore_errors=True)
        (tmp / "dem").mkdir(parents=True)
        for case in finished:
            os.symlink((self.folder / "dem" / case.name).resolve(), tmp / "dem" / case.name)
        write_text(tmp / "inputs.txt", self.inputs_text)
        part = StudyRun(self.study, tmp, workers=self.workers, ranks=self.ranks,
                        progress=self.progress, inputs_text=self.inputs_text,
                        cluster=self.cluster)
        part.dem_cases = finished
        missing = [c.name for c in self.dem_cases if c not in finished]
        part.interim_note = (f"INTERIM report: {len(finished)} of {len(self.dem_cases)} DEM "
                             f"cases had finished ({', '.join(c.name for c in finished)}); not "
                             f"yet: {', '.join(missing) or 'none'}. Claims that need those "
                             "read 'not testable here'. Written " +
                             time.strftime("%Y-%m-%d %H:%M:%S") + ".")
        for step in self.STEPS:
            if step != "dem":
                part._step(step, log)
        shutil.rmtree(target, ignore_errors=True)
        os.replace(tmp, target)
        return target

    @property
    def total_seconds(self) -> float:
        return math.fsum(self.timings.values())
