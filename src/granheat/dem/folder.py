"""A DEM run folder: its file names and the checkpointed progress in its state.json.

A run lives in a folder::

    RUN/recipe.toml        the recipe (SI numbers, the layout
                           :func:`~granheat.dem.recipe.load_recipe` reads)
    RUN/state.json         phase, step, frames written, current checkpoint, flow history
                           (:class:`RunState`)
    RUN/checkpoint-<step>.restart   the LAMMPS restart file named in state.json
                           (:func:`restart_name`)
    RUN/frames.h5          the trajectory (:mod:`granheat.trajectory`)
    RUN/fill.data          the particles before they were poured (LAMMPS data file)
    RUN/log.lammps         LAMMPS's own log, appended to by every LAMMPS instance of the run
    RUN/in.lammps          every command granheat sent to LAMMPS, appended as it is issued
                           (``clear`` where a new instance starts, ``#`` notes for what
                           granheat did between commands)
    RUN/citations.lammps   the citations LAMMPS asks for the styles the run used

:meth:`RunState.read` checks what a resume, a fork and ``granheat dem status`` rely on (a
JSON object with a known phase, non-negative step and frame counts, a restart file that is
in the folder) so that a corrupt or hand-edited state gives one line naming the file, not a
traceback inside the run.
"""

import dataclasses
import json
from dataclasses import dataclass, field
from pathlib import Path

from granheat.errors import ConfigError
from granheat.inputs import read_text
from granheat.outputs import write_text

STATE = "state.json"
RECIPE = "recipe.toml"
FRAMES = "frames.h5"
FILL = "fill.data"  # the particles before they are poured (LAMMPS data file)
LOG = "log.lammps"  # LAMMPS's log
DECK = "in.lammps"  # the commands sent to LAMMPS
CITATIONS = "citations.lammps"  # LAMMPS's citation reminder for the styles used

PHASES = ("settle", "transient", "stop", "sample", "done")


def restart_name(step: int) -> str:
    """The file name of the checkpoint written at a step.

    Parameters
    ----------
    step : int
        The time step [-] of the checkpoint.

    Returns
    -------
    str
        ``checkpoint-<step>.restart``, the step in 10 digits.
    """
    return f"checkpoint-{step:010d}.restart"


def _once_set():
    """A field that is None until the run sets it, and left out of state.json till then."""
    return field(default=None, metadata={"once_set": True})


