"""Independent reference solver: frequency-domain 2D finite volumes for the MPR problem.

The semi-analytic forward model (:mod:`granheat.mpr.forward`) Fourier-transforms along the
wall; this module solves the same physics in real space, so that the two share nothing but
the :class:`~granheat.mpr.case.Case`. In every layer the temperature phasor theta(x, z) of
the oscillation at angular frequency omega obeys Eqs. (S5)-(S6) of the paper in phasor form,

    i omega rho c theta + rho c U d(theta)/dx = d/dx(k d(theta)/dx) + d/dz(k d(theta)/dz),

with U the layer's velocity along the flow x (plug flow, Sec. S5; zero in stagnant layers),
perfect contact (continuous theta and normal flux) between layers, and at the heated surface
z = 0 the absorbed flux minus the linearised loss, -k d(theta)/dz = q(x) - h theta, with
h = 4 eps sigma T^3 + h_conv (S6) and q(x) = q0 on the strip |x| < W/2 (Table S1) or a
Gaussian of 1/e^2 diameter W. The back of the bed is adiabatic, isothermal, or semi-infinite
(truncated at a depth of ``depth_factor`` thermal lengths, where theta = 0 is imposed).

Discretisation: cell-centred finite volumes on a tensor grid, graded by a smooth map in x
(fine at the beam edges and the detector, growing geometrically outward) and in z (faces on
every layer interface, fine at the surface and the interfaces). Face conductances across an
interface are the series (harmonic-mean) of the two half cells; the advective face value is
the linear (central, upwind-free) interpolation, so the scheme is second order. The x-domain
is truncated ``margin`` lateral decay lengths beyond the beam; there theta = 0 by diffusion,
except where a moving layer leaves the domain (outflow: no diffusive flux, heat leaves with
the flow). The complex sparse system is solved directly (SuperLU). The scheme is
conservative, so the discrete energy balance (absorbed = lost + i omega stored + outflow)
holds to round-off; :meth:`FVSolution.energy_balance` returns its terms.
"""

import ctypes
import math
import os
from contextlib import contextmanager
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np
import scipy
import scipy.sparse as sp
from scipy.sparse.linalg import splu
from scipy.special import erf

from granheat.errors import ConfigError
from granheat.mpr.case import Case, validate
from granheat.results import Result, rows_of

SAMPLES_PER_CELL = 16  # sampling of the grid map, per finest cell


@dataclass(frozen=True)
class FVResolution:
    """Grid controls of the FV reference solver (all dimensionless [-]).

    Parameters
    ----------
    cells_per_scale : float, optional
        Cells across the smallest physical length at a feature (layer thickness or thermal
        penetration depth in z; the same at beam edges and detector in x).
    growth : float, optional
        Spacing growth rate away from features (adjacent cells differ by about
        1 + growth).
    refinement : int, optional
        Number of uniform halvings of every cell of the mapped grid (for convergence
        studies; the map is fixed, so each level nests the previous one).
    cells_per_wavelength : float, optional
        Cells per wavelength 2 pi max(U/omega, delta) of the thermal wave carried by a
        moving layer (delta its penetration depth, so slow flows stay cheap).
    max_cell_peclet : float, optional
        Cap on U dx/alpha in moving layers near the beam and detector.
    margin : float, optional
        x-domain extent beyond the beam and detector, in lateral decay lengths.
    depth_factor : float, optional
        Truncation depth of a semi-infinite bed, in thermal lengths.
    """

    cells_per_scale: float = 8.0
    growth: float = 0.1
    refinement: int = 0
    cells_per_wavelength: float = 16.0
    max_cell_peclet: float = 20.0
    margin: float = 10.0
    depth_factor: float = 10.0

    def __post_init__(self):
        for name in ("cells_per_scale", "growth", "cells_per_wavelength", "max_cell_peclet",
                     "depth_factor"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0):
                raise ConfigError(f"FVResolution.{name} must be positive, got {value!r}")
        if not (isinstance(self.refinement, int) and 0 <= self.refinement <= 6):
            raise ConfigError(f"FVResolution.refinement must be an integer in 0..6, "
                              f"got {self.refinement!r}")
        if not (math.isfinite(self.margin) and self.margin >= 3):
            raise ConfigError(f"FVResolution.margin must be >= 3 lateral lengths, "
                              f"got {self.margin!r}")

    def refined(self, levels: int = 1) -> "FVResolution":
        """The same grid map with every cell halved ``levels`` more times.

        Parameters
        ----------
        levels : int, optional
            Further halvings.

        Returns
        -------
        FVResolution
            The refined controls.
        """
        return replace(self, refinement=self.refinement + levels)


