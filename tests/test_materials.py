"""Materials library: data files, interpolation rules, CoolProp air against Table S1."""

import math

import numpy as np
import pytest

from granheat.errors import ConfigError
from granheat.materials import air, available, material
from granheat.units import to_si

# Table S1 of the paper (textbook air table, Cengel): T [degC] -> (k, rho, c)
TABLE_S1_AIR = {300: (0.044, 0.616, 1044), 450: (0.053, 0.488, 1081), 650: (0.063, 0.383, 1125)}


@pytest.mark.parametrize("t_c", sorted(TABLE_S1_AIR))
def test_coolprop_air_matches_table_s1_within_3_percent(t_c):
    """CoolProp's air (Lemmon 2000/2004) vs the paper's textbook table: within 3 %."""
    t = t_c + 273.15
    k, rho, c = TABLE_S1_AIR[t_c]
    assert air.conductivity(t) == pytest.approx(k, rel=0.03)
    assert air.density(t) == pytest.approx(rho, rel=0.03)
    assert air.specific_heat(t) == pytest.approx(c, rel=0.03)


def test_air_density_is_ideal_gas_and_mean_free_path_scales_as_t_over_p():
    """At 1 atm and 300-650 degC air is ideal to < 0.1 %; lambda = (mu/p) sqrt(pi R T/2) is
    68 nm at 25 degC (kinetic-theory value, e.g. Jennings 1988: 67.3 nm) within 3 %."""
    t = 573.15
    assert air.density(t) == pytest.approx(air.ATMOSPHERE / (287.05 * t), rel=1e-3)
    assert air.mean_free_path(298.15) == pytest.approx(67.3e-9, rel=0.03)
    assert air.mean_free_path(t, 2 * air.ATMOSPHERE) == pytest.approx(
        air.mean_free_path(t) / 2, rel=1e-3)


def test_air_rejects_out_of_range():
    with pytest.raises(ConfigError, match="air"):
        air.conductivity(10.0)
    with pytest.raises(ConfigError, match="pressure"):
        air.conductivity(300.0, -1.0)


def test_table_s1_values_and_interpolation():
    steel = material("stainless-316")
    assert steel.value("conductivity", 573.15) == 18.3
    assert steel.value("conductivity", 648.15) == pytest.approx((18.3 + 20.6) / 2)
    assert steel.value("density") == 7751
    hsp = material("hsp-40-70")
    assert hsp.value("particle_diameter") == 404e-6
    assert material("cp-40-100").value("particle_diameter") == 275e-6
    assert hsp.value("specific_heat", 723.15) == 1101


def test_outside_table_is_an_error_unless_extrapolating():
    steel = material("stainless-316")
    with pytest.raises(ConfigError, match="outside the table"):
        steel.value("conductivity", 300.0)
    slope = (20.6 - 18.3) / 150.0
    assert steel.value("conductivity", 473.15, extrapolate=True) == pytest.approx(
        18.3 - 100 * slope)


def test_solid_conductivity_is_per_metre_kelvin_not_per_square_metre():
    """The paper prints W m^-2 K^-1 (a typo); the library stores W/m/K, 4.51-5.21."""
    hsp = material("hsp-40-70")
    prop = hsp.properties["solid_conductivity"]
    assert prop.unit == "W/m/K"
    assert {prop.at(573.15), prop.at(923.15)} == {5.21, 4.51}
    assert to_si(f"{prop.at(573.15)} W/m/K", "W/m/K", "x") == 5.21


def test_borosilicate_effusivity_is_consistent_and_has_uncertainty():
    glass = material("borosilicate")
    e = math.sqrt(glass.value("conductivity") * glass.value("density")
                  * glass.value("specific_heat"))
    assert e == pytest.approx(glass.value("effusivity"), rel=1e-3)
    assert 1375 <= glass.value("effusivity") <= 1470
    assert glass.value("effusivity_uncertainty") > 0
    assert "Corning 7740" in glass.source


def test_every_material_states_a_source():
    for name in available():
        assert len(material(name).source) > 20, name


def test_unknown_material_and_property():
    with pytest.raises(ConfigError, match="unknown material"):
        material("unobtainium")
    with pytest.raises(ConfigError, match="no property"):
        material("stainless-316").value("viscosity")


def test_units_accept_strings_and_reject_nonsense():
    assert to_si("10 um", "m", "t") == pytest.approx(10e-6)
    assert to_si("300 degC", "K", "t") == pytest.approx(573.15)
    assert to_si("5 mm/s", "m/s", "u") == pytest.approx(0.005)
    for bad in ("abc", "3 kg", float("nan"), True, [1]):
        with pytest.raises(ConfigError):
            to_si(bad, "m", "t")


def test_one_atmosphere_table_is_coolprops_air():
    """At 101 325 Pa granheat interpolates CoolProp's air from a 1 K table (17 digits)
    instead of importing CoolProp. Against CoolProp itself: at the table's temperatures to
    1e-15; between them within the cubic interpolation error (3/128) (1 K)^4 |d4f/dT4|, which
    for the ideal-gas density (~ 1/T, d4f/dT4 / f = 24/T^4) is 5.5e-11 at 300 K: 2e-10 from
    300 K up. Below 300 K the conductivity curves more (its dilute-gas and critical terms):
    3.8e-9 measured at 200-300 K, 1e-8 there. Other pressures and temperatures ask CoolProp."""
    from CoolProp.CoolProp import PropsSI

    keys = {"conductivity": "L", "density": "D", "specific_heat": "C", "viscosity": "V"}
    for t in (200.0, 573.0, 2000.0):
        for name, key in keys.items():
            ref = PropsSI(key, "T", t, "P", air.ATMOSPHERE, "Air")
            assert getattr(air, name)(t) == pytest.approx(ref, rel=1e-15)
    for t in np.arange(200.5, 2000.0, 7.0):
        tolerance = 1e-8 if t < 300.0 else 2e-10
        for name, key in keys.items():
            ref = PropsSI(key, "T", t, "P", air.ATMOSPHERE, "Air")
            assert getattr(air, name)(t) == pytest.approx(ref, rel=tolerance)
        gamma = (PropsSI("C", "T", t, "P", air.ATMOSPHERE, "Air")
                 / PropsSI("O", "T", t, "P", air.ATMOSPHERE, "Air"))
        assert air.heat_capacity_ratio(t) == pytest.approx(gamma, rel=tolerance)
    # off the table: CoolProp, exactly
    for t, p in ((150.0, air.ATMOSPHERE), (573.0, 5e4)):
        assert air.conductivity(t, p) == PropsSI("L", "T", t, "P", p, "Air")
