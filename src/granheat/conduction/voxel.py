"""Resolved reference: finite-volume conduction on a voxelised packing.

The box is cut into cubic voxels of edge h = D/``resolution`` (D the mean particle
diameter); a voxel is solid when its centre lies inside a sphere, gas otherwise. Neighbouring
voxels exchange heat through the harmonic-mean face conductance
G = 2 k_a k_b/(k_a + k_b) h (the exact series resistance of two half voxels); a periodic
axis wraps around, other box faces are adiabatic except the two held faces of a fixed-face
direction, which are isothermal planes half a voxel outside the first and last voxel layers
(G = 2 k h). The same network solvers as the particle network
(:mod:`granheat.conduction.network`) give k_eff with Eq. 2 (fixed faces; L = box length) or
the periodic form. Gas is a continuum with its bulk conductivity (no temperature jump, no
radiation): the solver checks the network model where gaps are resolvable (k_s/k_g of
10-100 and overlapping or well separated spheres), it is not a production tool. The
surface staircase makes the error first order in h; :func:`convergence_study` measures it.
"""

import numpy as np

from granheat.axes import axis_index
from granheat.conduction.network import Graph, solve_fixed, solve_periodic
from granheat.errors import ConfigError
from granheat.packing import Packing
from granheat.results import Computation


def _sphere_voxels(packing: Packing, shape):
    """For each sphere, the voxel index ranges (ix, iy, iz) of its bounding box in a grid of
    ``shape`` over the box (periodic axes wrap, others are clipped) and the mask (3-D) of
    the voxels whose centre lies inside it."""
    shape = np.asarray(shape)
    h = packing.size / shape
    for c, r in zip(packing.centres - packing.lo, packing.radii, strict=True):
        ranges = []
        for axis in range(3):
            first = int(np.floor((c[axis] - r) / h[axis] - 0.5))
            last = int(np.ceil((c[axis] + r) / h[axis] - 0.5))
            index = np.arange(first, last + 1)
            centre = (index + 0.5) * h[axis]
            if packing.periodic[axis]:
                index = np.mod(index, shape[axis])
            else:
                keep = (index >= 0) & (index < shape[axis])
                index, centre = index[keep], centre[keep]
            ranges.append((index, (centre - c[axis]) ** 2))
        (ix, dx), (iy, dy), (iz, dz) = ranges
        yield (ix, iy, iz), dx[:, None, None] + dy[None, :, None] + dz[None, None, :] < r * r


def voxelise(packing: Packing, spacing: float, subsamples: int = 1) -> np.ndarray:
    """Solid volume fraction (nx, ny, nz) [-] of voxels of edge ~``spacing`` [m] (each box
    edge is split into a whole number of voxels, so the edges differ from ``spacing`` by
    < 1/n), sampled at ``subsamples**3`` points per voxel (1: a voxel is solid when its
    centre is inside a sphere)."""
    counts = np.maximum(np.round(packing.size / spacing).astype(int), 1)
    s = int(subsamples)
    solid = np.zeros(tuple(counts * s), bool)
    for index, inside in _sphere_voxels(packing, counts * s):
        # unbuffered OR: a sphere wider than a periodic box meets its own image twice
        np.logical_or.at(solid, np.ix_(*index), inside)
    return solid.reshape(counts[0], s, counts[1], s, counts[2], s).mean(axis=(1, 3, 5))


def sphere_means(packing: Packing, field: np.ndarray) -> np.ndarray:
    """Mean of a voxel ``field`` (nx, ny, nz) over the voxels whose centre lies inside each
    sphere (n,) [units of the field; NaN for a sphere that holds no voxel centre]: a
    particle's temperature in the resolved solution, the quantity a thermal network node
    carries."""
    means = np.full(packing.n, np.nan)
    for k, (index, inside) in enumerate(_sphere_voxels(packing, field.shape)):
        if inside.any():
            means[k] = float(field[np.ix_(*index)][inside].mean())
    return means