@dataclass(frozen=True)
class _Row:
    """Properties of one horizontal band of layers (a layer): thickness [m],
    conductivity [W/m/K], volumetric heat capacity [J/m3/K], velocity [m/s]."""

    thickness: float
    conductivity: float
    heat_capacity: float
    velocity: float

    def penetration(self, omega: float) -> float:
        """Thermal length sqrt(2 alpha/omega) [m]."""
        return math.sqrt(2.0 * self.conductivity / self.heat_capacity / omega)


@dataclass(frozen=True)
class FVGrid:
    """Tensor grid: cell faces along x and z [m], and per z-cell conductivity [W/m/K],
    volumetric heat capacity [J/m3/K] and velocity [m/s]; ``back`` is the condition at the
    deepest face ("adiabatic" or "isothermal")."""

    x_faces: np.ndarray
    z_faces: np.ndarray
    conductivity: np.ndarray
    heat_capacity: np.ndarray
    velocity: np.ndarray
    back: str

    @property
    def x_centres(self) -> np.ndarray:
        return 0.5 * (self.x_faces[1:] + self.x_faces[:-1])

    @property
    def z_centres(self) -> np.ndarray:
        return 0.5 * (self.z_faces[1:] + self.z_faces[:-1])

    @property
    def shape(self) -> tuple[int, int]:
        """(nz, nx) cells."""
        return len(self.z_faces) - 1, len(self.x_faces) - 1


@dataclass(frozen=True)
class FVSolution:
    """One solved frequency: the grid, the cell phasors ``theta`` [K] (shape nz, nx), the
    surface-face phasors ``surface`` [K] (nx), the absorbed flux per cell ``flux`` [W/m2],
    the loss coefficient h [W/m2/K], the angular frequency omega [rad/s], and the boundary
    outflow phasor [W/m] (heat leaving through the x-ends and the back, per unit length
    across the flow)."""

    grid: FVGrid
    theta: np.ndarray
    surface: np.ndarray
    flux: np.ndarray
    loss_coefficient: float
    omega: float
    outflow: complex

    def surface_at(self, x: float) -> complex:
        """Surface phasor [K] at position ``x`` [m], linear between cell centres."""
        xc = self.grid.x_centres
        if len(xc) == 1:
            return complex(self.surface[0])
        return complex(np.interp(x, xc, self.surface.real)
                       + 1j * np.interp(x, xc, self.surface.imag))

    def surface_average(self, x0: float, width: float) -> complex:
        """Average surface phasor [K] over [x0 - width/2, x0 + width/2] [m] (midpoint rule
        on the cells; the grid has faces on both ends of the span)."""
        xf = self.grid.x_faces
        lo = np.clip(xf[:-1], x0 - width / 2, x0 + width / 2)
        hi = np.clip(xf[1:], x0 - width / 2, x0 + width / 2)
        return complex(np.sum(self.surface * (hi - lo)) / width)

    def energy_balance(self) -> dict[str, complex]:
        """Phasors [W/m] per unit length across the flow: ``absorbed`` = sum q dx,
        ``lost`` = sum h theta_s dx, ``stored`` = i omega sum rho c theta dV, ``outflow``
        through the domain boundaries, and ``residual`` = absorbed - lost - stored - outflow
        (round-off for this conservative scheme)."""
        g = self.grid
        dx = np.diff(g.x_faces)
        dz = np.diff(g.z_faces)
        absorbed = complex(np.sum(self.flux * dx))
        lost = complex(np.sum(self.loss_coefficient * self.surface * dx))
        stored = complex(1j * self.omega * np.sum(
            (g.heat_capacity * dz)[:, None] * dx[None, :] * self.theta))
        return {"absorbed": absorbed, "lost": lost, "stored": stored,
                "outflow": self.outflow, "residual": absorbed - lost - stored - self.outflow}


