"""Packings of spheres: centres, radii, a box, periodic axes and plane walls (SI).

A :class:`Packing` is the input of the conduction solvers (:mod:`granheat.conduction`) and the
output of the micromechanics cuts (near-wall slabs and bulk cubes taken from DEM frames). It
is immutable; change it with :func:`dataclasses.replace` or the :meth:`Packing.select` and
:meth:`Packing.crop` methods.

Files
-----
CSV (``.csv``): plain CSV, one sphere per row, with the box in a JSON sidecar beside it
(``NAME.csv.json``, :func:`granheat.outputs.sidecar_path`)::

    x_m,y_m,z_m,radius_m          (an optional fifth column ``id``)
    0.0002,0.0002,0.0002,0.0002

    {"format": "granheat-packing", "units": "SI",
     "box_lo_m": [0, 0, 0], "box_hi_m": [0.004, 0.004, 0.004],
     "periodic": [true, true, false],
     "walls": [{"axis": 2, "position_m": 0.0, "normal": 1}]}

A wall has an axis 0, 1 or 2, a position [m] and a normal +1 or -1. A packing CSV written by
hand may instead give the box in ``#`` lines above its header, one key per line, and no
sidecar (not both)::

    # box_lo_m = 0, 0, 0
    # box_hi_m = 0.004, 0.004, 0.004
    # periodic = true, true, false
    # wall = 2, 0.0, +1           (axis, position [m], normal; one line per wall)

NumPy (``.npz``): arrays ``centres`` (N,3), ``radii`` (N,), ``box_lo`` (3,), ``box_hi`` (3,),
``periodic`` (3,), ``walls`` (K,3) rows (axis, position, normal), optional ``ids`` (N,) and
``contact_pairs`` (M,2) (row indices), and ``format = "granheat-packing"``.

A wall normal points into the granular material, as in :mod:`granheat.trajectory`.
"""

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import NamedTuple

import numpy as np

from granheat.bounds import BY_UNIT
from granheat.errors import DataError
from granheat.inputs import read_sidecar, read_text, readable_file
from granheat.outputs import atomic_path, sidecar_path, write_csv

FORMAT = "granheat-packing"
_CSV_COLUMNS = ("x_m", "y_m", "z_m", "radius_m")


class Wall(NamedTuple):
    """A plane wall ``x[axis] = position`` [m]; ``normal`` (+1 or -1) points into the bed."""

    axis: int
    position: float
    normal: int


def _readonly(array, dtype, shape_tail, name):
    out = np.array(array, dtype=dtype, copy=True)
    if out.ndim != 1 + len(shape_tail) or tuple(out.shape[1:]) != shape_tail:
        want = "(N" + "".join(f",{s}" for s in shape_tail) + ")"
        raise DataError(f"packing: {name} must have shape {want}, got {out.shape}")
    out.setflags(write=False)
    return out


