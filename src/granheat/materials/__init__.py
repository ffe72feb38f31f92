"""Material property library: data files with their sources, interpolated in temperature.

Each material is a TOML file in ``materials/data``, or a file of the user's: given by its
path, or by its name (the file's stem) in a directory listed in the environment variable
``GRANHEAT_MATERIALS`` (``os.pathsep``-separated; a study adds its own material files' folders
there, so that the processes it starts find them too). A property is
either a constant or a table against temperature [K]; between table points it is linearly
interpolated, and outside the table range it is an error unless the caller passes
``extrapolate=True`` (then the end segments are extended linearly). Gas properties come
from CoolProp, see :mod:`granheat.materials.air`.
"""

import os
import re
from dataclasses import dataclass
from functools import lru_cache
from importlib import resources
from pathlib import Path

import numpy as np

from granheat import bounds
from granheat.errors import ConfigError
from granheat.tomlconfig import Table, load_toml
from granheat.units import echo, to_si


@dataclass(frozen=True)
class PropertyTable:
    """One property: a constant or values against temperature.

    Parameters
    ----------
    name : str
        The property's name ("solid_conductivity").
    unit : str
        The unit of the values (SI for the properties granheat reads).
    temperatures : tuple of float
        Table temperatures [K], increasing; empty for a constant.
    values : tuple of float
        The values, one per temperature (one for a constant), in ``unit``.
    """

    name: str
    unit: str
    temperatures: tuple[float, ...]
    values: tuple[float, ...]

    def at(self, temperature=None, *, extrapolate: bool = False) -> float | np.ndarray:
        """Value at ``temperature``, in the table's ``unit``.

        Linear interpolation between the table points (:func:`numpy.interp`, so a table point
        gives its own value); beyond the table an error unless ``extrapolate``, which extends
        the end segments linearly.

        Parameters
        ----------
        temperature : float or array_like, optional
            Temperature [K]; None only for a constant.
        extrapolate : bool, optional
            Extend the end segments linearly beyond the table.

        Returns
        -------
        float or numpy.ndarray
            A float for a scalar temperature (or none, for a constant), an array of the
            temperature's shape for an array.

        Raises
        ------
        ConfigError
            If a table property gets no temperature, or one outside the table without
            ``extrapolate``.
        """
        if temperature is None:
            if self.temperatures:
                raise ConfigError(f"{self.name} depends on temperature: give a temperature")
            return self.values[0]
        temps = np.asarray(temperature, dtype=float)
        if len(self.values) == 1:
            result = np.full(temps.shape, float(self.values[0]))
        else:
            result = self._interpolate(temps, extrapolate)
        return float(result) if result.ndim == 0 else result

    def _interpolate(self, temps: np.ndarray, extrapolate: bool) -> np.ndarray:
        t = np.asarray(self.temperatures)
        v = np.asarray(self.values)
        lo, hi = t[0], t[-1]
        # a tolerance of 1e-9 K: a mean of two temperatures at the table's end may round
        # just past it
        too_far = ~((temps >= lo - 1e-9) & (temps <= hi + 1e-9))
        if np.any(too_far) and not extrapolate:
            bad = float(temps[too_far].flat[0])
            raise ConfigError(
                f"{self.name}: temperature {bad:.2f} K is outside the table "
                f"({lo:.2f}-{hi:.2f} K); allow extrapolation (extrapolate = true in a "
                f"config file, extrapolate=True in Python) to extend it linearly")
        i = np.where(temps < lo, 0, len(t) - 2)
        extended = v[i] + (v[i + 1] - v[i]) / (t[i + 1] - t[i]) * (temps - t[i])
        return np.where((temps < lo) | (temps > hi), extended, np.interp(temps, t, v))


