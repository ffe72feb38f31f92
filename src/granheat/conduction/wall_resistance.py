"""The near-wall thermal resistance of a packing: the temperature jump at the wall.

The MPR model (S5-S6) treats the bed as a continuum of conductivity k_eff that starts at the
wall behind a stagnant air gap, R_NW = D_air/k_air (main text). A packing between two
isothermal walls obeys the same picture away from the walls: the mean particle temperature
falls linearly across the interior, T(z) = a + b z, with k = q/|b| for the heat flux q. The
wall's own resistance is the jump between the wall temperature and that line extrapolated to
the wall plane,

    R_NW = s (T_wall - T_line(z_wall)) / q,    s = +1 at the hot wall, -1 at the cold one,

the thermal analogue of the slip length of a fluid (or of the Kapitza resistance). It holds
everything that makes the first layers conduct differently from the interior: the
particle-wall gaps, the lower solid fraction of the first layer and its layering. Expressed
as an air gap, D_air = R_NW k_air. This is beyond the paper, which estimates D_air from
particle diffusion (Eq. 6) instead; here it comes from the packing's structure alone.

Unlike the k_eff of a slab with a held far face (Eq. 2), the jump does not depend on where
the far face is cut: only the interior particles, away from both faces, enter the line.
"""

import math
from dataclasses import dataclass

import numpy as np

from granheat.axes import axis_index
from granheat.conduction.network import ThermalNetwork
from granheat.conduction.properties import BedProperties, bed_properties
from granheat.errors import ConfigError, DataError
from granheat.packing import Packing
from granheat.results import Result


@dataclass(frozen=True)
class WallLayers:
    """The zone between a wall and the interior line as layers: ``planes`` (m+1,) [m] from
    the wall (0, then the mean depth of the particle centres of each bin), the conductivity
    of each layer between consecutive planes (m,) [W/m/K] from the mean temperatures at its
    planes and the heat flux, and its solid fraction (m,) [-] (exact sphere volumes)."""

    planes: np.ndarray
    conductivity: np.ndarray
    solid_fraction: np.ndarray


@dataclass(frozen=True)
class WallResistance(Result):
    """The near-wall resistance of each wall of a sample and the interior conductivity.

    ``resistance`` R_NW [m2 K/W] and ``air_gap`` D_air = R_NW k_air [m] per wall (in the order
    of ``packing.walls`` along the heat flow), ``conductivity`` k of the interior [W/m/K]
    from the slope of the line, with standard errors ``resistance_error`` [m2 K/W] and
    ``conductivity_error`` [W/m/K] from the least-squares fit, ``gas_conductivity`` k_air
    [W/m/K], the number of interior particles ``n_interior``, ``temperature`` [K], and per
    wall the near-wall zone as :class:`WallLayers` (``profile``). The result face of
    :mod:`granheat.results`."""

    resistance: tuple[float, ...]
    resistance_error: tuple[float, ...]
    air_gap: tuple[float, ...]
    conductivity: float
    conductivity_error: float
    gas_conductivity: float
    n_interior: int
    temperature: float
    profile: tuple[WallLayers, ...] = ()

    def table(self) -> list[dict]:
        """One row per wall: R_NW [m2 K/W] and D_air [m] with the error of R_NW, the
        interior conductivity [W/m/K] with its error, and T [K]."""
        return [{"wall": i, "resistance_m2K_W": r, "resistance_error_m2K_W": e,
                 "air_gap_m": d, "interior_conductivity_W_m_K": self.conductivity,
                 "interior_conductivity_error_W_m_K": self.conductivity_error,
                 "temperature_K": self.temperature}
                for i, (r, e, d) in enumerate(zip(self.resistance, self.resistance_error,
                                                  self.air_gap, strict=True))]

    def layer_conductivity(self, thickness: float) -> tuple[float, ...]:
        """Mean conductivity [W/m/K] of the bed's first ``thickness`` [m] from each wall in
        the continuum picture: L/(R_NW + L/k). Unlike the Eq. 2 value of a slab of that
        thickness, it needs no held face at depth L (which in the layered zone is a
        resistance of its own, docs/conduction.md)."""
        if not thickness > 0.0:
            raise ConfigError(f"layer thickness {thickness!r} m must be positive")
        return tuple(thickness / (r + thickness / self.conductivity)
                     for r in self.resistance)


