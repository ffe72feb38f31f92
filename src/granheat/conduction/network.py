"""Thermal network of a packing: pair conductances on a sparse graph, solved for k_eff.

Each particle is one isothermal node (its conductivity is high against the gas gaps); each
pair of particles closer than a cut-off gap, and each particle near a wall, is an edge with
the conductance of :mod:`granheat.conduction.conductance`. The graph Laplacian
(``scipy.sparse``) is solved in one of two ways:

* **fixed faces** (a direction that is not periodic, as for the cubes and slabs cut from a
  DEM bed, the paper's COMSOL set-up of Fig. 3b): the two faces normal to the direction are
  isothermal planes at T_hot and T_cold, as COMSOL and the voxel solver hold them. A face
  with a wall is the wall; a face without one is a cut through the bed, an extra node that
  the spheres near or across it reach through a cut edge
  (:func:`~granheat.conduction.network.pair_network`, ``cuts``). k_eff follows Eq. 2, k_eff = L
  Q/(Delta T A), with L the distance between the faces and A the face area. The heat balance
  error is |Q_in - Q_out|/Q.
* **periodic** (a periodic direction): T = -G z + theta with theta periodic, driven by the
  mean gradient G across the periodic images; k_eff = (1/(V G)) sum_edges F_e dz_e. The heat
  balance error is the largest difference between the heat crossing four planes normal to
  the direction and its mean.

Before solving, the graph is checked: conductances must be finite and non-negative, and
nodes in clusters that reach no held node are reported as isolated and left out.
The solver is chosen by its measured cost: direct sparse LU
(``scipy.sparse.linalg.spsolve``) up to :data:`NETWORK_DIRECT_LIMIT` unknowns, otherwise
conjugate gradients preconditioned with aggregation AMG (``pyamg``, unsmoothed), both with
BLAS on one thread. On random packings of HSP at 300 degC (CPU time, 2-core machine under
load) the LU costs 0.8 x AMG-CG at 100-300 particles, 1.2-1.8 x at 1,000, 4-10 x at 5,000
and 15-45 x at 13,600: its fill grows faster than N in a 3D graph, AMG-CG's work as N.
AMG-CG stops at a relative residual of 1e-9 (``tolerance``). Both forms of k_eff are
stationary in the free temperatures (fixed faces: the heat is the dissipation, see
:func:`solve_fixed`), so the solver's error enters k_eff squared: at 13,600 and 45,900
particles between fixed faces k_eff moves by less than 2e-13 from tolerance 1e-8 to 1e-12
and agrees with the LU's to 2e-15 at 1e-9 (5,000 to 45,900 particles), where the heat
leaving the hot face (the form used before) differed from it by 7e-9 and 1.5e-8.
Memory is about 1.6 kB per particle at 45,900 particles (the pairs, their conductances, the
Laplacian and the AMG hierarchy); time is linear in N (docs/performance.md).
"""

import math
from dataclasses import dataclass, field

import numpy as np

from granheat.axes import axis_index
from granheat.conduction.conductance import (
    body_resistance,
    contact_conductance,
    contact_radius,
    gas_gap_conductance,
    overlap_circle_radius,
    radiation_conductance,
)
from granheat.conduction.properties import BedProperties
from granheat.errors import ConfigError, DataError
from granheat.packing import Packing, Wall
from granheat.results import Computation

