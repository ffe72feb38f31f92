"""Strict reading of TOML tables: every key known, every value checked.

:class:`Table` wraps a parsed TOML table with the path of its file and its own dotted name,
hands out validated values, and :meth:`Table.finish` rejects keys nobody asked for. The
same class serves case files, DEM recipes, studies and design files.
"""

import math
import tomllib
from pathlib import Path

from granheat import bounds
from granheat.errors import ConfigError
from granheat.inputs import read_text
from granheat.units import to_si

_MISSING = object()


def load_toml(path) -> dict:
    """Parse a TOML file, turning syntax and I/O errors into
    :class:`~granheat.errors.ConfigError` (the file passes :func:`granheat.inputs.read_text`)."""
    path = Path(path)
    text = read_text(path, ConfigError)
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError(f"{path}: not valid TOML ({exc})") from exc


def check_quantity(value, unit: str, where: str, raw=None, *, positive=False,
                   nonnegative=False, maximum=None, bound=None) -> float:
    """``value`` (a number in ``unit``, SI) checked: the sign rule (``positive``,
    ``nonnegative``), ``maximum`` and then ``bound`` (default: its unit's,
    :mod:`granheat.bounds`); a :class:`~granheat.errors.ConfigError` naming ``where`` and
    showing ``raw`` (what was written, default ``value``) otherwise. What :meth:`Table.quantity`
    and the dataclasses that check themselves (:mod:`granheat.dem.recipe`) check."""
    raw = value if raw is None else raw
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ConfigError(f"{where}: expected a number in {unit}, got {raw!r}")
    if positive and not value > 0:
        raise ConfigError(f"{where}: expected a positive value in {unit}, got {raw!r}")
    if nonnegative and value < 0:
        raise ConfigError(f"{where}: expected a value >= 0 in {unit}, got {raw!r}")
    if maximum is not None and value > maximum:
        raise ConfigError(f"{where}: expected at most {maximum} {unit}, got {raw!r}")
    return bounds.check(value, unit, where, bound, raw)


def check_integer(value, where: str, *, minimum=None, maximum=None) -> int:
    """``value`` checked to be an integer in [``minimum``, ``maximum``] (either may be None);
    a :class:`~granheat.errors.ConfigError` naming ``where`` otherwise."""
    if isinstance(value, bool) or not isinstance(value, int):
        raise ConfigError(f"{where}: expected an integer, got {value!r}")
    if minimum is not None and value < minimum:
        raise ConfigError(f"{where}: expected an integer >= {minimum}, got {value}")
    if maximum is not None and value > maximum:
        raise ConfigError(f"{where}: expected an integer <= {maximum}, got {value}")
    return value


def check_choice(value, choices, where: str):
    """``value`` checked to be one of ``choices`` (an enum); a
    :class:`~granheat.errors.ConfigError` naming ``where`` otherwise."""
    if value not in choices:
        options = ", ".join(repr(c) for c in choices)
        raise ConfigError(f"{where}: expected one of {options}, got {value!r}")
    return value


def check_boolean(value, where: str) -> bool:
    """``value`` checked to be true or false; a :class:`~granheat.errors.ConfigError` naming
    ``where`` otherwise."""
    if not isinstance(value, bool):
        raise ConfigError(f"{where}: expected true or false, got {value!r}")
    return value


