"""Cutting samples for the conduction solvers (Fig. 3a): a near-wall slab and a bulk cube.

The paper imports a 10 D_p x 8 D_p x 1.3 D_p slab adjacent to the channel wall and a 5 D_p
cube from the channel centre into COMSOL. Here both are :class:`granheat.packing.Packing`
objects (centres, radii, ids, contacts, box, walls) that :mod:`granheat.conduction` takes.
Spheres are kept when their centres lie in the sample box
(:meth:`~granheat.packing.Packing.crop`); spheres cut by the sample faces are kept whole, as the
conduction solver clips them to its box. The slab's 10 D_p runs along the flow axis, its 8 D_p
across the flow, its 1.3 D_p from the wall into the bed; it carries the channel wall, its other
faces are open (not periodic).

Along a periodic axis of the run a sample may cross the boundary and be as long as the
period: the particles are taken at their periodic images inside the sample, and contact
pairs that only touch through the boundary (across the sample's open faces) are dropped.
:func:`~granheat.micromechanics.sample_plan` sizes and places the samples of a frame, for the
command line and the study alike: the paper's sizes where they fit, each edge reduced to a
fraction of what fits otherwise (:data:`~granheat.micromechanics.samples.SAMPLE_MARGINS`), or a
:class:`~granheat.errors.ConfigError` for an explicit size that does not fit;
:meth:`SamplePlacement.cut` cuts each.
"""

from dataclasses import replace
from typing import NamedTuple

import numpy as np

from granheat.errors import ConfigError, DataError
from granheat.micromechanics.contacts import OVERLAP, ContactCriterion, contact_pairs
from granheat.micromechanics.wall_frame import WallGeometry
from granheat.packing import Packing, Wall
from granheat.trajectory import Frame

#: The near-wall slab's edges: flow, lateral, wall-normal [D_p] (Fig. 3a)
SLAB_SIZE_DP = (10.0, 8.0, 1.3)
#: The bulk cube's edge [D_p] (Fig. 3a)
CUBE_EDGE_DP = 5.0
#: Wall-normal thickness [D_p] of the slab that spans what MPR probes: "about 1 mm (or about
#: 3 D_p) from the wall" (paper, discussion of Fig. 3c); beyond the paper's 1.3 D_p slab.
MPR_DEPTH_DP = 3.0
#: Largest number of sample positions along the flow in a run's measurement section (the
#: study's samples of each frame sit at up to this many positions that do not overlap: the
#: independent samples of a run, since its frames are milliseconds apart).
SAMPLE_POSITIONS = 5
#: Fractions [-] of what each edge may span (the flow range, the lateral period or box, the
#: gap between the walls: :func:`~granheat.micromechanics.sample_plan`) that a sample sized to
#: the run takes at most when no size is given: a slab as long as the whole measurement section
#: would reach its ends, and a cube as tall as the whole gap would touch both walls and hold the
#: wall layers' packing instead of the bulk's; across the channel the sample stays just inside
#: the period or the box. The study's numbers (docs/reproduce.md) come from these.
SAMPLE_MARGINS = {"flow": 0.8, "lateral": 0.999, "normal": 0.8}
#: Largest thickness of the MPR-depth slab as a fraction of the gap [-]: the slabs at the
#: two walls do not meet.
MPR_DEPTH_GAP = 0.45
#: The kinds of sample of a frame (:func:`~granheat.micromechanics.sample_plan`): the near-wall
#: slab of Fig. 3a, the slab as deep as MPR probes
#: (:data:`~granheat.micromechanics.samples.MPR_DEPTH_DP`), the bulk cube of Fig. 3a and the
#: wall-to-wall slab of the wall resistance (:func:`wall_to_wall_slab`).
SAMPLE_KINDS = ("near_wall", "mpr_depth", "bulk", "wall_to_wall")
#: Distance [D_p] from each wall beyond which the wall-to-wall slab's particles enter the
#: line of the wall resistance: the layering of the solid fraction (Fig. 3d) has faded to a
#: few per cent there. At paper size, moving it from 1.5 to 3 D_p raises D_air by 8 %
#: (docs/conduction.md).
WALL_INTERIOR_DP = 2.0


