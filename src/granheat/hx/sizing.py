"""Design mode: the channel length, or the number of parallel channels, for a duty.

The duty is an outlet bulk temperature or a heat rate [W] (converted to the outlet
temperature through the bed enthalpy). In plug flow without axial conduction the bulk
temperature at x does not depend on the length downstream, so the length for a constant wall
temperature is first estimated on one march over a long enough channel (inverse
interpolation of ln(T_w - T_b) in x), then refined by the secant method on the outlet
temperature of ratings of the channel length itself. For a constant heat flux the energy
balance gives the heated area directly. The channel count for a fixed length is the
smallest integer that meets the duty (more channels: slower bed, longer contact), found by
doubling and integer bisection.
"""

import math
from dataclasses import dataclass

import numpy as np

from granheat.errors import ConfigError
from granheat.hx import graetz
from granheat.hx.channel import Design, Rating, rate, with_count, with_length
from granheat.results import Result

SOLVE_FOR = ("length", "count")


@dataclass(frozen=True)
class Sizing(Result):
    """Result of :func:`size`; the result face of :mod:`granheat.results`, :meth:`table` that of
    the rating.

    Parameters
    ----------
    solve_for : str
        "length" or "count".
    target : float
        The target outlet temperature [K].
    rating : Rating
        The rating of the sized design (its channel holds the answer).
    """

    solve_for: str
    target: float
    rating: Rating

    @property
    def length(self) -> float:
        """Channel length [m]."""
        return self.rating.design.channel.length

    @property
    def count(self) -> int:
        """Number of parallel channels."""
        return self.rating.design.channel.count

    def summary(self) -> dict:
        """The answer (length [m], count) and the sized design's :meth:`Rating.summary` (keys
        prefixed ``rating_``), SI units.
        """
        out = {"solve_for": self.solve_for, "target_outlet_temperature_K": self.target,
               "length_m": self.length, "count": self.count}
        out.update({f"rating_{k}": v for k, v in self.rating.summary().items()})
        return out

    def table(self) -> list[dict]:
        """The sized design's :meth:`Rating.table`."""
        return self.rating.table()

    def report(self) -> str:
        """A short text report: the answer, then the rating's report."""
        head = (f"granheat hx sizing: {self.solve_for} for T_out = "
                f"{self.target - 273.15:.2f} degC -> {self.count} channel(s) x "
                f"{self.length:.4g} m (heated area {self.rating.design.channel.heated_area:.4g}"
                f" m2)")
        return head + "\n" + self.rating.report()


def target_temperature(design: Design, *, outlet_temperature: float | None = None,
                       duty: float | None = None) -> float:
    """The outlet temperature that an outlet temperature or a duty asks for.

    Parameters
    ----------
    design : Design
        The design (its flow and bed give the enthalpy rise).
    outlet_temperature : float, optional
        Target outlet temperature [K].
    duty : float, optional
        Target duty [W].

    Returns
    -------
    float
        The outlet temperature [K].
    """
    if (outlet_temperature is None) == (duty is None):
        raise ConfigError("size: give exactly one of outlet_temperature or duty")
    if outlet_temperature is not None:
        return float(outlet_temperature)
    bed = design.bed
    t_in = design.flow.inlet_temperature
    target_h = float(bed.enthalpy(t_in)) + duty / design.flow.mass_flow
    temp = t_in + duty / design.flow.mass_flow / float(bed.c(t_in))
    for _ in range(20):
        temp += (target_h - float(bed.enthalpy(temp))) / float(bed.c(temp))
    return float(temp)


def _check_target(design: Design, target: float) -> None:
    t_in = design.flow.inlet_temperature
    if target == t_in:
        raise ConfigError("size: the target outlet temperature equals the inlet temperature")
    if design.wall.condition == "temperature":
        t_w = design.wall.temperature
        if not (min(t_in, t_w) < target < max(t_in, t_w)):
            raise ConfigError(f"size: outlet {target - 273.15:.2f} degC is not between the inlet "
                              f"{t_in - 273.15:.2f} degC and the wall {t_w - 273.15:.2f} degC")
    elif (target - t_in) * design.wall.heat_flux < 0:
        raise ConfigError("size: the wall heat flux has the wrong sign for the target outlet "
                          "temperature")


def size(design: Design, *, outlet_temperature: float | None = None,
         duty: float | None = None, solve_for: str = "length", method: str = "series",
         points: int = 201, max_count: int = 100_000) -> Sizing:
    """Size ``design`` for an outlet temperature or a duty.

    Parameters
    ----------
    design : Design
        The design; its length or count is the starting point.
    outlet_temperature : float, optional
        Target outlet temperature [K].
    duty : float, optional
        Target duty [W] (instead of ``outlet_temperature``).
    solve_for : str, optional
        "length" (keep the count) or "count" (keep the length).
    method : str, optional
        As in :func:`~granheat.hx.rate`.
    points : int, optional
        As in :func:`~granheat.hx.rate`.
    max_count : int, optional
        Bound of the search over the count.

    Returns
    -------
    Sizing
        The target and the rating of the sized design.

    Raises
    ------
    ConfigError
        If ``solve_for`` or the target is invalid.
    """
    if solve_for not in SOLVE_FOR:
        raise ConfigError(f"size.solve_for: expected one of {SOLVE_FOR}, got {solve_for!r}")
    target = target_temperature(design, outlet_temperature=outlet_temperature, duty=duty)
    _check_target(design, target)
    if solve_for == "length":
        return Sizing("length", target, _size_length(design, target, method, points))
    return Sizing("count", target, _size_count(design, target, method, points, max_count))


