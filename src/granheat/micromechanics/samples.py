"""Cutting samples for the conduction solvers (Fig. 3a): a near-wall slab and a bulk cube.

The paper imports a 10 D_p x 8 D_p x 1.3 D_p slab adjacent to the channel wall and a 5 D_p
cube from the channel centre into COMSOL. Here both are :class:`granheat.packing.Packing`
objects (centres, radii, ids, contacts, box, walls) that :mod:`granheat.conduction` takes.
Spheres are kept when their centres lie in the sample box (:meth:`Packing.crop`); spheres
cut by the sample faces are kept whole, as the conduction solver clips them to its box. The
slab's 10 D_p runs along the flow axis, its 8 D_p across the flow, its 1.3 D_p from the wall
into the bed; it carries the channel wall, its other faces are open (not periodic).
"""

import numpy as np

from granheat.errors import ConfigError, DataError
from granheat.micromechanics.contacts import OVERLAP, ContactCriterion, contact_pairs
from granheat.micromechanics.wall_frame import WallGeometry
from granheat.packing import Packing, Wall
from granheat.trajectory import Frame

SLAB_SIZE_DP = (10.0, 8.0, 1.3)   # flow, lateral, wall-normal [D_p], Fig. 3a
CUBE_EDGE_DP = 5.0                 # [D_p], Fig. 3a
#: Wall-normal thickness [D_p] of the slab that spans what MPR probes: "about 1 mm (or about
#: 3 D_p) from the wall" (paper, discussion of Fig. 3c); beyond the paper's 1.3 D_p slab.
MPR_DEPTH_DP = 3.0
#: Largest number of sample positions along the flow in a run's measurement section (the
#: study's samples of each frame sit at up to this many positions that do not overlap: the
#: independent samples of a run, since its frames are milliseconds apart).
SAMPLE_POSITIONS = 5
#: Distance [D_p] from each wall beyond which the wall-to-wall slab's particles enter the
#: line of the wall resistance: the layering of the solid fraction (Fig. 3d) has faded to a
#: few per cent there. At paper size, moving it from 1.5 to 3 D_p raises D_air by 8 %
#: (docs/conduction.md).
WALL_INTERIOR_DP = 2.0


def frame_to_packing(frame, geometry: WallGeometry | None = None,
                     contacts: ContactCriterion | None = None) -> Packing:
    """The spheres of ``frame`` as a :class:`Packing` in its box, with the walls of
    ``geometry`` and, if ``contacts`` is given, the contact pairs under that criterion."""
    box = np.asarray(frame.box, float)
    walls = () if geometry is None else tuple(Wall(geometry.axis, p, n)
                                              for p, n in geometry.walls)
    pairs = None if contacts is None else contact_pairs(frame, contacts)
    return Packing(frame.positions, frame.radii, box[0], box[1], frame.periodic, walls,
                   frame.ids, pairs)


def packing_to_frame(packing: Packing, velocities=None, angular_velocities=None,
                     time: float = 0.0, step: int = 0) -> Frame:
    """A :class:`Frame` holding ``packing`` (velocities [m/s], angular velocities [rad/s]
    optional), e.g. to analyse a known-answer lattice of :mod:`granheat.testing`."""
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
    """The near-wall slab of Fig. 3a: ``size_dp`` (flow, lateral, wall-normal) [D_p] against
    wall number ``wall`` of ``geometry``, centred at ``centre`` (3,) [m] along the flow and
    lateral axes (default the box centre). ``diameter`` D_p [m] defaults to the mean."""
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
    """The bulk cube of Fig. 3a, ``edge_dp`` [D_p] on a side, centred at ``centre`` (3,) [m]
    (default: midway between the walls, box centre along the other axes); no walls."""
    d_p = _diameter(frame, diameter)
    box = np.asarray(frame.box, float)
    c = box.mean(axis=0) if centre is None else np.asarray(centre, float)
    if centre is None and len(geometry.walls) == 2:
        c[geometry.axis] = 0.5 * (geometry.walls[0][0] + geometry.walls[1][0])
    half = 0.5 * edge_dp * d_p
    return _cut(frame, geometry, c - half, c + half, (), contacts)


def _cut(frame, geometry, lo, hi, walls, contacts):
    box = np.asarray(frame.box, float)
    if np.any(lo < box[0] - 1e-12 * np.abs(box[0])) or np.any(hi > box[1] + 1e-12 * np.abs(box[1])):
        raise DataError(f"sample box {lo.tolist()} .. {hi.tolist()} m leaves the simulation "
                        f"box {box[0].tolist()} .. {box[1].tolist()} m")
    whole = frame_to_packing(frame, geometry, contacts)
    sample = whole.crop(lo, hi, periodic=(False, False, False), walls=walls)
    if sample.n == 0:
        raise DataError("sample holds no sphere centres")
    return sample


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
    walls = tuple(Wall(a, p, n) for p, n in geometry.walls)
    return _cut(frame, geometry, lo, hi, walls, contacts)