def voxel_graph(conductivity: np.ndarray, spacing: np.ndarray, periodic, axis: int):
    """The FV network of a conductivity field (nx, ny, nz) [W/m/K], or of one field per
    axis (3, nx, ny, nz) (the diagonal of an anisotropic voxel conductivity: faces normal to
    axis a use field a), with voxel edges ``spacing`` (3,) [m]; returns a
    :class:`~granheat.conduction.network.Graph` (no boundary nodes)."""
    fields = conductivity if conductivity.ndim == 4 else (conductivity,) * 3
    shape = fields[0].shape
    index = np.arange(fields[0].size).reshape(shape)
    i_all, j_all, g_all, dz_all = [], [], [], []
    for a in range(3):
        if shape[a] == 1 and not periodic[a]:
            continue
        conductivity = fields[a]
        if periodic[a]:
            nb = np.roll(index, -1, axis=a)
            k_nb = np.roll(conductivity, -1, axis=a)
            i, j, k1, k2 = index.ravel(), nb.ravel(), conductivity.ravel(), k_nb.ravel()
        else:
            cut = [slice(None)] * 3
            cut[a] = slice(0, -1)
            nxt = [slice(None)] * 3
            nxt[a] = slice(1, None)
            i, j = index[tuple(cut)].ravel(), index[tuple(nxt)].ravel()
            k1, k2 = conductivity[tuple(cut)].ravel(), conductivity[tuple(nxt)].ravel()
        face = np.prod(np.delete(spacing, a))
        i_all.append(i)
        j_all.append(j)
        g_all.append(2.0 * k1 * k2 / (k1 + k2) * face / spacing[a])
        dz_all.append(np.full(i.size, spacing[axis] if a == axis else 0.0))
    coords = (np.indices(shape)[axis].ravel() + 0.5) * spacing[axis]
    return Graph(index.size, np.concatenate(i_all), np.concatenate(j_all),
                 np.concatenate(g_all), np.concatenate(dz_all), coords)


MIXING = ("mean", "tensor")


def mixed_conductivity(solid: np.ndarray, k_solid: float, k_gas: float, periodic,
                       mixing: str = "mean") -> np.ndarray:
    """Conductivity [W/m/K] of voxels with solid volume fraction ``solid`` (nx, ny, nz).

    "mean": the mean of the parallel (arithmetic) and series (harmonic) mixtures, one
    isotropic value per voxel. "tensor": the laminate rule of subpixel smoothing (Farjadpour
    et al., Opt. Lett. 31, 2972, 2006): a mixed voxel is a flat interface with normal n (the
    gradient of the solid-fraction field; periodic axes wrap), harmonic mean along n and
    arithmetic across it; the diagonal k_aa = n_a^2 k_harm + (1 - n_a^2) k_arith is
    returned per axis, (3, nx, ny, nz). Pure voxels get k_solid or k_gas either way."""
    arith = solid * k_solid + (1.0 - solid) * k_gas
    harm = 1.0 / (solid / k_solid + (1.0 - solid) / k_gas)
    if mixing == "mean":
        return 0.5 * (arith + harm)
    grad = np.stack([0.5 * (np.roll(solid, -1, a) - np.roll(solid, 1, a)) if periodic[a]
                     else np.gradient(solid, axis=a) if solid.shape[a] > 1
                     else np.zeros_like(solid) for a in range(3)])
    norm2 = np.sum(grad**2, axis=0)
    n2 = np.where(norm2 > 0.0, grad**2 / np.where(norm2 > 0.0, norm2, 1.0), 1.0 / 3.0)
    return n2 * harm + (1.0 - n2) * arith