@dataclass(frozen=True)
class SurfaceProfile(Result):
    """Surface temperature phasor along the flow at one frequency; the result face of
    :mod:`granheat.results` (figure: :func:`plot_surface_profile`).

    Parameters
    ----------
    frequency : float
        Modulation frequency [Hz].
    x : numpy.ndarray
        Cell centres along the flow [m].
    theta : numpy.ndarray
        Complex theta_s at each cell centre [K].
    """

    frequency: float
    x: np.ndarray
    theta: np.ndarray

    def table(self) -> list[dict]:
        """One row per cell: ``x_m``, ``amplitude_K``, ``phase_deg``."""
        return rows_of({"x_m": self.x, "amplitude_K": np.abs(self.theta),
                        "phase_deg": np.angle(self.theta, deg=True)})


# --------------------------------------------------------------------------- grid

def _rows(case: Case) -> list[_Row]:
    rows = [_Row(x.thickness, x.conductivity, x.volumetric_heat_capacity, x.velocity)
            for x in case.layers]
    b = case.bed
    rows.append(_Row(b.depth, b.conductivity, b.volumetric_heat_capacity, b.velocity))
    return rows


def lateral_length(case: Case, omega: float) -> float:
    """Lateral decay length [m] of the surface temperature outside the beam, as a fin:
    sqrt(G/Y) with G = sum k_l min(d_l, delta_l) [W/K] the in-plane conductance of the
    heated part of each layer and Y = h + omega sum rho_l c_l min(d_l, delta_l) [W/m2/K] its
    smallest sink (delta_l = sqrt(2 alpha_l/omega) [m]). For one thick layer it is
    delta/sqrt(2); the bed's own sink is neglected, so the estimate is long (safe)."""
    g = y = 0.0
    for r in _rows(case):
        d = min(r.thickness, r.penetration(omega))
        g += r.conductivity * d
        y += omega * r.heat_capacity * d
    return math.sqrt(g / (y + case.surface.loss_coefficient))


def _map_faces(edges: np.ndarray, spacing, refinement: int) -> np.ndarray:
    """Faces on [edges[0], edges[-1]] with a face on every entry of ``edges``: each segment
    gets n = ceil(int dx/s) 2^refinement cells placed at equal steps of the smooth map
    xi(x) = int dx/s(x), so that refinement halves every cell of the same map."""
    faces = [edges[:1]]
    for a, b in zip(edges[:-1], edges[1:], strict=True):
        probe = np.linspace(a, b, 64)
        step = max(np.min(spacing(probe)), (b - a) * 1e-6) / SAMPLES_PER_CELL
        n_s = int(min(max(64, math.ceil((b - a) / step)), 4_000_000))
        xs = np.linspace(a, b, n_s + 1)
        inv = 1.0 / spacing(xs)
        xi = np.concatenate(([0.0], np.cumsum(0.5 * (inv[1:] + inv[:-1]) * np.diff(xs))))
        n = max(1, math.ceil(xi[-1] - 1e-9)) * 2**refinement
        faces.append(np.interp(np.linspace(0.0, xi[-1], n + 1)[1:], xi, xs))
    out = np.concatenate(faces)
    out[-1] = edges[-1]
    return out


def _point_spacing(points, s0: float, growth: float):
    """s(x) = s0 + growth * distance to the nearest of ``points`` [m]."""
    pts = np.asarray(points, float)

    def s(x):
        return s0 + growth * np.min(np.abs(np.asarray(x)[..., None] - pts), axis=-1)
    return s


def _zone_spacing(lo: float, hi: float, s0: float, growth: float):
    """s(x) = s0 inside [lo, hi], growing by ``growth`` per unit distance outside [m]."""
    def s(x):
        x = np.asarray(x)
        return s0 + growth * np.maximum(np.maximum(lo - x, x - hi), 0.0)
    return s


def _min_spacing(*funcs):
    def s(x):
        return np.minimum.reduce([f(x) for f in funcs])
    return s


