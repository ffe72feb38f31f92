"""Physical bounds: the range each quantity read from a file or an argument may take.

A value that passes its reader's sign rule (positive, non-negative or any sign) must also
lie inside a :class:`Bound` on its magnitude: zero passes where the sign rule allows it, a
non-zero value needs ``low <= |value| <= high``. Every quantity of a recipe, case, design,
study or material file has the bound of its SI unit (:data:`BY_UNIT`) unless its key names a
narrower one (the named bounds below); so has every number of a sweep, detector-pair or
lock-in CSV. The bounds are wide enough for any granular-flow or
heat-transfer problem granheat models and narrow enough that no arithmetic on them
overflows, divides by zero or hands LAMMPS an absurd number. docs/bounds.md prints the
table; tests/test_bounds.py keeps it equal to this module.
"""

from dataclasses import dataclass

from granheat.errors import ConfigError, GranheatError
from granheat.units import _unit, bare_number, echo, exact_factor, registry, to_si


@dataclass(frozen=True)
class Bound:
    """The magnitudes ``low <= |value| <= high`` a non-zero value may take.

    Parameters
    ----------
    low : float
        The smallest magnitude, in ``unit``.
    high : float
        The largest magnitude, in ``unit``.
    unit : str
        The SI unit of the bound.
    what : str
        What the bound is of, for the error message.
    """

    low: float
    high: float
    unit: str
    what: str

    def check(self, value: float, where: str, raw=None, unit: str | None = None,
              error: type[GranheatError] = ConfigError) -> float:
        """``value`` if its magnitude is in the bound, else an error naming ``where``.

        Parameters
        ----------
        value : float
            The value, in ``unit``.
        where : str
            The key or argument, for the error message.
        raw : str, optional
            The text the value was read from, which the message quotes.
        unit : str, optional
            The unit of ``value``; None is the bound's ``unit``.
        error : type, optional
            The error raised: a data file's :class:`~granheat.errors.DataError`, by default
            :class:`~granheat.errors.ConfigError`.

        Returns
        -------
        float
            ``value``.
        """
        size = abs(value)
        if unit is not None and unit != self.unit:
            factor = exact_factor(unit, self.unit)
            if factor is not None:
                size *= factor
            else:
                quantity = registry().Quantity(value, _unit(unit))
                size = abs(float(quantity.to(_unit(self.unit)).magnitude))
        if size != 0 and not self.low <= size <= self.high:
            shown = echo(raw) if isinstance(raw, str) else f"{value:g}"
            raise error(f"{where}: {shown} is outside the physical bounds of "
                              f"{self.what} ({self.low:g} to {self.high:g} {self.unit}, "
                              "docs/bounds.md)")
        return value


#: the bound of a quantity in each SI unit, where its key names no narrower one
BY_UNIT = {b.unit: b for b in (
    Bound(1e-9, 1e3, "m", "a length"),
    Bound(1e-9, 1e8, "s", "a time"),
    Bound(1e-9, 1e3, "m/s", "a velocity"),
    Bound(1.0, 1e4, "K", "a temperature"),
    Bound(1e-3, 1e13, "Pa", "a pressure or modulus"),
    Bound(1e-3, 1e5, "kg/m3", "a density"),
    Bound(1e-4, 1e4, "W/m/K", "a thermal conductivity"),
    Bound(1.0, 1e5, "J/kg/K", "a specific heat"),
    Bound(1e-3, 1e6, "W*s**0.5/m**2/K", "a thermal effusivity"),
    Bound(1e-6, 1e10, "W/m**2", "a heat flux"),
    Bound(1e-6, 1e8, "W/m**2/K", "a heat transfer coefficient"),
    Bound(1e-9, 1e3, "m**2*K/W", "a thermal resistance"),
    Bound(1e-6, 1e9, "Hz", "a frequency"),
    Bound(1e-9, 1e5, "kg/s", "a mass flow"),
    Bound(1e-6, 1e10, "W", "a heat duty"),
    Bound(1e-12, 1e6, "dimensionless", "a dimensionless number"),
)}

