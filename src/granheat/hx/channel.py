"""A moving-bed channel: geometry, bed, near-wall gap, wall condition, and its rating.

The bed moves in plug flow at U = m_dot / (rho A n) through ``count`` parallel channels
(plates of spacing s heated on one or both walls, or tubes of diameter D).
:func:`~granheat.hx.rate` marches the bulk temperature along x and returns the local and mean
wall-to-bed coefficients, the Nusselt numbers, the bulk and wall temperatures and the outlet
temperature.

Two-resistance picture (paper, Sec. 1): the wall couples to the bed through the near-wall
resistance R_NW = D_air / k_air(T) in series with conduction into the bed (k_eff).

Temperature-dependent properties (``method="series"``, the default): the bulk temperature is
marched step by step; in each step the constant-property Graetz series of
:mod:`granheat.hx.graetz` is applied with properties frozen at the step's mean state
(predictor-corrector): k_eff and c at the bed film temperature (T_b + T_s)/2 and k_air at the
gap temperature (T_w + T_s)/2, T_s being the bed surface temperature; the thermal development
is carried by the accumulated Fourier number Fo(x) = int alpha dx / (U L_c^2). This
local-similarity approximation neglects the detailed transverse variation of the properties;
``method="numerical"`` solves the transverse conduction with k(T) and c(T) in every cell
(:mod:`granheat.hx.transverse_conduction`) and measures its size (docs/hx.md).
"""

import math
from dataclasses import dataclass, field, replace

import numpy as np
from scipy.integrate import simpson
from scipy.interpolate import CubicSpline

from granheat.errors import ConfigError
from granheat.hx import graetz
from granheat.hx.transverse_conduction import solve_transverse
from granheat.materials import PropertyTable, air, material
from granheat.results import Result, rows_of

SHAPES = ("plates", "tube")
CONDITIONS = ("temperature", "flux")
METHODS = ("series", "numerical")


def _positive(name: str, value) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not (
            math.isfinite(value) and value > 0):
        raise ConfigError(f"{name}: expected a positive number, got {value!r}")
    return float(value)


@dataclass(frozen=True)
class Channel:
    """Channel geometry.

    Parameters
    ----------
    shape : str
        "plates" or "tube".
    size : float
        Plate spacing s or tube inner diameter D [m].
    length : float
        Heated length [m].
    width : float, optional
        Span of the plates [m] (plates only).
    heated : str, optional
        "both" or "one" wall (plates; the other wall adiabatic), "wall" for a tube.
    count : int, optional
        Number of parallel channels sharing the mass flow.

    Raises
    ------
    ConfigError
        If a value is out of its range.
    """

    shape: str
    size: float
    length: float
    width: float = 1.0
    heated: str | None = None
    count: int = 1

    def __post_init__(self):
        if self.shape not in SHAPES:
            raise ConfigError(f"channel.shape: expected one of {SHAPES}, got {self.shape!r}")
        heated = self.heated or ("both" if self.shape == "plates" else "wall")
        allowed = ("both", "one") if self.shape == "plates" else ("wall",)
        if heated not in allowed:
            raise ConfigError(f"channel.heated: expected one of {allowed} for "
                              f"{self.shape}, got {heated!r}")
        object.__setattr__(self, "heated", heated)
        _positive("channel.size", self.size)
        _positive("channel.length", self.length)
        _positive("channel.width", self.width)
        if isinstance(self.count, bool) or not isinstance(self.count, int) or self.count < 1:
            raise ConfigError(f"channel.count: expected an integer >= 1, got {self.count!r}")

    @property
    def conduction_length(self) -> float:
        """L_c: s/2 (both walls heated), s (one wall), D/2 (tube) [m]."""
        if self.shape == "tube" or self.heated == "both":
            return 0.5 * self.size
        return self.size

    @property
    def hydraulic_diameter(self) -> float:
        """D_h: 2 s for plates, D for a tube [m]."""
        return 2.0 * self.size if self.shape == "plates" else self.size

    @property
    def flow_area(self) -> float:
        """Cross-section of one channel [m2]."""
        return self.size * self.width if self.shape == "plates" else math.pi * self.size**2 / 4

    @property
    def heated_perimeter(self) -> float:
        """Heated perimeter of one channel [m]."""
        if self.shape == "tube":
            return math.pi * self.size
        return 2.0 * self.width if self.heated == "both" else self.width

    @property
    def heated_area(self) -> float:
        """Heated wall area of all channels [m2]."""
        return self.heated_perimeter * self.length * self.count