@dataclass(frozen=True)
class Packing:
    """Spheres in a box. Arrays are read-only copies, SI units.

    Parameters
    ----------
    centres : array_like
        Centres, shape (N, 3) [m].
    radii : array_like
        Radii, shape (N,) [m].
    lo, hi : array_like
        The box's corners, shape (3,) [m].
    periodic : array_like, optional
        Whether each axis is periodic, shape (3,), bool.
    walls : tuple, optional
        :class:`Wall` objects, or (axis, position [m], normal) triples.
    ids : array_like, optional
        Particle ids, shape (N,), int.
    contact_pairs : array_like, optional
        Row indices of spheres in contact, shape (M, 2), as reported by the DEM (the
        conduction solvers find neighbours themselves from the geometry).

    Raises
    ------
    DataError
        If an array has the wrong shape or a value is not finite.
    """

    centres: np.ndarray
    radii: np.ndarray
    lo: np.ndarray
    hi: np.ndarray
    periodic: np.ndarray = field(default_factory=lambda: np.ones(3, dtype=bool))
    walls: tuple = ()
    ids: np.ndarray | None = None
    contact_pairs: np.ndarray | None = None

    def __post_init__(self):
        centres = _readonly(self.centres, float, (3,), "centres")
        radii = _readonly(self.radii, float, (), "radii")
        lo = np.array(self.lo, dtype=float)
        hi = np.array(self.hi, dtype=float)
        periodic = np.array(self.periodic, dtype=bool)
        if lo.shape != (3,) or hi.shape != (3,) or periodic.shape != (3,):
            raise DataError("packing: lo, hi and periodic must each have 3 entries")
        if len(radii) != len(centres):
            raise DataError(f"packing: {len(centres)} centres but {len(radii)} radii")
        if not (np.all(np.isfinite(centres)) and np.all(np.isfinite(radii))):
            raise DataError("packing: centres and radii must be finite")
        if np.any(radii <= 0.0):
            raise DataError(f"packing: radius of sphere {int(np.argmin(radii))} is not positive")
        if not (np.all(np.isfinite(lo)) and np.all(np.isfinite(hi)) and np.all(hi > lo)):
            raise DataError(f"packing: box hi {hi.tolist()} must exceed lo {lo.tolist()}")
        walls = []
        for w in self.walls:
            try:
                axis, position, normal = int(w[0]), float(w[1]), int(w[2])
            except (TypeError, ValueError, IndexError) as exc:
                raise DataError(f"packing: wall {w!r} is not (axis, position, normal)") from exc
            if axis not in (0, 1, 2) or normal not in (-1, 1) or not math.isfinite(position):
                raise DataError(f"packing: wall {w!r}: axis must be 0-2 and normal +1 or -1")
            if periodic[axis]:
                raise DataError(f"packing: wall on axis {axis}, which is periodic")
            walls.append(Wall(axis, position, normal))
        for name, value in (("lo", lo), ("hi", hi), ("periodic", periodic)):
            value.setflags(write=False)
            object.__setattr__(self, name, value)
        object.__setattr__(self, "centres", centres)
        object.__setattr__(self, "radii", radii)
        object.__setattr__(self, "walls", tuple(walls))
        if self.ids is not None:
            ids = _readonly(self.ids, np.int64, (), "ids")
            if len(ids) != len(radii):
                raise DataError(f"packing: {len(ids)} ids for {len(radii)} spheres")
            object.__setattr__(self, "ids", ids)
        if self.contact_pairs is not None:
            pairs = _readonly(np.reshape(self.contact_pairs, (-1, 2)), np.int64, (2,),
                              "contact_pairs")
            if pairs.size and (pairs.min() < 0 or pairs.max() >= len(radii)):
                raise DataError("packing: contact_pairs must be row indices 0..N-1")
            object.__setattr__(self, "contact_pairs", pairs)

    @property
    def n(self) -> int:
        """Number of spheres [-]."""
        return len(self.radii)

    @property
    def size(self) -> np.ndarray:
        """Box edge lengths hi - lo (3,) [m]."""
        return self.hi - self.lo

    @property
    def volume(self) -> float:
        """Box volume [m3]."""
        return float(np.prod(self.size))

    def displacement(self, i, j) -> np.ndarray:
        """Vectors from centre ``i`` to centre ``j`` (minimum image on periodic axes).

        Parameters
        ----------
        i, j : int or array_like of int
            Row indices.

        Returns
        -------
        numpy.ndarray
            The vectors, shape (..., 3) [m].
        """
        d = self.centres[np.asarray(j)] - self.centres[np.asarray(i)]
        L = self.size
        for axis in np.flatnonzero(self.periodic):
            d[..., axis] -= L[axis] * np.round(d[..., axis] / L[axis])
        return d

    def neighbour_pairs(self, max_gap: float = 0.0):
        """Pairs ``(i, j)`` (i < j) whose surface gap ``h = |x_j - x_i| - r_i - r_j`` is at most
        ``max_gap`` (negative h: overlap).

        Periodic images follow the minimum-image convention (``scipy.spatial.cKDTree`` with
        ``boxsize``), so a periodic box must be longer than 2 (2 r_max + gap).

        Parameters
        ----------
        max_gap : float, optional
            The largest surface gap of a pair [m].

        Returns
        -------
        pairs : numpy.ndarray
            Row indices, shape (M, 2).
        distances : numpy.ndarray
            Centre distances, shape (M,) [m].
        gaps : numpy.ndarray
            Surface gaps, shape (M,) [m].
        """
        from scipy.spatial import cKDTree

        if self.n < 2:
            return np.zeros((0, 2), np.int64), np.zeros(0), np.zeros(0)
        L = self.size
        reach = 2.0 * float(self.radii.max()) + max(float(max_gap), 0.0)
        if np.any(self.periodic & (L <= 2.0 * reach)):
            raise DataError(f"packing: periodic box {L.tolist()} m too small for a neighbour "
                            f"search reaching {reach:g} m")
        x = self.centres - self.lo
        boxsize = np.where(self.periodic, L, 0.0)
        x = np.where(self.periodic, np.mod(x, L), x)
        x = np.where(self.periodic & (x >= L), 0.0, x)  # mod can return L for tiny negatives
        tree = cKDTree(x, boxsize=boxsize if self.periodic.any() else None)
        pairs = tree.query_pairs(reach, output_type="ndarray").astype(np.int64)
        d = self.displacement(pairs[:, 0], pairs[:, 1])
        dist = np.sqrt(np.einsum("ij,ij->i", d, d))
        gaps = dist - self.radii[pairs[:, 0]] - self.radii[pairs[:, 1]]
        keep = gaps <= max_gap
        order = np.lexsort((pairs[keep, 1], pairs[keep, 0]))
        return pairs[keep][order], dist[keep][order], gaps[keep][order]

    def wall_gaps(self, wall: Wall) -> np.ndarray:
        """Gap between each sphere surface and a wall; negative: overlap.

        Parameters
        ----------
        wall : Wall
            The wall.

        Returns
        -------
        numpy.ndarray
            The gaps, shape (N,) [m].
        """
        return (self.centres[:, wall.axis] - wall.position) * wall.normal - self.radii

    def wall_footprints(self, wall: Wall, particles) -> np.ndarray:
        """Area of the wall nearest to each of ``particles`` among them: the cells of the 2D
        Voronoi tessellation of their centres projected onto ``wall``, within the box face.

        Periodic axes are handled by translated images, bounded ones by mirror images, so the
        cells end on the face's edges and the areas tile the face exactly. Uses
        ``scipy.spatial.Voronoi``; projections must be distinct.

        Parameters
        ----------
        wall : Wall
            The wall.
        particles : array_like of int
            Row indices of the spheres.

        Returns
        -------
        numpy.ndarray
            The areas, one per particle [m2].
        """
        particles = np.asarray(particles, dtype=np.int64)
        if particles.size == 0:
            return np.zeros(0)
        axes = [a for a in range(3) if a != wall.axis]
        size = self.size[axes]
        points = self.centres[particles][:, axes] - self.lo[axes]
        images = []
        for k in range(2):
            x = points[:, k]
            if self.periodic[axes[k]]:
                x = np.mod(x, size[k])
                images.append((x, x - size[k], x + size[k]))
            else:
                # (kept off the edge: a point on it would coincide with its mirror image)
                x = np.clip(x, 1e-9 * size[k], (1.0 - 1e-9) * size[k])
                images.append((x, -x, 2.0 * size[k] - x))
        # qhull would merge coincident points silently, leaving one of them no cell
        key = np.round(np.column_stack([images[0][0], images[1][0]]) / (1e-9 * size))
        if len(np.unique(key, axis=0)) < particles.size:
            raise DataError("packing: the wall footprints need distinct projections of the "
                            f"particles near wall {tuple(wall)}")
        # the images within a few spacings of the face shape its cells; all of them when
        # that leaves a cell open or too large (a sparse wall): the cells of the original
        # points can only grow when images are missing, so their areas then exceed the face
        spacing = math.sqrt(float(np.prod(size)) / particles.size)
        for band in (3.0 * spacing, math.inf):
            areas = _footprints(images, size, band, wall)
            if areas is not None and abs(areas.sum() / np.prod(size) - 1.0) < 1e-9:
                return areas
        raise DataError(f"packing: the footprints on wall {tuple(wall)} do not tile it")

    def solid_fraction(self, neighbours=None) -> float:
        """Volume fraction of the box occupied by spheres.

        Sphere volumes, less the lens shared by each overlapping pair and the caps outside each
        non-periodic box face. Exact unless three spheres share a point or a sphere crosses two
        faces at an edge of the box (both negligible for DEM overlaps of < 1 %).

        Parameters
        ----------
        neighbours : tuple, optional
            The (pairs, distances, gaps) of :meth:`neighbour_pairs` with any ``max_gap >= 0``,
            if already at hand (saves a search).

        Returns
        -------
        float
            The solid fraction [-].
        """
        r = self.radii
        total = float(np.sum(4.0 / 3.0 * np.pi * r**3))
        pairs, dist, gaps = self.neighbour_pairs(0.0) if neighbours is None else neighbours
        over = gaps < 0.0
        if over.any():
            r1, r2, d = r[pairs[over, 0]], r[pairs[over, 1]], dist[over]
            total -= float(np.sum(lens_volume(r1, r2, d)))
        for axis in np.flatnonzero(~self.periodic):
            x = self.centres[:, axis]
            for depth in (r - (x - self.lo[axis]), r - (self.hi[axis] - x)):
                h = np.clip(depth, 0.0, 2.0 * r)
                total -= float(np.sum(np.pi * h**2 * (3.0 * r - h) / 3.0))
        return total / self.volume

    def coordination(self, max_gap: float = 0.0) -> float:
        """Mean number of neighbours per sphere with a gap of at most ``max_gap`` (2 M / N).

        Parameters
        ----------
        max_gap : float, optional
            The largest surface gap of a neighbour [m].

        Returns
        -------
        float
            The mean coordination [-].
        """
        pairs, _, _ = self.neighbour_pairs(max_gap)
        return 2.0 * len(pairs) / max(self.n, 1)

    def select(self, mask) -> "Packing":
        """The spheres where ``mask`` is true, same box and walls; contact pairs are kept where
        both spheres are kept, renumbered.

        Parameters
        ----------
        mask : array_like
            Bool of shape (N,), or row indices.

        Returns
        -------
        Packing
            The selected spheres.
        """
        index = np.arange(self.n)[np.asarray(mask)]
        pairs = None
        if self.contact_pairs is not None:
            new = np.full(self.n, -1, np.int64)
            new[index] = np.arange(len(index))
            mapped = new[self.contact_pairs]
            pairs = mapped[np.all(mapped >= 0, axis=1)]
        return Packing(self.centres[index], self.radii[index], self.lo, self.hi, self.periodic,
                       self.walls, None if self.ids is None else self.ids[index], pairs)

    def crop(self, lo, hi, *, periodic=(False, False, False), walls=()) -> "Packing":
        """The spheres whose centres lie in [lo, hi), in a new box (a bulk cube or a near-wall
        slab).

        Parameters
        ----------
        lo, hi : array_like
            The new box's corners, shape (3,) [m].
        periodic : tuple of bool, optional
            The new box's periodic axes.
        walls : tuple, optional
            The new box's walls.

        Returns
        -------
        Packing
            The cropped packing.
        """
        lo = np.asarray(lo, float)
        hi = np.asarray(hi, float)
        inside = np.all((self.centres >= lo) & (self.centres < hi), axis=1)
        sub = self.select(inside)
        return Packing(sub.centres, sub.radii, lo, hi, periodic, walls, sub.ids,
                       sub.contact_pairs)