def build_grid(case: Case, frequency: float, resolution: FVResolution = FVResolution()
               ) -> FVGrid:
    """The graded tensor grid for ``case`` at ``frequency`` [Hz] (see :class:`FVResolution`
    for the controls; all lengths come from the physics at this frequency)."""
    res = resolution
    omega = 2.0 * math.pi * frequency
    rows = _rows(case)
    bed = rows[-1]
    n = res.cells_per_scale
    gam = res.growth
    lat = lateral_length(case, omega)
    src, det = case.source, case.detector
    one_d = not math.isfinite(src.beam_width)

    # z: each layer's finest scale; a moving layer also resolves the leading-edge boundary
    # layer sqrt(alpha L/U) over the lateral length L on which the wall temperature ramps.
    def z_scale(r: _Row) -> float:
        ell = min(r.thickness, r.penetration(omega))
        if r.velocity != 0.0 and not one_d:
            ell = min(ell, math.sqrt(r.conductivity / r.heat_capacity * lat / abs(r.velocity)))
        return ell / n

    if case.bed.back == "semi-infinite":
        depth = bed.penetration(omega)
        if bed.velocity != 0.0 and not one_d:
            span = src.beam_width + 2 * res.margin * lat + abs(det.position)
            depth = max(depth, math.sqrt(2 * bed.conductivity / bed.heat_capacity
                                         * span / abs(bed.velocity)))
        rows[-1] = _Row(res.depth_factor * depth, bed.conductivity, bed.heat_capacity,
                        bed.velocity)
    scales = [z_scale(r) for r in rows]
    z_edges = np.concatenate(([0.0], np.cumsum([r.thickness for r in rows])))
    z_parts = [z_edges[:1]]
    for i, r in enumerate(rows):
        top = min(scales[i], scales[i - 1]) if i > 0 else scales[i]
        funcs = [lambda z, a=z_edges[i], s=top: s + gam * (np.asarray(z) - a)]
        if i + 1 < len(rows):
            bot = min(scales[i], scales[i + 1])
            funcs.append(lambda z, b=z_edges[i + 1], s=bot: s + gam * (b - np.asarray(z)))
        funcs.append(lambda z, c=r.thickness / 2: np.full(np.shape(z), c))
        seg = _map_faces(z_edges[i:i + 2], _min_spacing(*funcs), res.refinement)
        z_parts.append(seg[1:])
    z_faces = np.concatenate(z_parts)
    layer_of_cell = np.searchsorted(z_edges, 0.5 * (z_faces[1:] + z_faces[:-1])) - 1
    k = np.array([r.conductivity for r in rows])[layer_of_cell]
    rc = np.array([r.heat_capacity for r in rows])[layer_of_cell]
    u = np.array([r.velocity for r in rows])[layer_of_cell]
    back = "adiabatic" if case.bed.back == "adiabatic" else "isothermal"

    if one_d:
        x_faces = np.array([-0.5, 0.5])
        return FVGrid(x_faces, z_faces, k, rc, u, back)

    # x: features (beam edges or Gaussian centre, detector), the spacing growing away from
    # them; with moving layers also a zone (beam and detector plus a few lateral lengths)
    # where the advective wavelength and the cell Peclet number cap the spacing.
    s_edge = min(scales)
    w = src.beam_width
    if src.shape == "uniform":
        points = [-w / 2, w / 2]
        reach = w / 2
        s_zone = math.inf
    else:
        points = [0.0]
        reach = 1.5 * w
        s_zone = w / (4 * n)
    if det.width > 0:
        points += [det.position - det.width / 2, det.position + det.width / 2]
    else:
        points.append(det.position)
    lo = min(-reach, det.position - det.width / 2) - 3 * lat
    hi = max(reach, det.position + det.width / 2) + 3 * lat
    for r in rows:
        if r.velocity != 0.0:
            alpha = r.conductivity / r.heat_capacity
            wave = 2 * math.pi * max(abs(r.velocity) / omega, r.penetration(omega))
            s_zone = min(s_zone, wave / res.cells_per_wavelength,
                         res.max_cell_peclet * alpha / abs(r.velocity))
    x_min = lo - (res.margin - 3) * lat
    x_max = hi + (res.margin - 3) * lat
    spacing = _min_spacing(_point_spacing(points, s_edge, gam),
                           _zone_spacing(lo, hi, s_zone, gam))
    edges = np.unique(np.concatenate(([x_min, x_max], points)))
    x_faces = _map_faces(edges, spacing, res.refinement)
    return FVGrid(x_faces, z_faces, k, rc, u, back)


# --------------------------------------------------------------------------- solver