#: the most unknowns :func:`solve_fixed` and :func:`solve_periodic` solve with the direct LU
#: when ``solver`` is "auto" (voxel grids; their own measurement)
DIRECT_LIMIT = 20_000
#: the same for particle networks (:class:`ThermalNetwork`): measured crossover 300-1,000
NETWORK_DIRECT_LIMIT = 500
@dataclass(frozen=True)
class Graph:
    """A conduction network: ``n`` nodes, edges ``i``-``j`` with ``conductance`` [W/K] and
    ``dz`` [m], the displacement from i to j along the heat-flow direction (minimum image),
    node coordinates ``z`` [m] along it, and optionally the conductance split into named
    parts (``parts``: name -> (M,) [W/K]) for the report."""

    n: int
    i: np.ndarray
    j: np.ndarray
    conductance: np.ndarray
    dz: np.ndarray
    z: np.ndarray
    parts: dict = field(default_factory=dict)

    def check(self, where: str) -> None:
        """Raise :class:`~granheat.errors.DataError` for NaN, infinite or negative conductances."""
        bad = ~np.isfinite(self.conductance) | (self.conductance < 0.0)
        if bad.any():
            k = int(np.flatnonzero(bad)[0])
            raise DataError(f"{where}: {int(bad.sum())} edges have an invalid conductance "
                            f"(first: nodes {self.i[k]}-{self.j[k]}, {self.conductance[k]!r} W/K)")

    def laplacian(self):
        import scipy.sparse as sp

        g = self.conductance
        off = sp.coo_matrix((np.concatenate([-g, -g]),
                             (np.concatenate([self.i, self.j]), np.concatenate([self.j, self.i]))),
                            shape=(self.n, self.n)).tocsr()
        degree = np.bincount(self.i, g, self.n) + np.bincount(self.j, g, self.n)
        return (off + sp.diags(degree)).tocsr()


@dataclass(frozen=True)
class Solution:
    """Node temperatures [K] (NaN for isolated nodes), the heat through the sample
    ``heat`` [W], ``heat_balance_error`` [-], ``isolated`` node count, ``solver`` used,
    ``iterations`` (0 for a direct solve) and the linear-solve ``residual`` [-]."""

    temperatures: np.ndarray
    heat: float
    heat_balance_error: float
    isolated: int
    solver: str
    iterations: int
    residual: float


def _one_blas_thread():
    """A context in which BLAS runs on one thread (``threadpoolctl``; nothing without it).

    The iterative solve's inner products and norms are BLAS calls on vectors of one value
    per node; a threaded BLAS splits each one across the cores and waits for all of them,
    which on a machine whose other cores are busy (a DEM run beside the solve) costs
    milliseconds per call: 3-4 x the CPU time of the whole solve at 45,900 particles."""
    try:
        from threadpoolctl import threadpool_limits
    except ImportError:  # pragma: no cover - threadpoolctl is a dependency
        from contextlib import nullcontext

        return nullcontext()
    return threadpool_limits(limits=1, user_api="blas")


def _solve(matrix, rhs, solver: str, tolerance: float, smoothed: bool = False,
           direct_limit: int = DIRECT_LIMIT):
    """Solve the SPD system; returns (x, name, iterations, relative residual).
    ``smoothed``: smoothed aggregation (fewer iterations; worth its set-up on grids);
    ``direct_limit``: the most unknowns that "auto" solves with the direct LU."""
    with _one_blas_thread():
        return _solve_here(matrix, rhs, solver, tolerance, smoothed, direct_limit)


def _solve_here(matrix, rhs, solver, tolerance, smoothed, direct_limit):
    import scipy.sparse.linalg as spla

    n = matrix.shape[0]
    if solver == "auto":
        solver = "direct" if n <= direct_limit else "amg-cg"
    if solver == "direct":
        x = spla.spsolve(matrix.tocsc(), rhs)
        iterations = 0
    elif solver == "amg-cg":
        import pyamg

        # particle graphs: plain aggregation (the Jacobi prolongation smoother's spectral
        # radius estimate costs more than the CG iterations it saves); voxel grids: smoothed
        extra = {} if smoothed else {"smooth": None, "improve_candidates": None}
        ml = pyamg.smoothed_aggregation_solver(matrix.tocsr(), symmetry="symmetric", **extra)
        residuals: list = []
        x = ml.solve(rhs, tol=tolerance, accel="cg", maxiter=500, residuals=residuals)
        iterations = len(residuals) - 1
    else:
        raise ConfigError(f"solver {solver!r}: expected auto, direct or amg-cg")
    norm = float(np.linalg.norm(rhs)) or 1.0
    residual = float(np.linalg.norm(matrix @ x - rhs)) / norm
    if not np.all(np.isfinite(x)) or residual > max(1e3 * tolerance, 1e-6):
        raise DataError(f"network solve ({solver}) failed: relative residual {residual:.2e}")
    return x, solver, iterations, residual