@dataclass(frozen=True)
class Bed:
    """The moving packed bed as a continuum.

    Parameters
    ----------
    conductivity : PropertyTable
        k_eff(T) [W/m/K] (a :class:`~granheat.materials.PropertyTable`).
    density : float
        Bed bulk density [kg/m3].
    specific_heat : PropertyTable
        c(T) [J/kg/K].
    particle_diameter : float
        D_p [m] (for the Sullivan & Sabersky comparison).
    velocity_reduction : float, optional
        a [-], the k_eff reduction with speed: k_eff(T, U) = k_eff(T) (1 - a min(U, 15 mm/s)
        / 15 mm/s) (the paper: 14-26 % from 0 to 15 mm/s).
    extrapolate : bool, optional
        Extend the property tables linearly beyond their range.
    name : str, optional
        The bed's name in reports.
    """

    conductivity: PropertyTable
    density: float
    specific_heat: PropertyTable
    particle_diameter: float
    velocity_reduction: float = 0.0
    extrapolate: bool = False
    name: str = "bed"

    def __post_init__(self):
        _positive("bed.density", self.density)
        _positive("bed.particle_diameter", self.particle_diameter)
        if not 0.0 <= self.velocity_reduction < 1.0:
            raise ConfigError(f"bed.velocity_reduction: expected a fraction in [0, 1), got "
                              f"{self.velocity_reduction!r}")

    def k(self, temperature, velocity: float = 0.0) -> float | np.ndarray:
        """k_eff at a temperature and bed speed.

        Parameters
        ----------
        temperature : float or array_like
            Temperature [K].
        velocity : float, optional
            Bed speed [m/s].

        Returns
        -------
        float or numpy.ndarray
            k_eff [W/m/K].
        """
        factor = 1.0 - self.velocity_reduction * min(abs(velocity), 0.015) / 0.015
        return factor * self.conductivity.at(temperature, extrapolate=self.extrapolate)

    def c(self, temperature) -> float | np.ndarray:
        """Specific heat at a temperature.

        Parameters
        ----------
        temperature : float or array_like
            Temperature [K].

        Returns
        -------
        float or numpy.ndarray
            c [J/kg/K].
        """
        return self.specific_heat.at(temperature, extrapolate=self.extrapolate)

    def enthalpy(self, temperature) -> np.ndarray:
        """Specific enthalpy relative to the first table temperature (exact integral of the
        piecewise-linear c(T)).

        Parameters
        ----------
        temperature : float or array_like
            Temperature [K].

        Returns
        -------
        numpy.ndarray
            Enthalpy [J/kg].
        """
        temps = np.asarray(temperature, dtype=float)
        c = self.specific_heat
        if not c.temperatures:
            return c.values[0] * temps
        knots = np.asarray(c.temperatures)
        values = np.asarray(c.values)
        if len(knots) == 1:
            return values[0] * temps
        cumulative = np.concatenate(([0.0], np.cumsum(0.5 * (values[1:] + values[:-1])
                                                      * np.diff(knots))))
        i = np.clip(np.searchsorted(knots, temps) - 1, 0, len(knots) - 2)
        c_here = c.at(temps, extrapolate=self.extrapolate)
        return cumulative[i] + 0.5 * (values[i] + c_here) * (temps - knots[i])


