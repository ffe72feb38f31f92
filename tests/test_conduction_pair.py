"""Pair conductance models and bed properties against closed forms and quadrature."""

import math

import numpy as np
import pytest
from scipy.integrate import quad

from granheat.conduction.conductance import (
    body_resistance,
    contact_conductance,
    contact_radius,
    gas_gap_conductance,
    overlap_circle_radius,
    radiation_conductance,
)
from granheat.conduction.properties import (
    STEFAN_BOLTZMANN,
    bed_properties,
    modified_mean_free_path,
    radiative_exchange_coefficient,
    vdi_accommodation_coefficient,
)
from granheat.materials import air

R = 2.0e-4


def _column_quad(r1, r2, d, rf, ks, kg, jump, beta):
    """The same column integral by adaptive quadrature (independent of the Gauss rule)."""
    plane = math.isinf(r2)
    rc = float(overlap_circle_radius(r1, r2, d))

    def f(r):
        z1 = math.sqrt(max(r1 * r1 - r * r, 0.0))
        z2 = 0.0 if plane else math.sqrt(max(r2 * r2 - r * r, 0.0))
        n = (r < r1) + (1 if plane else (r < r2))
        s = min(z1, beta * r) + (0.0 if plane else min(z2, beta * r))
        return 2 * math.pi * r / (s / ks + (max(d - z1 - z2, 0.0) + 0.5 * n * jump) / kg)

    points = [p for p in (r1, r2) if rc < p < rf]
    return quad(f, rc, rf, points=points or None, limit=400, epsrel=1e-10)[0]


@pytest.mark.parametrize("case", [
    (R, R, 2 * R + 1e-6, 1.1 * R, 5.0, 0.05, 1e-6, 1.0),      # near contact, rarefied
    (R, R, 2 * R, 1.13 * R, 5.0, 0.05, 0.0, 1.0),             # touching
    (R, R, 2 * R - 1e-6, 0.7 * R, 5.0, 0.05, 1e-6, np.inf),  # overlap, straight columns
    (R, 1.3 * R, 2.3 * R + 5e-5, R, 1.0, 0.1, 0.0, 1.0),      # unequal, wide gap
    (R, np.inf, R + 1e-7, 0.9 * R, 5.0, 0.05, 1e-6, 1.0),     # sphere-wall
])
def test_gas_gap_matches_adaptive_quadrature(case):
    # the 24-point Gauss rule in log(r) against QUADPACK: 1e-3 covers the kinks at r = r_i
    assert float(gas_gap_conductance(*case)) == pytest.approx(_column_quad(*case), rel=1e-3)


def test_sphere_wall_columns_closed_form_and_jump_shift():
    # straight columns, perfectly conducting sphere: G = 2 pi k [(u_f - R) + (h + R) ln((h + R
    # - u_f)/h)] with u_f = sqrt(R^2 - r_f^2) (integral of 2 pi r k/(h + R - sqrt(R^2 - r^2)))
    h, rf, kg = 2e-6, 0.8 * R, 0.05
    uf = math.sqrt(R**2 - rf**2)
    exact = 2 * math.pi * kg * ((uf - R) + (h + R) * math.log((h + R - uf) / h))
    g = gas_gap_conductance(R, np.inf, R + h, rf, 1e15, kg, 0.0, np.inf)
    assert float(g) == pytest.approx(exact, rel=1e-6)  # quadrature only
    # the Smoluchowski length adds l to every column that meets two surfaces
    jump = 0.7e-6
    shifted = gas_gap_conductance(R, np.inf, R + h + jump, rf, 1e15, kg, 0.0, np.inf)
    assert float(gas_gap_conductance(R, np.inf, R + h, rf, 1e15, kg, jump, np.inf)) == \
        pytest.approx(float(shifted), rel=1e-6)


def test_gas_gap_vectorised_and_monotone():
    gaps = np.array([-1e-6, 0.0, 1e-7, 1e-6, 1e-5, 1e-4])
    g = gas_gap_conductance(R, R, 2 * R + gaps, 1.1 * R, 5.0, 0.05, 1e-6)
    assert g.shape == gaps.shape
    assert np.all(np.diff(g[1:]) < 0.0)  # conductance falls as the gap opens


def test_near_contact_grows_like_batchelor_obrien():
    # Batchelor & O'Brien (1977): touching spheres, H/(k_g R) ~ pi ln(alpha^2) + const for
    # alpha >> 1; the slope per decade of alpha must be close to 2 pi ln 10 = 14.5
    def h(alpha):
        return float(gas_gap_conductance(R, R, 2 * R, R, alpha, 1.0)) / R
    slope = (h(1e5) - h(1e4))
    assert slope == pytest.approx(2 * math.pi * math.log(10), rel=0.05)  # asymptotic regime


