"""Design files: a TOML description of a moving-bed channel, read into :class:`Design`.

Tables and keys (values are numbers in SI or strings with units)::

    [channel]   shape = "plates" | "tube"; spacing (plates) or diameter (tube); length;
                width (plates, default 1 m); heated = "both" | "one" (plates); count (1)
    [bed]       particles = "hsp-40-70" (a material with bed_density, specific_heat,
                particle_diameter); k_eff = "paper" (the reported trend, default) or a
                value, or k_eff_temperatures + k_eff_values (a table);
                velocity_reduction (fraction at 15 mm/s; "paper" default 0.2 for the reported
                trend, 0 otherwise); extrapolate = false
    [near_wall] d_air = "flowing" | "stationary" (the paper's values for the particles) or a
                length, e.g. "31 um"; or resistance (m^2*K/W); pressure (1 atm)
    [wall]      temperature, or heat_flux (into the bed)
    [flow]      mass_flow (all channels); inlet_temperature
    [size]      solve_for = "length" | "count"; outlet_temperature or duty (for `hx size`)
    [model]     method = "series" | "numerical"; points (201)
"""

from dataclasses import dataclass
from pathlib import Path

from granheat.bounds import PRESSURE
from granheat.errors import ConfigError
from granheat.hx.channel import (
    METHODS,
    SHAPES,
    Channel,
    Design,
    Flow,
    NearWall,
    Wall,
    material_bed,
)
from granheat.hx.sizing import SOLVE_FOR
from granheat.materials import PropertyTable
from granheat.tomlconfig import Table, load_toml


@dataclass(frozen=True)
class SizeRequest:
    """What `hx size` solves for: ``solve_for``, and ``outlet_temperature`` [K] or ``duty`` [W]."""

    solve_for: str
    outlet_temperature: float | None
    duty: float | None


@dataclass(frozen=True)
class DesignFile:
    """A design file read.

    Parameters
    ----------
    design : Design
        The design.
    size : SizeRequest or None
        What ``hx size`` solves for, if the file asks.
    method : str
        The model: "series" or "numerical".
    points : int
        Points along x.
    source : str
        The file's path.
    """

    design: Design
    size: SizeRequest | None
    method: str
    points: int
    source: str


def read_design(path) -> DesignFile:
    """Read a design file (see the module docstring); errors name the file and key.

    Parameters
    ----------
    path : str or path-like
        The design file (TOML).

    Returns
    -------
    DesignFile
        The design and the model options.

    Raises
    ------
    ConfigError
        If a key is unknown, missing or invalid.
    """
    path = Path(path)
    top = Table(load_toml(path), str(path))
    channel = _channel(top.table("channel"))
    bed_table = top.table("bed")
    particles = bed_table.string("particles", "hsp-40-70")
    bed = _bed(bed_table, particles)
    near_wall = _near_wall(top.table("near_wall"), particles)
    wall = _wall(top.table("wall"))
    flow_table = top.table("flow")
    flow = Flow(flow_table.quantity("mass_flow", "kg/s", positive=True),
                flow_table.quantity("inlet_temperature", "K", positive=True))
    flow_table.finish()
    size_table = top.table("size", None)
    request = None
    if size_table is not None:
        request = SizeRequest(size_table.choice("solve_for", SOLVE_FOR, "length"),
                              size_table.quantity("outlet_temperature", "K", None,
                                                  positive=True),
                              size_table.quantity("duty", "W", None))
        if (request.outlet_temperature is None) == (request.duty is None):
            raise ConfigError(f"{size_table.where('outlet_temperature')}: give exactly one of "
                              "outlet_temperature or duty")
        size_table.finish()
    model = top.table("model", None)
    method, points = "series", 201
    if model is not None:
        method = model.choice("method", METHODS, "series")
        points = model.integer("points", 201, minimum=11, maximum=20001)
        model.finish()
    top.finish()
    return DesignFile(Design(channel, bed, near_wall, wall, flow), request, method, points,
                      str(path))


def _channel(t: Table) -> Channel:
    shape = t.choice("shape", SHAPES)
    if shape == "plates":
        size = t.quantity("spacing", "m", positive=True)
        width = t.quantity("width", "m", 1.0, positive=True)
        heated = t.choice("heated", ("both", "one"), "both")
    else:
        size = t.quantity("diameter", "m", positive=True)
        width, heated = 1.0, "wall"
    length = t.quantity("length", "m", positive=True)
    count = t.integer("count", 1, minimum=1, maximum=10 ** 6)
    t.finish()
    return Channel(shape, size, length, width=width, heated=heated, count=count)


def _bed(t: Table, particles: str):
    extrapolate = t.boolean("extrapolate", False)
    raw = t.data.get("k_eff", "paper")
    if t.has("k_eff_temperatures"):
        temps = t.quantities("k_eff_temperatures", "K", positive=True, min_length=2)
        values = t.quantities("k_eff_values", "W/m/K", positive=True, min_length=2)
        if len(temps) != len(values) or any(b <= a for a, b in zip(temps, temps[1:],
                                                                   strict=False)):
            raise ConfigError(f"{t.where('k_eff_values')}: one value per increasing "
                              "temperature expected")
        k_eff = PropertyTable("k_eff", "W/m/K", tuple(temps), tuple(values))
    elif raw == "paper":
        t.string("k_eff", "paper")
        k_eff = None
    else:
        k_eff = t.quantity("k_eff", "W/m/K", positive=True)
    reduction = t.quantity("velocity_reduction", "dimensionless", None, nonnegative=True,
                           maximum=0.99)
    t.finish()
    return material_bed(particles, k_eff, velocity_reduction=reduction,
                        extrapolate=extrapolate)


def _near_wall(t: Table, particles: str) -> NearWall:
    pressure = t.quantity("pressure", "Pa", 101325.0, positive=True, bound=PRESSURE)
    if t.has("resistance"):
        value = t.quantity("resistance", "m**2*K/W", nonnegative=True)
        t.finish()
        return NearWall(resistance=value, pressure=pressure)
    raw = t.data.get("d_air", "flowing")
    if raw in ("flowing", "stationary"):
        t.string("d_air", "flowing")
        gap = paper_d_air(particles, raw, t.where("d_air"))
    else:
        gap = t.quantity("d_air", "m", nonnegative=True)
    t.finish()
    return NearWall(gap=gap, pressure=pressure)


def paper_d_air(particles: str, state: str, where: str = "d_air") -> float:
    """The paper's D_air [m] for ``particles`` in ``state`` "stationary" or "flowing"."""
    from granheat.mpr.presets import paper_results

    reported = paper_results().get(particles)
    if not isinstance(reported, dict):
        raise ConfigError(f"{where}: no reported D_air for {particles!r}; give a length")
    return float(reported[f"d_air_{state}"])


def _wall(t: Table) -> Wall:
    if t.has("temperature") == t.has("heat_flux"):
        raise ConfigError(f"{t.where('temperature')}: give exactly one of temperature or "
                          "heat_flux")
    if t.has("temperature"):
        wall = Wall("temperature", temperature=t.quantity("temperature", "K", positive=True))
    else:
        wall = Wall("flux", heat_flux=t.quantity("heat_flux", "W/m**2"))
    t.finish()
    return wall