def solve_fixed(graph: Graph, hot: np.ndarray, cold: np.ndarray, delta_t: float = 1.0, *,
                solver: str = "auto", tolerance: float = 1e-10, smoothed: bool = False,
                direct_limit: int = DIRECT_LIMIT) -> Solution:
    """Hold nodes ``hot`` at ``delta_t`` [K] and ``cold`` at 0 and solve the network.

    ``heat`` [W] is the dissipation sum_e G_e (T_i - T_j)^2 over ``delta_t``: at the exact
    solution the heat that leaves the hot nodes and reaches the cold ones, and stationary in
    the free temperatures (an iterative solve's error enters it squared; in the heat leaving
    the hot nodes, to the first power). ``heat_balance_error`` compares those two heats.
    """
    import scipy.sparse as sp
    from scipy.sparse.csgraph import connected_components

    graph.check("network")
    hot = np.unique(np.asarray(hot, np.int64))
    cold = np.unique(np.asarray(cold, np.int64))
    if hot.size == 0 or cold.size == 0:
        raise DataError("network: no particle touches one of the two fixed faces")
    if np.intersect1d(hot, cold).size:
        raise DataError("network: the sample is too thin: a particle touches both fixed faces")
    L = graph.laplacian()
    live = graph.conductance > 0.0
    adjacency = sp.coo_matrix((np.ones(int(live.sum())), (graph.i[live], graph.j[live])),
                              shape=(graph.n, graph.n))
    _, labels = connected_components(adjacency, directed=False)
    hot_labels = np.unique(labels[hot])
    cold_labels = np.unique(labels[cold])
    if np.intersect1d(hot_labels, cold_labels).size == 0:
        raise DataError("network: no conducting path joins the two fixed faces")
    anchored = np.isin(labels, np.union1d(hot_labels, cold_labels))
    value = np.full(graph.n, np.nan)
    value[hot] = delta_t
    value[cold] = 0.0
    fixed = np.zeros(graph.n, bool)
    fixed[hot] = fixed[cold] = True
    free = np.flatnonzero(anchored & ~fixed)
    held = np.flatnonzero(fixed)
    name, iterations, residual = "none", 0, 0.0
    if free.size:
        rhs = -(L[free][:, held] @ value[held])
        x, name, iterations, residual = _solve(L[free][:, free], rhs, solver, tolerance,
                                               smoothed, direct_limit)
        value[free] = x
    drop = value[graph.i] - value[graph.j]
    flux = graph.conductance * drop
    is_hot = np.zeros(graph.n, bool)
    is_hot[hot] = True
    is_cold = np.zeros(graph.n, bool)
    is_cold[cold] = True

    def leaving(mask):
        out = mask[graph.i] & ~mask[graph.j]
        into = mask[graph.j] & ~mask[graph.i]
        return float(np.nansum(flux[out]) - np.nansum(flux[into]))

    q_in = leaving(is_hot)
    q_out = -leaving(is_cold)
    # the dissipation sum_e G_e dT_e^2 = Q delta_t at the exact solution; an error e in the
    # free temperatures adds only e^T L e to it (they minimise it), where q_in and q_out
    # change by the first power of e
    heat = float(np.nansum(flux * drop)) / delta_t
    error = abs(q_in - q_out) / abs(heat) if heat != 0.0 else math.inf
    return Solution(value, heat, error, int(np.sum(~anchored)), name, iterations, residual)