def frame_to_packing(frame, geometry: WallGeometry | None = None,
                     contacts: ContactCriterion | None = None) -> Packing:
    """The spheres of a frame as a :class:`~granheat.packing.Packing` in its box.

    Parameters
    ----------
    frame : Frame
        A frame of a run (:class:`granheat.trajectory.Frame`), SI.
    geometry : WallGeometry, optional
        Its walls become the packing's walls; None gives none.
    contacts : ContactCriterion, optional
        If given, the packing holds the contact pairs under that criterion.

    Returns
    -------
    Packing
        The packing.
    """
    box = np.asarray(frame.box, float)
    walls = () if geometry is None else geometry.plane_walls
    pairs = None if contacts is None else contact_pairs(frame, contacts)
    return Packing(frame.positions, frame.radii, box[0], box[1], frame.periodic, walls,
                   frame.ids, pairs)


def packing_to_frame(packing: Packing, velocities=None, angular_velocities=None,
                     time: float = 0.0, step: int = 0) -> Frame:
    """A :class:`~granheat.trajectory.Frame` holding a packing, e.g. to analyse a known-answer
    lattice of :mod:`granheat.testing`.

    Parameters
    ----------
    packing : Packing
        The packing.
    velocities : array_like, optional
        Particle velocities, shape (N, 3) [m/s].
    angular_velocities : array_like, optional
        Angular velocities, shape (N, 3) [rad/s].
    time : float, optional
        The frame's time [s].
    step : int, optional
        The frame's time step number.

    Returns
    -------
    Frame
        The frame.
    """
    ids = packing.ids if packing.ids is not None else np.arange(1, packing.n + 1)
    return Frame(time=time, step=step, ids=np.asarray(ids), types=np.ones(packing.n, np.int32),
                 positions=np.array(packing.centres), velocities=velocities,
                 radii=np.array(packing.radii), box=np.stack([packing.lo, packing.hi]),
                 periodic=np.array(packing.periodic), angular_velocities=angular_velocities)


def _diameter(frame, diameter):
    d = float(2.0 * np.mean(frame.radii)) if diameter is None else float(diameter)
    if not d > 0:
        raise ConfigError(f"diameter {diameter!r} m must be positive")
    return d


def near_wall_slab(frame, geometry: WallGeometry, *, wall: int = 0,
                   size_dp=SLAB_SIZE_DP, diameter: float | None = None, centre=None,
                   contacts: ContactCriterion | None = OVERLAP) -> Packing:
    """The near-wall slab of Fig. 3a.

    Parameters
    ----------
    frame : Frame
        A frame of a run (:class:`granheat.trajectory.Frame`), SI.
    geometry : WallGeometry
        The wall geometry.
    wall : int, optional
        Number of the wall in ``geometry`` the slab lies against.
    size_dp : tuple of float, optional
        (flow, lateral, wall-normal) size [D_p].
    diameter : float, optional
        D_p [m]; None takes the mean diameter of the frame.
    centre : array_like, optional
        Centre along the flow and lateral axes, shape (3,) [m]; None takes the box centre.
    contacts : ContactCriterion, optional
        How the sample's contact pairs are found; None records none.

    Returns
    -------
    Packing
        The slab with its wall.
    """
    d_p = _diameter(frame, diameter)
    box = np.asarray(frame.box, float)
    c = box.mean(axis=0) if centre is None else np.asarray(centre, float)
    position, normal = geometry.walls[wall]
    lo, hi = c.copy(), c.copy()
    for axis, length in zip((geometry.flow_axis, geometry.lateral_axis),
                            size_dp[:2], strict=True):
        lo[axis] = c[axis] - 0.5 * length * d_p
        hi[axis] = c[axis] + 0.5 * length * d_p
    thickness = size_dp[2] * d_p
    a = geometry.axis
    lo[a], hi[a] = ((position, position + thickness) if normal > 0
                    else (position - thickness, position))
    return _cut(frame, geometry, lo, hi, (Wall(a, position, normal),), contacts)


