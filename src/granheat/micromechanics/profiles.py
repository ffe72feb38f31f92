"""Wall-normal profiles of a granular flow: Figs. 3d, 3e, 4a-c, 5, S5 and S11 of the paper.

:class:`WallProfiles` is configured in its constructor and run over frames
(``WallProfiles(geometry).run(frames)`` returns itself); :attr:`WallProfiles.result` is a
:class:`ProfileResult`. Per bin of the wall distance y (bins down to D_p/20) and averaged over
frames:

- solid fraction: exact sphere volume inside each slab (:mod:`.slab_volume`) over the slab
  volume, Fig. 3d;
- mean velocity (x, y, z in the wall frame of :mod:`.wall_frame`), Fig. S5;
- velocity fluctuation about the bin's mean, Eq. (3): v'_i = sqrt(sum (v_ik - mean_i)^2 / N)
  (population form, N in the denominator as printed);
- kinetic-theory D_yy, Eq. (4) in the Savage & Dai form with g0 of Eq. (5) at the bin's solid
  fraction (:mod:`.kinetic_theory`), with both temperature readings;
- P_center, Eq. (7): N_c / (N_c + N_w), N_c (N_w) particles whose wall-normal velocity points
  away from (towards) their wall; exactly zero velocities count in neither;
- mean translational (1/2 m |v|^2) and rotational (1/2 I |omega|^2, I = 2/5 m R^2) kinetic
  energy per particle, Fig. S11; beyond the paper, their fluctuating parts about the bin's
  mean velocity and mean spin (1/2 m_bin sum v'_i^2, 1/2 I_bin sum omega'_i^2, exact for
  equal masses, m_bin and I_bin being the bin's mean mass and moment of inertia), the
  translational one also in the x-y plane of Fig. 3a alone (1/2 m_bin (v'_x^2 + v'_y^2),
  without the streamwise scatter), and the bin's mean spin in the wall frame (an axial
  vector, :meth:`WallGeometry.to_wall_frame_axial`);
- coordination number (:mod:`.contacts`), per bin, overall and its distribution, Fig. 3e.

Particles are binned by centre; the solid fraction by volume. Each frame's bins are kept as
mergeable moments (:mod:`.block_statistics`), so adjacent bins can be merged afterwards (the
first particle layer) without a second pass, and every value has a block-averaged error.
Only particles whose centres lie inside ``window`` (lab-axis limits across the other two
axes) are used; the slab cross-section is the window's area, else per axis the periodic box
length or the extent the spheres occupy. This centre selection across the lateral
directions is unbiased for a laterally homogeneous bed.
"""

import math
from dataclasses import dataclass, field

import numpy as np

from granheat.errors import ConfigError, DataError
from granheat.micromechanics.block_statistics import (
    block_error,
    block_slices,
    frame_moments,
    merge_moments,
)
from granheat.micromechanics.contacts import OVERLAP, ContactCriterion, coordination_numbers
from granheat.micromechanics.kinetic_theory import (
    TEMPERATURE_MODES,
    carnahan_starling_g0,
    granular_temperature,
    savage_dai_self_diffusivity,
)
from granheat.micromechanics.slab_volume import binned_solid_volume
from granheat.micromechanics.wall_frame import WallGeometry, checked_window, in_window
from granheat.results import Computation, Result, rows_of
from granheat.trajectory import transit_velocity

# per-particle columns of the moment arrays
_Q = ("vx", "vy", "vz", "e_trans", "e_rot", "coordination", "wx", "wy", "wz")
MAX_COORDINATION = 20

#: Table columns with their units; each has an ``_err`` column beside it.
COLUMNS = {
    "solid_fraction": "-", "v_mean_x": "m/s", "v_mean_y": "m/s", "v_mean_z": "m/s",
    "v_fluct_x": "m/s", "v_fluct_y": "m/s", "v_fluct_z": "m/s", "g0": "-",
    "D_yy": "m2/s", "D_yy_transverse": "m2/s", "D_yy_isotropic": "m2/s",
    "P_center": "-", "E_trans": "J", "E_trans_fluct": "J", "E_trans_fluct_xy": "J",
    "E_rot": "J", "E_rot_fluct": "J",
    "omega_mean_x": "rad/s", "omega_mean_y": "rad/s", "omega_mean_z": "rad/s",
    "coordination": "-", "particles_per_frame": "-",
}