def material_bed(particles: str = "hsp-40-70", k_eff: PropertyTable | float | None = None,
                 *, velocity_reduction: float | None = None,
                 extrapolate: bool = False) -> Bed:
    """A :class:`Bed` of ``particles`` from the materials library.

    Bed density, c(T) and D_p come from ``material(particles)``.

    Parameters
    ----------
    particles : str, optional
        Material name (or file) of the particles.
    k_eff : PropertyTable or float, optional
        A table, a constant [W/m/K], or None for the paper's reported trend (stationary
        k_eff from ``presets/paper_results.toml``, reduced linearly with speed, 20 % at
        15 mm/s).
    velocity_reduction : float, optional
        a [-] of :class:`Bed`; None takes the paper's trend's with ``k_eff`` None, else 0.
    extrapolate : bool, optional
        Extend the property tables linearly beyond their range.

    Returns
    -------
    Bed
        The bed.
    """
    from granheat.mpr.presets import paper_results

    mat = material(particles)
    for prop in ("bed_density", "specific_heat", "particle_diameter"):
        if not mat.has(prop):
            raise ConfigError(f"material {particles!r} lacks {prop!r}, needed for a bed")
    reduction = velocity_reduction
    if k_eff is None:
        reported = paper_results().get(particles)
        if not isinstance(reported, dict):
            raise ConfigError(f"no reported k_eff for {particles!r}: give bed.k_eff")
        k_eff = PropertyTable("k_eff", "W/m/K", tuple(reported["k_eff_stationary_K"]),
                              tuple(reported["k_eff_stationary"]))
        if reduction is None:
            reduction = reported["k_eff_reduction_at_15mm_s"]
    elif not isinstance(k_eff, PropertyTable):
        k_eff = PropertyTable("k_eff", "W/m/K", (), (_positive("bed.k_eff", k_eff),))
    return Bed(conductivity=k_eff, density=mat.value("bed_density"),
               specific_heat=mat.properties["specific_heat"],
               particle_diameter=mat.value("particle_diameter"),
               velocity_reduction=reduction or 0.0, extrapolate=extrapolate, name=particles)


@dataclass(frozen=True)
class NearWall:
    """The near-wall resistance; exactly one of ``gap`` and ``resistance`` is given.

    Parameters
    ----------
    gap : float, optional
        A gas gap D_air [m], with R_NW = D_air / k_air(T).
    resistance : float, optional
        A fixed R_NW [m2 K/W].
    pressure : float, optional
        Gas pressure for k_air [Pa].
    """

    gap: float | None = None
    resistance: float | None = None
    pressure: float = air.ATMOSPHERE

    def __post_init__(self):
        if (self.gap is None) == (self.resistance is None):
            raise ConfigError("near_wall: give exactly one of d_air or resistance")
        value = self.gap if self.gap is not None else self.resistance
        if not (math.isfinite(value) and value >= 0):
            raise ConfigError(f"near_wall: expected a value >= 0, got {value!r}")
        _positive("near_wall.pressure", self.pressure)

    def at(self, temperature: float) -> float:
        """R_NW at a gap temperature.

        Parameters
        ----------
        temperature : float
            Gap temperature [K].

        Returns
        -------
        float
            R_NW [m2 K/W].
        """
        if self.resistance is not None:
            return float(self.resistance)
        if self.gap == 0:
            return 0.0
        return self.gap / air.conductivity(float(temperature), self.pressure)

    def tabulated(self, low: float, high: float):
        """R_NW(T) as a fast function: k_air from CoolProp on a 5 K grid over [low, high] joined by
        a cubic spline (relative error below 1e-8), CoolProp itself outside.

        Parameters
        ----------
        low : float
            Lowest temperature of the grid [K].
        high : float
            Highest temperature of the grid [K].

        Returns
        -------
        callable
            R_NW [m2 K/W] of a temperature [K].
        """
        if self.resistance is not None or self.gap == 0:
            return self.at
        low = max(low - 20.0, 60.0)
        high = min(high + 20.0, 2000.0)
        grid = np.linspace(low, high, max(4, int((high - low) / 5.0) + 2))
        spline = CubicSpline(grid, [air.conductivity(t, self.pressure) for t in grid])

        def resistance(temperature: float) -> float:
            if low <= temperature <= high:
                return self.gap / float(spline(temperature))
            return self.at(temperature)

        return resistance


@dataclass(frozen=True)
class Wall:
    """Wall condition.

    Parameters
    ----------
    condition : str
        "temperature" or "flux".
    temperature : float, optional
        Wall temperature T_w [K] (condition "temperature").
    heat_flux : float, optional
        Heat flux q into the bed [W/m2] (condition "flux"); negative cools the bed.
    """

    condition: str
    temperature: float | None = None
    heat_flux: float | None = None

    def __post_init__(self):
        if self.condition not in CONDITIONS:
            raise ConfigError(f"wall.condition: expected one of {CONDITIONS}, got "
                              f"{self.condition!r}")
        if self.condition == "temperature":
            _positive("wall.temperature", self.temperature)
        elif self.heat_flux is None or not math.isfinite(self.heat_flux) or self.heat_flux == 0:
            raise ConfigError("wall.heat_flux: expected a non-zero number in W/m2")


