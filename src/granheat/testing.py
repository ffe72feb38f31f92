"""Known-answer packings, public so that users can check the solvers themselves.

Lattices (:func:`simple_cubic`, :func:`fcc`) and :func:`two_spheres` have exactly known solid
fraction and coordination; :func:`random_packing` makes a reproducible random dense packing
for tests and benchmarks before DEM packings are at hand. Each lattice can be bounded by two
plane walls across one axis (``wall_axis``); the outer layers then touch the walls and the
axis is not periodic.
"""

import math

import numpy as np

from granheat.errors import ConfigError
from granheat.packing import Packing, Wall


def _counts(n) -> tuple[int, int, int]:
    counts = (n, n, n) if np.isscalar(n) else tuple(n)
    if len(counts) != 3 or any(int(c) != c or c < 1 for c in counts):
        raise ConfigError(f"lattice size {n!r}: expected a positive integer or three of them")
    return tuple(int(c) for c in counts)


def _lattice(basis, cell, counts, radius, wall_axis):
    """Centres of ``basis`` (fractions of ``cell``) repeated ``counts`` times; with a wall
    axis, the layers across it are shifted to touch two walls."""
    if radius <= 0.0:
        raise ConfigError(f"radius {radius!r} m must be positive")
    grid = np.stack(np.meshgrid(*[np.arange(c) for c in counts], indexing="ij"), -1)
    grid = grid.reshape(-1, 3)
    centres = (grid[:, None, :] + np.asarray(basis)[None, :, :]).reshape(-1, 3) * cell
    lo = np.zeros(3)
    hi = np.asarray(counts, float) * cell
    periodic = np.ones(3, bool)
    walls = ()
    if wall_axis is not None:
        if wall_axis not in (0, 1, 2):
            raise ConfigError(f"wall_axis {wall_axis!r}: expected 0, 1 or 2")
        a = wall_axis
        lowest = centres[:, a].min()
        centres[:, a] += radius - lowest
        hi[a] = centres[:, a].max() + radius
        periodic[a] = False
        walls = (Wall(a, 0.0, +1), Wall(a, float(hi[a]), -1))
    return centres, lo, hi, periodic, walls


def simple_cubic(n, radius: float, overlap: float = 0.0, *, wall_axis: int | None = None
                 ) -> Packing:
    """A simple cubic array of spheres. Periodic: solid fraction pi/6 at zero overlap,
    coordination 6.

    Parameters
    ----------
    n : int or tuple of int
        Cells per side (one number, or one per axis).
    radius : float
        Sphere radius r [m].
    overlap : float, optional
        Overlap of neighbours [m] (lattice spacing 2 r - overlap; a negative value is a
        gap).
    wall_axis : int, optional
        An axis (0-2) bounded by two walls at the box faces; None: periodic in all axes.

    Returns
    -------
    Packing
        The array.
    """
    counts = _counts(n)
    spacing = 2.0 * radius - overlap
    if not (0.0 < spacing) or overlap > radius:
        raise ConfigError(f"overlap {overlap!r} m must be below the radius {radius!r} m")
    centres, lo, hi, periodic, walls = _lattice([[0.5, 0.5, 0.5]], spacing, counts, radius,
                                                wall_axis)
    return Packing(centres, np.full(len(centres), radius), lo, hi, periodic, walls)


def fcc(n, radius: float, *, wall_axis: int | None = None) -> Packing:
    """A face-centred cubic crystal: four touching spheres per cubic cell (cell edge
    2 sqrt(2) r). Periodic: solid fraction pi/(3 sqrt 2) = 0.7405, coordination 12.

    Parameters
    ----------
    n : int or tuple of int
        Cells per side (one number, or one per axis).
    radius : float
        Sphere radius r [m].
    wall_axis : int, optional
        An axis (0-2) bounded by two walls at the box faces; None: periodic in all axes.

    Returns
    -------
    Packing
        The crystal.
    """
    counts = _counts(n)
    cell = 2.0 * math.sqrt(2.0) * radius
    basis = np.array([[0.25, 0.25, 0.25], [0.75, 0.75, 0.25], [0.75, 0.25, 0.75],
                      [0.25, 0.75, 0.75]])
    centres, lo, hi, periodic, walls = _lattice(basis, cell, counts, radius, wall_axis)
    return Packing(centres, np.full(len(centres), radius), lo, hi, periodic, walls)


def two_spheres(radius: float, gap: float, *, walls: bool = False) -> Packing:
    """Two spheres on the x axis in a non-periodic box that just holds them (x from 0 to
    4 r + gap, y and z from 0 to 2 r).

    Parameters
    ----------
    radius : float
        Sphere radius r [m].
    gap : float
        Surface gap [m]; negative: overlap.
    walls : bool, optional
        Two walls at the x faces, touching the spheres.

    Returns
    -------
    Packing
        The pair.
    """
    if radius <= 0.0 or gap <= -radius:
        raise ConfigError(f"two_spheres: radius {radius!r} m must be positive and the gap "
                          f"{gap!r} m above -radius")
    length = 4.0 * radius + gap
    centres = np.array([[radius, radius, radius], [3.0 * radius + gap, radius, radius]])
    wall_list = (Wall(0, 0.0, +1), Wall(0, length, -1)) if walls else ()
    return Packing(centres, np.full(2, radius), np.zeros(3),
                   np.array([length, 2.0 * radius, 2.0 * radius]), np.zeros(3, bool), wall_list)