def test_contact_radius_hertz_and_modulus_correction():
    delta = 1e-6
    assert float(contact_radius(R, R, delta)) == pytest.approx(math.sqrt(R / 2 * delta))
    assert float(contact_radius(R, np.inf, delta)) == pytest.approx(math.sqrt(R * delta))
    # a ~ E^(-1/3) at fixed load: E_sim/E_real = 1e-3 shrinks a tenfold
    assert float(contact_radius(R, R, delta, 1e-3)) == pytest.approx(
        0.1 * math.sqrt(R / 2 * delta), rel=1e-12)
    assert float(contact_radius(R, R, -1e-6)) == 0.0


def test_contact_and_body_and_radiation_closed_forms():
    assert float(contact_conductance(1e-5, 5.0)) == pytest.approx(2 * 5.0 * 1e-5)
    assert float(contact_conductance(1e-5, 5.0, np.inf)) == pytest.approx(4 * 5.0 * 1e-5)
    assert float(body_resistance(R, R, 5.0)) == pytest.approx(2 * 0.22 / (5.0 * R))
    assert float(body_resistance(R, np.inf, 5.0)) == pytest.approx(0.22 / (5.0 * R))
    # a body shared by 12 pairs gives each of them half the simple cubic (6-pair) share
    assert float(body_resistance(R, R, 5.0, 0.22, 12, 12)) == pytest.approx(4 * 0.22 / (5 * R))
    hr = radiative_exchange_coefficient(900.0, 0.9)
    assert hr == pytest.approx(4 * STEFAN_BOLTZMANN * 900.0**3 / (2 / 0.9 - 1))
    assert float(radiation_conductance(R, R, 2 * R, hr)) == pytest.approx(hr * math.pi * R**2)
    assert float(radiation_conductance(R, R, 0.5 * R, hr)) == pytest.approx(
        hr * math.pi * (0.5 * R) ** 2)


def test_overlap_circle_radius_geometry():
    # equal spheres at distance d: a^2 = R^2 - (d/2)^2 (exact)
    d = 1.9 * R
    assert float(overlap_circle_radius(R, R, d)) == pytest.approx(math.sqrt(R**2 - (d / 2) ** 2))
    assert float(overlap_circle_radius(R, np.inf, 0.6 * R)) == pytest.approx(0.8 * R)


def test_modified_mean_free_path_equals_vdi_form():
    # VDI D6.3: l = 2 (2 - g)/g sqrt(2 pi R T/M) k/(p (2 cp - R/M)), evaluated independently
    T, p, g = 700.0, 101325.0, 0.8
    r_air = 8.314462618 / 0.02896546
    vdi = (2 * (2 - g) / g * math.sqrt(2 * math.pi * r_air * T) * air.conductivity(T, p)
           / (p * (2 * air.specific_heat(T, p) - r_air)))
    # the two forms differ only through cp - cv = R/M of CoolProp's real-gas air (< 0.5 %)
    assert modified_mean_free_path(T, p, g) == pytest.approx(vdi, rel=5e-3)


def test_vdi_accommodation_hand_value():
    # lg(1/g - 1) = 0.6 - (1000/573.15 + 1)/2.8 = -0.38023 -> g = 1/(1 + 0.41666) = 0.70589
    assert vdi_accommodation_coefficient(573.15) == pytest.approx(0.70589, rel=1e-4)


def test_bed_properties_of_hsp_use_library_values():
    props = bed_properties(573.15)
    assert props.solid_conductivity == pytest.approx(5.21)  # data file, 300 degC
    assert props.gas_conductivity == pytest.approx(air.conductivity(573.15))
    assert props.emissivity == 0.9
    assert 0.5e-6 < props.jump_length < 2e-6  # ~ 2 x 2 x 0.15 um mean free path / Pr
    off = bed_properties(573.15, rarefaction=False, radiation=False)
    assert off.jump_length == 0.0 and off.radiative_coefficient == 0.0


def test_a_cut_plane_is_half_of_a_pair_and_takes_no_jump():
    # two equal spheres with the plane midway: the columns of the half pair carry the same
    # solid and half the gas (and half the Smoluchowski jump) of the pair's, so the cut's
    # gas conductance is twice the pair's; to the 24-point quadrature, whose log grid
    # differs between the two (5e-4 at 650 degC, docs in test_conduction_network)
    props = bed_properties(923.15)
    ks, kg, jump = props.solid_conductivity, props.gas_conductivity, props.jump_length
    d, facet = 2.01 * R, 1.2 * R
    pair = gas_gap_conductance(R, R, d, facet, ks, kg, jump)
    cut = gas_gap_conductance(R, np.inf, d / 2, facet, ks, kg, jump, plane_surface=False)
    wall = gas_gap_conductance(R, np.inf, d / 2, facet, ks, kg, jump)
    assert float(cut) == pytest.approx(2.0 * float(pair), rel=1e-3)
    assert float(wall) < float(cut)  # a wall adds its own temperature jump
    # in continuum gas a wall and a cut are the same plane
    assert float(gas_gap_conductance(R, np.inf, d / 2, facet, ks, kg, 0.0)) == pytest.approx(
        float(gas_gap_conductance(R, np.inf, d / 2, facet, ks, kg, 0.0,
                                  plane_surface=False)), rel=1e-14)
