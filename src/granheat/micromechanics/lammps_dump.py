"""LAMMPS / LIGGGHTS ``dump custom`` text files: read into SI
:class:`~granheat.trajectory.Frame` objects.

A frame is::

    ITEM: TIME                  (optional, ``dump_modify time yes``, in time units)
    8e-06
    ITEM: TIMESTEP
    1000
    ITEM: NUMBER OF ATOMS
    45000
    ITEM: BOX BOUNDS pp ff pp   (orthogonal boxes only; flags p = periodic, f/s/m = not)
    xlo xhi
    ylo yhi
    zlo zhi
    ITEM: ATOMS id type x y z vx vy vz omegax omegay omegaz radius
    ...

Columns are found by name in any order: ``id``, ``type``, positions ``x y z`` (also wrapped
``xu yu zu``, or scaled ``xs ys zs`` / ``xsu ysu zsu``), velocities ``vx vy vz``, angular
velocities ``omegax omegay omegaz``, and ``radius`` or ``diameter``. Only what a quantity
needs must be present (positions and a size always; a constant ``radius`` can be given
instead). Values are converted to SI once, here: lengths by ``length`` [m per dump unit],
times by ``time`` [s per dump unit], from a LAMMPS ``units`` style (si, cgs, micro, nano) or
explicit unit strings ("mm", "us"). Frame times come from ``ITEM: TIME`` when present, else
timestep x ``dt`` [s]; without either they are NaN. An axis whose bounds are ``ff`` is taken
as bounded by two plane walls at the box bounds (:func:`dump_walls`).
"""

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from granheat.errors import ConfigError, DataError
from granheat.inputs import decode_line, readable_file
from granheat.trajectory import Frame
from granheat.units import to_si

#: LAMMPS unit styles: (metres per length unit, seconds per time unit)
UNIT_STYLES = {"si": (1.0, 1.0), "cgs": (1e-2, 1.0), "micro": (1e-6, 1e-6),
               "nano": (1e-9, 1e-9)}
_AXIS_COLUMNS = (("x", "xu", "xs", "xsu"), ("y", "yu", "ys", "ysu"), ("z", "zu", "zs", "zsu"))


@dataclass(frozen=True)
class DumpUnits:
    """Scale factors of a dump to SI (:meth:`parse` makes them from a LAMMPS units style).

    Parameters
    ----------
    length : float, optional
        Metres per length unit of the dump [m].
    time : float, optional
        Seconds per time unit of the dump [s].
    """

    length: float = 1.0
    time: float = 1.0

    @classmethod
    def parse(cls, style: str = "si", length=None, time=None) -> "DumpUnits":
        """From a LAMMPS units ``style`` (si, cgs, micro, nano), optionally overridden by unit
        strings ``length`` (e.g. "mm") and ``time`` (e.g. "us")."""
        key = str(style).lower()
        if key not in UNIT_STYLES:
            raise ConfigError(f"dump units {style!r}: expected one of "
                              f"{', '.join(UNIT_STYLES)} (lj has no SI scale)")
        ell, tau = UNIT_STYLES[key]
        if length is not None:
            ell = to_si(f"1 {length}" if isinstance(length, str) else length, "m",
                        "dump length unit")
        if time is not None:
            tau = to_si(f"1 {time}" if isinstance(time, str) else time, "s", "dump time unit")
        if not (ell > 0 and tau > 0):
            raise ConfigError("dump length and time units must be positive")
        return cls(ell, tau)