@contextmanager
def _serial_blas():
    """Run SuperLU with one OpenBLAS thread. SuperLU calls BLAS on small dense blocks, where
    OpenBLAS threads only contend: on this project's loaded 2-core machine a 34k-unknown
    factorisation took 5.3 s CPU with the default threads and 0.29 s with one. An explicit
    OPENBLAS_NUM_THREADS in the environment is respected; without scipy's bundled OpenBLAS
    nothing is changed."""
    libs = sorted((Path(scipy.__file__).parent.parent / "scipy.libs").glob(
        "libscipy_openblas*.so*"))
    lib = None
    if libs and "OPENBLAS_NUM_THREADS" not in os.environ:
        handle = ctypes.CDLL(str(libs[0]))
        if hasattr(handle, "scipy_openblas_set_num_threads"):
            lib = handle
    if lib is None:
        yield
        return
    before = lib.scipy_openblas_get_num_threads()
    lib.scipy_openblas_set_num_threads(1)
    try:
        yield
    finally:
        lib.scipy_openblas_set_num_threads(before)


def absorbed_flux(case: Case, x_faces: np.ndarray) -> np.ndarray:
    """Cell average [W/m2] of the absorbed flux amplitude on the cells between ``x_faces``
    [m]: q0 on |x| < W/2 (uniform) or q0 exp(-8 x^2/W^2) (Gaussian, W the 1/e^2 diameter)."""
    src = case.source
    if not math.isfinite(src.beam_width):
        return np.full(len(x_faces) - 1, src.heat_flux)
    dx = np.diff(x_faces)
    if src.shape == "uniform":
        cover = np.clip(x_faces, -src.beam_width / 2, src.beam_width / 2)
        return src.heat_flux * np.diff(cover) / dx
    a = math.sqrt(8.0) / src.beam_width
    return src.heat_flux * math.sqrt(math.pi) / (2 * a) * np.diff(erf(a * x_faces)) / dx


def solve_frequency(case: Case, frequency: float,
                    resolution: FVResolution = FVResolution()) -> FVSolution:
    """Solve the phasor equation for ``case`` at ``frequency`` [Hz] on its graded grid."""
    _check(case, [frequency])
    omega = 2.0 * math.pi * frequency
    g = build_grid(case, frequency, resolution)
    nz, nx = g.shape
    xf, zf = g.x_faces, g.z_faces
    dx, dz = np.diff(xf), np.diff(zf)
    xc = g.x_centres
    k, rc, u = g.conductivity, g.heat_capacity, g.velocity
    h = case.surface.loss_coefficient
    idx = np.arange(nz * nx).reshape(nz, nx)
    rows, cols, vals = [], [], []

    def add(r, c, v):
        rows.append(r.ravel())
        cols.append(c.ravel())
        vals.append(np.broadcast_to(v, r.shape).ravel())

    add(idx, idx, 1j * omega * rc[:, None] * dz[:, None] * dx[None, :])
    one_d = nx == 1
    if not one_d:
        # x faces between cells i and i+1: diffusion plus central (linear) advection.
        dist = np.diff(xc)
        cond = k[:, None] * dz[:, None] / dist[None, :]
        wp = ((xc[1:] - xf[1:-1]) / dist)[None, :]
        m = (rc * u * dz)[:, None]
        p, e = idx[:, :-1], idx[:, 1:]
        add(p, p, cond + m * wp)
        add(p, e, -cond + m * (1 - wp))
        add(e, e, cond - m * (1 - wp))
        add(e, p, -cond - m * wp)
        # x ends: theta = 0 by diffusion; outflow of a moving layer carries heat away.
        ends = []
        for col, outward in ((0, -1.0), (nx - 1, 1.0)):
            un = u * outward
            coef = np.where(un > 0, rc * un * dz, 2.0 * k * dz / dx[col])
            add(idx[:, col], idx[:, col], coef)
            ends.append((col, coef))
    # z faces between cells j and j+1: series conductance of the two half cells.
    cz = 1.0 / (dz[:-1] / (2 * k[:-1]) + dz[1:] / (2 * k[1:]))
    cond = cz[:, None] * dx[None, :]
    p, s = idx[:-1, :], idx[1:, :]
    add(p, p, cond)
    add(p, s, -cond)
    add(s, s, cond)
    add(s, p, -cond)
    # surface: -k dtheta/dz = q - h theta_s, with theta_s on the face (half-cell gradient).
    q = absorbed_flux(case, xf)
    a = 2.0 * k[0] / dz[0]
    add(idx[0], idx[0], dx * a * h / (h + a))
    rhs = np.zeros(nz * nx, complex)
    rhs[idx[0]] = dx * a * q / (h + a)
    back = None
    if g.back == "isothermal":
        back = 2.0 * k[-1] / dz[-1] * dx
        add(idx[-1], idx[-1], back)
    matrix = sp.csc_matrix((np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))),
                           shape=(nz * nx, nz * nx))
    with _serial_blas():
        theta = splu(matrix).solve(rhs).reshape(nz, nx)
    surface = (q + a * theta[0]) / (h + a)
    outflow = 0j
    if not one_d:
        for col, coef in ends:
            outflow += complex(np.sum(coef * theta[:, col]))
    if back is not None:
        outflow += complex(np.sum(back * theta[-1]))
    return FVSolution(g, theta, surface, q, h, omega, outflow)


