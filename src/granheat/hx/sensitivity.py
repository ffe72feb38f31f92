"""What the paper's finding means for equipment: sensitivity to D_air and k_eff.

The paper measures D_air = 20.5 um (stationary) and about 31 um (flowing) for HSP 40/70 and a
14-26 % lower k_eff when flowing. :func:`~granheat.hx.sensitivity.sensitivity` rates one design
for a set of gap thicknesses (by default: no gap, stationary, flowing, and Sullivan & Sabersky's
0.085 D_p) and of k_eff scale factors, and, given a target outlet temperature, sizes the channel
length for each, so that the engineering consequence (h, T_out, length) is read off directly.
"""

from dataclasses import dataclass, replace

import numpy as np

from granheat.errors import ConfigError
from granheat.hx.channel import Design, NearWall, Rating, rate
from granheat.hx.correlations import SULLIVAN_SABERSKY_CHI
from granheat.hx.sizing import size
from granheat.materials import PropertyTable
from granheat.results import Result


@dataclass(frozen=True)
class SensitivityCase:
    """One variant of a sensitivity study.

    Parameters
    ----------
    label : str
        The variant's label.
    d_air : float
        Gas gap D_air [m].
    k_factor : float
        Scale of k_eff [-].
    rating : Rating
        Its rating.
    length : float or None
        The length needed for the target [m], when a target was given.
    """

    label: str
    d_air: float
    k_factor: float
    rating: Rating
    length: float | None


@dataclass(frozen=True)
class Sensitivity(Result):
    """All variants of :func:`~granheat.hx.sensitivity.sensitivity`. The result face of
    :mod:`granheat.results`; the figure is :func:`granheat.hx.plot_sensitivity`.

    Parameters
    ----------
    cases : tuple of SensitivityCase
        The variants.
    target : float or None
        The target outlet temperature [K], or None.
    """

    cases: tuple[SensitivityCase, ...]
    target: float | None

    def table(self) -> list[dict]:
        """One row per case: gap [um], k factor, h_mean [W/m2/K], T_out and max T_w [K],
        length [m]."""
        return [{"label": c.label, "d_air_um": c.d_air * 1e6, "k_factor": c.k_factor,
                 "h_mean_W_m2K": c.rating.h_mean, "outlet_temperature_K":
                 c.rating.outlet_temperature, "max_wall_temperature_K":
                 float(np.max(c.rating.wall_temperature)), "length_m": c.length}
                for c in self.cases]

    def report(self) -> str:
        """The :meth:`table` as text (temperatures in degC)."""
        lines = ["granheat hx sensitivity to D_air and k_eff",
                 f"{'case':<22}{'D_air um':>9}{'k x':>6}{'h_mean':>10}{'T_out C':>10}"
                 f"{'T_w,max C':>10}{'length m':>10}"]
        for row in self.table():
            length = f"{row['length_m']:.4g}" if row["length_m"] is not None else "-"
            lines.append(f"{row['label']:<22}{row['d_air_um']:>9.1f}{row['k_factor']:>6.2f}"
                         f"{row['h_mean_W_m2K']:>10.4g}"
                         f"{row['outlet_temperature_K'] - 273.15:>10.2f}"
                         f"{row['max_wall_temperature_K'] - 273.15:>10.2f}{length:>10}")
        return "\n".join(lines)


def default_gaps(design: Design, stationary: float, flowing: float) -> dict:
    """Gap thicknesses: none, the paper's stationary and flowing values, and 0.085 D_p.

    Parameters
    ----------
    design : Design
        The design (its bed gives D_p).
    stationary : float
        The paper's stationary D_air [m].
    flowing : float
        The paper's flowing D_air [m].

    Returns
    -------
    dict
        {label: D_air [m]}.
    """
    return {"no gap": 0.0, "stationary D_air": stationary, "flowing D_air": flowing,
            "Sullivan-Sabersky": SULLIVAN_SABERSKY_CHI * design.bed.particle_diameter}


def scaled_conductivity(design: Design, factor: float) -> Design:
    """``design`` with k_eff(T) multiplied by ``factor`` [-]."""
    if not factor > 0:
        raise ConfigError(f"k_eff factor must be positive, got {factor!r}")
    table = design.bed.conductivity
    scaled = PropertyTable(table.name, table.unit, table.temperatures,
                           tuple(v * factor for v in table.values))
    return replace(design, bed=replace(design.bed, conductivity=scaled))


def sensitivity(design: Design, gaps: dict, k_factors=(0.8, 1.0, 1.2), *,
                target: float | None = None, method: str = "series",
                points: int = 101, progress=None) -> Sensitivity:
    """Rate (and size, given ``target`` [K]) ``design`` for each gap in ``gaps`` (label ->
    D_air [m]) at k_eff x 1, and for each factor in ``k_factors`` [-] at every gap.
    ``progress(done, total)`` is called after each case (e.g. to advance a progress bar)."""
    if not gaps:
        raise ConfigError("sensitivity: give at least one gap thickness")
    cases = []
    factors = sorted(set(float(f) for f in k_factors) | {1.0})
    total = len(gaps) * len(factors)
    for label, gap in gaps.items():
        for factor in factors:
            variant = scaled_conductivity(
                replace(design, near_wall=NearWall(gap=gap,
                                                   pressure=design.near_wall.pressure)), factor)
            rating = rate(variant, method=method, points=points)
            length = None
            if target is not None:
                length = size(variant, outlet_temperature=target, solve_for="length",
                              method=method, points=points).length
            cases.append(SensitivityCase(label, float(gap), factor, rating, length))
            if progress is not None:
                progress(len(cases), total)
    return Sensitivity(tuple(cases), target)


def relative_change(result: Sensitivity, quantity: str, label: str, reference: str) -> float:
    """(value(label) - value(reference)) / value(reference) at k factor 1 for ``quantity``
    "h_mean", "length" or "outlet_rise" [-]."""
    def value(name):
        for case in result.cases:
            if case.label == name and case.k_factor == 1.0:
                if quantity == "h_mean":
                    return case.rating.h_mean
                if quantity == "length":
                    return case.length
                return case.rating.outlet_temperature - case.rating.design.flow.inlet_temperature
        raise ConfigError(f"no case {name!r} at k factor 1")
    a, b = value(label), value(reference)
    if a is None or b is None:
        raise ConfigError("length changes need a target outlet temperature")
    return float(np.divide(a - b, b))