def bulk_cube(frame, geometry: WallGeometry, *, edge_dp: float = CUBE_EDGE_DP,
              diameter: float | None = None, centre=None,
              contacts: ContactCriterion | None = OVERLAP) -> Packing:
    """The bulk cube of Fig. 3a; it has no walls.

    Parameters
    ----------
    frame : Frame
        A frame of a run (:class:`granheat.trajectory.Frame`), SI.
    geometry : WallGeometry
        The wall geometry.
    edge_dp : float, optional
        Edge of the cube [D_p].
    diameter : float, optional
        D_p [m]; None takes the mean diameter of the frame.
    centre : array_like, optional
        Centre, shape (3,) [m]; None takes midway between the walls and the box centre along
        the other axes.
    contacts : ContactCriterion, optional
        How the sample's contact pairs are found; None records none.

    Returns
    -------
    Packing
        The cube.
    """
    d_p = _diameter(frame, diameter)
    box = np.asarray(frame.box, float)
    c = box.mean(axis=0) if centre is None else np.asarray(centre, float)
    if centre is None and len(geometry.walls) == 2:
        c[geometry.axis] = 0.5 * (geometry.walls[0][0] + geometry.walls[1][0])
    half = 0.5 * edge_dp * d_p
    return _cut(frame, geometry, c - half, c + half, (), contacts)


def _cut(frame, geometry, lo, hi, walls, contacts):
    """The spheres of ``frame`` with centres in [lo, hi) [m] as a packing with ``walls``;
    along periodic axes the sample may cross the boundary (up to one period long)."""
    box = np.asarray(frame.box, float)
    periodic = np.asarray(frame.periodic, bool)
    period = box[1] - box[0]
    slack = 1e-12 * np.maximum(np.abs(box[0]), np.abs(box[1]))
    outside = ((lo < box[0] - slack) | (hi > box[1] + slack)) & ~periodic
    too_long = periodic & (hi - lo > period * (1 + 1e-12))
    if np.any(outside | too_long):
        raise DataError(f"sample box {lo.tolist()} .. {hi.tolist()} m leaves the simulation "
                        f"box {box[0].tolist()} .. {box[1].tolist()} m (periodic "
                        f"{periodic.tolist()})")
    whole = frame_to_packing(frame, geometry, contacts)
    centres = np.array(whole.centres)
    for axis in np.flatnonzero(periodic):
        # the image in [lo, lo + period): unchanged for every centre already there
        centres[:, axis] -= np.floor((centres[:, axis] - lo[axis]) / period[axis]) * period[axis]
    sample = replace(whole, centres=centres).crop(lo, hi, periodic=(False, False, False),
                                                  walls=walls)
    if sample.n == 0:
        raise DataError("sample holds no sphere centres")
    if sample.contact_pairs is not None and periodic.any():
        i, j = sample.contact_pairs.T
        apart = np.abs(sample.centres[j] - sample.centres[i])
        through = np.any(periodic & (apart > 0.5 * period), axis=1)
        sample = replace(sample, contact_pairs=sample.contact_pairs[~through])
    return sample


class SampleSizes(NamedTuple):
    """Sizes of the samples of one frame [D_p]: the near-wall slab (flow, lateral,
    wall-normal), the bulk cube's edge, and the edges that were reduced to fit the box
    (empty where every size is the paper's or the one asked for)."""

    slab: tuple
    cube: float
    reduced: tuple