def _check(case: Case, frequencies) -> None:
    validate(case, "FV reference")
    if case.source.beam_length is not None:
        raise ConfigError("FV reference: only the 2D strip beam is solved "
                          "(source.beam_length must be absent)")
    for f in frequencies:
        if not (isinstance(f, (int, float, np.integer, np.floating)) and math.isfinite(f)
                and f > 0):
            raise ConfigError(f"FV reference: frequencies must be positive [Hz], got {f!r}")


def detector_phasor(case: Case, solution: FVSolution) -> complex:
    """The detector reading [K]: the surface phasor at ``detector.position`` (point) or its
    average over ``detector.width`` [m]."""
    d = case.detector
    if d.width > 0 and solution.grid.shape[1] > 1:
        return solution.surface_average(d.position, d.width)
    return solution.surface_at(d.position)


def fv_surface_temperature_phasor(case: Case, frequencies=None,
                                  resolution: FVResolution = FVResolution(),
                                  progress: bool = False) -> np.ndarray:
    """Complex surface-temperature phasor at the detector by the 2D finite-volume
    reference solver.

    Parameters
    ----------
    case : Case
        The forward problem.
    frequencies : array_like, optional
        Modulation frequencies [Hz]; None takes the case's sweep.
    resolution : FVResolution, optional
        Grid controls.
    progress : bool, optional
        Show a progress bar over the frequencies.

    Returns
    -------
    numpy.ndarray
        Complex theta_s at each frequency [K].
    """
    freqs = list(case.frequencies if frequencies is None else np.atleast_1d(frequencies))
    _check(case, freqs)
    out = np.empty(len(freqs), complex)
    from granheat.progress import progress as display

    with display(enabled=progress) as bar:
        task = bar.add_task("FV reference", total=len(freqs))
        for i, f in enumerate(freqs):
            out[i] = detector_phasor(case, solve_frequency(case, float(f), resolution))
            bar.advance(task)
    return out


def fv_surface_profile(case: Case, frequency: float,
                       resolution: FVResolution = FVResolution()) -> SurfaceProfile:
    """The surface phasor theta_s(x) along the flow by the FV reference solver.

    Parameters
    ----------
    case : Case
        The forward problem.
    frequency : float
        Modulation frequency [Hz].
    resolution : FVResolution, optional
        Grid controls.

    Returns
    -------
    SurfaceProfile
        theta_s [K] at the cell centres of the surface.
    """
    sol = solve_frequency(case, frequency, resolution)
    return SurfaceProfile(frequency, sol.grid.x_centres, sol.surface)


def plot_surface_profile(profile: SurfaceProfile, ax=None):
    """Amplitude |theta_s| [K] and phase [deg] of the surface phasor along the flow, x in mm.

    Parameters
    ----------
    profile : SurfaceProfile
        The profile.
    ax : matplotlib.axes.Axes, optional
        Where to draw the amplitude (the phase goes on a twin axis); None draws on a new
        figure.

    Returns
    -------
    matplotlib.axes.Axes
        The amplitude's axes.
    """
    from matplotlib.figure import Figure

    if ax is None:
        ax = Figure(figsize=(5, 3.5)).subplots()
    x_mm = profile.x * 1e3
    ax.plot(x_mm, np.abs(profile.theta), "k-", label="|theta_s|")
    ax.set_xlabel("x along the flow [mm]")
    ax.set_ylabel("|theta_s| [K]")
    twin = ax.twinx()
    twin.plot(x_mm, np.degrees(np.angle(profile.theta)), "C0--", label="phase")
    twin.set_ylabel("phase [deg]")
    ax.set_title(f"FV reference, f = {profile.frequency:g} Hz")
    return ax
