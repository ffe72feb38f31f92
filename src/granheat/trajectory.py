"""DEM trajectories in SI: frames, run metadata, and the granheat HDF5 format.

This module is the contract between the DEM engine (:mod:`granheat.dem`, which writes) and the
micromechanics (:mod:`granheat.micromechanics`, which reads). Arrays are SI the moment they
are read. Layout of a run file (``frames.h5``)::

    /                attrs: format="granheat-trajectory", version=1, units="SI",
                     metadata (JSON: recipe, walls, axes, engine version, seed, ...)
    /frames/<index>  one group per frame, index zero-padded to 8 digits;
                     attrs: time [s], step [-];
                     datasets: id (N,) int64, type (N,) int32, position (N,3) [m],
                     velocity (N,3) [m/s], angular_velocity (N,3) [rad/s] (optional),
                     radius (N,) [m], box (2,3) [m] (lo, hi), periodic (3,) bool,
                     contact_pairs (M,2) int64 ids, contact_overlap (M,) [m],
                     contact_force (M,3) [N] (the three contact datasets optional)

``metadata["walls"]`` lists plane walls as ``{"axis": 0|1|2, "position": float [m],
"normal": +1|-1}`` (the normal points into the granular material; :func:`walls_of` reads them
as :class:`granheat.packing.Wall`, which a writer turns into this form with ``_asdict()``);
``metadata["flow_axis"]``
and ``metadata["wall_axis"]`` name the flow and wall-normal axes (0, 1, 2 = x, y, z).
"""

import json
import math
from dataclasses import dataclass

import numpy as np

from granheat.errors import DataError
from granheat.inputs import readable_file
from granheat.packing import Wall

FORMAT = "granheat-trajectory"
VERSION = 1



def walls_of(metadata: dict, source: str = "run") -> tuple[Wall, ...]:
    """The plane walls of a run's ``metadata["walls"]`` as :class:`granheat.packing.Wall`.

    Parameters
    ----------
    metadata : dict
        The run's metadata; without a ``walls`` list it has none.
    source : str, optional
        The run, as errors name it.

    Returns
    -------
    tuple of Wall
        The walls.

    Raises
    ------
    DataError
        If an entry is not an axis 0-2, a finite position and a normal +1 or -1.
    """
    walls = []
    for k, w in enumerate(metadata.get("walls", ())):
        try:
            wall = Wall(int(w["axis"]), float(w["position"]), int(w["normal"]))
        except (TypeError, ValueError, KeyError) as exc:
            raise DataError(f"{source}: metadata walls[{k}] {w!r} is not an axis, a position "
                            "and a normal") from exc
        if wall.axis not in (0, 1, 2) or wall.normal not in (-1, 1) or not math.isfinite(
                wall.position):
            raise DataError(f"{source}: metadata walls[{k}] {w!r}: axis must be 0-2, normal "
                            "+1 or -1, position finite")
        walls.append(wall)
    return tuple(walls)

@dataclass(frozen=True)
class Frame:
    """One snapshot of a granular system, SI units. Optional arrays are None when absent.

    Parameters
    ----------
    time : float
        Simulated time [s].
    step : int
        Time step number.
    ids : numpy.ndarray
        Particle ids, shape (N,).
    types : numpy.ndarray
        Particle types, shape (N,).
    positions : numpy.ndarray
        Centres, shape (N, 3) [m].
    velocities : numpy.ndarray or None
        Velocities, shape (N, 3) [m/s].
    radii : numpy.ndarray
        Radii, shape (N,) [m].
    box : numpy.ndarray
        The box's (lo, hi) corners, shape (2, 3) [m].
    periodic : numpy.ndarray
        Whether each axis is periodic, shape (3,), bool.
    angular_velocities : numpy.ndarray, optional
        Angular velocities, shape (N, 3) [rad/s].
    contact_pairs : numpy.ndarray, optional
        Ids of the particle pairs in contact, shape (M, 2).
    contact_overlap : numpy.ndarray, optional
        Their overlaps, shape (M,) [m].
    contact_force : numpy.ndarray, optional
        Their contact forces, shape (M, 3) [N].
    """

    time: float
    step: int
    ids: np.ndarray
    types: np.ndarray
    positions: np.ndarray
    velocities: np.ndarray | None
    radii: np.ndarray
    box: np.ndarray
    periodic: np.ndarray
    angular_velocities: np.ndarray | None = None
    contact_pairs: np.ndarray | None = None
    contact_overlap: np.ndarray | None = None
    contact_force: np.ndarray | None = None

    @property
    def n(self) -> int:
        """The number of particles."""
        return len(self.ids)


_OPTIONAL = {"velocity": "velocities", "angular_velocity": "angular_velocities",
             "contact_pairs": "contact_pairs", "contact_overlap": "contact_overlap",
             "contact_force": "contact_force"}