@dataclass(frozen=True)
class Flow:
    """The bed's flow.

    Parameters
    ----------
    mass_flow : float
        Total bed mass flow over all channels [kg/s].
    inlet_temperature : float
        Inlet temperature [K].
    """

    mass_flow: float
    inlet_temperature: float

    def __post_init__(self):
        _positive("flow.mass_flow", self.mass_flow)
        _positive("flow.inlet_temperature", self.inlet_temperature)


@dataclass(frozen=True)
class Design:
    """Everything a rating needs; change parts with :func:`dataclasses.replace`.

    Parameters
    ----------
    channel : Channel
        The geometry.
    bed : Bed
        The bed.
    near_wall : NearWall
        The near-wall resistance.
    wall : Wall
        The wall condition.
    flow : Flow
        The mass flow and inlet temperature.
    """

    channel: Channel
    bed: Bed
    near_wall: NearWall
    wall: Wall
    flow: Flow

    @property
    def velocity(self) -> float:
        """Plug-flow speed U = m_dot / (rho A n) [m/s]."""
        return self.flow.mass_flow / (self.bed.density * self.channel.flow_area
                                      * self.channel.count)

    @property
    def contact_time(self) -> float:
        """Residence time at the wall, L / U [s]."""
        return self.channel.length / self.velocity

    @property
    def geometry(self) -> str:
        """The transverse conduction problem: "plates" (slab) or "tube" (cylinder)."""
        return "plates" if self.channel.shape == "plates" else "tube"