def _footprints(images, size, band: float, wall: Wall):
    """Voronoi cell areas [m2] of the original points (``images[k][0]``) among their images
    that lie within ``band`` [m] of the face [0, size]; None if a cell is open."""
    from scipy.spatial import QhullError, Voronoi

    (x0, *xs), (y0, *ys) = images
    grid, n = [np.column_stack((x0, y0))], x0.size
    for x in (x0, *xs):
        for y in (y0, *ys):
            if x is x0 and y is y0:
                continue
            near = ((x > -band) & (x < size[0] + band) & (y > -band) & (y < size[1] + band))
            grid.append(np.column_stack((x[near], y[near])))
    grid = np.vstack(grid)
    try:
        cells = Voronoi(grid)
    except QhullError as exc:  # (degenerate input that the check of distinct points missed)
        raise DataError(f"packing: no Voronoi cells for the footprints on wall {tuple(wall)} "
                        f"({str(exc).splitlines()[0]})") from exc
    # each cell is the fan of triangles from its point to its ridges
    ends = np.asarray(cells.ridge_vertices)
    finite = np.all(ends >= 0, axis=1)
    if np.any(cells.ridge_points[~finite] < n):
        return None
    a, b = cells.vertices[ends[finite, 0]], cells.vertices[ends[finite, 1]]
    areas = np.zeros(n)
    for owner in cells.ridge_points[finite].T:
        mine = owner < n
        u, v = a[mine] - grid[owner[mine]], b[mine] - grid[owner[mine]]
        np.add.at(areas, owner[mine], 0.5 * np.abs(u[:, 0] * v[:, 1] - u[:, 1] * v[:, 0]))
    return areas