def solve_periodic(graph: Graph, length: float, gradient: float = 1.0, *, solver: str = "auto",
                   tolerance: float = 1e-10, smoothed: bool = False,
                   direct_limit: int = DIRECT_LIMIT) -> Solution:
    """Solve for theta with T = -gradient z + theta periodic (``length`` [m]: the period
    along the direction, ``gradient`` [K/m]). ``heat`` [W m] is sum_edges F_e dz_e (divide
    by the volume and the gradient for k_eff); ``temperatures`` are theta [K]."""
    import scipy.sparse as sp
    from scipy.sparse.csgraph import connected_components

    graph.check("network")
    g = graph.conductance
    L = graph.laplacian()
    rhs = -gradient * (np.bincount(graph.i, g * graph.dz, graph.n)
                       - np.bincount(graph.j, g * graph.dz, graph.n))
    live = g > 0.0
    adjacency = sp.coo_matrix((np.ones(int(live.sum())), (graph.i[live], graph.j[live])),
                              shape=(graph.n, graph.n))
    _, labels = connected_components(adjacency, directed=False)
    # pin the first node of every cluster (theta is defined up to a constant per cluster)
    _, first = np.unique(labels, return_index=True)
    pinned = np.zeros(graph.n, bool)
    pinned[first] = True
    free = np.flatnonzero(~pinned)
    theta = np.zeros(graph.n)
    x, name, iterations, residual = _solve(L[free][:, free], rhs[free], solver, tolerance,
                                           smoothed, direct_limit)
    theta[free] = x
    flux = g * (theta[graph.i] - theta[graph.j] + gradient * graph.dz)
    moment = float(np.sum(flux * graph.dz))
    # conservation check: the heat crossing planes z = c must be the same for every c
    z0 = np.mod(graph.z, length)
    crossings = []
    for c in (0.125, 0.375, 0.625, 0.875):
        plane = c * length
        start = z0[graph.i]
        end = start + graph.dz
        wraps = np.floor((end - plane) / length) - np.floor((start - plane) / length)
        crossings.append(float(np.sum(flux * wraps)))
    mean = moment / length
    spread = max(abs(c - mean) for c in crossings)
    error = spread / abs(mean) if mean != 0.0 else math.inf
    sizes = np.bincount(labels)
    isolated = int(np.sum(sizes[labels] == 1))
    return Solution(theta, moment, error, isolated, name, iterations, residual)


def neighbour_counts(n: int, pairs: np.ndarray, wall_particles: np.ndarray) -> np.ndarray:
    """Network neighbours of each of ``n`` particles (n,) [-]: its pairs and its walls."""
    return (np.bincount(pairs.ravel(), minlength=n)
            + np.bincount(wall_particles, minlength=n))


# The body share of a wall edge (:func:`~granheat.conduction.conductance.body_resistance`):
# that of the lattice on which the body coefficient was set, whatever the particle's count
WALL_EDGE_NEIGHBOURS = 6


def facet_radii(packing: Packing, pairs: np.ndarray, wall_index: np.ndarray,
                wall_particles: np.ndarray, solid_fraction: float):
    """Facet disc radius r_f [m] of each particle pair and each particle-wall pair.

    Pairs, by "cell-surface sharing": particle i owns a cell of volume V_i = (4/3) pi
    r_i^3/phi (``solid_fraction`` phi [-]) and surface S_i = 6 V_i^(2/3) (a cube); it shares
    S_i evenly among its n_i network neighbours (walls included), and a pair's facet area is
    the mean of its two shares, A = pi r_f^2. Exact for the simple cubic lattice (facet =
    (2r)^2), 12 % above the true facet of FCC; in random packings the area of the far
    Voronoi faces is lent to the near neighbours, which carry that heat in reality too.

    Walls: the facet of a particle on wall ``packing.walls[wall_index]`` is its footprint,
    the part of the wall nearer to it than to the wall's other particles
    (:meth:`~granheat.packing.Packing.wall_footprints`). The footprints tile the wall, and
    they do not shrink when a particle has more neighbours above it, as a share of S_i
    would (with the share, random packings covered 63 % of their walls). On the simple
    cubic lattice between walls the two agree, (2r)^2.
    """
    r = packing.radii
    count = neighbour_counts(packing.n, pairs, wall_particles)
    cell = 4.0 / 3.0 * np.pi * r**3 / solid_fraction
    share = 6.0 * cell ** (2.0 / 3.0) / np.maximum(count, 1)
    pair_area = 0.5 * (share[pairs[:, 0]] + share[pairs[:, 1]])
    wall_area = np.empty(wall_particles.size)
    for k, wall in enumerate(packing.walls):
        on = wall_index == k
        wall_area[on] = packing.wall_footprints(wall, wall_particles[on])
    return np.sqrt(pair_area / np.pi), np.sqrt(wall_area / np.pi)


