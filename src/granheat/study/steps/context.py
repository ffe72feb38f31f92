"""What a step of a study is given: :class:`StepContext`."""

from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path

from granheat.study.cluster import Cluster
from granheat.study.config import Study
from granheat.study.plan import DemCase


@dataclass(frozen=True)
class StepContext:
    """The typed inputs of one step of a study (:mod:`granheat.study.steps`), made by
    :meth:`granheat.study.StudyRun.context`.

    Attributes
    ----------
    study : Study
        The study being run.
    folder : Path
        The study folder every step writes into.
    dem_cases : tuple of DemCase
        The DEM cases the steps use (:func:`granheat.study.plan.dem_runs`; an interim
        report's finished ones only).
    workers : int
        Processes side by side for the fits and, with one rank each, the DEM cases.
    ranks : int
        MPI ranks of each DEM run.
    cluster : Cluster or None
        Where the DEM cases run as Parsl tasks (None: on this machine).
    progress : bool
        Whether the steps show progress bars.
    inputs_text : str
        The study's input as the report shows it.
    timings : Mapping of str to float
        Seconds each step done so far took (the report's run-time table).
    interim_note : str
        On an interim report, the note that says which DEM cases it lacks; else "".
    """

    study: Study
    folder: Path
    dem_cases: tuple[DemCase, ...]
    workers: int = 2
    ranks: int = 1
    cluster: Cluster | None = None
    progress: bool = True
    inputs_text: str = ""
    timings: Mapping[str, float] = field(default_factory=dict)
    interim_note: str = ""