def _energy_length(design: Design, target: float) -> float:
    """Heated length from the energy balance at constant flux [m]."""
    bed = design.bed
    ch = design.channel
    rise = float(bed.enthalpy(target) - bed.enthalpy(design.flow.inlet_temperature))
    return design.flow.mass_flow * rise / (design.wall.heat_flux * ch.heated_perimeter * ch.count)


def _size_length(design: Design, target: float, method: str, points: int) -> Rating:
    if design.wall.condition == "flux":
        return rate(with_length(design, _energy_length(design, target)), method=method,
                    points=points)
    t_w = design.wall.temperature
    t_in = design.flow.inlet_temperature
    bed = design.bed
    ch = design.channel
    # first guess: fully developed coefficient at the inlet properties (the entry region only
    # raises h, so the guess is long enough unless properties change much)
    k = float(bed.k(t_in, design.velocity))
    r = design.near_wall.at(0.5 * (t_in + t_w))
    bi = math.inf if r == 0 else ch.conduction_length / (k * r)
    h_fd = graetz.cwt_fully_developed_nusselt(bi, design.geometry) * k / ch.conduction_length
    ntu = math.log((t_w - t_in) / (t_w - target))
    length = 1.2 * ntu * design.flow.mass_flow * float(bed.c(t_in)) / (
        h_fd * ch.heated_perimeter * ch.count)
    for _ in range(40):
        rating = rate(with_length(design, length), method=method, points=points)
        if (rating.outlet_temperature - target) * (t_w - t_in) >= 0:
            break
        length *= 2.0
    else:
        raise ConfigError("size: the target outlet temperature is not reached")
    # the crossing on the long march is the first estimate; the secant method on
    # T_out(L) - target then removes the difference between grids (the grid scales with L,
    # so T_out(L) is smooth)
    tolerance = 1e-7 * abs(t_w - t_in)
    lengths = [_crossing(rating, target)]
    ratings = [rate(with_length(design, lengths[0]), method=method, points=points)]
    lengths.append(lengths[0] * 1.001)
    for _ in range(12):
        if abs(ratings[-1].outlet_temperature - target) <= tolerance:
            return ratings[-1]
        ratings.append(rate(with_length(design, lengths[-1]), method=method, points=points))
        f_new = ratings[-1].outlet_temperature - target
        f_old = ratings[-2].outlet_temperature - target
        if abs(f_new) <= tolerance or f_new == f_old:
            return ratings[-1]
        lengths.append(lengths[-1] - f_new * (lengths[-1] - lengths[-2]) / (f_new - f_old))
    raise ConfigError("size: the length iteration did not converge")


def _crossing(rating: Rating, target: float) -> float:
    """x [m] where the bulk temperature reaches ``target``, from ln(T_w - T_b) along x."""
    t_w = rating.design.wall.temperature
    log_difference = np.log(np.abs(t_w - rating.bulk_temperature))
    goal = math.log(abs(t_w - target))
    # ln|T_w - T_b| decreases monotonically along x: interpolate on the reversed arrays
    return float(np.interp(-goal, -log_difference, rating.x))


def _meets(rating: Rating, target: float) -> bool:
    direction = 1.0 if target > rating.design.flow.inlet_temperature else -1.0
    return (rating.outlet_temperature - target) * direction >= 0


def _size_count(design: Design, target: float, method: str, points: int,
                max_count: int) -> Rating:
    ch = design.channel
    if design.wall.condition == "flux":
        length_one = _energy_length(with_count(design, 1), target)
        count = max(1, math.ceil(length_one / ch.length - 1e-12))
        if count > max_count:
            raise ConfigError(f"size: {count} channels needed, more than max_count {max_count}")
        return rate(with_count(design, count), method=method, points=points)
    low, high = 0, 1
    ratings = {}
    while True:
        ratings[high] = rate(with_count(design, high), method=method, points=points)
        if _meets(ratings[high], target):
            break
        low, high = high, high * 2
        if high > max_count:
            raise ConfigError(f"size: the target is not met with max_count = {max_count} "
                              "channels; lengthen the channel")
    while high - low > 1:
        middle = (low + high) // 2
        ratings[middle] = rate(with_count(design, middle), method=method, points=points)
        if _meets(ratings[middle], target):
            high = middle
        else:
            low = middle
    return ratings[high]