def lens_volume(r1, r2, d):
    """Volume shared by two overlapping spheres (zero when apart):
    V = pi (r1 + r2 - d)^2 (d^2 + 2 d (r1 + r2) - 3 (r1 - r2)^2)/(12 d).

    Valid where ``abs(r1 - r2) <= d`` (neither sphere inside the other). All arguments
    broadcast.

    Parameters
    ----------
    r1, r2 : float or array_like
        The radii [m].
    d : float or array_like
        The centre distance [m].

    Returns
    -------
    numpy.ndarray
        The shared volume [m3].
    """
    r1, r2, d = np.broadcast_arrays(np.asarray(r1, float), np.asarray(r2, float),
                                    np.asarray(d, float))
    h = np.clip(r1 + r2 - d, 0.0, None)
    return np.pi * h**2 * (d**2 + 2.0 * d * (r1 + r2) - 3.0 * (r1 - r2) ** 2) / (12.0 * d)


def _parse_header(path, lineno, key, text, count, kind):
    parts = [p.strip() for p in text.split(",")]
    if len(parts) != count:
        raise DataError(f"{path}:{lineno}: {key} needs {count} comma-separated values")
    try:
        if kind is bool:
            lookup = {"true": True, "false": False, "1": True, "0": False}
            return [lookup[p.lower()] for p in parts]
        return [kind(float(p)) if kind is int else float(p) for p in parts]
    except (KeyError, ValueError) as exc:
        raise DataError(f"{path}:{lineno}: cannot read {key} = {text.strip()!r}") from exc