@dataclass(frozen=True)
class Rating(Result):
    """Result of :func:`~granheat.hx.rate`, with the result face of :mod:`granheat.results`
    (figures in :mod:`granheat.hx.figures`). Arrays are along ``x``.

    Parameters
    ----------
    design : Design
        The design rated.
    method : str
        "series" or "numerical".
    x : numpy.ndarray
        Positions along the channel [m]; x[0] = 0, the inlet.
    bulk_temperature : numpy.ndarray
        Bulk (mixing-cup) temperature [K].
    wall_temperature : numpy.ndarray
        Wall temperature [K].
    h_local : numpy.ndarray
        Wall-to-bulk coefficient q/(T_w - T_b) [W/m2/K] (at x = 0: 1/R_NW, inf without a
        gap).
    heat_flux : numpy.ndarray
        Wall heat flux [W/m2].
    nusselt_local : numpy.ndarray
        h D_h / k_eff(T_b) [-].
    fourier : numpy.ndarray
        Accumulated Fourier number Fo [-].
    biot : numpy.ndarray
        L_c/(k_eff R_NW) [-].
    h_mean : float
        The area mean of h for a wall temperature (= Q/(A dT_lm) at constant properties),
        q/mean(T_w - T_b) for a flux [W/m2/K].
    nusselt_mean : float
        The mean Nusselt number [-].
    duty : float
        Enthalpy rise of the bed [W].
    wall_heat : float
        The integral of the local wall flux over the heated area [W] (equals ``duty`` by
        energy balance).
    extra : dict, optional
        Further values of the method (the fully developed h, R_NW at the inlet).
    """

    design: Design
    method: str
    x: np.ndarray
    bulk_temperature: np.ndarray
    wall_temperature: np.ndarray
    h_local: np.ndarray
    heat_flux: np.ndarray
    nusselt_local: np.ndarray
    fourier: np.ndarray
    biot: np.ndarray
    h_mean: float
    nusselt_mean: float
    duty: float
    wall_heat: float
    extra: dict = field(default_factory=dict)

    @property
    def outlet_temperature(self) -> float:
        """Bulk (mixing-cup) temperature at the outlet [K]."""
        return float(self.bulk_temperature[-1])

    def summary(self) -> dict:
        """The scalar results, SI units, for reports and JSON."""
        d = self.design
        return {
            "method": self.method,
            "shape": d.channel.shape, "heated": d.channel.heated, "wall": d.wall.condition,
            "length_m": d.channel.length, "count": d.channel.count,
            "velocity_m_s": d.velocity, "contact_time_s": d.contact_time,
            "inlet_temperature_K": d.flow.inlet_temperature,
            "outlet_temperature_K": self.outlet_temperature,
            "max_wall_temperature_K": float(np.max(self.wall_temperature)),
            "h_mean_W_m2K": self.h_mean, "nusselt_mean": self.nusselt_mean,
            "h_outlet_W_m2K": float(self.h_local[-1]),
            "fully_developed_h_W_m2K": self.extra.get("fully_developed_h"),
            "duty_W": self.duty, "wall_heat_W": self.wall_heat,
            "heated_area_m2": d.channel.heated_area,
            "near_wall_resistance_inlet_m2K_W": self.extra.get("resistance_inlet"),
        }

    def table(self) -> list[dict]:
        """One row per point along the channel: x [m], bulk and wall temperature [K], local
        h [W/m2/K], heat flux [W/m2], local Nusselt number, Fourier and Biot numbers."""
        columns = {"x_m": self.x, "bulk_temperature_K": self.bulk_temperature,
                   "wall_temperature_K": self.wall_temperature, "h_local_W_m2K": self.h_local,
                   "heat_flux_W_m2": self.heat_flux, "nusselt_local": self.nusselt_local,
                   "fourier": self.fourier, "biot": self.biot}
        return rows_of(columns)

    def report(self) -> str:
        """A short text report."""
        s = self.summary()
        d = self.design
        lines = [
            f"granheat hx rating ({s['method']}): {s['shape']} ({s['heated']}), wall "
            f"{s['wall']}, {d.channel.count} x L = {d.channel.length:.4g} m, "
            f"size {d.channel.size * 1e3:.4g} mm",
            f"  bed {d.bed.name}: U = {s['velocity_m_s'] * 1e3:.4g} mm/s, contact time "
            f"{s['contact_time_s']:.4g} s",
            f"  T_in = {s['inlet_temperature_K'] - 273.15:.2f} degC -> T_out = "
            f"{s['outlet_temperature_K'] - 273.15:.2f} degC (max wall "
            f"{s['max_wall_temperature_K'] - 273.15:.2f} degC)",
            f"  h_mean = {s['h_mean_W_m2K']:.4g} W/m2/K (Nu_Dh = {s['nusselt_mean']:.4g}), "
            f"h_outlet = {s['h_outlet_W_m2K']:.4g}, fully developed "
            f"{s['fully_developed_h_W_m2K']:.4g} W/m2/K",
            f"  duty = {s['duty_W']:.5g} W, wall heat = {s['wall_heat_W']:.5g} W, area "
            f"{s['heated_area_m2']:.4g} m2",
        ]
        return "\n".join(lines)


def _grid(length: float, points: int) -> np.ndarray:
    """x = L u^2 on uniform u: fine at the inlet where h varies as x^-1/2."""
    u = np.linspace(0.0, 1.0, points)
    return length * u * u


def _biot(lc: float, k: float, resistance: float) -> float:
    return math.inf if resistance == 0 else lc / (k * resistance)


def rate(design: Design, *, method: str = "series", points: int = 201) -> Rating:
    """Rate ``design``: march the bulk temperature along the channel (see module docstring).

    Parameters
    ----------
    design : Design
        The design.
    method : str, optional
        "series" (Graetz series, local properties) or "numerical" (transverse finite volumes
        with k(T), c(T)).
    points : int, optional
        Points along x (clustered at the inlet), at least 11.

    Returns
    -------
    Rating
        Temperatures, coefficients and the duty along the channel.

    Raises
    ------
    ConfigError
        If an option is invalid or the design transfers no heat.
    """
    if method not in METHODS:
        raise ConfigError(f"method: expected one of {METHODS}, got {method!r}")
    if isinstance(points, bool) or not isinstance(points, int) or points < 11:
        raise ConfigError(f"points: expected an integer >= 11, got {points!r}")
    _check_direction(design)
    x = _grid(design.channel.length, points)
    if method == "numerical":
        return _rate_numerical(design, x)
    if design.wall.condition == "temperature":
        return _rate_cwt(design, x)
    return _rate_chf(design, x)