@dataclass(frozen=True)
class FrameSummaries:
    """Per-frame, per-bin accumulators (F frames, B bins, Q per-particle quantities)."""

    time: np.ndarray            # (F,) [s]
    n: np.ndarray               # (F,B) particle counts
    mean: np.ndarray            # (F,B,Q)
    m2: np.ndarray              # (F,B,Q)
    solid_volume: np.ndarray    # (F,B) [m3]
    bin_volume: np.ndarray      # (F,B) [m3]
    n_center: np.ndarray        # (F,B)
    n_wall: np.ndarray          # (F,B)
    coordination_histogram: np.ndarray  # (F, MAX_COORDINATION+1) counts over the window
    flow_velocity: np.ndarray   # (F,) mean flow-axis velocity in the window [m/s]
    transit_velocity: np.ndarray  # (F,) since the previous frame (NaN for the first) [m/s]


@dataclass(frozen=True)
class ProfileResult(Result):
    """Profiles across the wall with block-averaged standard errors (see module docstring).

    The result face of :mod:`granheat.results` (figures in :mod:`granheat.micromechanics.plots`);
    :class:`WallProfiles` makes it.

    Parameters
    ----------
    edges : numpy.ndarray
        Bin edges of the wall distance y, shape (B+1,) [m].
    diameter : float
        Particle diameter D_p [m].
    restitution : float
        Coefficient of restitution e_p [-].
    temperature : str
        The default reading of T for D_yy, "transverse" or "isotropic".
    contacts : ContactCriterion or None
        The contact criterion of the coordination numbers (None: none counted).
    n_blocks : int
        The requested number of blocks.
    frames : FrameSummaries
        The per-frame, per-bin accumulators.
    """

    edges: np.ndarray
    diameter: float
    restitution: float
    temperature: str
    contacts: ContactCriterion | None
    n_blocks: int
    frames: FrameSummaries
    _cache: dict = field(default_factory=dict, repr=False, compare=False)

    @property
    def n_frames(self) -> int:
        return len(self.frames.time)

    @property
    def y(self) -> np.ndarray:
        """Bin centres, distance from the wall [m]."""
        return 0.5 * (self.edges[1:] + self.edges[:-1])

    @property
    def y_dp(self) -> np.ndarray:
        """Bin centres in particle diameters [-]."""
        return self.y / self.diameter

    def _derive(self, frames, bins=None) -> dict:
        """Derived quantities of the frames ``frames`` (index array); per bin, or for the
        union of the bins in ``bins`` (index array) as one bin."""
        f = self.frames
        n, mean, m2 = merge_moments(f.n[frames], f.mean[frames], f.m2[frames], axis=0)
        vol, bvol = f.solid_volume[frames].sum(0), f.bin_volume[frames].sum(0)
        nc, nw = f.n_center[frames].sum(0), f.n_wall[frames].sum(0)
        if bins is not None:
            n, mean, m2 = merge_moments(n[bins], mean[bins], m2[bins], axis=0)
            n, mean, m2 = n[None], mean[None], m2[None]
            vol, bvol = vol[bins].sum(keepdims=True), bvol[bins].sum(keepdims=True)
            nc, nw = nc[bins].sum(keepdims=True), nw[bins].sum(keepdims=True)
        with np.errstate(invalid="ignore", divide="ignore"):
            nu = np.where(bvol > 0, vol / bvol, np.nan)
            safe_n = np.where(n > 0, n, np.nan)
            fluct = np.sqrt(m2[:, :3] / safe_n[:, None])
            avg = np.where(n[:, None] > 0, mean, np.nan)
            p_center = nc / (nc + nw)
        out = {"solid_fraction": nu, "g0": carnahan_starling_g0(nu),
               "P_center": p_center, "E_trans": avg[:, 3], "E_rot": avg[:, 4],
               "coordination": avg[:, 5], "particles_per_frame": n / len(frames)}
        for k, c in enumerate("xyz"):
            out[f"v_mean_{c}"] = avg[:, k]
            out[f"v_fluct_{c}"] = fluct[:, k]
            out[f"omega_mean_{c}"] = avg[:, 6 + k]
        v, w = (avg[:, 3], avg[:, :3], m2[:, :3]), (avg[:, 4], avg[:, 6:], m2[:, 6:])
        out["E_trans_fluct"] = _fluctuation_energy(*v, safe_n)
        out["E_trans_fluct_xy"] = _fluctuation_energy(*v, safe_n, slice(0, 2))
        out["E_rot_fluct"] = _fluctuation_energy(*w, safe_n)
        for mode in TEMPERATURE_MODES:
            out[f"D_yy_{mode}"] = savage_dai_self_diffusivity(
                self.diameter, granular_temperature(fluct, mode), self.restitution, nu)
        out["D_yy"] = out[f"D_yy_{self.temperature}"]
        return out

    def _values_and_errors(self, bins=None):
        everything = np.arange(self.n_frames)
        value = self._derive(everything, bins)
        blocks = [self._derive(s, bins) for s in block_slices(self.n_frames, self.n_blocks)]
        error = {k: block_error([b[k] for b in blocks]) for k in value}
        return value, error

    def _profiles(self):
        if "profiles" not in self._cache:
            self._cache["profiles"] = self._values_and_errors()
        return self._cache["profiles"]

    def value(self, name: str) -> np.ndarray:
        """Profile of a column of :data:`~granheat.micromechanics.profiles.COLUMNS` per bin.

        Parameters
        ----------
        name : str
            The column.

        Returns
        -------
        numpy.ndarray
            Its value per bin, in its unit in :data:`~granheat.micromechanics.profiles.COLUMNS`.
        """
        if name not in COLUMNS:
            raise ConfigError(f"unknown profile {name!r}; known: {', '.join(COLUMNS)}")
        return self._profiles()[0][name]

    def error(self, name: str) -> np.ndarray:
        """Block-averaged standard error of :meth:`value` (NaN with fewer than 2 blocks).

        Parameters
        ----------
        name : str
            The column.

        Returns
        -------
        numpy.ndarray
            Its standard error per bin, in its unit.
        """
        if name not in COLUMNS:
            raise ConfigError(f"unknown profile {name!r}; known: {', '.join(COLUMNS)}")
        return self._profiles()[1][name]

    def layer(self, y_lo: float, y_hi: float) -> dict:
        """All columns for the particles with centres at y_lo <= y < y_hi as one bin (bins whose
        centres fall in the range are merged exactly).

        Parameters
        ----------
        y_lo, y_hi : float
            The layer's limits of the wall distance [m].

        Returns
        -------
        dict
            {name: (value, error)}.
        """
        bins = np.flatnonzero((self.y >= y_lo) & (self.y < y_hi))
        if len(bins) == 0:
            raise ConfigError(f"no bin centre between {y_lo:g} m and {y_hi:g} m")
        value, error = self._values_and_errors(bins)
        return {k: (float(value[k][0]), float(error[k][0])) for k in value}

    def first_layer(self) -> dict:
        """The first layer of wall-adjacent particles, the paper's "y = 0.5 D_p": centres at
        0.25-0.75 D_p from the wall (the ``"paper"`` layout of :mod:`.layers`)."""
        return self.layer(0.25 * self.diameter, 0.75 * self.diameter)

    def bed_velocity(self) -> tuple[float, float]:
        """Bed velocity U [m/s] and its error: the mean transit velocity between successive
        frames (:func:`~granheat.trajectory.transit_velocity`, a time average) where every frame
        has one, else the magnitude of the snapshots' mean flow-axis velocity (one frame, no ids
        or no times). In a soft DEM column that rings elastically the snapshots can be biased:
        the paper channel at 5 mm/s read 5.65 mm/s from 50 snapshots and 5.15 mm/s in
        transit."""
        u = self.frames.transit_velocity[1:]
        if not (len(u) and np.all(np.isfinite(u))):
            u = self.frames.flow_velocity
        blocks = [np.mean(u[s]) for s in block_slices(len(u), self.n_blocks)]
        return float(abs(np.mean(u))), float(block_error(blocks))

    def coordination_distribution(self) -> tuple[np.ndarray, np.ndarray]:
        """Fraction of particles with 0, 1, ... MAX_COORDINATION contacts (time-averaged)."""
        h = self.frames.coordination_histogram.sum(0)
        return np.arange(len(h)), h / max(h.sum(), 1)

    def mean_coordination(self) -> tuple[float, float]:
        """Average coordination number over all particles in the window and its error."""
        h = self.frames.coordination_histogram
        k = np.arange(h.shape[1])

        def avg(rows):
            counts = h[rows].sum(0)
            return float(np.dot(k, counts) / counts.sum()) if counts.sum() else math.nan

        blocks = [avg(s) for s in block_slices(self.n_frames, self.n_blocks)]
        return avg(np.arange(self.n_frames)), float(block_error(blocks))

    def columns(self) -> dict:
        """Tidy columns (arrays, one entry per bin): ``y_m``, ``y_Dp`` and every
        :data:`~granheat.micromechanics.profiles.COLUMNS` entry with ``_err``."""
        out = {"y_m": self.y, "y_Dp": self.y_dp}
        for name in COLUMNS:
            out[name] = self.value(name)
            out[f"{name}_err"] = self.error(name)
        return out

    def table(self) -> list[dict]:
        """:meth:`columns` as rows, one per bin."""
        return rows_of(self.columns())


