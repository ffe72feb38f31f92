"""The unit parser: every spelling of a power, linear time, a length limit, a short echo."""

import math
import time

import pytest

from granheat.errors import ConfigError
from granheat.units import ECHO_LENGTH, MAX_LENGTH, to_si


@pytest.mark.parametrize("text", ["3480 kg/m^3", "3480 kg m^-3", "3480 kg/m3", "3480 kg/m**3",
                                  "3.48 g/cm^3", "3480kg/m3"])
@pytest.mark.parametrize("unit", ["kg/m3", "kg/m^3", "kg/m**3"])
def test_every_spelling_of_a_density_is_one_unit(text, unit):
    assert to_si(text, unit, "density") == pytest.approx(3480.0, rel=1e-12)


@pytest.mark.parametrize("text, unit, value", [
    ("300 degC", "K", 573.15), ("10 um", "m", 1e-5), ("5 mm/s", "m/s", 5e-3),
    ("-10 um", "m", -1e-5), (".5 mm", "m", 5e-4), ("1e-3m", "m", 1e-3), ("2 %", "", 0.02),
    ("1422 W*s**0.5/m**2/K", "W*s**0.5/m**2/K", 1422.0), ("1 W/m2/K", "W/m**2/K", 1.0),
    ("70 GPa", "Pa", 7e10), ("0.5", "dimensionless", 0.5), (12, "m", 12.0),
    ("2/s", "Hz", 2.0), ("1e-5 1/K", "1/K", 1e-5), ("3 W m^-1 K^-1", "W/m/K", 3.0),
])
def test_quantities(text, unit, value):
    assert to_si(text, unit or "dimensionless", "x") == pytest.approx(value, rel=1e-12)


@pytest.mark.parametrize("text", ["10**400 m", "9**9**9 m", "1 m**999", "1 m**2**3", "1e999 m",
                                  "nan m", "3 furlongs per", "", "1 m/s"])
def test_bad_or_dangerous_strings_are_config_errors(text):
    with pytest.raises(ConfigError) as exc:
        to_si(text, "m", "key")
    assert str(exc.value).startswith("key: ")


@pytest.mark.parametrize("unit", ["dimensionless", "m"])
@pytest.mark.parametrize("text", ["", "   "])
def test_an_empty_string_is_no_quantity(text, unit):
    """An empty string read as 1 where a dimensionless number was expected (a restitution,
    an emissivity); found by tests/test_reliability_properties.py."""
    with pytest.raises(ConfigError, match="^key: an empty string"):
        to_si(text, unit, "key")


@pytest.mark.parametrize("n", [10_000, 100_000, 1_000_000])
def test_long_strings_answer_at_once_and_echo_little(n):
    for text in ("1" * n + " m", "1 " + "m*" * (n // 2) + "m", "x" * n):
        start = time.perf_counter()
        with pytest.raises(ConfigError) as exc:
            to_si(text, "m", "key")
        # a million characters are scanned in about 2 ms; 0.1 s leaves room for a busy CI
        assert time.perf_counter() - start < 0.1
        message = str(exc.value)
        assert len(message) < 2 * ECHO_LENGTH + 100 and str(MAX_LENGTH) in message


def test_strings_up_to_the_limit_are_read():
    text = "1" + " " * (MAX_LENGTH - 3) + "mm"
    assert len(text) == MAX_LENGTH and to_si(text, "m", "x") == pytest.approx(1e-3)


def test_the_factors_known_without_pint_are_pints():
    """exact_factor's shortcuts (same unit, degrees and radians) give pint's own values."""
    import pint

    from granheat.units import exact_factor, to_si

    ureg = pint.UnitRegistry()
    for a, b in (("deg", "rad"), ("rad", "deg"), ("K", "K")):
        assert exact_factor(a, b) == pytest.approx(ureg.Quantity(1.0, a).to(b).magnitude,
                                                   rel=1e-15)
    assert exact_factor("mK", "K") is None and exact_factor("degC", "K") is None
    assert to_si("180 deg", "rad", "x") == pytest.approx(math.pi, rel=1e-15)
    assert to_si("300 degC", "degC", "x") == 300.0