def _check_direction(design: Design) -> None:
    if design.wall.condition == "temperature" and (
            design.wall.temperature == design.flow.inlet_temperature):
        raise ConfigError("wall.temperature equals the inlet temperature: no heat transfer")


def _no_gap_h(resistance: float) -> float:
    """h at the inlet (Fo = 0): 1/R_NW, or inf without a gap [W/m2/K]."""
    return 1.0 / resistance if resistance > 0 else math.inf


def _local_cwt(design, fo, t_bulk, u, gap):
    """Local state at Fourier number ``fo`` and bulk temperature ``t_bulk`` [K], wall at T_w.

    Returns (h, R_NW, Bi, k_film, c_film). The bed surface temperature T_s = T_w - q R_NW and
    the local h are found by fixed-point iteration; k_air is taken at the gap temperature
    (T_w + T_s)/2 and k_eff, c at the bed film temperature (T_b + T_s)/2, the mean over the
    bed's thermal layer (for a linear k(T) the exact conductance of a steady layer). Two
    passes from T_s = (T_w + T_b)/2 change T_out by < 1e-5 of the rise against three.
    """
    lc = design.channel.conduction_length
    t_w = design.wall.temperature
    t_s = 0.5 * (t_w + t_bulk)
    for _ in range(2):
        t_film = 0.5 * (t_bulk + t_s)
        k = float(design.bed.k(t_film, u))
        resistance = gap(0.5 * (t_w + t_s))
        bi = _biot(lc, k, resistance)
        h = (float(graetz.cwt_local_nusselt(fo, bi, design.geometry)) * k / lc if fo > 0
             else _no_gap_h(resistance))
        t_s = t_w if resistance == 0 else t_w - h * resistance * (t_w - t_bulk)
    return h, resistance, bi, k, float(design.bed.c(t_film))


def _rate_cwt(design: Design, x: np.ndarray) -> Rating:
    geometry = design.geometry
    lc = design.channel.conduction_length
    u = design.velocity
    bed = design.bed
    t_w = design.wall.temperature
    n = x.size
    t_b = np.empty(n)
    fo = np.zeros(n)
    t_b[0] = design.flow.inlet_temperature
    gap = design.near_wall.tabulated(min(t_b[0], t_w), max(t_b[0], t_w))
    for i in range(n - 1):
        dx = x[i + 1] - x[i]
        t_mid, fo_mid = t_b[i], fo[i]
        for _ in range(2):  # predictor-corrector: properties at the step's mean state
            _, _, bi, k, c_film = _local_cwt(design, fo_mid, t_mid, u, gap)
            fo_next = fo[i] + k / (bed.density * c_film) * dx / (u * lc * lc)
            log_next = float(graetz.cwt_log_solution(fo_next, bi, geometry)[0])
            log_here = (float(graetz.cwt_log_solution(fo[i], bi, geometry)[0])
                        if fo[i] > 0 else 0.0)
            # d ln(T_w - T_b) = (c_film / c_bulk) d ln(theta_b) (energy uses the bulk c)
            ratio = c_film / float(bed.c(t_mid))
            t_next = t_w - (t_w - t_b[i]) * math.exp(ratio * (log_next - log_here))
            t_mid, fo_mid = 0.5 * (t_b[i] + t_next), 0.5 * (fo[i] + fo_next)
        t_b[i + 1] = t_next
        fo[i + 1] = fo_next
    states = [_local_cwt(design, fo[i], t_b[i], u, gap) for i in range(n)]
    h = np.array([st[0] for st in states])
    q = h * (t_w - t_b)
    return _finish(design, "series", x, t_b, np.full(n, t_w), h, q, fo,
                   np.array([st[2] for st in states]), np.array([st[1] for st in states]))


def _local_chf(design, fo, t_bulk, u, gap):
    """Local state at constant flux: (h, R_NW, Bi, k_film, c_film), properties as in
    :func:`_local_cwt` with T_s = T_b + q (1/h - R_NW); three passes from T_s = T_b."""
    lc = design.channel.conduction_length
    q = design.wall.heat_flux
    t_s = t_bulk
    resistance = gap(t_bulk)
    for _ in range(3):
        t_film = 0.5 * (t_bulk + t_s)
        k = float(design.bed.k(t_film, u))
        bi = _biot(lc, k, resistance)
        h = (float(graetz.chf_local_nusselt(fo, bi, design.geometry)) * k / lc if fo > 0
             else _no_gap_h(resistance))
        if math.isinf(h):
            break
        t_s = t_bulk + q * (1.0 / h - resistance)
        resistance = gap(t_s + 0.5 * q * resistance)
    return h, resistance, bi, k, float(design.bed.c(t_film))