class SamplePlacement(NamedTuple):
    """One sample of a frame as :func:`~granheat.micromechanics.sample_plan` places it: its
    ``kind`` (one of :data:`~granheat.micromechanics.samples.SAMPLE_KINDS`), its ``position``
    (number along the flow range), the ``wall`` it lies against (-1: none, or both), its
    ``size`` [D_p] ((flow, lateral, wall-normal), the cube's (edge,)) and its ``centre`` (3,)
    [m] along the flow and lateral axes (and, for the cube, the wall-normal axis)."""

    kind: str
    position: int
    wall: int
    size: tuple
    centre: np.ndarray

    @property
    def label(self) -> str:
        """The size as the tables write it, e.g. '10x8x1.3' (D_p)."""
        return "x".join(f"{v:.3g}" for v in self.size)

    def cut(self, frame, geometry: WallGeometry, *, diameter: float | None = None,
            contacts: ContactCriterion | None = OVERLAP) -> Packing:
        """Cut this sample from ``frame``.

        Parameters
        ----------
        frame : Frame
            The frame the plan was made for (:class:`granheat.trajectory.Frame`), SI.
        geometry : WallGeometry
            Its wall geometry.
        diameter : float, optional
            D_p [m]; None takes the mean diameter of the frame.
        contacts : ContactCriterion, optional
            How the sample's contact pairs are found; None records none.

        Returns
        -------
        Packing
            The sample (:func:`~granheat.micromechanics.near_wall_slab`,
            :func:`~granheat.micromechanics.bulk_cube` or :func:`wall_to_wall_slab`).
        """
        kw = {"diameter": diameter, "centre": self.centre, "contacts": contacts}
        if self.kind == "bulk":
            return bulk_cube(frame, geometry, edge_dp=self.size[0], **kw)
        if self.kind == "wall_to_wall":
            return wall_to_wall_slab(frame, geometry, size_dp=self.size[:2], **kw)
        return near_wall_slab(frame, geometry, wall=self.wall, size_dp=self.size, **kw)


class SamplePlan(NamedTuple):
    """The samples of one frame (:func:`~granheat.micromechanics.sample_plan`): their ``sizes``
    and, in the order they are cut, their ``samples`` (:class:`SamplePlacement`)."""

    sizes: SampleSizes
    samples: tuple


def flow_range(frame, geometry: WallGeometry, window=None) -> tuple[float, float, str]:
    """Where samples may lie along the flow axis: (lo [m], hi [m], what that is): the
    period of a periodic flow axis, else ``window``'s limits on that axis where given (a
    run's measurement section), else the middle 90 % of the particle centres (a bed in a
    box taller than it)."""
    axis = geometry.flow_axis
    box = np.asarray(frame.box, float)
    name = "xyz"[axis]
    if frame.periodic[axis]:
        return float(box[0, axis]), float(box[1, axis]), f"the period along {name}"
    if window and axis in window:
        lo, hi = window[axis]
        return float(lo), float(hi), f"the window (measurement section) along {name}"
    lo, hi = np.quantile(np.asarray(frame.positions)[:, axis], (0.05, 0.95))
    return float(lo), float(hi), f"the middle 90 % of the particles along {name}"


def _limits(frame, geometry: WallGeometry, d_p: float, flow: tuple) -> dict:
    """{edge: (largest size [D_p], what limits it)} for the flow (``flow``, the
    :func:`~granheat.micromechanics.samples.flow_range`), lateral (its period, or the box) and
    wall-normal edges (the gap between two walls, or the box with one)."""
    box = np.asarray(frame.box, float)
    lo, hi, why = flow
    lateral = geometry.lateral_axis
    extent = (box[1] - box[0]) / d_p
    a = geometry.axis
    if len(geometry.walls) == 2:
        normal = ((geometry.walls[1][0] - geometry.walls[0][0]) / d_p,
                  f"the gap between the walls along {'xyz'[a]}")
    else:
        normal = (extent[a], f"the box along {'xyz'[a]}")
    return {"flow": ((hi - lo) / d_p, why),
            "lateral": (extent[lateral], f"the {'period' if frame.periodic[lateral] else 'box'}"
                                         f" along {'xyz'[lateral]}"),
            "normal": normal}


