"""Figures of a rating and of the sensitivity study.

Each function takes a result and an optional axes and returns the axes (without one, on a
new :class:`matplotlib.figure.Figure`, outside pyplot); save with
:func:`granheat.outputs.save_figure`.
"""

import numpy as np
from matplotlib.figure import Figure

from granheat.hx.channel import Rating
from granheat.hx.correlations import (
    penetration_local_h,
    sullivan_sabersky_mean_h,
)
from granheat.hx.sensitivity import Sensitivity
from granheat.materials import air


def _axes(ax):
    if ax is None:
        ax = Figure(figsize=(5.5, 4.0)).subplots()
    return ax


def plot_heat_transfer_coefficient(rating: Rating, ax=None):
    """Local h(x) of the rating with the penetration model, 1/R_NW and the fully developed
    value for reference; x on a log axis (the entry region is where the models differ).

    Parameters
    ----------
    rating : Rating
        The rating.
    ax : matplotlib.axes.Axes, optional
        Where to draw; None draws on a new figure.

    Returns
    -------
    matplotlib.axes.Axes
        The axes drawn on.
    """
    ax = _axes(ax)
    d = rating.design
    x = rating.x[1:]
    ax.loglog(x, rating.h_local[1:], "k-", label=f"slug flow + R_NW ({rating.method})")
    t = x / d.velocity
    k = rating.design.bed.k(rating.bulk_temperature[1:], d.velocity)
    rho_c = d.bed.density * d.bed.c(rating.bulk_temperature[1:])
    ax.loglog(x, penetration_local_h(t, k, rho_c), "b--", label="penetration, R_NW = 0")
    r0 = rating.extra.get("resistance_inlet") or 0.0
    if r0 > 0:
        ax.axhline(1.0 / r0, color="r", ls=":", label="1/R_NW")
    ax.axhline(rating.extra["fully_developed_h"], color="g", ls="-.", label="fully developed")
    ax.set_xlabel("distance from inlet x [m]")
    ax.set_ylabel("local wall-to-bed h [W m$^{-2}$ K$^{-1}$]")
    ax.legend(fontsize=8)
    return ax


def plot_temperature(rating: Rating, ax=None):
    """Bulk and wall temperature along the channel [degC].

    Parameters
    ----------
    rating : Rating
        The rating.
    ax : matplotlib.axes.Axes, optional
        Where to draw; None draws on a new figure.

    Returns
    -------
    matplotlib.axes.Axes
        The axes drawn on.
    """
    ax = _axes(ax)
    ax.plot(rating.x, rating.bulk_temperature - 273.15, "k-", label="bulk $T_b$")
    finite = np.isfinite(rating.wall_temperature)
    ax.plot(rating.x[finite], rating.wall_temperature[finite] - 273.15, "r--",
            label="wall $T_w$")
    ax.set_xlabel("distance from inlet x [m]")
    ax.set_ylabel("temperature [°C]")
    ax.legend(fontsize=8)
    return ax


def plot_sensitivity(result: Sensitivity, axes=None):
    """Two panels: (a) h(x) for each gap at k_eff x 1, with Sullivan & Sabersky's mean
    coefficient; (b) against the k_eff factor per gap: the maximum wall temperature (wall
    flux), the length needed (a target given) or the mean h.

    Parameters
    ----------
    result : Sensitivity
        The sensitivity study.
    axes : sequence of matplotlib.axes.Axes, optional
        The two axes; None draws on a new figure.

    Returns
    -------
    numpy.ndarray of matplotlib.axes.Axes
        The two axes.
    """
    if axes is None:
        axes = Figure(figsize=(10, 4)).subplots(1, 2)
    ax_h, ax_k = axes
    labels = list(dict.fromkeys(c.label for c in result.cases))
    for label in labels:
        base = next(c for c in result.cases if c.label == label and c.k_factor == 1.0)
        r = base.rating
        ax_h.loglog(r.x[1:], r.h_local[1:], label=f"{label} ({base.d_air * 1e6:.1f} µm)")
        cases = sorted((c for c in result.cases if c.label == label), key=lambda c: c.k_factor)
        factors = [c.k_factor for c in cases]
        ax_k.plot(factors, [_panel_b_value(result, c) for c in cases], "o-", label=label)
    first = result.cases[0].rating
    d = first.design
    t = first.x[1:] / d.velocity
    t_mean = 0.5 * (first.bulk_temperature[0] + first.bulk_temperature[-1])
    k = d.bed.k(t_mean, d.velocity)
    rho_c = d.bed.density * d.bed.c(t_mean)
    ax_h.loglog(first.x[1:], sullivan_sabersky_mean_h(t, k, rho_c, air.conductivity(t_mean),
                                                      d.bed.particle_diameter),
                "k:", label="Sullivan-Sabersky mean h(L = x)")
    ax_h.set_xlabel("distance from inlet x [m]")
    ax_h.set_ylabel("local h [W m$^{-2}$ K$^{-1}$]")
    ax_h.set_title("(a) near-wall gap")
    ax_h.legend(fontsize=7)
    ax_k.set_xlabel("k$_{eff}$ / k$_{eff}$(given)")
    if d.wall.condition == "flux":
        ax_k.set_ylabel("maximum wall temperature [°C]")
    elif result.target is not None:
        ax_k.set_ylabel(f"length for T_out = {result.target - 273.15:.0f} °C [m]")
    else:
        ax_k.set_ylabel("mean h [W m$^{-2}$ K$^{-1}$]")
    ax_k.set_title("(b) bed conductivity")
    ax_k.legend(fontsize=7)
    return axes


def _panel_b_value(result: Sensitivity, case) -> float:
    """What a designer trades: the wall temperature at a given flux, else the length for the
    target, else the mean h."""
    if case.rating.design.wall.condition == "flux":
        return float(np.max(case.rating.wall_temperature)) - 273.15
    if result.target is not None:
        return case.length
    return case.rating.h_mean