def random_packing(n: int, radius: float, *, solid_fraction: float = 0.60,
                   polydispersity: float = 0.0, wall_axis: int | None = None,
                   seed: int = 0, max_sweeps: int = 5000, tolerance: float = 1e-3) -> Packing:
    """A random dense packing of spheres in a cube.

    Collective rearrangement (overlap removal, in the spirit of Jodrey & Tory 1985 without
    their shrinking diameter): uniformly random centres in a box sized for the target
    solid fraction, then repeated sweeps that push every overlapping pair apart along its
    line of centres by half the overlap each (with 20 % over-relaxation), until no overlap
    exceeds ``tolerance`` times the mean diameter. This is a random close-ish packing
    without gravity or friction: for targets up to about 0.62 it converges in tens to
    hundreds of sweeps, and many neighbours end up at gaps well below 1 % of the diameter,
    as in a DEM bed.

    Parameters
    ----------
    n : int
        Number of spheres.
    radius : float
        Mean radius [m].
    solid_fraction : float, optional
        Target solid fraction [-].
    polydispersity : float, optional
        Radii are uniform in r (1 +- polydispersity) [-].
    wall_axis : int, optional
        An axis (0-2) bounded by two walls (spheres are kept inside); None: periodic in all
        axes.
    seed : int, optional
        Seed of the random centres and radii.
    max_sweeps : int, optional
        The most sweeps before giving up.
    tolerance : float, optional
        The largest overlap left, as a fraction of the mean diameter [-].

    Returns
    -------
    Packing
        The packing.
    """
    if n < 2 or radius <= 0.0 or not (0.05 <= solid_fraction <= 0.64):
        raise ConfigError("random_packing: need n >= 2, radius > 0 and a solid fraction of "
                          "0.05-0.64")
    if not (0.0 <= polydispersity < 1.0):
        raise ConfigError(f"polydispersity {polydispersity!r} must be in [0, 1)")
    rng = np.random.default_rng(seed)
    radii = radius * (1.0 + polydispersity * rng.uniform(-1.0, 1.0, n))
    edge = (np.sum(4.0 / 3.0 * np.pi * radii**3) / solid_fraction) ** (1.0 / 3.0)
    L = np.full(3, edge)
    periodic = np.ones(3, bool)
    if wall_axis is not None:
        if wall_axis not in (0, 1, 2):
            raise ConfigError(f"wall_axis {wall_axis!r}: expected 0, 1 or 2")
        periodic[wall_axis] = False
    x = rng.uniform(0.0, 1.0, (n, 3)) * L
    limit = tolerance * 2.0 * radius
    skin = 0.2 * radius
    box = np.zeros(3)
    moved = np.full(n, np.inf)
    for _ in range(max_sweeps):
        if moved.max() > 0.5 * skin:  # rebuild the Verlet list of candidate pairs
            pairs, _, _ = Packing(x, radii, box, L, periodic).neighbour_pairs(skin)
            i, j = pairs[:, 0], pairs[:, 1]
            moved = np.zeros(n)
        d = x[j] - x[i]
        d -= np.where(periodic, L, 0.0) * np.round(d / L)
        dist = np.sqrt(np.einsum("ij,ij->i", d, d))
        overlap = radii[i] + radii[j] - dist
        worst = overlap.max(initial=0.0)
        if not periodic.all():
            low = radii - x[:, wall_axis]
            high = x[:, wall_axis] + radii - L[wall_axis]
            worst = max(worst, low.max(), high.max())
        if worst <= limit:
            break
        touching = overlap > 0.0
        push = (0.6 * overlap[touching] / dist[touching])[:, None] * d[touching]
        move = np.zeros_like(x)
        for k in range(3):
            move[:, k] = (np.bincount(j[touching], push[:, k], n)
                          - np.bincount(i[touching], push[:, k], n))
        if not periodic.all():  # walls push as hard as a neighbour would
            move[:, wall_axis] += 1.2 * (np.clip(low, 0.0, None) - np.clip(high, 0.0, None))
        x = x + move
        moved += np.sqrt(np.einsum("ij,ij->i", move, move))
    else:
        raise ConfigError(f"random_packing: overlaps did not fall below {limit:g} m in "
                          f"{max_sweeps} sweeps (solid fraction {solid_fraction} too high?)")
    x = np.where(periodic, np.mod(x, L), x)
    walls = ()
    if wall_axis is not None:
        walls = (Wall(wall_axis, 0.0, +1), Wall(wall_axis, float(L[wall_axis]), -1))
    return Packing(x, radii, np.zeros(3), L, periodic, walls)


__all__ = ["fcc", "random_packing", "simple_cubic", "two_spheres"]