def _fit_sizes(limits: dict, slab_dp, cube_dp) -> SampleSizes:
    """The sizes of :func:`~granheat.micromechanics.sample_plan` from the ``limits`` of
    :func:`_limits`."""
    edges = ("flow", "lateral", "normal")
    asked = ([("slab size (--slab-size)", dict(zip(edges, slab_dp, strict=True)))]
             if slab_dp else [])
    if cube_dp:
        asked.append(("cube edge (--cube-edge)", dict.fromkeys(edges, cube_dp)))
    for what, sizes in asked:
        misfits = [(limits[e][0], e) for e in edges if sizes[e] > limits[e][0] * (1 + 1e-9)]
        if misfits:
            limit, edge = min(misfits)
            raise ConfigError(f"{what}: {sizes[edge]:.4g} D_p does not fit the {edge} edge: "
                              f"{limits[edge][1]} is {limit:.4g} D_p (leave the option out "
                              "to size the samples to the box)")
    room = {e: (SAMPLE_MARGINS[e] * limits[e][0],
                f"{SAMPLE_MARGINS[e]:g} of {limits[e][1]}") for e in edges}
    reduced = []
    if slab_dp:
        slab = tuple(float(v) for v in slab_dp)
    else:
        slab = tuple(min(default, room[edge][0])
                     for edge, default in zip(edges, SLAB_SIZE_DP, strict=True))
        reduced += [f"slab {edge} {room[edge][0]:.3g} D_p ({room[edge][1]})"
                    for edge, default in zip(edges, SLAB_SIZE_DP, strict=True)
                    if room[edge][0] < default]
    if cube_dp:
        cube = float(cube_dp)
    else:
        limit, edge = min((room[e][0], e) for e in edges)
        cube = min(CUBE_EDGE_DP, limit)
        if limit < CUBE_EDGE_DP:
            reduced.append(f"cube {limit:.3g} D_p ({room[edge][1]})")
    return SampleSizes(slab, cube, tuple(reduced))


