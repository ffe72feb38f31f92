"""Transverse self-diffusivity measured from particle displacements (beyond the paper).

For each bin of the starting wall distance y0, the mean-square wall-normal displacement
MSD(tau) = <(s_k(t0 + tau) - s_k(t0))^2> of the particles that start in that bin (and in
the ``window``, the measurement section of a channel), over time origins t0 at every
``origin_stride``-th frame (default every frame) and lags 1..``max_lag`` frames. Particles
are matched by id; particles missing at the later frame (left the window or the run) are
skipped. The wall-normal axis carries walls, so it is never periodic and positions need no
unwrapping.

Eq. 6 of the paper asks for the transverse spreading during the time a particle takes to
pass one diameter, tau = D_p / U. The diffusivity is therefore read *at that lag*,
D_yy(tau) = MSD(tau) / (2 tau) (Einstein;
:meth:`~granheat.micromechanics.MSDResult.diffusivity_at`), so that L_D = sqrt(D_yy tau) =
sqrt(MSD(tau) / 2) is the measured spreading itself. The MSD is interpolated linearly between
the two lags that bracket tau. A slope fitted over lags much longer than tau would measure
something else: the first layer's coordinate is confined between the wall and the second layer,
so its MSD bends over (caged motion) and a long-lag slope underestimates the spreading during tau.

The standard error comes from blocks of contiguous time origins: the origins are split
into up to ``n_blocks`` groups each spanning at least tau, D_yy(tau) is computed in each
group, and the error is their standard deviation over sqrt(groups). Groups shorter than
tau would share most of their displacements; this keeps them nearly independent.
"""

import math
import warnings
from dataclasses import dataclass

import numpy as np

from granheat.errors import ConfigError, DataError
from granheat.micromechanics.wall_frame import WallGeometry, checked_window, in_window
from granheat.results import Computation, Result


class TransverseMSD(Computation):
    """Wall-normal MSD per bin of starting distance from the wall.

    ``run(frames)`` returns self, with :attr:`~granheat.results.Computation.result` (an
    :class:`MSDResult`).

    Parameters
    ----------
    geometry : WallGeometry
        The wall geometry.
    edges : array_like
        Bin edges of the starting distance y0, shape (B+1,) [m], increasing.
    max_lag : int, optional
        The longest lag [frames].
    origin_stride : int, optional
        Frames between time origins; 1 makes every frame an origin.
    window : dict, optional
        {lab axis: (lo, hi) [m]}: only the particles whose centres are inside it at a time
        origin are followed (the measurement section of a DEM channel, as in
        :class:`~granheat.micromechanics.profiles.WallProfiles`).

    Raises
    ------
    ConfigError
        If the edges, ``max_lag`` or ``origin_stride`` are invalid.
    """

    compute_call = "run(frames)"

    def __init__(self, geometry: WallGeometry, edges, *, max_lag: int = 10,
                 origin_stride: int = 1, window: dict | None = None):
        self.geometry = geometry
        self.window = checked_window(window, geometry)
        self.edges = np.asarray(edges, float)
        if self.edges.ndim != 1 or len(self.edges) < 2 or np.any(np.diff(self.edges) <= 0):
            raise ConfigError("edges must be strictly increasing, at least two values [m]")
        if max_lag < 1:
            raise ConfigError(f"need max_lag >= 1 frame, got {max_lag}")
        if origin_stride < 1:
            raise ConfigError("origin_stride must be at least 1 frame")
        self.max_lag, self.origin_stride = int(max_lag), int(origin_stride)
        self._result = None

    def begin(self) -> "TransverseMSD":
        """Start a new accumulation (called by :meth:`run`; for one-pass drivers)."""
        self._active, self._sums, self._counts, self._lags = [], [], [], []
        self._index = 0
        return self

    def step(self, frame) -> None:
        """Accumulate one frame (it needs ids and a finite time).

        Parameters
        ----------
        frame : Frame
            The frame, SI.
        """
        B, L = len(self.edges) - 1, self.max_lag
        index = self._index
        self._index += 1
        t = float(frame.time)
        if not np.isfinite(t):
            raise DataError(f"frame at step {frame.step}: time unknown; the MSD needs frame "
                            "times (give the DEM time step for a dump)")
        ids = np.asarray(frame.ids)
        order = np.argsort(ids, kind="stable")
        ids_sorted = ids[order]
        s = np.asarray(frame.positions, float)[order, self.geometry.axis]
        for o_index, t0, o_ids, o_s, o_bin, row in self._active:
            k = index - o_index
            pos = np.minimum(np.searchsorted(ids_sorted, o_ids), len(ids_sorted) - 1)
            found = ids_sorted[pos] == o_ids
            d2 = (s[pos[found]] - o_s[found]) ** 2
            b = o_bin[found]
            self._sums[row][k - 1] += np.bincount(b, d2, minlength=B)
            self._counts[row][k - 1] += np.bincount(b, minlength=B)
            self._lags[row][k - 1] = t - t0
        self._active = [o for o in self._active if index - o[0] < L]
        if index % self.origin_stride == 0:
            positions = np.asarray(frame.positions, float)[order]
            y, _ = self.geometry.assign(positions)
            inside = (y >= self.edges[0]) & (y < self.edges[-1]) & in_window(positions,
                                                                             self.window)
            b = np.searchsorted(self.edges, y[inside], side="right") - 1
            self._active.append((index, t, ids_sorted[inside], s[inside], b, len(self._sums)))
            self._sums.append(np.zeros((L, B)))
            self._counts.append(np.zeros((L, B)))
            self._lags.append(np.full(L, np.nan))

    def finish(self) -> "TransverseMSD":
        """Build :attr:`~granheat.results.Computation.result` (an :class:`MSDResult`) from every
        time origin that reached at least one lag (an origin near the end of the frames
        contributes its shorter lags only)."""
        reached = [i for i in range(len(self._sums)) if np.isfinite(self._lags[i][0])]
        if not reached:
            raise DataError(f"TransverseMSD: need at least 2 frames, got {self._index}")
        self._result = MSDResult(self.edges, np.array([self._lags[i] for i in reached]),
                                 np.array([self._sums[i] for i in reached]),
                                 np.array([self._counts[i] for i in reached]))
        return self

    def run(self, frames) -> "TransverseMSD":
        """Accumulate displacements over frames (they need ids and times).

        Parameters
        ----------
        frames : iterable of Frame
            The frames, SI, in time order.

        Returns
        -------
        TransverseMSD
            self, with :attr:`~granheat.results.Computation.result`.
        """
        self.begin()
        for frame in frames:
            self.step(frame)
        return self.finish()