@dataclass(frozen=True)
class PairNetwork:
    """The pairs of a packing with their conductances: ``pairs`` (M,2) particle rows,
    ``walls`` (K,) wall index and ``wall_particles`` (K,) particle rows, conductances split
    into ``contact``, ``gas`` and ``radiation`` [W/K] for pairs (``*_wall`` for walls), the
    facet radii [m] used (``facet_radius``, ``facet_radius_wall``), and ``body`` [K/W], the
    particle-body resistance in series with their sum
    (:func:`~granheat.conduction.conductance.body_resistance`)."""

    pairs: np.ndarray
    distance: np.ndarray
    contact: np.ndarray
    gas: np.ndarray
    radiation: np.ndarray
    facet_radius: np.ndarray
    walls: np.ndarray
    wall_particles: np.ndarray
    contact_wall: np.ndarray
    gas_wall: np.ndarray
    radiation_wall: np.ndarray
    facet_radius_wall: np.ndarray
    body: np.ndarray
    body_wall: np.ndarray
    solid_fraction: float
    contacts: int

    @property
    def surface(self) -> np.ndarray:
        """Contact + gas + radiation conductance of each pair [W/K]."""
        return self.contact + self.gas + self.radiation

    @property
    def surface_wall(self) -> np.ndarray:
        return self.contact_wall + self.gas_wall + self.radiation_wall

    @property
    def total(self) -> np.ndarray:
        """Pair conductance with the body resistance in series [W/K]."""
        return 1.0 / (self.body + 1.0 / self.surface)

    @property
    def total_wall(self) -> np.ndarray:
        return 1.0 / (self.body_wall + 1.0 / self.surface_wall)