def _frames_raw(path: Path):
    """Yield (line number, timestep, time, box (3,2), flags (3,), columns, rows text)."""
    with readable_file(path).open("rb") as handle:
        lineno = 0

        def line():
            nonlocal lineno
            lineno += 1
            return decode_line(handle.readline(), path, lineno)

        text = line()
        while text:
            if not text.strip():
                text = line()
                continue
            start = lineno
            step = time = count = box = words = None
            try:
                # header items in any order (LAMMPS writes UNITS and TIME before TIMESTEP)
                while not text.startswith("ITEM: ATOMS"):
                    if text.startswith("ITEM: TIMESTEP"):
                        step = int(line().split()[0])
                    elif text.startswith("ITEM: TIME"):
                        time = float(line().split()[0])
                    elif text.startswith("ITEM: UNITS"):
                        line()
                    elif text.startswith("ITEM: NUMBER OF ATOMS"):
                        count = int(line().split()[0])
                    elif text.startswith("ITEM: BOX BOUNDS"):
                        words = text.split()[3:]
                        if len(words) != 3:
                            raise DataError(f"{path}:{lineno}: only orthogonal boxes are "
                                            f"supported (got bounds {' '.join(words)!r})")
                        box = np.array([[float(v) for v in line().split()[:2]]
                                        for _ in range(3)])
                    else:
                        raise DataError(f"{path}:{lineno}: unexpected {text.strip()[:40]!r} "
                                        "(not a dump custom file?)")
                    text = line()
                    if not text:
                        raise DataError(f"{path}:{lineno}: file ends inside a frame header")
                if step is None or count is None or box is None:
                    raise DataError(f"{path}:{start}: frame header lacks TIMESTEP, NUMBER OF "
                                    "ATOMS or BOX BOUNDS")
                columns = text.split()[2:]
                rows = [line() for _ in range(count)]
            except (ValueError, IndexError) as exc:
                raise DataError(f"{path}:{lineno}: malformed frame header ({exc})") from exc
            if count and not rows[-1]:
                raise DataError(f"{path}:{start}: frame at step {step} is truncated")
            yield start, step, time, box, words, columns, rows
            text = line()


def dump_box_flags(path) -> list[str]:
    """The boundary flags of the first frame, e.g. ['pp', 'ff', 'pp']."""
    for _, _, _, _, flags, _, _ in _frames_raw(Path(path)):
        return flags
    raise DataError(f"{path}: no frame")


def dump_walls(path, units: DumpUnits = DumpUnits(), axis: int | None = None):
    """(axis, ((lo [m], +1), (hi [m], -1))): plane walls at the box bounds of ``axis``, or
    of the one axis with ``ff`` bounds when ``axis`` is None (first frame). DataError when
    the axis is periodic, or when no axis or several are ``ff`` and none is named."""
    for _, _, _, box, flags, _, _ in _frames_raw(Path(path)):
        if axis is None:
            axes = [k for k, f in enumerate(flags) if f == "ff"]
            if len(axes) != 1:
                raise DataError(f"{path}: box bounds {' '.join(flags)} have {len(axes)} 'ff' "
                                "axes; give the wall-normal axis")
            axis = axes[0]
        elif flags[axis] == "pp":
            raise DataError(f"{path}: axis {'xyz'[axis]} is periodic ('pp'), it has no walls")
        lo, hi = box[axis] * units.length
        return axis, ((float(lo), 1), (float(hi), -1))
    raise DataError(f"{path}: no frame")


def count_dump_frames(path) -> int:
    """Number of frames in a dump (counts 'ITEM: TIMESTEP' lines) [-]."""
    n = 0
    with readable_file(path).open("rb") as handle:
        for text in handle:
            n += text.startswith(b"ITEM: TIMESTEP")
    return n