class VoxelConduction(Computation):
    """Finite-volume k_eff of a packing.

    ``compute(packing, direction)`` returns self; :attr:`~granheat.results.Computation.result` is a
    :class:`~granheat.conduction.result.KeffResult`.

    Parameters
    ----------
    k_solid : float
        Conductivity of the solid [W/m/K].
    k_gas : float
        Conductivity of the gas, a continuum [W/m/K].
    resolution : int, optional
        Voxels per mean particle diameter [-], at least 4.
    subsamples : int, optional
        Points per voxel edge at which the solid fraction is sampled [-] (see
        :func:`~granheat.conduction.voxel.voxelise`).
    mixing : str, optional
        Conductivity of a mixed voxel, "mean" or "tensor" (see
        :func:`~granheat.conduction.voxel.mixed_conductivity`).
    solver : str, optional
        "auto", "direct" or "amg-cg", as for the network.
    tolerance : float, optional
        Relative residual of AMG-CG [-].
    temperature : float, optional
        Bed temperature [K], only recorded in the result.

    Raises
    ------
    ConfigError
        If a conductivity is not positive or an option is out of its range.
    """

    compute_call = "compute(packing, direction)"

    def __init__(self, k_solid: float, k_gas: float, *, resolution: int = 24,
                 subsamples: int = 2, mixing: str = "mean", solver: str = "auto",
                 tolerance: float = 1e-10, temperature: float = float("nan")):
        if not (k_solid > 0.0 and k_gas > 0.0):
            raise ConfigError("voxel: conductivities must be positive")
        if resolution < 4:
            raise ConfigError(f"voxel: resolution {resolution!r} must be at least 4 per diameter")
        self.k_solid = k_solid
        self.k_gas = k_gas
        self.resolution = int(resolution)
        if subsamples < 1:
            raise ConfigError(f"voxel: subsamples {subsamples!r} must be at least 1")
        self.subsamples = int(subsamples)
        if mixing not in MIXING:
            raise ConfigError(f"voxel: mixing {mixing!r}: expected one of {', '.join(MIXING)}")
        self.mixing = mixing
        self.solver = solver
        self.tolerance = tolerance
        self.temperature = temperature
        self._result = None
        self._temperatures = None

    @property
    def temperatures(self) -> np.ndarray:
        """The solved voxel temperatures (nx, ny, nz) of the last :meth:`compute` [K above
        the cold face, per kelvin between the faces; the hot face is the lower one], or for
        a periodic direction the periodic part theta (T = -G z + theta)."""
        return self._computed(self._temperatures)

    def compute(self, packing: Packing, direction="y") -> "VoxelConduction":
        """Voxelise ``packing`` and solve the finite-volume problem along ``direction``.

        Parameters
        ----------
        packing : Packing
            The particles, their box and walls.
        direction : str or int, optional
            Axis of the heat flow, "x", "y", "z" or 0-2.

        Returns
        -------
        VoxelConduction
            self, with :attr:`~granheat.results.Computation.result` and :attr:`temperatures`.
        """
        from granheat.conduction.result import KeffResult

        axis = axis_index(direction, "direction")
        spacing_target = 2.0 * float(np.mean(packing.radii)) / self.resolution
        solid = voxelise(packing, spacing_target, self.subsamples)
        shape = np.array(solid.shape)
        spacing = packing.size / shape
        k = mixed_conductivity(solid, self.k_solid, self.k_gas, packing.periodic, self.mixing)
        graph = voxel_graph(k, spacing, packing.periodic, axis)
        area = float(np.prod(np.delete(packing.size, axis)))
        length = float(packing.size[axis])
        if packing.periodic[axis]:
            sol = solve_periodic(graph, length, solver=self.solver, tolerance=self.tolerance,
                                 smoothed=True)
            value = sol.heat / packing.volume
            boundary = "periodic"
        else:
            # two boundary nodes: the isothermal planes at the faces, half a voxel away
            layer = np.indices(solid.shape)[axis].ravel()
            face = np.prod(np.delete(spacing, axis))
            kflat = (k[axis] if k.ndim == 4 else k).ravel()
            first = np.flatnonzero(layer == 0)
            last = np.flatnonzero(layer == shape[axis] - 1)
            n = graph.n
            g_face = 2.0 * face / spacing[axis]
            i = np.concatenate([graph.i, first, last])
            j = np.concatenate([graph.j, np.full(first.size, n), np.full(last.size, n + 1)])
            g = np.concatenate([graph.conductance, g_face * kflat[first], g_face * kflat[last]])
            dz = np.concatenate([graph.dz, np.full(first.size, -0.5 * spacing[axis]),
                                 np.full(last.size, 0.5 * spacing[axis])])
            z = np.concatenate([graph.z, [0.0, length]])
            graph = Graph(n + 2, i, j, g, dz, z)
            sol = solve_fixed(graph, [n], [n + 1], solver=self.solver, tolerance=self.tolerance,
                              smoothed=True)
            value = sol.heat * length / area
            boundary = "faces"
        self._temperatures = sol.temperatures[:solid.size].reshape(solid.shape)
        details = {"voxels": int(solid.size), "shape": [int(s) for s in shape],
                   "resolution": self.resolution, "voxel_solid_fraction": float(solid.mean()),
                   "k_solid": self.k_solid, "k_gas": self.k_gas, "solver": sol.solver,
                   "iterations": sol.iterations, "residual": sol.residual}
        self._result = KeffResult("voxel", float(value), self.temperature, axis,
                                  sol.heat_balance_error, packing.solid_fraction(), packing.n,
                                  boundary, length, area, details)
        return self


def convergence_study(packing: Packing, k_solid: float, k_gas: float, resolutions,
                      direction="y", **options):
    """k_eff at each voxel ``resolution`` (voxels per diameter), the observed order of
    convergence p from the last three (log of the ratio of successive differences over the
    log of the refinement ratio, for resolutions in geometric progression) and the
    Richardson-extrapolated value. Returns (values (n,) [W/m/K], p [-], extrapolated)."""
    values = np.array([VoxelConduction(k_solid, k_gas, resolution=n, **options)
                       .compute(packing, direction).result.value for n in resolutions])
    if len(values) < 3:
        return values, float("nan"), float("nan")
    n1, n2, n3 = resolutions[-3:]
    ratio = n2 / n1
    e1, e2 = values[-2] - values[-3], values[-1] - values[-2]
    p = float(np.log(abs(e1 / e2)) / np.log(ratio)) if e2 != 0.0 else float("inf")
    extrapolated = float(values[-1] + e2 / (ratio**p - 1.0)) if np.isfinite(p) else values[-1]
    return values, p, extrapolated


__all__ = ["MIXING", "VoxelConduction", "convergence_study", "mixed_conductivity",
           "sphere_means", "voxel_graph", "voxelise"]