def pair_network(packing: Packing, props: BedProperties, *, cutoff: float = 0.5,
                 wall_cutoff: float = 1.0, spreading: float = 1.0, body: float = 0.22,
                 contact: str = "hertz", cuts=()) -> PairNetwork:
    """Pairs within a surface gap of ``cutoff`` [-] times the mean radius, and particles
    within ``wall_cutoff`` [-] mean radii of a wall (the first layer: its centres lie within
    a diameter of the wall, and nothing can lie between them and it; a second-layer sphere
    sits more than 1.6 r away), with their contact, gas-gap and radiation conductances [W/K]
    and body resistances [K/W] (``body``: the coefficient of
    :func:`~granheat.conduction.conductance.body_resistance`). ``contact`` is "hertz" (the
    contact radius of elastic spheres with the DEM overlap, corrected for the DEM modulus)
    or "geometric" (the circle where the undeformed spheres intersect, for comparison with
    the voxel solver, which sees the geometric overlap).

    ``cuts``: indices into ``packing.walls`` of planes that are not walls but cuts through
    the bed, the isothermal faces of a sample (Fig. 3b, as COMSOL holds them). A sphere cut
    by one touches it on the circle where the plane cuts it (geometric, whatever
    ``contact``: the cut is not a contact), its gas columns take no temperature jump at the
    plane, and it radiates across the plane as to the particle beyond it, with twice the
    pair coefficient (the plane sits midway, at the mean temperature). Spheres whose centres
    lie beyond a plane get no edge to it. On a simple cubic array cut at its mid-planes
    each cut edge is half of a pair, to the quadrature of the gas columns (tests)."""
    if contact not in ("hertz", "geometric"):
        raise ConfigError(f"contact {contact!r}: expected hertz or geometric")
    for name, value in (("cutoff", cutoff), ("wall_cutoff", wall_cutoff)):
        if not value > 0.0:
            raise ConfigError(f"{name} {value!r} must be positive (a fraction of the mean "
                              "radius)")
    r = packing.radii
    max_gap = cutoff * float(np.mean(r))
    pairs, dist, gaps = packing.neighbour_pairs(max_gap)
    wall_index, wall_particles, wall_distance = [], [], []
    for k, wall in enumerate(packing.walls):
        gap = packing.wall_gaps(wall)
        near = np.flatnonzero((gap <= wall_cutoff * float(np.mean(r))) & (gap + r > 0.0))
        wall_index.append(np.full(near.size, k))
        wall_particles.append(near)
        wall_distance.append(gap[near] + r[near])
    wall_index = np.concatenate(wall_index) if wall_index else np.zeros(0, np.int64)
    wall_particles = (np.concatenate(wall_particles).astype(np.int64) if wall_particles
                      else np.zeros(0, np.int64))
    wall_distance = np.concatenate(wall_distance) if wall_distance else np.zeros(0)
    phi = packing.solid_fraction((pairs, dist, gaps))
    if not (0.0 < phi < 1.0):
        raise DataError(f"packing: solid fraction {phi:.3f} is not in (0, 1)")
    rf, rf_wall = facet_radii(packing, pairs, wall_index, wall_particles, phi)
    count = neighbour_counts(packing.n, pairs, wall_particles)
    ks, kg, jump = props.solid_conductivity, props.gas_conductivity, props.jump_length
    r1, r2 = r[pairs[:, 0]], r[pairs[:, 1]]
    rw = r[wall_particles]
    cut = np.isin(wall_index, np.asarray(cuts, dtype=np.int64))
    a_wall = overlap_circle_radius(rw, np.inf, wall_distance)
    if contact == "hertz":
        a = contact_radius(r1, r2, -gaps, props.modulus_ratio, props.contact_exponent)
        a_wall = np.where(cut, a_wall, contact_radius(rw, np.inf, rw - wall_distance,
                                                      props.modulus_ratio,
                                                      props.contact_exponent))
    else:
        a = overlap_circle_radius(r1, r2, dist)
    h_wall = np.where(cut, 2.0 * props.radiative_coefficient, props.wall_radiative_coefficient)
    return PairNetwork(
        pairs, dist, contact_conductance(a, ks),
        gas_gap_conductance(r1, r2, dist, rf, ks, kg, jump, spreading),
        radiation_conductance(r1, r2, rf, props.radiative_coefficient), rf,
        wall_index, wall_particles, contact_conductance(a_wall, ks, np.inf),
        gas_gap_conductance(rw, np.inf, wall_distance, rf_wall, ks, kg, jump, spreading,
                            plane_surface=~cut),
        radiation_conductance(rw, np.inf, rf_wall, h_wall), rf_wall,
        body_resistance(r1, r2, ks, body, count[pairs[:, 0]], count[pairs[:, 1]]),
        body_resistance(rw, np.inf, ks, body, WALL_EDGE_NEIGHBOURS), phi,
        int(np.sum(gaps < 0.0)))


__all__ = ["Graph", "PairNetwork", "Solution", "facet_radii", "neighbour_counts",
           "pair_network",
           "solve_fixed", "solve_periodic"]