#: a Young's modulus (particles, walls)
MODULUS = Bound(1e3, 1e13, "Pa", "a Young's modulus")
#: a gas pressure
PRESSURE = Bound(1.0, 1e8, "Pa", "a gas pressure")
#: a stress in a granular bed (a flow-periodic channel's axial stress)
BED_STRESS = Bound(1e-3, 1e9, "Pa", "a granular stress")
#: a DEM particle's diameter
PARTICLE_DIAMETER = Bound(1e-6, 0.1, "m", "a DEM particle diameter")
#: a DEM particle's density
PARTICLE_DENSITY = Bound(10.0, 1e5, "kg/m3", "a DEM particle density")
#: a DEM time (a block, a frame interval, the longest settling or transient)
DEM_TIME = Bound(1e-6, 1e4, "s", "a DEM time")
#: a solid's or bed's density (materials, MPR layers and bodies)
SOLID_DENSITY = Bound(1.0, 1e5, "kg/m3", "a solid or bed density")
#: a geometric contact's gap tolerance (any small value, up to a millimetre)
GAP_TOLERANCE = Bound(0.0, 1e-3, "m", "a contact gap tolerance")
#: a measured temperature amplitude or its uncertainty (sweep and detector-pair CSVs)
TEMPERATURE_AMPLITUDE = Bound(1e-9, 1e4, "K", "a temperature amplitude")
#: a sweep's standard deviation of the amplitude: any positive value (a lock-in record of a
#: noise-free signal gives 1e-17 K), up to the amplitudes' bound
TEMPERATURE_STD = Bound(0.0, 1e4, "K", "a temperature amplitude's standard deviation")
#: a measured phase or its uncertainty (sweep CSV), up to ten turns
PHASE = Bound(0.0, 3600.0, "deg", "a phase")
#: a detector or reference voltage (detector-pair and lock-in CSVs)
VOLTAGE = Bound(0.0, 1e4, "V", "a detector voltage")
#: the time of a sample of a lock-in record, from its start (zero allowed)
RECORD_TIME = Bound(0.0, 1e8, "s", "a record time")

#: the named bounds, for the docs table
NAMED = {"MODULUS": MODULUS, "PRESSURE": PRESSURE, "BED_STRESS": BED_STRESS,
         "PARTICLE_DIAMETER": PARTICLE_DIAMETER,
         "PARTICLE_DENSITY": PARTICLE_DENSITY, "DEM_TIME": DEM_TIME,
         "SOLID_DENSITY": SOLID_DENSITY, "GAP_TOLERANCE": GAP_TOLERANCE,
         "TEMPERATURE_AMPLITUDE": TEMPERATURE_AMPLITUDE,
         "TEMPERATURE_STD": TEMPERATURE_STD, "PHASE": PHASE, "VOLTAGE": VOLTAGE,
         "RECORD_TIME": RECORD_TIME}


def for_unit(unit: str) -> Bound | None:
    """The bound of a quantity in ``unit``.

    Parameters
    ----------
    unit : str
        The unit.

    Returns
    -------
    Bound or None
        Its :data:`BY_UNIT` entry, or the entry of the same dimension (``"mm"`` -> the
        length bound), or None for a dimension it has none for.
    """
    if unit in BY_UNIT:
        return BY_UNIT[unit]
    import pint

    try:
        dims = _unit(unit).dimensionality
    except (ValueError, pint.errors.PintError, AttributeError, TypeError):
        return None
    for name, bound in BY_UNIT.items():
        if _unit(name).dimensionality == dims:
            return bound
    return None


def check(value: float, unit: str, where: str, bound: Bound | None = None, raw=None) -> float:
    """``value`` checked against a bound.

    Parameters
    ----------
    value : float
        The value, in ``unit``.
    unit : str
        Its unit.
    where : str
        The key or argument, for the error message.
    bound : Bound, optional
        The bound; None takes :func:`for_unit`'s.
    raw : str, optional
        The text the value was read from, which the message quotes.

    Returns
    -------
    float
        ``value``.

    Raises
    ------
    ConfigError
        If its magnitude is outside the bound.
    """
    bound = bound or for_unit(unit)
    return value if bound is None else bound.check(value, where, raw, unit)


def argument(value, unit: str, where: str, *, positive: bool = False, nonnegative: bool = False,
             bound: Bound | None = None) -> float:
    """A command-line quantity in SI, checked like a file's: the sign rule and then the bound.

    Every dimensional option of the ``granheat`` command is read here.

    Parameters
    ----------
    value : float or str
        A number, a string holding a bare number (both taken in ``unit``, SI, as a config
        file's numbers are) or a string with a unit ("300 degC").
    unit : str
        The SI unit.
    where : str
        The option ("--coating-thickness"), for the error message.
    positive : bool, optional
        Require a value > 0.
    nonnegative : bool, optional
        Require a value >= 0.
    bound : Bound, optional
        The bound; None takes its unit's.

    Returns
    -------
    float
        The value in ``unit``.

    Raises
    ------
    ConfigError
        If the value is not a quantity of ``unit``'s dimension, breaks the sign rule or is
        outside the bound.
    """
    if isinstance(value, str) and bare_number(value) is not None:
        value = bare_number(value)
    result = to_si(value, unit, where)
    shown = echo(value) if isinstance(value, str) else repr(value)
    if positive and not result > 0:
        raise ConfigError(f"{where}: expected a positive value in {unit}, got {shown}")
    if nonnegative and result < 0:
        raise ConfigError(f"{where}: expected a value >= 0 in {unit}, got {shown}")
    return check(result, unit, where, bound, value)
