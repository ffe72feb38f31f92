"""Exact volume of spheres inside plane slabs: the solid fraction across a wall (Fig. 3d).

Counting sphere centres per bin is wrong at the wall (a sphere touching the wall has half its
volume in the first radius) and for bins narrower than a diameter. Here each sphere's volume
between two parallel planes is integrated in closed form: with u the distance from the centre
along the normal, the cross-section is pi (R^2 - u^2), so the volume between u = a and u = b
(|a|, |b| clipped to R) is F(b) - F(a), F(u) = pi (R^2 u - u^3/3), a difference of two
spherical caps.
"""

import numpy as np

from granheat.errors import DataError


def _cap_primitive(u, radius):
    """F(u) = pi (R^2 u - u^3 / 3) with u clipped to [-R, R] [m3]."""
    u = np.minimum(np.maximum(u, -radius), radius)
    return np.pi * u * (radius * radius - u * u / 3.0)


def sphere_slab_volume(centre, radius, lo, hi):
    """Volume of a sphere inside the slab lo <= s <= hi; exact (no quadrature).

    All arguments broadcast.

    Parameters
    ----------
    centre : float or array_like
        The sphere centre's coordinate s along the slab normal [m].
    radius : float or array_like
        The sphere's radius [m].
    lo, hi : float or array_like
        The slab's faces, lo < hi [m].

    Returns
    -------
    float or numpy.ndarray
        The volume inside the slab [m3].
    """
    centre = np.asarray(centre, float)
    radius = np.asarray(radius, float)
    return _cap_primitive(np.asarray(hi, float) - centre, radius) - _cap_primitive(
        np.asarray(lo, float) - centre, radius)


def binned_solid_volume(centre, radius, edges, *, chunk: int = 50_000) -> np.ndarray:
    """Total sphere volume in each bin between consecutive edges.

    Each sphere only visits the bins it spans (searchsorted on the edges), so the cost is
    O(N * bins per diameter), not O(N * B); edges need not be uniform.

    Parameters
    ----------
    centre : array_like
        Centre coordinates along the bin axis, shape (N,) [m].
    radius : array_like
        Radii, shape (N,) [m].
    edges : array_like
        Bin edges, shape (B+1,) [m].
    chunk : int, optional
        Spheres handled at once (bounds the memory).

    Returns
    -------
    numpy.ndarray
        Solid volume in each bin, shape (B,) [m3].
    """
    edges = np.asarray(edges, float)
    centre = np.asarray(centre, float)
    radius = np.broadcast_to(np.asarray(radius, float), centre.shape)
    if edges.ndim != 1 or len(edges) < 2 or np.any(np.diff(edges) <= 0.0):
        raise DataError("bin edges must be a strictly increasing 1-D array of at least 2 values")
    n_bins = len(edges) - 1
    total = np.zeros(n_bins)
    for start in range(0, len(centre), chunk):
        c = centre[start:start + chunk, None]
        r = radius[start:start + chunk, None]
        first = np.clip(np.searchsorted(edges, c[:, 0] - r[:, 0], side="right") - 1, 0,
                        n_bins - 1)
        last = np.clip(np.searchsorted(edges, c[:, 0] + r[:, 0], side="left") - 1, 0,
                       n_bins - 1)
        span = int(np.max(last - first, initial=0)) + 1
        # F at the span + 1 edges around each sphere; clipped edges repeat, adding nothing
        index = first[:, None] + np.arange(span + 1)[None, :]
        v = np.diff(_cap_primitive(edges[np.minimum(index, n_bins)] - c, r), axis=1)
        bins = np.minimum(index[:, :-1], n_bins - 1)
        total += np.bincount(bins.ravel(), v.ravel(), minlength=n_bins)
    return total
