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
    """Parse a TOML file, turning syntax and I/O errors into :class:`ConfigError` (the file
    passes :func:`granheat.inputs.read_text`)."""
    path = Path(path)
    text = read_text(path, ConfigError)
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError(f"{path}: not valid TOML ({exc})") from exc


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
        value = to_si(raw, unit, self.where(key))
        if positive and not value > 0:
            raise ConfigError(f"{self.where(key)}: expected a positive value in {unit}, "
                              f"got {raw!r}")
        if nonnegative and value < 0:
            raise ConfigError(f"{self.where(key)}: expected a value >= 0 in {unit}, got {raw!r}")
        if maximum is not None and value > maximum:
            raise ConfigError(f"{self.where(key)}: expected at most {maximum} {unit}, "
                              f"got {raw!r}")
        return bounds.check(value, unit, self.where(key), bound, raw)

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
        if minimum is not None and raw < minimum:
            raise ConfigError(f"{self.where(key)}: expected an integer >= {minimum}, got {raw}")
        if maximum is not None and raw > maximum:
            raise ConfigError(f"{self.where(key)}: expected an integer <= {maximum}, got {raw}")
        return raw

    def choice(self, key, choices, default=_MISSING) -> str:
        """One of a fixed set of strings (an enum)."""
        raw = self._raw(key, default)
        if raw not in choices:
            options = ", ".join(repr(c) for c in choices)
            raise ConfigError(f"{self.where(key)}: expected one of {options}, got {raw!r}")
        return raw

    def boolean(self, key, default=_MISSING) -> bool:
        raw = self._raw(key, default)
        if not isinstance(raw, bool):
            raise ConfigError(f"{self.where(key)}: expected true or false, got {raw!r}")
        return raw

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
        """Raise :class:`ConfigError` naming any key that was not read."""
        unknown = sorted(set(self.data) - self._used)
        if unknown:
            raise ConfigError(f"{self.where(unknown[0])}: unknown key (known here: "
                              f"{', '.join(sorted(self._used)) or 'none'})")