@dataclass(frozen=True, eq=False)
class MSDResult(Result):
    """Per-origin MSD sums for O time origins in frame order; the result face of
    :mod:`granheat.results`.

    Parameters
    ----------
    edges : numpy.ndarray
        Bin edges of the starting distance, shape (B+1,) [m].
    lags : numpy.ndarray
        Lags, shape (O, L) [s]; NaN where an origin did not reach the lag.
    sums : numpy.ndarray
        Sums of the squared wall-normal displacements, shape (O, L, B) [m2].
    counts : numpy.ndarray
        Number of particles in each sum, shape (O, L, B).
    """

    edges: np.ndarray
    lags: np.ndarray
    sums: np.ndarray
    counts: np.ndarray

    def table(self) -> list[dict]:
        """One row per lag and starting bin: ``tau_s``, ``y_m``, ``msd_m2`` (all origins
        pooled)."""
        msd = self.msd()
        return [{"tau_s": float(t), "y_m": float(y), "msd_m2": float(msd[k, b])}
                for k, t in enumerate(self.tau) for b, y in enumerate(self.y)]

    @property
    def y(self) -> np.ndarray:
        """Bin centres of the starting distance [m]."""
        return 0.5 * (self.edges[1:] + self.edges[:-1])

    @property
    def tau(self) -> np.ndarray:
        """Lag times, averaged over the origins that reached them (L,) [s]."""
        with np.errstate(invalid="ignore"), warnings.catch_warnings():
            warnings.simplefilter("ignore", RuntimeWarning)
            return np.nanmean(self.lags, axis=0)

    def msd(self) -> np.ndarray:
        """MSD(tau) per bin (L,B) [m2], all origins pooled (NaN where no particle)."""
        with np.errstate(invalid="ignore", divide="ignore"):
            return self.sums.sum(0) / self.counts.sum(0)

    def reach(self, tau: float) -> str | None:
        """Why D_yy cannot be read at a lag from these frames, or None if it can: the lag must
        lie within the measured lags.

        Parameters
        ----------
        tau : float
            The lag [s].

        Returns
        -------
        str or None
            The reason, or None.
        """
        lags = self.tau
        if not (math.isfinite(tau) and tau > 0):
            return f"no time scale D_p/U (tau = {tau:g} s)"
        if tau < lags[0] * (1 - 1e-9):
            return (f"frames {lags[0] * 1e3:.3g} ms apart, coarser than D_p/U = "
                    f"{tau * 1e3:.3g} ms (write a fine-frame tail)")
        if tau > np.nanmax(lags) * (1 + 1e-9):
            return (f"the frames span {np.nanmax(lags) * 1e3:.3g} ms of lag, less than D_p/U "
                    f"= {tau * 1e3:.3g} ms")
        return None

    def _at(self, tau, sums, counts, lags):
        """D_yy(tau) = MSD(tau)/(2 tau) per bin from pooled ``sums``/``counts`` (L,B) at
        mean ``lags`` (L,), interpolated linearly in the lag."""
        with np.errstate(invalid="ignore", divide="ignore"):
            msd = sums / counts
        out = np.full(msd.shape[1], np.nan)
        for b in range(msd.shape[1]):
            good = np.isfinite(msd[:, b]) & np.isfinite(lags)
            t = lags[good]
            if good.sum() and t[0] * (1 - 1e-9) <= tau <= t[-1] * (1 + 1e-9):
                out[b] = np.interp(tau, t, msd[good, b]) / (2.0 * tau)
        return out

    def diffusivity_at(self, tau: float, n_blocks: int = 5, bins=None):
        """D_yy(tau) = MSD(tau) / (2 tau) per bin, or pooled over ``bins``, with its standard
        error from up to ``n_blocks`` blocks of contiguous origins, each spanning at least
        ``tau`` (NaN with fewer than two); NaN everywhere when :meth:`reach` gives a reason.

        Parameters
        ----------
        tau : float
            The lag [s].
        n_blocks : int, optional
            Blocks of origins at most.
        bins : array_like of int, optional
            Bins pooled exactly into one value; None gives one value per bin.

        Returns
        -------
        diffusivity : numpy.ndarray
            D_yy [m2/s].
        error : numpy.ndarray
            Its standard error [m2/s].
        """
        sums, counts = self.sums, self.counts
        if bins is not None:
            sums = sums[:, :, bins].sum(2, keepdims=True)
            counts = counts[:, :, bins].sum(2, keepdims=True)
        if self.reach(tau) is not None:
            nan = np.full(sums.shape[2], np.nan)
            return nan, nan.copy()
        d = self._at(tau, sums.sum(0), counts.sum(0), self.tau)
        # origins are frames; their spacing is the first lag
        span = self.lags.shape[0] * float(self.tau[0])
        k = int(min(n_blocks, span // tau)) if tau > 0 else 0
        if k < 2:
            return d, np.full_like(d, np.nan)
        with np.errstate(invalid="ignore"), warnings.catch_warnings():
            warnings.simplefilter("ignore", RuntimeWarning)   # lags no origin of a block reached
            per = np.array([self._at(tau, sums[g].sum(0), counts[g].sum(0),
                                     np.nanmean(self.lags[g], axis=0))
                            for g in np.array_split(np.arange(self.lags.shape[0]), k)])
        good = np.isfinite(per)
        n = good.sum(0)
        x = np.where(good, per, 0.0)
        with np.errstate(invalid="ignore", divide="ignore"):
            mean = x.sum(0) / n
            var = np.sum(np.where(good, (x - mean) ** 2, 0.0), axis=0) / (n - 1)
            err = np.sqrt(var / n)
        return d, np.where(n >= 2, err, np.nan)

    def layer_diffusivity_at(self, tau: float, y_lo: float, y_hi: float,
                             n_blocks: int = 5) -> tuple[float, float]:
        """D_yy(tau) and its error for the particles starting at y_lo <= y0 < y_hi (bins whose
        centres fall in the range, pooled exactly).

        Parameters
        ----------
        tau : float
            The lag [s].
        y_lo, y_hi : float
            The layer's limits of the starting distance [m].
        n_blocks : int, optional
            Blocks of origins at most.

        Returns
        -------
        tuple of float
            D_yy and its standard error [m2/s].
        """
        bins = np.flatnonzero((self.y >= y_lo) & (self.y < y_hi))
        if len(bins) == 0:
            raise ConfigError(f"no MSD bin centre between {y_lo:g} m and {y_hi:g} m")
        d, err = self.diffusivity_at(tau, n_blocks, bins)
        return float(d[0]), float(err[0])