def _fluctuation_energy(energy_mean, v_mean, m2, n, components=slice(None)):
    """Fluctuating kinetic energy per particle [J] of a bin, 1/2 c sum_k M2_k / N over the
    ``components`` k, where c = 2 <E> / <|v|^2> is the bin's mean mass [kg] (or, for spins,
    moment of inertia [kg m2]) recovered from the mean energy <E> [J] and the moments of v
    (omega): <|v|^2> = |<v>|^2 + sum M2 / N (exact for equal masses). Zero for a bin at
    rest, NaN for an empty one."""
    v2 = np.sum(v_mean**2, axis=1) + np.sum(m2, axis=1) / n
    part = np.sum(m2[:, components], axis=1) / n
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(v2 > 0, energy_mean * part / v2, 0.0 * part)


class WallProfiles(Computation):
    """Profiles across the wall, run over frames (freud/MDAnalysis style).

    ``run(frames)`` returns self, with :attr:`~granheat.results.Computation.result` (a
    :class:`ProfileResult`).

    Parameters
    ----------
    geometry : WallGeometry
        The wall geometry.
    edges : array_like, optional
        Explicit bin edges of y [m]; else ``bin_width`` and ``y_max`` make them.
    bin_width : float, optional
        Bin width [m]; None takes D_p/20.
    y_max : float, optional
        The last edge [m]; None takes half the gap between two folded walls, or the gap.
    diameter : float, optional
        D_p [m]; None takes the mean diameter in the first frame.
    density : float, optional
        Particle density [kg/m3] (3480, Table I).
    restitution : float, optional
        Coefficient of restitution e_p [-] (0.5, Table I).
    temperature : str, optional
        "transverse" or "isotropic" reading of T for D_yy.
    contacts : ContactCriterion, optional
        The contact criterion; None skips the coordination numbers.
    window : dict, optional
        {lab axis: (lo, hi) [m]}: limits on the particle centres across the other axes (the
        measurement section of a DEM channel).
    n_blocks : int, optional
        Number of blocks for the standard errors.

    Raises
    ------
    ConfigError
        If an option is invalid.
    """

    compute_call = "run(frames)"

    def __init__(self, geometry: WallGeometry, edges=None, *, bin_width: float | None = None,
                 y_max: float | None = None, diameter: float | None = None,
                 density: float = 3480.0, restitution: float = 0.5,
                 temperature: str = "transverse",
                 contacts: ContactCriterion | None = OVERLAP,
                 window: dict | None = None, n_blocks: int = 5):
        if temperature not in TEMPERATURE_MODES:
            raise ConfigError(f"temperature {temperature!r}: expected one of "
                              f"{', '.join(TEMPERATURE_MODES)}")
        for name, v in (("bin_width", bin_width), ("y_max", y_max), ("diameter", diameter)):
            if v is not None and not (np.isfinite(v) and v > 0):
                raise ConfigError(f"{name} = {v!r} m must be positive")
        if not (density > 0) or not (0.0 <= restitution <= 1.0) or int(n_blocks) < 1:
            raise ConfigError("density must be positive, restitution in [0, 1], n_blocks >= 1")
        self.geometry = geometry
        self.edges = None if edges is None else np.asarray(edges, float)
        if self.edges is not None and (self.edges.ndim != 1 or len(self.edges) < 2
                                       or np.any(np.diff(self.edges) <= 0)):
            raise ConfigError("edges must be strictly increasing, at least two values [m]")
        self.bin_width, self.y_max, self.diameter = bin_width, y_max, diameter
        self.density, self.restitution = float(density), float(restitution)
        self.temperature, self.contacts = temperature, contacts
        self.window = checked_window(window, geometry)
        self.n_blocks = int(n_blocks)
        self._result = None

    def resolve_edges(self, frame) -> np.ndarray:
        """The bin edges this analysis uses for a run whose first frame is ``frame``.

        Parameters
        ----------
        frame : Frame
            The run's first frame.

        Returns
        -------
        numpy.ndarray
            The bin edges [m].
        """
        return self._prepare(frame)[1]

    def _prepare(self, frame):
        d_p = self.diameter or float(2.0 * np.mean(frame.radii))
        edges = self.edges
        if edges is None:
            y_max = self.y_max or self.geometry.default_y_max
            if not np.isfinite(y_max):
                box = np.asarray(frame.box, float)[:, self.geometry.axis]
                p, n = self.geometry.walls[0]
                y_max = (box[1] - p) if n > 0 else (p - box[0])
            width = self.bin_width or d_p / 20.0
            if width > y_max:
                raise ConfigError(f"bin width {width:g} m exceeds y_max {y_max:g} m")
            # bins of ``width`` from the wall; the last one ends at y_max (narrower if needed)
            edges = np.arange(0.0, y_max, width)
            if y_max - edges[-1] < 1e-9 * width:
                edges = edges[:-1]
            edges = np.append(edges, y_max)
        return d_p, edges

    def _area(self, frame, pos, r) -> float:
        """Slab cross-section [m2]: across each axis parallel to the wall, the window, else
        the box length if periodic, else the extent the spheres occupy (a DEM box is often
        taller than its bed)."""
        box = np.asarray(frame.box, float)
        area = 1.0
        for axis in (self.geometry.lateral_axis, self.geometry.flow_axis):
            if axis in self.window:
                lo, hi = self.window[axis]
            elif frame.periodic[axis] or len(r) == 0:
                lo, hi = box[0, axis], box[1, axis]
            else:
                lo = max(box[0, axis], float(np.min(pos[:, axis] - r)))
                hi = min(box[1, axis], float(np.max(pos[:, axis] + r)))
            area *= hi - lo
        return area

    def _frame(self, frame, edges):
        g = self.geometry
        B = len(edges) - 1
        pos = np.asarray(frame.positions, float)
        keep = in_window(pos, self.window)
        r = np.asarray(frame.radii, float)
        y, normal = g.assign(pos)
        bins = np.searchsorted(edges, y, side="right") - 1
        bins = np.where(keep & (y >= edges[0]) & (y < edges[-1]), bins, -1)
        mass = self.density * 4.0 / 3.0 * np.pi * r**3
        n = frame.n
        if frame.velocities is None:
            v = np.full((n, 3), np.nan)
        else:
            v = g.to_wall_frame(frame.velocities, normal)
        if frame.angular_velocities is None:
            w = np.full((n, 3), np.nan)
        else:
            w = g.to_wall_frame_axial(frame.angular_velocities, normal)
        e_rot = 0.5 * 0.4 * mass * r**2 * np.einsum("ij,ij->i", w, w)
        if self.contacts is None:
            z = np.full(n, np.nan)
            hist = np.zeros(MAX_COORDINATION + 1)
        else:
            z = coordination_numbers(frame, self.contacts).astype(float)
            hist = np.bincount(np.minimum(z[keep].astype(int), MAX_COORDINATION),
                               minlength=MAX_COORDINATION + 1)
        e_trans = 0.5 * mass * np.einsum("ij,ij->i", v, v)
        values = np.column_stack([v, e_trans, e_rot, z, w])
        counts, mean, m2 = frame_moments(bins, values, B)
        walls = (range(len(g.walls)) if (g.fold and len(g.walls) == 2) else [0])
        distances = g.wall_distances(pos)
        solid = sum(binned_solid_volume(distances[k][keep], r[keep], edges) for k in walls)
        bin_volume = np.diff(edges) * self._area(frame, pos[keep], r[keep]) * len(walls)
        inb = bins >= 0
        nc = np.bincount(bins[inb & (v[:, 1] > 0)], minlength=B)
        nw = np.bincount(bins[inb & (v[:, 1] < 0)], minlength=B)
        flow = float(np.mean(v[keep, 2])) if keep.any() else math.nan
        return (float(frame.time), counts, mean, m2, solid, bin_volume, nc, nw, hist, flow)

    def begin(self) -> "WallProfiles":
        """Start a new accumulation (called by :meth:`run`; for one-pass drivers)."""
        self._rows, self._d_p, self._edges_used, self._previous = [], None, None, None
        return self

    def step(self, frame) -> None:
        """Accumulate one frame.

        Parameters
        ----------
        frame : Frame
            A :class:`granheat.trajectory.Frame`, SI.
        """
        if self._edges_used is None:
            self._d_p, self._edges_used = self._prepare(frame)
        row = self._frame(frame, self._edges_used)
        transit = math.nan
        if frame.ids is not None and math.isfinite(frame.time):
            axis = self.geometry.flow_axis
            pos = np.asarray(frame.positions, float)
            box = np.asarray(frame.box, float)
            length = box[1, axis] - box[0, axis] if frame.periodic[axis] else None
            if self._previous is not None and frame.time > self._previous[0]:
                t0, ids0, s0 = self._previous
                transit = transit_velocity(ids0, s0, frame.ids, pos[:, axis],
                                           frame.time - t0, length)
            inside = in_window(pos, self.window)
            self._previous = (float(frame.time), np.asarray(frame.ids)[inside],
                              pos[inside, axis])
        self._rows.append(row + (transit,))

    def finish(self) -> "WallProfiles":
        """Build :attr:`~granheat.results.Computation.result` (a :class:`ProfileResult`) from
        the accumulated frames."""
        if not self._rows:
            raise DataError("WallProfiles: no frames to analyse")
        cols = list(zip(*self._rows, strict=True))
        summaries = FrameSummaries(*(np.array(c) for c in cols))
        self._result = ProfileResult(self._edges_used, self._d_p, self.restitution,
                                      self.temperature, self.contacts, self.n_blocks, summaries)
        self._rows = []
        return self

    def run(self, frames) -> "WallProfiles":
        """Accumulate over frames.

        Parameters
        ----------
        frames : iterable of Frame
            :class:`granheat.trajectory.Frame` objects, SI.

        Returns
        -------
        WallProfiles
            self, with :attr:`~granheat.results.Computation.result`.
        """
        self.begin()
        for frame in frames:
            self.step(frame)
        return self.finish()