_SIDECAR_KEYS = ("units", "box_lo_m", "box_hi_m", "periodic", "walls")


def _sidecar_box(meta: dict, sidecar: Path) -> tuple:
    """(lo [m], hi [m], periodic, walls as (axis, position [m], normal)) from the metadata
    of a packing's sidecar (module docstring); raises :class:`~granheat.errors.DataError` naming
    the key."""
    unknown = sorted(set(meta) - set(_SIDECAR_KEYS))
    missing = [k for k in _SIDECAR_KEYS if k not in meta]
    if unknown or missing:
        raise DataError(f"{sidecar}: " + ("unknown keys " + ", ".join(unknown) if unknown
                                          else "missing keys " + ", ".join(missing)))

    def number(v):
        return isinstance(v, (int, float)) and not isinstance(v, bool)

    def triple(key, check, what):
        value = meta[key]
        if not (isinstance(value, list) and len(value) == 3 and all(map(check, value))):
            raise DataError(f"{sidecar}: {key} must be a list of 3 {what}, got {value!r}")
        return value

    lo = [float(v) for v in triple("box_lo_m", number, "numbers")]
    hi = [float(v) for v in triple("box_hi_m", number, "numbers")]
    periodic = triple("periodic", lambda v: isinstance(v, bool), "true/false")
    walls = meta["walls"]
    if not (isinstance(walls, list) and all(
            isinstance(w, dict) and set(w) == {"axis", "position_m", "normal"}
            and all(map(number, w.values())) for w in walls)):
        raise DataError(f"{sidecar}: walls must be a list of {{\"axis\", \"position_m\", "
                        f"\"normal\"}} numbers, got {walls!r}")
    return lo, hi, periodic, [(w["axis"], float(w["position_m"]), w["normal"]) for w in walls]