@dataclass(frozen=True)
class Material:
    """A named material with its properties and the source of the data.

    Parameters
    ----------
    name : str
        The material's name.
    kind : str
        "solid", "particles" or "gas".
    description : str
        What the material is.
    source : str
        Where the data come from.
    properties : dict
        {name: PropertyTable}.
    """

    name: str
    kind: str
    description: str
    source: str
    properties: dict

    def value(self, prop: str, temperature: float | None = None, *,
              extrapolate: bool = False) -> float:
        """Property ``prop`` at ``temperature``, in SI.

        Parameters
        ----------
        prop : str
            The property's name.
        temperature : float, optional
            Temperature [K]; None for a constant property.
        extrapolate : bool, optional
            Extend a table's end segments linearly beyond its range.

        Returns
        -------
        float
            The value in the property's unit (the table's ``unit``).

        Raises
        ------
        ConfigError
            If the material has no such property, or the temperature is missing or
            outside the table.
        """
        if prop not in self.properties:
            known = ", ".join(sorted(self.properties))
            raise ConfigError(f"material {self.name!r} has no property {prop!r} (has: {known})")
        return self.properties[prop].at(temperature, extrapolate=extrapolate)

    def has(self, prop: str) -> bool:
        """Whether the material gives property ``prop``.

        Parameters
        ----------
        prop : str
            The property's name.

        Returns
        -------
        bool
            True if it does.
        """
        return prop in self.properties


#: the SI unit of each property granheat reads from a material; a file may give the
#: property in any unit of the same dimension, and its values are converted to this one
PROPERTY_UNITS = {
    "density": "kg/m3", "particle_density": "kg/m3", "bed_density": "kg/m3",
    "conductivity": "W/m/K", "solid_conductivity": "W/m/K", "specific_heat": "J/kg/K",
    "youngs_modulus": "Pa", "poisson_ratio": "dimensionless", "restitution": "dimensionless",
    "friction": "dimensionless", "rolling_friction": "dimensionless",
    "emissivity": "dimensionless", "particle_diameter": "m",
    "effusivity": "W*s**0.5/m**2/K", "effusivity_uncertainty": "W*s**0.5/m**2/K",
}
#: properties with a bound narrower than their unit's (docs/bounds.md)
PROPERTY_BOUNDS = {"density": bounds.SOLID_DENSITY, "particle_density": bounds.SOLID_DENSITY,
                   "bed_density": bounds.SOLID_DENSITY, "youngs_modulus": bounds.MODULUS,
                   "particle_diameter": bounds.PARTICLE_DIAMETER}
#: known properties that may be zero; the others of PROPERTY_UNITS must be positive
MAY_BE_ZERO = {"friction", "rolling_friction", "emissivity", "effusivity_uncertainty"}


def _check_value(value: float, name: str, unit: str, where: str) -> None:
    if name in PROPERTY_UNITS and (value < 0 or (value == 0 and name not in MAY_BE_ZERO)):
        sign = ">= 0" if name in MAY_BE_ZERO else "> 0"
        raise ConfigError(f"{where}: {name} must be {sign}, got {value:g} {unit}")
    bounds.check(value, unit, where, PROPERTY_BOUNDS.get(name))


def _property_unit(table: Table, name: str) -> tuple[str, str, float]:
    """The unit the file gives property ``name`` in, the unit it is stored in (the SI unit
    of a known property, the file's own for another) and the factor from one to the other."""
    given = table.string("unit")
    unit = PROPERTY_UNITS.get(name, given)
    try:
        factor = to_si(f"1 {given}", unit, table.where("unit"))
    except ConfigError as exc:
        hint = f"a unit of {PROPERTY_UNITS[name]}" if name in PROPERTY_UNITS else "a unit"
        raise ConfigError(f"{table.where('unit')}: expected {hint}, got {echo(given)}") \
            from exc
    if not factor > 0:
        raise ConfigError(f"{table.where('unit')}: expected a unit, got {echo(given)}")
    return given, unit, factor


def _read_property(table: Table, name: str) -> PropertyTable:
    given, unit, factor = _property_unit(table, name)
    if table.has("value"):
        value = table.quantity("value", given) * factor
        _check_value(value, name, unit, table.where("value"))
        table.finish()
        return PropertyTable(name, unit, (), (value,))
    temps = table.quantities("temperature_K", "K", positive=True)
    values = [v * factor for v in table.quantities("values", given)]
    for i, value in enumerate(values):
        _check_value(value, name, unit, f"{table.where('values')}[{i}]")
    table.finish()
    if len(temps) != len(values):
        raise ConfigError(f"{table.where('values')}: {len(values)} values for "
                          f"{len(temps)} temperatures")
    if any(b <= a for a, b in zip(temps, temps[1:], strict=False)):
        raise ConfigError(f"{table.where('temperature_K')}: temperatures must increase")
    return PropertyTable(name, unit, tuple(temps), tuple(values))