def read_dump(path, units: DumpUnits = DumpUnits(), *, dt: float | None = None,
              radius: float | None = None, start: int = 0, stop: int | None = None,
              step: int = 1):
    """Yield SI :class:`~granheat.trajectory.Frame` objects from a ``dump custom`` file (see
    module docstring).

    Rows are sorted by id.

    Parameters
    ----------
    path : str or path-like
        The dump file.
    units : DumpUnits, optional
        The dump's units.
    dt : float, optional
        The DEM time step [s], for frames without ``ITEM: TIME``.
    radius : float, optional
        A constant particle radius [m], when the dump has no size column.
    start, stop, step : int, optional
        Select frames by index, as a slice does.

    Yields
    ------
    Frame
        One frame per selected snapshot, in SI.

    Raises
    ------
    DataError
        Naming the file and line, for a malformed dump.
    """
    path = Path(path)
    ell, tau = units.length, units.time
    for index, (lineno, timestep, time, box, flags, columns, rows) in enumerate(
            _frames_raw(path)):
        if index < start or (stop is not None and index >= stop) or (index - start) % step:
            continue
        col = {name: k for k, name in enumerate(columns)}
        try:
            data = np.array(" ".join(rows).split(), dtype=float).reshape(len(rows), len(columns))
        except ValueError as exc:
            raise DataError(f"{path}:{lineno}: frame at step {timestep}: atom rows are not "
                            f"{len(columns)} numbers each") from exc
        n = len(rows)
        ids = data[:, col["id"]].astype(np.int64) if "id" in col else np.arange(1, n + 1)
        types = data[:, col["type"]].astype(np.int32) if "type" in col else np.ones(n, np.int32)
        positions = np.empty((n, 3))
        for axis, names in enumerate(_AXIS_COLUMNS):
            name = next((c for c in names if c in col), None)
            if name is None:
                raise DataError(f"{path}:{lineno}: no {'/'.join(names)} column (have "
                                f"{' '.join(columns)})")
            value = data[:, col[name]]
            if "s" in name[1:]:
                value = box[axis, 0] + value * (box[axis, 1] - box[axis, 0])
            positions[:, axis] = value * ell
        if "radius" in col:
            radii = data[:, col["radius"]] * ell
        elif "diameter" in col:
            radii = 0.5 * data[:, col["diameter"]] * ell
        elif radius is not None:
            radii = np.full(n, float(radius))
        else:
            raise DataError(f"{path}:{lineno}: no radius or diameter column; give a constant "
                            "particle radius")
        velocities = _vector(data, col, ("vx", "vy", "vz"), ell / tau, path, lineno)
        omega = _vector(data, col, ("omegax", "omegay", "omegaz"), 1.0 / tau, path, lineno)
        if time is not None:
            t = time * tau
        elif dt is not None:
            t = timestep * float(dt)
        else:
            t = float("nan")
        order = np.argsort(ids, kind="stable")
        yield Frame(time=t, step=timestep, ids=ids[order], types=types[order],
                    positions=positions[order],
                    velocities=None if velocities is None else velocities[order],
                    radii=radii[order], box=(box * ell).T.copy(),
                    periodic=np.array([f == "pp" for f in flags]),
                    angular_velocities=None if omega is None else omega[order])


def _vector(data, col, names, scale, path, lineno):
    present = [c in col for c in names]
    if not any(present):
        return None
    if not all(present):
        raise DataError(f"{path}:{lineno}: need all of {' '.join(names)} or none")
    return data[:, [col[c] for c in names]] * scale


def write_dump(path, frames, units: DumpUnits = DumpUnits(), *, walls_axis: int | None = None,
               with_time: bool = True) -> None:
    """Write SI frames as a ``dump custom`` text file, atomically (for exchange and tests, and
    ``granheat dem export``).

    The columns are id type x y z, vx vy vz and omegax omegay omegaz where present, radius.
    Periodic axes are written ``pp``, ``walls_axis`` ``ff``, the others ``fm``.

    Parameters
    ----------
    path : str or path-like
        The file to write.
    frames : iterable of Frame
        The frames, in SI.
    units : DumpUnits, optional
        The units to write in.
    walls_axis : int, optional
        The axis (0-2) with walls.
    with_time : bool, optional
        Write ``ITEM: TIME`` before each time step.
    """
    from granheat.outputs import atomic_path

    ell, tau = units.length, units.time
    with atomic_path(path) as tmp, tmp.open("w") as out:
        for f in frames:
            flags = ["pp" if p else ("ff" if k == walls_axis else "fm")
                     for k, p in enumerate(f.periodic)]
            cols = ["id", "type", "x", "y", "z"]
            data = [f.ids, f.types, *(np.asarray(f.positions).T / ell)]
            if f.velocities is not None:
                cols += ["vx", "vy", "vz"]
                data += list(np.asarray(f.velocities).T / (ell / tau))
            if f.angular_velocities is not None:
                cols += ["omegax", "omegay", "omegaz"]
                data += list(np.asarray(f.angular_velocities).T * tau)
            cols.append("radius")
            data.append(np.asarray(f.radii) / ell)
            if with_time:   # LAMMPS order: TIME before TIMESTEP
                out.write(f"ITEM: TIME\n{float(f.time) / tau!r}\n")
            out.write(f"ITEM: TIMESTEP\n{int(f.step)}\n")
            out.write(f"ITEM: NUMBER OF ATOMS\n{f.n}\nITEM: BOX BOUNDS {' '.join(flags)}\n")
            box = np.asarray(f.box, float) / ell
            for k in range(3):
                out.write(f"{float(box[0, k])!r} {float(box[1, k])!r}\n")
            out.write("ITEM: ATOMS " + " ".join(cols) + "\n")
            table = np.column_stack(data)
            fmt = ["%d", "%d"] + ["%.17g"] * (len(cols) - 2)
            np.savetxt(out, table, fmt=fmt)