def _rate_chf(design: Design, x: np.ndarray) -> Rating:
    lc = design.channel.conduction_length
    u = design.velocity
    bed = design.bed
    ch = design.channel
    q = design.wall.heat_flux
    n = x.size
    t_b = np.empty(n)
    fo = np.zeros(n)
    t_b[0] = design.flow.inlet_temperature
    per_channel_flow = design.flow.mass_flow / ch.count
    rise_total = q * ch.heated_perimeter * ch.length / per_channel_flow / float(bed.c(t_b[0]))
    gap = design.near_wall.tabulated(min(t_b[0], t_b[0] + rise_total),
                                     max(t_b[0], t_b[0] + rise_total))

    def diffusivity(fo_here, t_here):
        _, _, _, k, c_film = _local_chf(design, fo_here, t_here, u, gap)
        return k / (bed.density * c_film)

    for i in range(n - 1):
        dx = x[i + 1] - x[i]
        rise = q * ch.heated_perimeter * dx / per_channel_flow  # enthalpy rise [J/kg]
        target = float(bed.enthalpy(t_b[i])) + rise
        t_next = t_b[i] + rise / float(bed.c(t_b[i]))
        for _ in range(4):  # Newton on H(T) = target
            t_next += (target - float(bed.enthalpy(t_next))) / float(bed.c(t_next))
        alpha_here = diffusivity(fo[i], t_b[i])
        fo_pred = fo[i] + alpha_here * dx / (u * lc * lc)
        alpha_next = diffusivity(fo_pred, t_next)
        fo[i + 1] = fo[i] + 0.5 * (alpha_here + alpha_next) * dx / (u * lc * lc)
        t_b[i + 1] = t_next
    states = [_local_chf(design, fo[i], t_b[i], u, gap) for i in range(n)]
    h = np.array([st[0] for st in states])
    with np.errstate(divide="ignore"):
        t_w = t_b + q / h
    return _finish(design, "series", x, t_b, t_w, h, np.full(n, float(q)), fo,
                   np.array([st[2] for st in states]), np.array([st[1] for st in states]))


def _rate_numerical(design: Design, x: np.ndarray) -> Rating:
    bed = design.bed
    u = design.velocity
    times = x[1:] / u
    wall = design.wall
    t_in = design.flow.inlet_temperature
    t_far = wall.temperature if wall.condition == "temperature" else t_in + (
        wall.heat_flux * design.channel.heated_area / design.flow.mass_flow
        / float(bed.c(t_in)))
    gap = design.near_wall.tabulated(min(t_in, t_far), max(t_in, t_far))
    if wall.condition == "temperature":
        # the exact field stays between T_in and T_w (maximum principle); clip the trial
        # iterates of the implicit solver so that they never leave a property table
        low, high = min(t_in, t_far), max(t_in, t_far)

        def bounded(function):
            return lambda t: function(np.clip(t, low, high))
    else:
        def bounded(function):
            return function
    solution = solve_transverse(
        design.geometry, design.channel.conduction_length, times,
        bounded(lambda t: bed.k(t, u)), bed.density, bounded(bed.c), bounded(bed.enthalpy),
        design.flow.inlet_temperature,
        wall_temperature=wall.temperature if wall.condition == "temperature" else None,
        wall_heat_flux=wall.heat_flux if wall.condition == "flux" else None,
        wall_resistance=gap)
    r0 = gap(t_in if wall.condition == "flux" else
                             0.5 * (wall.temperature + t_in))
    h0 = 1.0 / r0 if r0 > 0 else math.inf
    t_b = np.concatenate(([t_in], solution.bulk_temperature))
    q0 = wall.heat_flux if wall.condition == "flux" else h0 * (wall.temperature - t_in)
    t_w0 = wall.temperature if wall.condition == "temperature" else t_in + wall.heat_flux * r0
    t_w = np.concatenate(([t_w0], solution.wall_temperature))
    q = np.concatenate(([q0], solution.wall_heat_flux))
    h = np.concatenate(([h0], solution.heat_transfer_coefficient))
    k_local = bed.k(t_b, u)
    lc = design.channel.conduction_length
    fo = np.zeros_like(x)
    alpha = k_local / (bed.density * bed.c(t_b))  # reported Fo: bulk-temperature diffusivity
    fo[1:] = np.cumsum(0.5 * (alpha[1:] + alpha[:-1]) * np.diff(x)) / (u * lc * lc)
    resistances = np.array([gap(0.5 * (a + b)) for a, b in
                            zip(t_w, t_b, strict=True)])
    biot = np.array([_biot(lc, k, r) for k, r in zip(k_local, resistances, strict=True)])
    rating = _finish(design, "numerical", x, t_b, t_w, h, q, fo, biot, resistances)
    # heat per unit wall area absorbed over the contact time [J/m2] -> rate [W]: x = U t
    rating.extra["wall_heat_numerical_W"] = float(solution.wall_heat[-1] * u
                                                  * design.channel.heated_perimeter
                                                  * design.channel.count)
    return rating


