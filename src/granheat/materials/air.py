"""Air properties at any temperature and pressure, from CoolProp.

CoolProp's pseudo-pure "Air" (Lemmon et al. 2000 equation of state, Lemmon & Jacobsen 2004
transport) is used in place of the textbook table of Table S1 (Cengel); the two agree within
3 % over 300-650 degC (see tests/test_materials.py). The mean free path uses the kinetic-theory
relation of a hard-sphere gas, lambda = (mu/p) * sqrt(pi R T / (2 M)) (Chapman & Cowling;
e.g. Bird, Molecular Gas Dynamics, Eq. 4.52), which is the standard choice for
Smoluchowski gap corrections.

At one atmosphere (exactly 101 325 Pa) and 200-2000 K the values are CoolProp's own,
tabulated every 1 K to 17 digits (``data/air-1atm.csv``, written by
scripts/make_air_table.py) and interpolated by cubic Lagrange polynomials through the four
nearest points: CoolProp's import costs about 1.3 s of CPU (its fluid library loads then),
twice a whole ``granheat mpr fit``. The interpolation error in mid-interval,
(3/128) (1 K)^4 abs(f''''), is largest for the ideal-gas density (~ 1/T, f''''/f = 24/T^4):
4e-10 of the value at 200 K and 4e-12 at 573 K (tests/test_materials.py). Any other pressure
or temperature asks CoolProp.
"""

import functools
import math
from importlib.resources import files

import numpy as np

from granheat.errors import ConfigError

ATMOSPHERE = 101325.0  # Pa
_R_AIR = 8.314462618 / 0.02896546  # J/kg/K, CoolProp's molar mass of Air
#: CoolProp's output keys in the order of the table's columns after the temperature
_KEYS = ("L", "D", "C", "O", "V")


@functools.lru_cache(maxsize=1)
def _table() -> np.ndarray:
    """(N, 6) [SI]: temperature and CoolProp's L, D, C, O, V at one atmosphere."""
    path = files("granheat.materials") / "data" / "air-1atm.csv"
    return np.loadtxt(str(path), delimiter=",", skiprows=1)


def _cubic(grid: np.ndarray, values: np.ndarray, x: float) -> float:
    """Cubic Lagrange interpolation through the four points of the uniform ``grid`` around
    ``x`` (the stencil kept inside the table at its ends)."""
    h = grid[1] - grid[0]
    i = min(max(int((x - grid[0]) // h), 1), len(grid) - 3)
    s = (x - grid[i]) / h
    w = (-s * (s - 1) * (s - 2) / 6, (s + 1) * (s - 1) * (s - 2) / 2,
         -(s + 1) * s * (s - 2) / 2, (s + 1) * s * (s - 1) / 6)
    return float(sum(wk * values[i - 1 + k] for k, wk in enumerate(w)))


def _props(key: str, temperature: float, pressure: float) -> float:
    """CoolProp's ``key`` of air at ``temperature`` [K], ``pressure`` [Pa] (SI), from the
    one-atmosphere table where it applies."""
    _check(temperature, pressure)
    table = _table() if pressure == ATMOSPHERE else None
    if table is not None and table[0, 0] <= temperature <= table[-1, 0]:
        return _cubic(table[:, 0], table[:, 1 + _KEYS.index(key)], temperature)
    from CoolProp.CoolProp import PropsSI

    return float(PropsSI(key, "T", temperature, "P", pressure, "Air"))


def _check(temperature: float, pressure: float) -> None:
    if not (math.isfinite(temperature) and 60.0 <= temperature <= 2000.0):
        raise ConfigError(f"air: temperature {temperature!r} K outside CoolProp's 60-2000 K")
    if not (math.isfinite(pressure) and 0.0 < pressure <= 2.0e8):
        raise ConfigError(f"air: pressure {pressure!r} Pa must be positive")


def conductivity(temperature: float, pressure: float = ATMOSPHERE) -> float:
    """Thermal conductivity of air [W/m/K] at ``temperature`` [K], ``pressure`` [Pa]."""
    return _props("L", temperature, pressure)


def density(temperature: float, pressure: float = ATMOSPHERE) -> float:
    """Density of air [kg/m3]."""
    return _props("D", temperature, pressure)


def specific_heat(temperature: float, pressure: float = ATMOSPHERE) -> float:
    """Isobaric specific heat of air [J/kg/K]."""
    return _props("C", temperature, pressure)


def viscosity(temperature: float, pressure: float = ATMOSPHERE) -> float:
    """Dynamic viscosity of air [Pa s]."""
    return _props("V", temperature, pressure)


def heat_capacity_ratio(temperature: float, pressure: float = ATMOSPHERE) -> float:
    """cp/cv of air [-]."""
    return _props("C", temperature, pressure) / _props("O", temperature, pressure)


def prandtl(temperature: float, pressure: float = ATMOSPHERE) -> float:
    """Prandtl number of air [-]."""
    return (specific_heat(temperature, pressure) * viscosity(temperature, pressure)
            / conductivity(temperature, pressure))


def mean_free_path(temperature: float, pressure: float = ATMOSPHERE) -> float:
    """Molecular mean free path of air [m]: lambda = (mu/p) sqrt(pi R T / 2)."""
    mu = viscosity(temperature, pressure)
    return mu / pressure * math.sqrt(math.pi * _R_AIR * temperature / 2.0)
