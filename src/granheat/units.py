"""Units at the boundary: one pint registry, SI floats inside.

Config values may be plain numbers (taken as SI) or strings with a unit ("10 um", "300 degC",
"5 mm/s"). :func:`to_si` converts either to a float in the requested SI unit.

A string is read in time linear in its length and at most :data:`MAX_LENGTH` characters
long: its leading number is read by a regular expression, and only the unit after it goes to
pint. Powers may be written ``m**3``, ``m^3`` or ``m3`` ("kg/m^3", "kg m^-3", "kg/m3" and
"kg/m**3" are one unit); exponents are numbers up to 99 and are not stacked (``m**2**3``),
so no string makes pint compute a huge power. Error messages echo at most
:data:`ECHO_LENGTH` characters of the string.

pint is imported, and its registry built (about 0.25 s of CPU together), on the first string
that needs it: a number passes through without them, so a command whose inputs are plain SI
numbers never loads pint. ``granheat.units.ureg`` is the registry, built on first access.
"""

import math
import re
from functools import lru_cache

from granheat.errors import ConfigError

#: the longest string :func:`to_si` reads [characters]
MAX_LENGTH = 100
#: the most characters of a bad string an error message repeats [characters]
ECHO_LENGTH = 40

_NUMBER = re.compile(r"\s*([+-]?(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?)")
_BARE_POWER = re.compile(r"(?<=[A-Za-z])(\d+)")  # m3 -> m**3
_POWER = re.compile(r"\*\*\s*\(?\s*[+-]?\s*([\d.]+)")
_STACKED_POWER = re.compile(r"\*\*\s*\(?\s*[+-]?\s*[\d.]+\s*\)?\s*\*\*")


@lru_cache(maxsize=1)
def registry():
    """The one pint registry (offset units such as degC convert to their base unit), built on
    the first call.

    Returns
    -------
    pint.UnitRegistry
        The registry.
    """
    import pint

    return pint.UnitRegistry(autoconvert_offset_to_baseunit=True)


def __getattr__(name: str):
    # `granheat.units.ureg` builds the registry where it is first used (PEP 562)
    if name == "ureg":
        return registry()
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


#: factors between units that granheat converts without pint (the legacy sweep columns'
#: degrees and the SI phase's radians)
_EXACT = {("deg", "rad"): math.pi / 180.0, ("rad", "deg"): 180.0 / math.pi}


def exact_factor(unit: str, to: str) -> float | None:
    """The factor from ``unit`` to ``to`` where it is known without pint (the same unit, or
    degrees and radians). Multiplicative only: no offset unit is in it.

    Parameters
    ----------
    unit : str
        The unit converted from.
    to : str
        The unit converted to.

    Returns
    -------
    float or None
        The factor, or None where pint is needed.
    """
    unit, to = unit.strip(), to.strip()
    return 1.0 if unit == to else _EXACT.get((unit, to))


def bare_number(text: str) -> float | None:
    """The number ``text`` holds when it is a number and nothing else ("573.15", " -2e-3 "):
    on the command line such a number is SI, as a number in a config file is.

    Parameters
    ----------
    text : str
        The text.

    Returns
    -------
    float or None
        The number, or None when ``text`` holds anything else.
    """
    match = _NUMBER.fullmatch(text.strip())
    return float(match.group(1)) if match else None


def echo(text: str) -> str:
    """``text`` quoted for an error message, cut to :data:`ECHO_LENGTH` characters.

    Parameters
    ----------
    text : str
        The text.

    Returns
    -------
    str
        The quoted text.
    """
    if len(text) <= ECHO_LENGTH:
        return repr(text)
    return repr(text[:ECHO_LENGTH]) + f"... ({len(text)} characters)"


def unit_text(text: str) -> str:
    """A unit expression in pint's spelling: ``^`` and a bare digit after a letter become
    ``**`` (``kg/m^3``, ``kg/m3`` -> ``kg/m**3``).

    Parameters
    ----------
    text : str
        The unit expression.

    Returns
    -------
    str
        The expression in pint's spelling.
    """
    return _BARE_POWER.sub(r"**\1", text.replace("^", "**"))


@lru_cache(maxsize=256)
def _unit(unit: str):
    """The pint unit of ``unit`` (pint's or :func:`unit_text`'s spelling); ValueError and
    pint's errors for a string that is not one."""
    text = unit_text(unit.strip())
    if _STACKED_POWER.search(text) or any(len(p) > 6 or float(p) > 99
                                          for p in _POWER.findall(text)):
        raise ValueError("exponents must be numbers up to 99, not stacked")
    ureg = registry()
    return ureg.Unit(text) if text else ureg.dimensionless


def _parse(text: str, unit: str, where: str) -> float:
    """The quantity in ``text`` ("3480 kg/m^3", "300 degC", "0.5") in ``unit``."""
    match = _NUMBER.match(text)
    magnitude = float(match.group(1)) if match else 1.0
    rest = text[match.end():] if match else text
    if rest.lstrip().startswith("/"):  # "2/s": the number is the numerator
        rest = "1" + rest.lstrip()
    factor = exact_factor(rest, unit) if match else None
    if factor is not None:  # no need of pint
        return magnitude * factor
    import pint

    try:
        quantity = registry().Quantity(magnitude, _unit(rest))
    except Exception as exc:  # pint raises several unrelated types on bad text
        raise ConfigError(f"{where}: cannot read {echo(text)} as a quantity in {unit}") from exc
    try:
        return float(quantity.to(_unit(unit)).magnitude)
    except pint.DimensionalityError as exc:
        raise ConfigError(f"{where}: {echo(text)} is not convertible to {unit}") from exc


def to_si(value, unit: str, where: str) -> float:
    """Return ``value`` as a float in ``unit``.

    NaN, infinities and booleans are rejected.

    Parameters
    ----------
    value : float or str
        A number (already in ``unit``) or a string with a unit ("300 degC"), at most
        :data:`~granheat.units.MAX_LENGTH` characters.
    unit : str
        The SI unit to convert to, such as "W/m/K".
    where : str
        The key or argument, for the error message.

    Returns
    -------
    float
        The value in ``unit``.

    Raises
    ------
    ConfigError
        If ``value`` is not a finite number or a quantity of ``unit``'s dimension.
    """
    if isinstance(value, bool):
        raise ConfigError(f"{where}: expected a number in {unit}, got {value!r}")
    if isinstance(value, (int, float)):
        try:
            result = float(value)
        except OverflowError:
            result = math.inf
        shown = repr(value) if math.isfinite(result) else echo(str(value))
    elif isinstance(value, str):
        if len(value) > MAX_LENGTH:
            raise ConfigError(f"{where}: {echo(value)} is longer than {MAX_LENGTH} characters; "
                              f"expected a number with a unit in {unit}")
        if not value.strip():
            raise ConfigError(f"{where}: an empty string; expected a number or a number with a "
                              f"unit in {unit}")
        result = _parse(value.strip(), unit, where)
        shown = echo(value)
    else:
        shown = repr(value)
        shown = shown if len(shown) <= ECHO_LENGTH else shown[:ECHO_LENGTH] + "..."
        raise ConfigError(f"{where}: expected a number or a string with a unit, got {shown}")
    if not math.isfinite(result):
        raise ConfigError(f"{where}: expected a finite number in {unit}, got {shown}")
    return result