def sample_plan(frame, geometry: WallGeometry, *, slab_dp=None, cube_dp=None,
                diameter: float | None = None, window=None, positions: int = 1,
                walls=None, kinds=SAMPLE_KINDS) -> SamplePlan:
    """The samples of a frame, sized and placed: the one rule of ``granheat analyze
    --samples``, :func:`~granheat.micromechanics.cut_samples` and the study's conduction
    step.

    Each edge may span the flow range (:func:`~granheat.micromechanics.samples.flow_range`: the
    period, the measurement section or ``window``, else the middle 90 % of the particles), the
    lateral period or box, and normal to the walls the gap between them (the box with one wall).
    Sizes given are checked against those whole spans; by default the paper's sizes
    (:data:`~granheat.micromechanics.samples.SLAB_SIZE_DP`,
    :data:`~granheat.micromechanics.samples.CUBE_EDGE_DP`) are taken, each edge reduced to the
    :data:`~granheat.micromechanics.samples.SAMPLE_MARGINS` of its span where that is less. The
    MPR-depth slab has the slab's face and is
    :data:`~granheat.micromechanics.samples.MPR_DEPTH_DP` thick, or
    :data:`~granheat.micromechanics.samples.MPR_DEPTH_GAP` of the gap where that is less; the
    wall-to-wall slab has the slab's face and spans the gap. The samples sit at ``positions``
    positions spread evenly along the flow range, fewer where they would overlap (at least one,
    in its middle), centred across the channel; the cube lies midway between two walls.

    Parameters
    ----------
    frame : Frame
        A frame of a run (:class:`granheat.trajectory.Frame`), SI.
    geometry : WallGeometry
        The wall geometry.
    slab_dp : tuple of float, optional
        (flow, lateral, wall-normal) size of the near-wall slab [D_p]; None: the paper's,
        reduced to what fits. A size that does not fit raises a one-line
        :class:`~granheat.errors.ConfigError` naming the edge and what limits it.
    cube_dp : float, optional
        Edge of the bulk cube [D_p], likewise.
    diameter : float, optional
        D_p [m]; None takes the mean diameter of the frame.
    window : dict, optional
        {axis: (lo, hi) [m]}: the measurement section along the flow axis, as in
        :func:`~granheat.micromechanics.samples.flow_range`.
    positions : int, optional
        Largest number of positions along the flow range (the study's
        :data:`~granheat.micromechanics.samples.SAMPLE_POSITIONS`; one, in the middle, for the
        command line).
    walls : iterable of int, optional
        The walls (numbers in ``geometry``) the near-wall and MPR-depth slabs lie against;
        None: every wall.
    kinds : iterable of str, optional
        The kinds of sample (:data:`~granheat.micromechanics.samples.SAMPLE_KINDS`) to place; a
        wall-to-wall slab only in a channel with two walls.

    Returns
    -------
    SamplePlan
        The sizes and the samples: at each position the kinds in the order of ``kinds``
        (the slabs at each wall in the order of ``walls``).
    """
    d_p = _diameter(frame, diameter)
    flow = flow_range(frame, geometry, window)
    limits = _limits(frame, geometry, d_p, flow)
    sizes = _fit_sizes(limits, slab_dp, cube_dp)
    gap = limits["normal"][0]
    slab = sizes.slab
    shapes = {"near_wall": slab, "mpr_depth": slab[:2] + (min(MPR_DEPTH_DP, MPR_DEPTH_GAP * gap),),
              "bulk": (sizes.cube,), "wall_to_wall": slab[:2] + (gap,)}
    unknown = set(kinds) - set(shapes)
    if unknown:
        raise ConfigError(f"sample kinds {sorted(unknown)}: expected some of {SAMPLE_KINDS}")
    walls = range(len(geometry.walls)) if walls is None else tuple(walls)
    two = len(geometry.walls) == 2
    lo, hi, _ = flow
    n = max(1, min(int(positions), int(limits["flow"][0] // max(slab[0], sizes.cube))))
    out = []
    for position in range(n):
        centre = np.asarray(frame.box, float).mean(axis=0)
        centre[geometry.flow_axis] = lo + (position + 0.5) * (hi - lo) / n
        for kind in kinds:
            if kind in ("near_wall", "mpr_depth"):
                out += [SamplePlacement(kind, position, wall, shapes[kind], centre)
                        for wall in walls]
            elif kind == "bulk":
                middle = centre.copy()
                if two:
                    middle[geometry.axis] = 0.5 * (geometry.walls[0][0] + geometry.walls[1][0])
                out.append(SamplePlacement(kind, position, -1, shapes[kind], middle))
            elif two:
                out.append(SamplePlacement(kind, position, -1, shapes[kind], centre))
    return SamplePlan(sizes, tuple(out))


def wall_to_wall_slab(frame, geometry: WallGeometry, *, size_dp=SLAB_SIZE_DP[:2],
                      diameter: float | None = None, centre=None,
                      contacts: ContactCriterion | None = OVERLAP) -> Packing:
    """A slab that spans the channel from wall to wall, ``size_dp`` (flow, lateral) [D_p]
    (default the 10 x 8 D_p face of the near-wall slab), centred at ``centre`` (3,) [m]
    along the flow and lateral axes (default the box centre), carrying both walls: the
    sample of :func:`granheat.conduction.wall_resistance.wall_resistance` (beyond the
    paper)."""
    if len(geometry.walls) != 2:
        raise ConfigError("a wall-to-wall slab needs a channel with two walls")
    d_p = _diameter(frame, diameter)
    box = np.asarray(frame.box, float)
    c = box.mean(axis=0) if centre is None else np.asarray(centre, float)
    lo, hi = c.copy(), c.copy()
    for axis, length in zip((geometry.flow_axis, geometry.lateral_axis), size_dp, strict=True):
        lo[axis] = c[axis] - 0.5 * length * d_p
        hi[axis] = c[axis] + 0.5 * length * d_p
    a = geometry.axis
    (p0, _), (p1, _) = sorted(geometry.walls)
    lo[a], hi[a] = p0, p1
    return _cut(frame, geometry, lo, hi, geometry.plane_walls, contacts)