@dataclass
class RunState:
    """The checkpointed progress of a DEM run (its folder's state.json), changed as the
    run goes on.

    Attributes
    ----------
    phase : str
        ``settle``, ``transient`` (a channel until its flow is steady), ``stop`` (a channel
        with ``flow.stop``, its outlet shut, coming to rest), ``sample`` or ``done``.
    step : int
        The time step [-] of the checkpoint.
    frames : int
        Frames [-] written up to the checkpoint.
    restart : str or None
        The checkpoint's restart file, in the folder; None before the first.
    interval : int or None
        Steps [-] between two particles of the feed; None without a feed.
    solid_fraction : float or None
        Solid fraction [-] of the measurement section of the settled bed.
    surface : float or None
        Height [m] of the settled bed's surface.
    blocks : list of dict
        The flow blocks of the transient: ``step``, ``velocity`` [m/s],
        ``snapshot_velocity`` [m/s], ``solid_fraction`` [-] (and, flow-periodic,
        ``drive_base`` [m/s2], ``carried`` [m/s2], ``stress_target`` [Pa], ``period`` [m]).
    frame_velocity : list of list
        [step [-], velocity [m/s], solid fraction [-]] of the measurement section at each
        frame.
    flow_start_step : int or None
        The step [-] the flow began at.
    wall_seconds : float
        Wall time [s] counted over every session that ran the run.
    wall_steps : int
        The steps [-] ``wall_seconds`` counts.
    conveyor_speed : float or None
        Speed [m/s] of the outlet conveyor.
    period : list of float or None
        Bottom and top [m] of the box of a flow-periodic channel.
    particles : int or None
        Particles [-] of a flow-periodic channel once its bed is cut.
    drive_base : float or None
        Integral part [m/s2] of the body-force drive.
    seam_deleted : int or None
        Particles [-] deleted at the seam of the cut.
    stress_target : float or None
        Axial stress [Pa] the barostat holds.
    carried : float or None
        Acceleration [m/s2] the walls' friction carried over the last window.
    stopped_step : int or None
        The step [-] the outlet of a stopped channel was shut at.
    steady_step : int or None
        The step [-] the flow was found steady at.
    recent_steps_per_second : float or None
        Throughput [steps/s] of the last checkpoint interval.
    load_imbalance : dict or None
        Particles on the busiest MPI rank over the mean [-]: ``step``, ``after`` and
        ``before`` the last rebalancing.
    forked_from : dict or None
        ``run`` (the source run's folder) and ``step`` [-] of a forked stopped channel.
    extra : dict
        Keys of a state.json that no field holds, written back as they were.
    """

    phase: str = "settle"
    step: int = 0
    frames: int = 0
    restart: str | None = None
    interval: int | None = None
    solid_fraction: float | None = None
    surface: float | None = None
    blocks: list[dict] = field(default_factory=list)
    frame_velocity: list[list] = field(default_factory=list)
    flow_start_step: int | None = None
    wall_seconds: float = 0.0
    wall_steps: int = 0
    conveyor_speed: float | None = _once_set()
    period: list[float] | None = _once_set()
    particles: int | None = _once_set()
    drive_base: float | None = _once_set()
    seam_deleted: int | None = _once_set()
    stress_target: float | None = _once_set()
    carried: float | None = _once_set()
    stopped_step: int | None = _once_set()
    steady_step: int | None = _once_set()
    recent_steps_per_second: float | None = _once_set()
    load_imbalance: dict | None = _once_set()
    forked_from: dict | None = _once_set()
    extra: dict = field(default_factory=dict)

    def to_dict(self) -> dict:
        """The state as the JSON object of state.json: every field by its name (a field
        that is None until the run sets it only once set), and the extra keys.

        Returns
        -------
        dict
            The JSON object, SI values.
        """
        data = dict(self.extra)
        for f in dataclasses.fields(self):
            value = getattr(self, f.name)
            if f.name != "extra" and not (value is None and f.metadata.get("once_set")):
                data[f.name] = value
        return data

    @classmethod
    def from_dict(cls, data: dict) -> "RunState":
        """The state of a state.json's JSON object (unchecked: :meth:`read` checks).

        Parameters
        ----------
        data : dict
            The JSON object; keys that no field holds are kept in ``extra``.

        Returns
        -------
        RunState
            The state.
        """
        names = {f.name for f in dataclasses.fields(cls)} - {"extra"}
        return cls(**{k: v for k, v in data.items() if k in names},
                   extra={k: v for k, v in data.items() if k not in names})

    @classmethod
    def read(cls, path) -> "RunState":
        """The state in a run folder's state.json, checked.

        Parameters
        ----------
        path : str or path-like
            The state.json file.

        Returns
        -------
        RunState
            The state.

        Raises
        ------
        ConfigError
            Naming the file and key, if it is no JSON object, lacks ``phase``, ``step`` or
            ``frames``, or holds a value a run cannot go on from.
        """
        path = Path(path)
        try:
            data = json.loads(read_text(path, ConfigError))
        except json.JSONDecodeError as exc:
            raise ConfigError(f"{path}: not valid JSON ({exc.msg}, line {exc.lineno})") from None
        if not isinstance(data, dict):
            raise ConfigError(f"{path}: expected a JSON object")
        for key in ("phase", "step", "frames"):
            if key not in data:
                raise ConfigError(f"{path}: missing key {key!r}")
        if data["phase"] not in PHASES:
            raise ConfigError(f"{path}: phase: expected one of {', '.join(PHASES)}, got "
                              f"{data['phase']!r}")
        for key in ("step", "frames"):
            value = data[key]
            if isinstance(value, bool) or not isinstance(value, int) or value < 0:
                raise ConfigError(f"{path}: {key}: expected an integer >= 0, got {value!r}")
        restart = data.get("restart")
        if restart is not None:
            if not isinstance(restart, str) or Path(restart).name != restart or not restart:
                raise ConfigError(f"{path}: restart: expected a file name in the run folder, "
                                  f"got {restart!r}")
            if not (path.parent / restart).is_file():
                raise ConfigError(f"{path}: restart: {restart} is not in {path.parent}")
        if not isinstance(data.get("blocks", []), list):
            raise ConfigError(f"{path}: blocks: expected a list")
        return cls.from_dict(data)

    def write(self, path) -> None:
        """Write the state to ``path`` atomically (:func:`granheat.outputs.write_text`).

        Parameters
        ----------
        path : str or path-like
            The state.json file.
        """
        write_text(path, json.dumps(self.to_dict(), indent=1))


def run_state(folder) -> RunState:
    """The state of the run in a folder: its state.json's, else that of a run that has
    not checkpointed yet.

    Parameters
    ----------
    folder : str or path-like
        The run folder.

    Returns
    -------
    RunState
        The state (:meth:`RunState.read`), or ``RunState()`` where the folder holds a
        recipe but no state.json.

    Raises
    ------
    ConfigError
        If the folder holds neither.
    """
    folder = Path(folder)
    path = folder / STATE
    if path.is_file():
        return RunState.read(path)
    if (folder / RECIPE).is_file():
        return RunState()
    raise ConfigError(f"{folder}: not a DEM run folder (no {RECIPE} or {STATE}; "
                      "start one with `granheat dem run`)")