def _shares(graph: Graph, temperatures: np.ndarray, periodic: bool) -> dict:
    """Share of the heat carried by each named conductance part [-]: sum_e G_part dT_e dz_e
    over sum_e G dT_e dz_e (exact for the periodic form of k_eff; for fixed faces the
    weights dz_e make it the share of the heat moved along the direction)."""
    drop = np.nan_to_num(temperatures[graph.i] - temperatures[graph.j])
    if periodic:
        drop = drop + graph.dz  # T = -z + theta (unit gradient)
    drop = drop * graph.dz
    total = float(np.sum(graph.conductance * drop))
    if total == 0.0:
        return {name: math.nan for name in graph.parts}
    return {name: float(np.sum(part * drop)) / total for name, part in graph.parts.items()}


class ThermalNetwork(Computation):
    """Effective conductivity of a packing from its particle-scale thermal network.

    Configure in the constructor; then ``compute(packing, direction)`` returns self, with
    :attr:`~granheat.results.Computation.result` (a
    :class:`~granheat.conduction.result.KeffResult`). Walls parallel to the heat flow are adiabatic.

    Parameters
    ----------
    properties : BedProperties
        The bed's properties at its temperature.
    cutoff : float, optional
        Largest surface gap of a particle pair in the network, in mean radii [-] (see
        :func:`~granheat.conduction.network.pair_network`).
    wall_cutoff : float, optional
        Largest surface gap of a particle-wall pair, in mean radii [-].
    spreading : float, optional
        Spreading coefficient [-] of
        :func:`~granheat.conduction.conductance.gas_gap_conductance`.
    body : float, optional
        Body coefficient [-] of :func:`~granheat.conduction.conductance.body_resistance`.
    contact : str, optional
        Contact radius model, "hertz" or "geometric" (see
        :func:`~granheat.conduction.network.pair_network`).
    solver : str, optional
        "auto", "direct" or "amg-cg".
    tolerance : float, optional
        Relative residual of AMG-CG [-].
    wall_boundary : bool, optional
        True: a wall at a fixed face is the isothermal face itself, so the value includes
        the particle-wall gap; False: that face is a cut through the bed, as a face
        without a wall is (module docstring).
    """

    compute_call = "compute(packing, direction)"

    def __init__(self, properties: BedProperties, *, cutoff: float = 0.5,
                 wall_cutoff: float = 1.0, spreading: float = 1.0, body: float = 0.22,
                 contact: str = "hertz", solver: str = "auto", tolerance: float = 1e-9,
                 wall_boundary: bool = True):
        self.properties = properties
        self.body = body
        self.contact = contact
        self.cutoff = cutoff
        self.wall_cutoff = wall_cutoff
        self.spreading = spreading
        self.solver = solver
        self.tolerance = tolerance
        self.wall_boundary = wall_boundary
        self._result = None
        self._temperatures = None

    @property
    def temperatures(self) -> tuple[np.ndarray, dict]:
        """The solved temperatures of the last :meth:`compute`: particles (n,) [K above
        the cold face, per kelvin between the faces; NaN for isolated particles] and the
        wall nodes as {index into ``packing.walls``: temperature}. Periodic solutions give
        the periodic part theta (T = -G z + theta)."""
        return self._computed(self._temperatures)

    def compute(self, packing: Packing, direction="y") -> "ThermalNetwork":
        """Solve the network of ``packing`` for a unit temperature difference along ``direction``.

        Parameters
        ----------
        packing : Packing
            The particles, their box and walls.
        direction : str or int, optional
            Axis of the heat flow, "x", "y", "z" or 0-2.

        Returns
        -------
        ThermalNetwork
            self, with :attr:`~granheat.results.Computation.result` and :attr:`temperatures`.

        Raises
        ------
        DataError
            If the packing has two walls at one face across the heat flow (a sample has
            at most one wall at each face).
        """
        from granheat.conduction.result import KeffResult

        axis = axis_index(direction, "direction")
        walls = [w for w in packing.walls if w.axis == axis] if self.wall_boundary else []
        real = len(walls)
        if len({w.normal for w in walls}) < real:
            raise DataError(f"network: {real} walls across {'xyz'[axis]}, but a sample has at "
                            "most one wall at each face")
        if not packing.periodic[axis]:  # a face without a wall is a cut through the bed
            normals = {w.normal for w in walls}
            walls += [Wall(axis, float(packing.lo[axis]), 1)] if 1 not in normals else []
            walls += [Wall(axis, float(packing.hi[axis]), -1)] if -1 not in normals else []
        view = Packing(packing.centres, packing.radii, packing.lo, packing.hi,
                       packing.periodic, tuple(walls))
        net = pair_network(view, self.properties, cutoff=self.cutoff,
                           wall_cutoff=self.wall_cutoff, spreading=self.spreading,
                           body=self.body, contact=self.contact,
                           cuts=tuple(range(real, len(walls))))
        n = packing.n
        i = np.concatenate([net.pairs[:, 0], net.wall_particles])
        j = np.concatenate([net.pairs[:, 1], n + net.walls])
        dz_pairs = view.displacement(net.pairs[:, 0], net.pairs[:, 1])[:, axis]
        wall_pos = np.array([w.position for w in walls])
        z = np.concatenate([packing.centres[:, axis], wall_pos])
        dz = np.concatenate([dz_pairs, z[j[len(dz_pairs):]] - z[i[len(dz_pairs):]]])
        # each path's share of a pair's conductance: its part of the surface conductance
        total = np.concatenate([net.total, net.total_wall])
        surface = np.concatenate([net.surface, net.surface_wall])
        parts = {name: total * np.concatenate([getattr(net, name), getattr(net, name + "_wall")])
                 / surface for name in ("contact", "gas", "radiation")}
        graph = Graph(n + len(walls), i, j, total, dz, z, parts)
        size = packing.size
        area = float(np.prod(np.delete(size, axis)))
        if packing.periodic[axis]:
            sol = solve_periodic(graph, float(size[axis]), solver=self.solver,
                                 tolerance=self.tolerance, direct_limit=NETWORK_DIRECT_LIMIT)
            value = sol.heat / packing.volume
            boundary, length = "periodic", float(size[axis])
        else:
            # the hot face's node, with any sphere whose centre lies beyond it (held there)
            x = packing.centres[:, axis]
            (hot_k, hot_wall), = [(k, w) for k, w in enumerate(walls) if w.normal == 1]
            (cold_k, cold_wall), = [(k, w) for k, w in enumerate(walls) if w.normal == -1]
            hot = np.append(np.flatnonzero(x <= hot_wall.position), n + hot_k)
            cold = np.append(np.flatnonzero(x >= cold_wall.position), n + cold_k)
            sol = solve_fixed(graph, hot, cold, solver=self.solver, tolerance=self.tolerance,
                              direct_limit=NETWORK_DIRECT_LIMIT)
            length = cold_wall.position - hot_wall.position
            if not (length > 0.0):
                raise DataError("network: the held planes do not enclose any sample length")
            value = sol.heat * length / area
            boundary = "faces"
        shares = _shares(graph, sol.temperatures, periodic=boundary == "periodic")
        details = {"pairs": int(len(net.pairs)), "wall_pairs": int(len(net.wall_particles)),
                   "contacts": net.contacts, "isolated_particles": sol.isolated,
                   "solver": sol.solver, "iterations": sol.iterations,
                   "residual": sol.residual, "cutoff": self.cutoff,
                   "wall_cutoff": self.wall_cutoff,
                   "spreading": self.spreading, "body": self.body, "contact": self.contact,
                   **{f"{k}_share": v for k, v in shares.items()}}
        held = [k for k, w in enumerate(packing.walls) if w in walls]
        self._temperatures = (sol.temperatures[:n],
                              {k: float(sol.temperatures[n + m]) for m, k in enumerate(held)})
        self._result = KeffResult("network", float(value), self.properties.temperature, axis,
                                  sol.heat_balance_error, net.solid_fraction, packing.n,
                                  boundary, length, area, details)
        return self