def wall_resistance(packing: Packing, temperature: float, direction="y", *,
                    interior: tuple[float, float], layers: int = 4,
                    particles: str = "hsp-40-70", properties: BedProperties | None = None,
                    **options) -> WallResistance:
    """R_NW of every wall of ``packing`` normal to ``direction`` at ``temperature`` [K].

    The packing must carry a wall at both faces along ``direction`` (a wall-to-wall slab of a
    channel). The thermal network (:class:`~granheat.conduction.ThermalNetwork`, ``options``)
    holds the walls at 1 K and 0 K; the line is fitted to the temperatures of the particles
    whose centres lie between ``interior`` = (near, far) [m] from the hot wall (choose it at
    least two particle diameters from each wall, where the layering has faded). Raises
    :class:`~granheat.errors.DataError` when fewer than three particles lie in that window. The
    zone between each wall and ``near`` is described by ``layers`` equal bins of particle depth
    (:class:`WallLayers`; empty bins are skipped).
    """
    axis, walls, near, far = _walls_and_window(packing, direction, interior)
    props = properties if properties is not None else bed_properties(temperature, particles)
    net = ThermalNetwork(props, wall_boundary=True, **options).compute(packing, axis)
    t_particles, t_walls = net.temperatures
    q = net.result.value / net.result.length  # heat flux [W/m2] per kelvin between walls
    profile = _profile(packing, axis, walls, t_walls, t_particles, q, near, layers)
    return _interior_line(packing, axis, walls, t_particles, t_walls, q, (near, far),
                          props.gas_conductivity, props.temperature, profile)


def voxel_wall_resistance(packing: Packing, k_solid: float, k_gas: float, direction="y", *,
                          interior: tuple[float, float], resolution: int = 16,
                          layers: int = 4, **options) -> WallResistance:
    """R_NW of every wall of ``packing`` from the resolved voxel solution
    (:class:`~granheat.conduction.voxel.VoxelConduction`: continuum gas of conductivity
    ``k_gas``, solid ``k_solid`` [W/m/K], no radiation, ``resolution`` voxels per diameter,
    ``options`` passed on), the independent reference for :func:`wall_resistance`.

    The walls must lie on the box faces (the voxel solver holds those). A particle's
    temperature is the mean over the voxels inside it
    (:func:`~granheat.conduction.voxel.sphere_means`), and the interior line, the jumps and
    their errors and the near-wall ``profile`` of ``layers`` bins follow as in
    :func:`wall_resistance`; ``temperature`` is NaN."""
    from granheat.conduction.voxel import VoxelConduction, sphere_means

    axis, walls, near, far = _walls_and_window(packing, direction, interior)
    faces = {1: packing.lo[axis], -1: packing.hi[axis]}  # by the normal into the bed
    if any(abs(w.position - faces[w.normal]) > 1e-9 * packing.size[axis] for _, w in walls):
        raise ConfigError("voxel_wall_resistance: the walls must lie on the box faces along "
                          f"{'xyz'[axis]}, where the voxel solver holds the temperature")
    vc = VoxelConduction(k_solid, k_gas, resolution=resolution, **options).compute(packing, axis)
    t_particles = sphere_means(packing, vc.temperatures)
    t_walls = {k: 1.0 if w.normal == 1 else 0.0 for k, w in walls}  # hot face: the lower one
    q = vc.result.value / vc.result.length
    profile = _profile(packing, axis, walls, t_walls, t_particles, q, near, layers)
    return _interior_line(packing, axis, walls, t_particles, t_walls, q, (near, far), k_gas,
                          math.nan, profile)


def _walls_and_window(packing: Packing, direction, interior):
    """The axis, the two walls across it as (index into ``packing.walls``, wall) and the
    interior window (near, far) [m], checked."""
    axis = axis_index(direction, "direction")
    walls = [(k, w) for k, w in enumerate(packing.walls) if w.axis == axis]
    if len(walls) != 2 or {w.normal for _, w in walls} != {1, -1}:
        raise ConfigError("wall_resistance: the sample needs a wall at both faces along "
                          f"{'xyz'[axis]} (a wall-to-wall slab)")
    near, far = (float(v) for v in interior)
    if not (0.0 <= near < far):
        raise ConfigError(f"wall_resistance: interior {interior!r} m must be 0 <= near < far")
    return axis, walls, near, far


