"""Transverse self-diffusivity measured from particle displacements (beyond the paper).

For each bin of the starting wall distance y0, the mean-square wall-normal displacement
MSD(tau) = <(s_k(t0 + tau) - s_k(t0))^2> of the particles that start in that bin (and in
the ``window``, the measurement section of a channel), over time
origins t0 every ``origin_stride`` frames and lags 1..``max_lag`` frames. Particles are
matched by id; particles missing at the later frame (left the window or the run) are
skipped. The wall-normal axis carries walls, so it is never periodic and positions need no
unwrapping. D_yy is half the least-squares slope of MSD against tau (with an intercept, so a
short ballistic start biases it little) over the lags from ``fit_from`` to ``max_lag``:
MSD = 2 D_yy tau + c in the diffusive regime (Einstein). Its standard error is the spread of
the per-origin slopes over sqrt(origins); with origins at least ``max_lag`` frames apart the
windows do not overlap.
"""

import numpy as np

from granheat.errors import ConfigError, DataError
from granheat.micromechanics.profiles import NotRunError
from granheat.micromechanics.wall_frame import WallGeometry, checked_window, in_window


class TransverseMSD:
    """MSD-based D_yy per bin of starting distance from the wall.

    ``geometry`` a :class:`WallGeometry`; ``edges`` (B+1,) [m] of the starting distance y0;
    ``max_lag`` the longest lag [frames]; ``origin_stride`` frames between time origins
    (default ``max_lag``: independent windows); ``fit_from`` first lag used in the fit
    [frames] (default 1); ``window`` {lab axis: (lo, hi) [m]}: only the particles whose
    centres are inside it at a time origin are followed (the measurement section of a DEM
    channel, as in :class:`~granheat.micromechanics.profiles.WallProfiles`).
    """

    def __init__(self, geometry: WallGeometry, edges, *, max_lag: int = 10,
                 origin_stride: int | None = None, fit_from: int = 1,
                 window: dict | None = None):
        self.geometry = geometry
        self.window = checked_window(window, geometry)
        self.edges = np.asarray(edges, float)
        if self.edges.ndim != 1 or len(self.edges) < 2 or np.any(np.diff(self.edges) <= 0):
            raise ConfigError("edges must be strictly increasing, at least two values [m]")
        if max_lag < 1 or not 1 <= fit_from <= max_lag:
            raise ConfigError(f"need max_lag >= 1 and 1 <= fit_from <= max_lag, got "
                              f"max_lag={max_lag}, fit_from={fit_from}")
        self.max_lag, self.fit_from = int(max_lag), int(fit_from)
        self.origin_stride = int(origin_stride or max_lag)
        if self.origin_stride < 1:
            raise ConfigError("origin_stride must be at least 1 frame")
        self._result = None

    def begin(self) -> "TransverseMSD":
        """Start a new accumulation (called by :meth:`run`; for one-pass drivers)."""
        self._active, self._sums, self._counts, self._lags = [], [], [], []
        self._index = 0
        return self

    def step(self, frame) -> None:
        """Accumulate one frame (needs ids and a finite time)."""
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
        """Build :attr:`results` from the complete time origins."""
        complete = [i for i in range(len(self._sums)) if np.all(np.isfinite(self._lags[i]))]
        if not complete:
            raise DataError(f"TransverseMSD: need at least {self.max_lag + 1} frames for lags "
                            f"up to {self.max_lag} frames, got {self._index}")
        self._result = MSDResult(self.edges, np.array([self._lags[i] for i in complete]),
                                 np.array([self._sums[i] for i in complete]),
                                 np.array([self._counts[i] for i in complete]), self.fit_from)
        return self

    def run(self, frames) -> "TransverseMSD":
        """Accumulate displacements over ``frames`` (needs ids and times). Returns self."""
        self.begin()
        for frame in frames:
            self.step(frame)
        return self.finish()

    @property
    def results(self) -> "MSDResult":
        """The :class:`MSDResult`; raises before :meth:`run`."""
        if self._result is None:
            raise NotRunError("TransverseMSD: no results yet; call run(frames) first")
        return self._result


class MSDResult:
    """Per-origin MSD sums: ``lags`` (O,L) [s], ``sums`` (O,L,B) [m2], ``counts`` (O,L,B)."""

    def __init__(self, edges, lags, sums, counts, fit_from):
        self.edges, self.lags, self.sums, self.counts = edges, lags, sums, counts
        self.fit_from = fit_from

    @property
    def y(self) -> np.ndarray:
        """Bin centres of the starting distance [m]."""
        return 0.5 * (self.edges[1:] + self.edges[:-1])

    @property
    def tau(self) -> np.ndarray:
        """Lag times, averaged over origins (L,) [s]."""
        return self.lags.mean(axis=0)

    def msd(self) -> np.ndarray:
        """MSD(tau) per bin (L,B) [m2], all origins pooled (NaN where no particle)."""
        with np.errstate(invalid="ignore", divide="ignore"):
            return self.sums.sum(0) / self.counts.sum(0)

    def _slope(self, tau, msd):
        sel = slice(self.fit_from - 1, None)
        t = tau[sel]
        m = msd[sel]
        if len(t) < 2:   # one lag: line through the origin
            return m[0] / t[0] / 2.0
        tc = t - t.mean()
        return np.sum(tc[:, None] * (m - m.mean(axis=0)), axis=0) / np.sum(tc**2) / 2.0

    def layer_diffusivity(self, y_lo: float, y_hi: float) -> tuple[float, float]:
        """D_yy [m2/s] and its error for the particles starting at y_lo <= y0 < y_hi [m]
        (bins whose centres fall in the range, pooled exactly)."""
        bins = np.flatnonzero((self.y >= y_lo) & (self.y < y_hi))
        if len(bins) == 0:
            raise ConfigError(f"no MSD bin centre between {y_lo:g} m and {y_hi:g} m")
        d, err = self._diffusivity(self.sums[:, :, bins].sum(2, keepdims=True),
                                   self.counts[:, :, bins].sum(2, keepdims=True))
        return float(d[0]), float(err[0])

    def diffusivity(self) -> tuple[np.ndarray, np.ndarray]:
        """D_yy per bin [m2/s] from the pooled MSD and its standard error [m2/s] from the
        per-origin slopes (NaN with fewer than two origins)."""
        return self._diffusivity(self.sums, self.counts)

    def _diffusivity(self, sums, counts):
        with np.errstate(invalid="ignore", divide="ignore"):
            d = self._slope(self.tau, sums.sum(0) / counts.sum(0))
            per = np.array([self._slope(self.lags[o], sums[o] / counts[o])
                            for o in range(len(self.lags))])
        if len(per) < 2:
            return d, np.full_like(d, np.nan)
        good = np.isfinite(per)
        n = good.sum(0)
        x = np.where(good, per, 0.0)
        with np.errstate(invalid="ignore", divide="ignore"):
            mean = x.sum(0) / n
            var = np.sum(np.where(good, (x - mean) ** 2, 0.0), axis=0) / (n - 1)
            err = np.sqrt(var / n)
        return d, np.where(n >= 2, err, np.nan)