def read_material(path) -> Material:
    """Read a material file (TOML with a ``[material]`` table and ``[properties.*]``).

    Parameters
    ----------
    path : str or path-like
        The material file.

    Returns
    -------
    Material
        The material, its values in SI.

    Raises
    ------
    ConfigError
        If the file is not a valid material file, naming the file and key.
    """
    top = Table(load_toml(path), str(path))
    head = top.table("material")
    name = head.string("name")
    kind = head.choice("kind", ("solid", "particles", "gas"))
    description = head.string("description", "")
    source = head.string("source")
    head.finish()
    props_table = top.table("properties")
    props = {key: _read_property(props_table.table(key), key) for key in props_table.data}
    props_table.finish()
    top.finish()
    return Material(name, kind, description, source, props)


def _data_dir():
    return resources.files("granheat.materials") / "data"


def available() -> list[str]:
    """Names of the built-in materials.

    Returns
    -------
    list of str
        The names, sorted.
    """
    return sorted(p.name[:-5] for p in _data_dir().iterdir() if p.name.endswith(".toml"))


#: environment variable with the folders of the user's material files (os.pathsep-separated)
MATERIALS_ENV = "GRANHEAT_MATERIALS"


def user_material_dirs() -> list[Path]:
    """The folders named in ``GRANHEAT_MATERIALS``, searched after the built-in materials.

    Returns
    -------
    list of pathlib.Path
        The folders, in their order in the variable.
    """
    return [Path(d) for d in os.environ.get(MATERIALS_ENV, "").split(os.pathsep) if d]


def add_user_material_dirs(folders) -> None:
    """Put ``folders`` first in ``GRANHEAT_MATERIALS`` of this process.

    The processes it starts inherit them; their files win over same-named ones in the
    folders already there (the built-ins still come first).

    Parameters
    ----------
    folders : iterable of str or path-like
        Folders of material files.
    """
    first = list(dict.fromkeys(str(Path(f).resolve()) for f in folders))
    rest = [str(d) for d in user_material_dirs() if str(d) not in first]
    os.environ[MATERIALS_ENV] = os.pathsep.join(first + rest)


#: what a material's name may be (a file's stem; it reaches file names, never LAMMPS)
MATERIAL_NAME = re.compile(r"[A-Za-z0-9][A-Za-z0-9_.-]{0,63}")


def user_material_file(name: str) -> Path | None:
    """The file that ``name`` finds in the folders of ``GRANHEAT_MATERIALS``.

    Parameters
    ----------
    name : str
        A material name (a file's stem).

    Returns
    -------
    pathlib.Path or None
        ``name``.toml in the first folder that holds it, or None.
    """
    return next((d / f"{name}.toml" for d in user_material_dirs()
                 if (d / f"{name}.toml").is_file()), None)


def material(name_or_path: str) -> Material:
    """A built-in material by name, a material file by path, or by name in a folder of
    ``GRANHEAT_MATERIALS``. Files are read again when they change.

    Parameters
    ----------
    name_or_path : str
        A name ("stainless-316") or the path of a material .toml file.

    Returns
    -------
    Material
        The material.

    Raises
    ------
    ConfigError
        If no material has that name or path, or its file is invalid.
    """
    if name_or_path in _built_in_names():
        return _built_in(name_or_path)
    path = Path(name_or_path)
    if not (path.suffix == ".toml" and path.exists()):
        path = user_material_file(name_or_path)
        if path is None:
            raise ConfigError(f"unknown material {name_or_path!r} (built-in: "
                              f"{', '.join(available())}; or give the path of a material "
                              f".toml file, or put it in a folder named in {MATERIALS_ENV})")
    path = path.resolve()
    return _read_file(path, path.stat().st_mtime_ns)


@lru_cache(maxsize=1)
def _built_in_names() -> frozenset:
    return frozenset(available())


@lru_cache(maxsize=64)
def _built_in(name: str) -> Material:
    with resources.as_file(_data_dir() / f"{name}.toml") as real:
        return read_material(real)


@lru_cache(maxsize=64)
def _read_file(path: Path, mtime_ns: int) -> Material:
    """A user's material file, cached by its path and modification time."""
    return read_material(path)


__all__ = ["MATERIALS_ENV", "MATERIAL_NAME", "Material", "PropertyTable",
           "add_user_material_dirs", "available", "material", "read_material", "to_si",
           "user_material_dirs", "user_material_file"]