def _read_csv(path: Path) -> Packing:
    lo = hi = None
    periodic = [True, True, True]
    walls = []
    rows = []
    ids = []
    header = None
    commented = False  # the box given in '#' lines
    lines = read_text(path).splitlines()
    for lineno, raw in enumerate(lines, start=1):
        line = raw.strip()
        if not line:
            continue
        if line.startswith("#"):
            body = line.lstrip("#").strip()
            if "=" not in body:
                continue
            key, _, value = (s.strip() for s in body.partition("="))
            commented = commented or key in ("box_lo_m", "box_hi_m", "periodic", "wall")
            if key == "box_lo_m":
                lo = _parse_header(path, lineno, key, value, 3, float)
            elif key == "box_hi_m":
                hi = _parse_header(path, lineno, key, value, 3, float)
            elif key == "periodic":
                periodic = _parse_header(path, lineno, key, value, 3, bool)
            elif key == "wall":
                walls.append(_parse_header(path, lineno, key, value, 3, float))
            continue
        cells = [c.strip() for c in line.split(",")]
        if header is None:
            header = tuple(cells)
            if header[:4] != _CSV_COLUMNS or len(header) > 5 or header[4:] not in ((), ("id",)):
                raise DataError(f"{path}:{lineno}: expected the columns "
                                f"{','.join(_CSV_COLUMNS)}[,id], got {line!r}")
            continue
        if len(cells) != len(header):
            raise DataError(f"{path}:{lineno}: expected {len(header)} values, got {len(cells)}")
        try:
            values = [float(c) for c in cells[:4]]
            if len(header) == 5:
                ids.append(int(cells[4]))
        except ValueError as exc:
            raise DataError(f"{path}:{lineno}: not a number in {line!r}") from exc
        if not all(math.isfinite(v) for v in values):
            raise DataError(f"{path}:{lineno}: values must be finite")
        if values[3] <= 0.0:
            raise DataError(f"{path}:{lineno}: radius_m must be positive, got {values[3]:g}")
        rows.append(values)
    if header is None:
        raise DataError(f"{path}: no column header {','.join(_CSV_COLUMNS)}")
    meta = read_sidecar(path, FORMAT)
    if meta is not None:
        if commented:
            raise DataError(f"{path}: the box both in '#' lines and in "
                            f"{sidecar_path(path).name}; keep one")
        lo, hi, periodic, walls = _sidecar_box(meta, sidecar_path(path))
    elif lo is None and hi is None:
        raise DataError(f"{path}: no box: expected its sidecar {sidecar_path(path).name} "
                        "(written with the CSV) or '# box_lo_m = x, y, z' and "
                        "'# box_hi_m = ...' lines above the header")
    elif lo is None or hi is None:
        raise DataError(f"{path}: header lines '# box_lo_m = x, y, z' and '# box_hi_m = ...' "
                        "are required")
    data = np.array(rows, dtype=float).reshape(-1, 4)
    walls = [(int(a), p, int(n)) for a, p, n in walls]
    try:
        return Packing(data[:, :3], data[:, 3], lo, hi, periodic, tuple(walls),
                       np.array(ids) if ids else None)
    except DataError as exc:
        raise DataError(f"{path}: {exc}") from exc


def _inside(packing: Packing, path) -> Packing:
    """``packing`` once it is known to hold a sphere, a box within the bounds of a length,
    no sphere wider than the box and every sphere in its box: along an axis with walls or
    open ends it must at least touch the box, along a periodic axis its centre may be at
    most one box length outside (an unwrapped image)."""
    if len(packing.radii) == 0:
        raise DataError(f"{path}: no spheres (a packing needs at least one)")
    length = BY_UNIT["m"]
    reach = float(np.max(np.abs(np.concatenate([packing.lo, packing.hi]))))
    if reach > length.high:
        raise DataError(f"{path}: the box reaches {reach:g} m, beyond the bounds of a length "
                        f"(up to {length.high:g} m, docs/bounds.md)")
    size = packing.hi - packing.lo
    big = int(np.argmax(packing.radii))
    length.check(float(packing.radii[big]), f"{path}: sphere {big}: radius_m", error=DataError)
    if 2 * packing.radii[big] > size.min():
        raise DataError(f"{path}: sphere {big} (radius {packing.radii[big]:g} m) is wider than "
                        f"its box ({size.min():g} m across)")
    reach = np.where(packing.periodic[None, :], size[None, :], packing.radii[:, None])
    outside = (packing.centres < packing.lo - reach) | (packing.centres > packing.hi + reach)
    if np.any(outside):
        i, axis = (int(v) for v in np.argwhere(outside)[0])
        raise DataError(f"{path}: sphere {i} at {packing.centres[i].tolist()} m lies outside "
                        f"the box [{packing.lo[axis]:g}, {packing.hi[axis]:g}] m along axis "
                        f"{'xyz'[axis]} ({int(np.count_nonzero(np.any(outside, axis=1)))} "
                        "spheres outside)")
    return packing