class Table:
    """A TOML table being read: ``source`` is the file, ``name`` the dotted key path."""

    def __init__(self, data, source: str = "<config>", name: str = ""):
        if not isinstance(data, dict):
            raise ConfigError(f"{source}: {name or 'top level'}: expected a table")
        self.data = data
        self.source = str(source)
        self.name = name
        self._used: set[str] = set()

    def where(self, key: str) -> str:
        dotted = f"{self.name}.{key}" if self.name else key
        return f"{self.source}: {dotted}"

    def has(self, key: str) -> bool:
        return key in self.data

    def _raw(self, key, default):
        self._used.add(key)
        if key in self.data:
            return self.data[key]
        if default is _MISSING:
            raise ConfigError(f"{self.where(key)}: missing (required)")
        return default

    def quantity(self, key, unit: str, default=_MISSING, *, positive=False, nonnegative=False,
                 maximum=None, bound=None):
        """A number in ``unit`` (SI float); strings with units are converted. A missing key
        gives ``default`` as it is (it may be None or inf). A value given must also lie in
        ``bound`` (default: its unit's, :mod:`granheat.bounds`)."""
        if key not in self.data and default is not _MISSING:
            self._used.add(key)
            return default
        raw = self._raw(key, default)
        return check_quantity(to_si(raw, unit, self.where(key)), unit, self.where(key), raw,
                              positive=positive, nonnegative=nonnegative, maximum=maximum,
                              bound=bound)

    def quantities(self, key, unit: str, default=_MISSING, *, positive=False, min_length=1,
                   bound=None):
        """A list of numbers in ``unit``, each in ``bound`` (default: its unit's)."""
        raw = self._raw(key, default)
        if raw is None:
            return None
        if not isinstance(raw, list) or len(raw) < min_length:
            raise ConfigError(f"{self.where(key)}: expected a list of at least {min_length} "
                              f"values in {unit}")
        values = [to_si(item, unit, f"{self.where(key)}[{i}]") for i, item in enumerate(raw)]
        if positive and any(not v > 0 for v in values):
            raise ConfigError(f"{self.where(key)}: expected positive values in {unit}")
        for i, (item, value) in enumerate(zip(raw, values, strict=True)):
            bounds.check(value, unit, f"{self.where(key)}[{i}]", bound, item)
        return values

    def integer(self, key, default=_MISSING, *, minimum=None, maximum=None) -> int:
        raw = self._raw(key, default)
        if isinstance(raw, bool) or not isinstance(raw, int):
            if isinstance(raw, float) and math.isfinite(raw) and raw == int(raw):
                raw = int(raw)
            else:
                raise ConfigError(f"{self.where(key)}: expected an integer, got {raw!r}")
        return check_integer(raw, self.where(key), minimum=minimum, maximum=maximum)

    def choice(self, key, choices, default=_MISSING) -> str:
        """One of a fixed set of strings (an enum)."""
        return check_choice(self._raw(key, default), choices, self.where(key))

    def boolean(self, key, default=_MISSING) -> bool:
        return check_boolean(self._raw(key, default), self.where(key))

    def string(self, key, default=_MISSING) -> str:
        raw = self._raw(key, default)
        if raw is not None and not isinstance(raw, str):
            raise ConfigError(f"{self.where(key)}: expected a string, got {raw!r}")
        return raw

    def strings(self, key, default=_MISSING) -> list[str]:
        """A non-empty list of strings."""
        raw = self._raw(key, default)
        if not isinstance(raw, list) or not raw or not all(isinstance(x, str) for x in raw):
            raise ConfigError(f"{self.where(key)}: expected a non-empty list of strings")
        return raw

    def table(self, key, default=_MISSING) -> "Table | None":
        raw = self._raw(key, default)
        if raw is None:
            return None
        return Table(raw, self.source, f"{self.name}.{key}" if self.name else key)

    def tables(self, key, default=_MISSING) -> list["Table"]:
        """An array of tables (``[[key]]``)."""
        raw = self._raw(key, default)
        if not isinstance(raw, list) or not all(isinstance(item, dict) for item in raw):
            raise ConfigError(f"{self.where(key)}: expected an array of tables [[{key}]]")
        base = f"{self.name}.{key}" if self.name else key
        return [Table(item, self.source, f"{base}[{i}]") for i, item in enumerate(raw)]

    def finish(self) -> None:
        """Raise :class:`~granheat.errors.ConfigError` naming any key that was not read."""
        unknown = sorted(set(self.data) - self._used)
        if unknown:
            raise ConfigError(f"{self.where(unknown[0])}: unknown key (known here: "
                              f"{', '.join(sorted(self._used)) or 'none'})")
