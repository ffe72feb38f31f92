"""What granheat's figures share: the axis range of a quantity that takes one value."""

import numpy as np


def span_from_zero(ax, values, axis: str = "x", *, at_least: float = 1.0) -> None:
    """Give ``axis`` ("x" or "y") of ``ax`` a range from 0 to 1.5 times the value (with
    matplotlib's 5 % margins) when every finite one of ``values`` (in the axis's units) is
    the same: a study with one velocity or one temperature. Without this matplotlib shows a
    few per cent around the lone value, an axis with no scale to read. A value below
    ``at_least`` in size (a bed at rest, measured at 0.001 mm/s) spans 0 to ``at_least``.
    Other ``values`` leave the axis as it is."""
    v = np.asarray(values, float).ravel()
    v = v[np.isfinite(v)]
    if v.size == 0 or np.ptp(v) > 1e-9 * np.max(np.abs(v)):
        return
    top = 1.5 * v[0] if abs(1.5 * v[0]) >= at_least else at_least
    lo, hi = min(0.0, top), max(0.0, top)
    pad = 0.05 * (hi - lo)
    (ax.set_xlim if axis == "x" else ax.set_ylim)(lo - pad, hi + pad)