def _read_npz(path: Path) -> Packing:
    try:
        with np.load(path, allow_pickle=False) as data:
            arrays = {key: data[key] for key in data.files}
    except (OSError, ValueError) as exc:
        raise DataError(f"{path}: cannot read as .npz ({exc})") from exc
    if str(arrays.get("format", "")) != FORMAT:
        raise DataError(f"{path}: not a granheat packing (array 'format' missing)")
    for key in ("centres", "radii", "box_lo", "box_hi", "periodic"):
        if key not in arrays:
            raise DataError(f"{path}: array {key!r} missing")
    walls = arrays.get("walls", np.zeros((0, 3)))
    try:
        return Packing(arrays["centres"], arrays["radii"], arrays["box_lo"], arrays["box_hi"],
                       arrays["periodic"],
                       tuple((int(a), float(p), int(n)) for a, p, n in np.reshape(walls, (-1, 3))),
                       arrays.get("ids"), arrays.get("contact_pairs"))
    except DataError as exc:
        raise DataError(f"{path}: {exc}") from exc


def read_packing(path) -> Packing:
    """Read a packing from ``.csv`` or ``.npz`` (format in the module docstring), SI units.

    Parameters
    ----------
    path : str or path-like
        The packing file.

    Returns
    -------
    Packing
        The packing.

    Raises
    ------
    DataError
        If the file is malformed, naming the file and row.
    """
    path = readable_file(path)
    if path.suffix.lower() == ".csv":
        return _inside(_read_csv(path), path)
    if path.suffix.lower() == ".npz":
        return _inside(_read_npz(path), path)
    raise DataError(f"{path}: unknown packing format (expected .csv or .npz)")


def write_packing(path, packing: Packing) -> Path:
    """Write a packing atomically.

    The CSV holds centres, radii and ids (17 significant digits), its sidecar
    ``NAME.csv.json`` the box and walls (module docstring); contact pairs are kept only in
    ``.npz``.

    Parameters
    ----------
    path : str or path-like
        The file, ``.csv`` or ``.npz``.
    packing : Packing
        The packing.

    Returns
    -------
    pathlib.Path
        The path written.
    """
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix not in (".csv", ".npz"):
        raise DataError(f"{path}: unknown packing format (expected .csv or .npz)")
    if suffix == ".csv":
        columns = list(_CSV_COLUMNS) + (["id"] if packing.ids is not None else [])
        fmt = ",".join(["%.17g"] * 3)
        lines = [",".join(columns)]
        for k in range(packing.n):
            row = fmt % tuple(packing.centres[k]) + f",{packing.radii[k]:.17g}"
            if packing.ids is not None:
                row += f",{int(packing.ids[k])}"
            lines.append(row)
        meta = {"units": "SI", "box_lo_m": packing.lo.tolist(),
                "box_hi_m": packing.hi.tolist(), "periodic": packing.periodic.tolist(),
                "walls": [{"axis": w.axis, "position_m": w.position, "normal": w.normal}
                          for w in packing.walls]}
        return write_csv(path, "\n".join(lines) + "\n", FORMAT, meta)
    walls = np.array([tuple(w) for w in packing.walls], dtype=float).reshape(-1, 3)
    arrays = {"format": np.array(FORMAT), "centres": packing.centres,
              "radii": packing.radii, "box_lo": packing.lo, "box_hi": packing.hi,
              "periodic": packing.periodic, "walls": walls}
    if packing.ids is not None:
        arrays["ids"] = packing.ids
    if packing.contact_pairs is not None:
        arrays["contact_pairs"] = packing.contact_pairs
    with atomic_path(path) as tmp, tmp.open("wb") as handle:
        np.savez(handle, **arrays)
    return path


__all__ = ["Packing", "Wall", "lens_volume", "read_packing", "write_packing"]