def _integral_over_x(x: np.ndarray, values: np.ndarray) -> float:
    """Simpson's rule in u = sqrt(x/L), where integrands with x^-1/2 singularities are
    smooth."""
    length = x[-1]
    u = np.sqrt(x / length)
    with np.errstate(invalid="ignore"):
        integrand = values * 2.0 * u * length
    if not np.isfinite(integrand[0]):
        # h ~ x^-1/2 at a wall without gap: the u-space integrand is finite at u = 0;
        # extrapolate it linearly from the next two points
        integrand[0] = 2.0 * integrand[1] - integrand[2]
    return float(simpson(integrand, x=u))


def _finish(design, method, x, t_b, t_w, h, q, fo, biot, resistances) -> Rating:
    ch = design.channel
    bed = design.bed
    k_local = bed.k(t_b, design.velocity)
    t_in = design.flow.inlet_temperature
    duty = design.flow.mass_flow * float(bed.enthalpy(t_b[-1]) - bed.enthalpy(t_in))
    wall_heat = _integral_over_x(x, q) * ch.heated_perimeter * ch.count
    if design.wall.condition == "temperature":
        # area mean of the local h; at constant properties it equals Q / (A dT_lm)
        h_mean = _integral_over_x(x, h) / ch.length
    else:
        mean_difference = _integral_over_x(x, t_w - t_b) / ch.length
        h_mean = design.wall.heat_flux / mean_difference if mean_difference != 0 else math.inf
    k_mean = float(bed.k(0.5 * (t_in + t_b[-1]), design.velocity))
    nusselt = h * ch.hydraulic_diameter / k_local
    fd_bi = biot[-1]
    fd = (graetz.cwt_fully_developed_nusselt(fd_bi, design.geometry)
          if design.wall.condition == "temperature"
          else graetz.chf_fully_developed_nusselt(fd_bi, design.geometry))
    return Rating(design=design, method=method, x=x, bulk_temperature=t_b,
                  wall_temperature=t_w, h_local=h, heat_flux=q, nusselt_local=nusselt,
                  fourier=fo, biot=biot, h_mean=float(h_mean),
                  nusselt_mean=float(h_mean * ch.hydraulic_diameter / k_mean),
                  duty=duty, wall_heat=wall_heat,
                  extra={"fully_developed_h": float(fd * k_local[-1] / ch.conduction_length),
                         "resistance_inlet": float(resistances[0])})


def with_length(design: Design, length: float) -> Design:
    """``design`` with the channel length replaced.

    Parameters
    ----------
    design : Design
        The design.
    length : float
        Heated length [m].

    Returns
    -------
    Design
        The changed copy.
    """
    return replace(design, channel=replace(design.channel, length=length))


def with_count(design: Design, count: int) -> Design:
    """``design`` with the number of parallel channels replaced.

    Parameters
    ----------
    design : Design
        The design.
    count : int
        Number of parallel channels.

    Returns
    -------
    Design
        The changed copy.
    """
    return replace(design, channel=replace(design.channel, count=count))