def _interior_line(packing, axis, walls, t_particles, t_walls, q, window, k_gas,
                   temperature, profile=()) -> WallResistance:
    """The least-squares line T = a + b z through the temperatures of the particles whose
    centres lie ``window`` = (near, far) [m] from the hot wall, and each wall's jump from it
    per unit heat flux ``q`` [W/m2 per K between the walls], as a :class:`WallResistance`."""
    near, far = window
    hot = next(w for _, w in walls if w.normal == 1)
    z = packing.centres[:, axis]
    depth = z - hot.position
    chosen = (depth >= near) & (depth <= far) & np.isfinite(t_particles)
    n = int(chosen.sum())
    if n < 3:
        raise DataError(f"wall_resistance: {n} particles between {near:.3g} and {far:.3g} m "
                        "from the hot wall; the line needs at least 3")
    a = np.column_stack([np.ones(n), z[chosen]])
    coef, residual, *_ = np.linalg.lstsq(a, t_particles[chosen], rcond=None)
    dof = max(n - 2, 1)
    sigma2 = float(residual[0]) / dof if residual.size else 0.0
    cov = sigma2 * np.linalg.inv(a.T @ a)
    slope = float(coef[1])  # the hot wall (normal +1) is the lower one: T falls with z
    if not slope < 0.0:
        raise DataError("wall_resistance: the interior temperature does not fall from the hot "
                        "wall to the cold one")
    resistance, errors = [], []
    for k, w in walls:
        sign = 1.0 if w.normal == 1 else -1.0
        resistance.append(float(sign * (t_walls[k] - coef[0] - slope * w.position) / q))
        x = np.array([1.0, w.position])
        errors.append(math.sqrt(max(float(x @ cov @ x), 0.0)) / q)
    k_interior = float(q / abs(slope))
    k_error = float(k_interior * math.sqrt(cov[1, 1]) / abs(slope))
    return WallResistance(tuple(resistance), tuple(errors),
                          tuple(r * k_gas for r in resistance), k_interior, k_error, k_gas, n,
                          temperature, profile)


def _profile(packing, axis, walls, t_walls, t_particles, q, near, n_bins):
    """:class:`WallLayers` of every wall ((index, wall) pairs), in their order."""
    area = float(np.prod(np.delete(packing.size, axis)))
    return tuple(_wall_layers(packing, axis, w, t_walls[k], t_particles, q, near, n_bins,
                              area) for k, w in walls)


def _wall_layers(packing, axis, wall, t_wall, t_particles, q, near, n_bins, area):
    """:class:`WallLayers` of the zone [0, near] [m] in front of ``wall``: theta, the
    temperature drop from the wall per unit flux, at the wall (0) and at the mean depth of
    each bin's particles; k = q dz/d(theta) between consecutive planes."""
    from granheat.micromechanics.slab_volume import binned_solid_volume

    if int(n_bins) != n_bins or n_bins < 1:
        raise ConfigError(f"wall_resistance: layers {n_bins!r} must be a positive integer")
    depth = wall.normal * (packing.centres[:, axis] - wall.position)
    drop = wall.normal * (t_wall - t_particles)   # > 0: the temperature falls into the bed
    edges = np.linspace(0.0, near, int(n_bins) + 1)
    planes, drops = [0.0], [0.0]
    for lo, hi in zip(edges[:-1], edges[1:], strict=True):
        inside = (depth >= lo) & (depth < hi) & np.isfinite(drop)
        if inside.any():
            planes.append(float(depth[inside].mean()))
            drops.append(float(drop[inside].mean()))
    planes, drops = np.array(planes), np.array(drops)
    if np.any(np.diff(drops) <= 0.0) or np.any(np.diff(planes) <= 0.0):
        raise DataError("wall_resistance: the mean temperature does not fall monotonically "
                        f"through the {n_bins} layers next to a wall; use fewer layers")
    conductivity = q * np.diff(planes) / np.diff(drops)
    solid = binned_solid_volume(depth, packing.radii, planes) / (area * np.diff(planes))
    return WallLayers(planes, conductivity, solid)
