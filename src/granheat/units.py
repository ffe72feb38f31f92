"""Units at the boundary: one pint registry, SI floats inside.

Config values may be plain numbers (taken as SI) or strings with a unit ("10 um", "300 degC",
"5 mm/s"). :func:`to_si` converts either to a float in the requested SI unit.

pint is imported, and its registry built (about 0.25 s of CPU together), on the first string
that needs it: a number passes through without them, so a command whose inputs are plain SI
numbers never loads pint. ``granheat.units.ureg`` is the registry, built on first access.
"""

import math
from functools import lru_cache

from granheat.errors import ConfigError


@lru_cache(maxsize=1)
def registry():
    """The one pint registry (offset units such as degC convert to their base unit), built
    on the first call."""
    import pint

    return pint.UnitRegistry(autoconvert_offset_to_baseunit=True)


def __getattr__(name: str):
    # `granheat.units.ureg` builds the registry where it is first used (PEP 562)
    if name == "ureg":
        return registry()
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


@lru_cache(maxsize=256)
def _unit(unit: str):
    return registry().Unit(unit)


def to_si(value, unit: str, where: str) -> float:
    """Return ``value`` as a float in ``unit`` (an SI unit string such as "W/m/K").

    ``value`` is a number (already in ``unit``) or a string with a unit. ``where`` names the
    key or argument, for the error message. NaN, infinities and booleans are rejected.
    """
    if isinstance(value, bool):
        raise ConfigError(f"{where}: expected a number in {unit}, got {value!r}")
    if isinstance(value, (int, float)):
        result = float(value)
    elif isinstance(value, str):
        import pint

        ureg = registry()
        text = value.strip()
        try:
            quantity = ureg.Quantity(text)
        except Exception as exc:  # pint raises several unrelated types on bad text
            raise ConfigError(f"{where}: cannot read {value!r} as a quantity in {unit}") from exc
        try:
            if isinstance(quantity, (int, float)):
                result = float(ureg.Quantity(quantity, "dimensionless").to(_unit(unit)).magnitude)
            else:
                result = float(quantity.to(_unit(unit)).magnitude)
        except pint.DimensionalityError as exc:
            raise ConfigError(f"{where}: {value!r} is not convertible to {unit}") from exc
    else:
        raise ConfigError(f"{where}: expected a number or a string with a unit, got {value!r}")
    if not math.isfinite(result):
        raise ConfigError(f"{where}: expected a finite number in {unit}, got {value!r}")
    return result