def transit_velocity(start_ids, start_s, end_ids, end_s, seconds: float,
                     length: float | None = None) -> float:
    """Mean velocity along a lab axis of a set of particles between two frames, matched by id
    (particles missing at the end are skipped).

    The mean displacement over the time is the exact time average of the mean velocity,
    which snapshots only sample.

    Parameters
    ----------
    start_ids : array_like
        Ids of the particles at the start.
    start_s : array_like
        Their positions on the axis at the start [m].
    end_ids : array_like
        Ids of the particles at the end.
    end_s : array_like
        Their positions on the axis at the end [m].
    seconds : float
        The time between the frames [s].
    length : float, optional
        The box length of a periodic axis [m]: displacements are taken as the minimum image
        (they must be under half of it).

    Returns
    -------
    float
        The mean velocity [m/s]; NaN when no particle is in both sets.
    """
    common, i0, i1 = np.intersect1d(start_ids, end_ids, assume_unique=True,
                                    return_indices=True)
    if len(common) == 0:
        return math.nan
    d = np.asarray(end_s, float)[i1] - np.asarray(start_s, float)[i0]
    if length is not None:
        d = d - length * np.round(d / length)
    return float(np.mean(d) / seconds)


def write_frames(path, frames, metadata: dict, *, append: bool = False) -> None:
    """Write frames to a granheat HDF5 trajectory (layout in the module docstring).

    With ``append=True`` the frames are added after those already in the file; the caller
    (the DEM run) is responsible for atomicity across checkpoints.

    Parameters
    ----------
    path : str or path-like
        The file.
    frames : iterable of Frame
        The frames, SI.
    metadata : dict
        The run's metadata, stored as JSON (when the file is new).
    append : bool, optional
        Add to the frames already in the file.
    """
    import h5py

    mode = "a" if append else "w"
    with h5py.File(path, mode) as h5:
        if not append or "frames" not in h5:
            h5.attrs["format"] = FORMAT
            h5.attrs["version"] = VERSION
            h5.attrs["units"] = "SI"
            h5.attrs["metadata"] = json.dumps(metadata)
            h5.require_group("frames")
        group = h5["frames"]
        start = len(group)
        for k, frame in enumerate(frames):
            g = group.create_group(f"{start + k:08d}")
            g.attrs["time"] = float(frame.time)
            g.attrs["step"] = int(frame.step)
            g["id"] = np.asarray(frame.ids, dtype=np.int64)
            g["type"] = np.asarray(frame.types, dtype=np.int32)
            g["position"] = np.asarray(frame.positions, dtype=float)
            g["radius"] = np.asarray(frame.radii, dtype=float)
            g["box"] = np.asarray(frame.box, dtype=float)
            g["periodic"] = np.asarray(frame.periodic, dtype=bool)
            for key, attr in _OPTIONAL.items():
                value = getattr(frame, attr)
                if value is not None:
                    g[key] = np.asarray(value)


def read_metadata(path) -> dict:
    """The run metadata of a granheat HDF5 trajectory.

    Parameters
    ----------
    path : str or path-like
        The trajectory file.

    Returns
    -------
    dict
        The metadata.

    Raises
    ------
    DataError
        If the file is not a granheat trajectory or its metadata are not JSON.
    """
    import h5py

    path = readable_file(path)
    try:
        with h5py.File(path, "r") as h5:
            if h5.attrs.get("format") != FORMAT:
                raise DataError(f"{path}: not a granheat trajectory (format attribute missing)")
            return json.loads(h5.attrs["metadata"])
    except OSError as exc:
        raise DataError(f"{path}: cannot open as HDF5 ({exc})") from exc
    except (KeyError, TypeError, ValueError) as exc:
        raise DataError(f"{path}: its metadata attribute is missing or not JSON") from exc


def count_frames(path) -> int:
    """The number of frames in a granheat HDF5 trajectory.

    Parameters
    ----------
    path : str or path-like
        The trajectory file.

    Returns
    -------
    int
        The number of frames (0 without a frames group).

    Raises
    ------
    DataError
        If the file cannot be opened as HDF5.
    """
    import h5py

    path = readable_file(path)
    try:
        with h5py.File(path, "r") as h5:
            return len(h5["frames"]) if "frames" in h5 else 0
    except OSError as exc:
        raise DataError(f"{path}: cannot open as HDF5 ({exc})") from exc


def read_frames(path, start: int = 0, stop: int | None = None, step: int = 1):
    """Yield :class:`Frame` objects from a granheat HDF5 trajectory (SI).

    Parameters
    ----------
    path : str or path-like
        The trajectory file.
    start, stop, step : int, optional
        Select frames by index, as a slice does.

    Yields
    ------
    Frame
        Each selected frame.

    Raises
    ------
    DataError
        If the file is not a granheat trajectory or a frame is malformed.
    """
    import h5py

    read_metadata(path)
    with h5py.File(path, "r") as h5:
        if "frames" not in h5:
            raise DataError(f"{path}: no frames group")
        names = sorted(h5["frames"])[start:stop:step]
        for name in names:
            g = h5["frames"][name]
            try:
                extra = {attr: (g[key][()] if key in g else None)
                         for key, attr in _OPTIONAL.items()}
                frame = Frame(time=float(g.attrs["time"]), step=int(g.attrs["step"]),
                              ids=g["id"][()], types=g["type"][()],
                              positions=g["position"][()], radii=g["radius"][()],
                              box=g["box"][()], periodic=g["periodic"][()], **extra)
            except (KeyError, TypeError, ValueError, OSError) as exc:
                raise DataError(f"{path}: frame {name}: missing or malformed data "
                                f"({' '.join(str(exc).split())})") from exc
            yield frame
