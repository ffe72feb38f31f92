"""Evidence for the MPR forward model (granheat.mpr.forward / impedance).

Each test checks against something that could prove the model wrong: exact solutions, an
independent formulation, an independent quadrature (QUADPACK), symmetry, limits, and a
real-space heat balance.
"""

import math
from dataclasses import replace

import numpy as np
import pytest
from scipy.integrate import quad

from granheat.errors import ConfigError
from granheat.mpr.case import Bed, Case, Detector, Layer, Source, Surface
from granheat.mpr.forward import surface_profile, sweep
from granheat.mpr.impedance import depth_profile, surface_response
from granheat.mpr.presets import paper_case

NO_LOSS = Surface(emissivity=0.0, temperature=300.0, convection=0.0)
FREQS = np.array([0.03, 0.3, 3.0, 20.0])


def one_d(case: Case) -> Case:
    return replace(case, source=replace(case.source, beam_width=math.inf))


def test_semi_infinite_solid_is_q0_over_e_sqrt_omega():
    """S3's calibration rule: |theta| = q0/(e sqrt(omega)), phase -45 deg (exact)."""
    glass = Bed(conductivity=1.165, density=2230, specific_heat=778.3, depth=math.inf,
                back="semi-infinite")
    case = Case(Source(1000.0, math.inf), NO_LOSS, (), glass)
    s = sweep(case, FREQS)
    expected = 1000.0 / (glass.effusivity * np.sqrt(2 * np.pi * FREQS))
    np.testing.assert_allclose(s.amplitude, expected, rtol=1e-12)  # closed form: round-off only
    np.testing.assert_allclose(s.phase_deg, -45.0, atol=1e-9)


def _cosh_sinh_matrix(layer, omega):
    """Independent formulation: the textbook 2x2 quadrupole with cosh/sinh (Maillet 2000)."""
    b = np.sqrt(1j * omega / layer.diffusivity)
    kb = layer.conductivity * b
    return np.array([[np.cosh(b * layer.thickness), np.sinh(b * layer.thickness) / kb],
                     [kb * np.sinh(b * layer.thickness), np.cosh(b * layer.thickness)]])


@pytest.mark.parametrize("n_layers", [1, 2])
def test_wide_beam_layers_match_closed_form_quadrupole(n_layers):
    """One and two layers over an adiabatic slab: tanh recursion = product of cosh/sinh
    matrices (theta_s = q A/C for an adiabatic back, with losses q Z/(1 + h Z))."""
    coat = Layer("coating", 10e-6, 0.5, 1100, 1100)
    sheet = Layer("sheet", 100e-6, 18.3, 7751, 535)
    layers = (coat, sheet)[:n_layers]
    bed = Bed(0.3, 2278, 1038, depth=5e-3)
    surface = Surface(emissivity=0.9, temperature=573.15)
    case = Case(Source(5000.0, math.inf), surface, layers, bed)
    s = sweep(case, FREQS)
    for f, theta in zip(FREQS, s.phasor, strict=True):
        w = 2 * np.pi * f
        m = np.eye(2, dtype=complex)
        for lay in (*layers, Layer("bed", bed.depth, bed.conductivity, bed.density,
                                    bed.specific_heat)):
            m = m @ _cosh_sinh_matrix(lay, w)
        z = m[0, 0] / m[1, 0]  # [theta; phi]_top = M [theta; 0]_back
        expected = 5000.0 * z / (1 + surface.loss_coefficient * z)
        assert abs(theta - expected) < 1e-10 * abs(expected)  # same physics, two algebras


def _quadpack_strip(case: Case, f: float) -> complex:
    """Independent quadrature: QUADPACK (quad + QAWF for the sine tail) of the folded
    strip integrand 1/(2 pi) Int_0^inf 2 q0 sin(a xi)/xi [H(xi) + H(-xi)] d xi (x0 = 0)."""
    w = 2 * np.pi * f
    a = case.source.beam_width / 2
    q0 = case.source.heat_flux

    def g(x, part):
        v = 2 * q0 / x * (surface_response(case, w, x) + surface_response(case, w, -x))
        return v.real if part == 0 else v.imag

    cuts = sorted({1e-12, *([w / abs(case.bed.velocity)] if case.bed.velocity else []), 2000.0})
    total = 0j
    for part, unit in ((0, 1.0), (1, 1j)):
        for lo, hi in zip(cuts[:-1], cuts[1:], strict=True):
            total += unit * quad(lambda x, p=part: g(x, p) * math.sin(a * x), lo, hi, limit=2000,
                                 epsabs=0, epsrel=1e-11)[0]
        total += unit * quad(lambda x, p=part: g(x, p), cuts[-1], np.inf, weight="sin", wvar=a,
                             limlst=200)[0]
    return total / (2 * np.pi)


@pytest.mark.parametrize("velocity", [0.0, 0.010])
def test_strip_quadrature_matches_quadpack(velocity):
    """The Filon/Gauss quadrature agrees with adaptive QUADPACK to well inside rtol."""
    case = paper_case("hsp-40-70", 573.15, velocity)
    for f in (0.03, 1.0, 20.0):
        ours = sweep(case, [f], rtol=1e-6).phasor[0]
        ref = _quadpack_strip(case, f)
        assert abs(ours - ref) < 1e-6 * abs(ref)  # both converged far below 1e-6


def test_error_estimate_bounds_true_error_and_tightens():
    """The reported error bounds the true error, and a tighter rtol gives a smaller one."""
    case = paper_case("hsp-40-70", 573.15, 0.010)
    freqs = np.geomspace(0.03, 20, 12)
    ref = sweep(case, freqs, rtol=1e-10).phasor
    loose = sweep(case, freqs, rtol=1e-3)
    true = np.abs(loose.phasor - ref)
    assert np.all(true <= loose.error + 1e-15)
    assert np.all(loose.error <= 1e-3 * np.abs(loose.phasor))
    tight = sweep(case, freqs, rtol=1e-7)
    assert np.max(np.abs(tight.phasor - ref) / np.abs(ref)) < 1e-7


def test_wide_strip_tends_to_one_dimensional():
    """A 1 m wide strip seen at its centre is 1D (edge effects decay as exp(-W/L_p))."""
    case = paper_case("hsp-40-70", 573.15, 0.0)
    wide = replace(case, source=replace(case.source, beam_width=1.0))
    np.testing.assert_allclose(sweep(wide, FREQS).phasor, sweep(one_d(case), FREQS).phasor,
                               rtol=1e-4)


def test_flow_mirror_symmetry():
    """Reversing the flow and mirroring the detector gives the same temperature."""
    case = paper_case("hsp-40-70", 573.15, 0.010)
    case = replace(case, detector=Detector(position=3e-3))
    mirrored = replace(case, bed=replace(case.bed, velocity=-0.010),
                       detector=Detector(position=-3e-3))
    np.testing.assert_allclose(sweep(case, FREQS, rtol=1e-7).phasor,
                               sweep(mirrored, FREQS, rtol=1e-7).phasor, rtol=1e-6)


def test_velocity_to_zero_is_continuous():
    """U -> 0 recovers the stationary bed (the flow resonance moves out of the spectrum)."""
    still = paper_case("hsp-40-70", 573.15, 0.0)
    creeping = replace(still, bed=replace(still.bed, velocity=1e-7))
    np.testing.assert_allclose(sweep(creeping, FREQS).phasor, sweep(still, FREQS).phasor,
                               rtol=2e-4)  # first-order effect of U ~ U/(omega W) ~ 1e-4


def test_detector_width_is_the_average_of_point_readings():
    """A detector of width w reads the mean of point detectors across w (Simpson, 41 pts)."""
    case = paper_case("hsp-40-70", 573.15, 0.010)
    w = 4e-3
    spot = sweep(replace(case, detector=Detector(0.0, w)), [0.05], rtol=1e-8).phasor[0]
    xs = np.linspace(-w / 2, w / 2, 41)
    points = [sweep(replace(case, detector=Detector(x)), [0.05], rtol=1e-8).phasor[0]
              for x in xs]
    from scipy.integrate import simpson
    assert abs(simpson(points, x=xs) / w - spot) < 1e-5 * abs(spot)  # Simpson error ~1e-7


def test_real_space_heat_balance():
    """Integrating theta_s(x) over the wall in real space gives the xi = 0 mode:
    Int theta_s dx = q0 W H(0) with H(0) = Z/(1+hZ), i.e. absorbed q0 W = lost h Int theta_s dx
    + conducted into the stack. Checks the Fourier synthesis independently (Simpson in x)."""
    from scipy.integrate import simpson

    case = paper_case("hsp-40-70", 573.15, 0.010)
    f = 1.0
    xs = np.linspace(-0.03, 0.05, 321)  # 0.25 mm spacing, beam edges at grid points
    integral = simpson(surface_profile(case, f, xs), x=xs)
    omega = 2 * np.pi * f
    expected = case.source.heat_flux * case.source.beam_width * surface_response(case, omega, 0.0)
    # truncation at x = -30/+50 mm: theta_s there is < 1e-5 of the peak at 1 Hz
    assert abs(integral - expected) < 1e-3 * abs(expected)


def test_one_dimensional_energy_balance():
    """1D: absorbed = lost + stored, with stored = i omega Int rho c theta dz from the depth
    profile (adiabatic back: nothing leaves). Simpson quadrature in each layer."""
    from scipy.integrate import simpson

    case = one_d(paper_case("hsp-40-70", 573.15, 0.0))
    omega = 2 * np.pi * 0.2
    theta_s = case.source.heat_flux * surface_response(case, omega, 0.0)
    stored = 0j
    top = 0.0
    bodies = [(x.thickness, x.volumetric_heat_capacity) for x in case.layers]
    bodies.append((case.bed.depth, case.bed.volumetric_heat_capacity))
    for thickness, rc in bodies:
        z = np.linspace(top, top + thickness, 4001)
        theta = case.source.heat_flux * depth_profile(case, omega, z)
        stored += 1j * omega * rc * simpson(theta, x=z)
        top += thickness
    lost = case.surface.loss_coefficient * theta_s
    # Simpson on 4000 intervals per layer: error far below 1e-6 of the flux
    assert abs(case.source.heat_flux - lost - stored) < 1e-6 * case.source.heat_flux


def test_three_dimensional_spot_tends_to_strip():
    """A rectangle 0.5 m long across the flow reads like the infinite 2D strip."""
    case = paper_case("hsp-40-70", 573.15, 0.010)
    spot = replace(case, source=replace(case.source, beam_length=0.5))
    np.testing.assert_allclose(sweep(spot, [0.1, 2.0], rtol=1e-4).phasor,
                               sweep(case, [0.1, 2.0]).phasor, rtol=5e-4)


def test_round_gaussian_spot_matches_hankel_transform():
    """Stationary bed, round Gaussian spot: the 2D Fourier integral reduces to a Hankel
    transform theta = 1/(2 pi) Int q^(rho) H(rho) rho d rho, q^ = q0 pi a^2/2 exp(-a^2 rho^2/8),
    integrated here independently with QUADPACK."""
    case = paper_case("hsp-40-70", 573.15, 0.0)
    d = 6e-3
    spot = replace(case, source=replace(case.source, shape="gaussian", beam_width=d,
                                        beam_length=d))
    a = d / 2
    for f in (0.05, 2.0):
        w = 2 * np.pi * f

        def g(rho, part, w=w):
            v = (case.source.heat_flux * np.pi * a * a / 2 * np.exp(-(a * rho) ** 2 / 8)
                 * surface_response(case, w, rho) * rho)
            return v.real if part == 0 else v.imag
        ref = sum(unit * quad(g, 0, 40 / a, args=(part,), limit=500, epsrel=1e-10)[0]
                  for part, unit in ((0, 1.0), (1, 1j))) / (2 * np.pi)
        ours = sweep(spot, [f], rtol=1e-5).phasor[0]
        assert abs(ours - ref) < 1e-4 * abs(ref)  # rtol 1e-5 requested, margin 10x


def test_gaussian_beam_wide_limit_is_one_dimensional_peak():
    """A very wide Gaussian beam (stationary bed) reads the 1D response at its peak flux; the
    curvature correction is ~ (lateral diffusion length / radius)^2 ~ (7 mm / 1 m)^2."""
    case = paper_case("hsp-40-70", 573.15, 0.0)
    wide = replace(case, source=replace(case.source, shape="gaussian", beam_width=2.0))
    np.testing.assert_allclose(sweep(wide, FREQS).phasor, sweep(one_d(case), FREQS).phasor,
                               rtol=1e-4)


def test_invalid_inputs_raise_config_errors():
    case = paper_case("hsp-40-70", 573.15, 0.0)
    with pytest.raises(ConfigError, match="frequencies"):
        sweep(case, [0.1, -1.0])
    with pytest.raises(ConfigError, match="thickness"):
        sweep(case.with_layer("air_gap", thickness=-1e-6))
    with pytest.raises(ConfigError, match="rtol"):
        sweep(case, rtol=0.5)


def test_cached_rules_give_the_same_result_as_a_cold_start():
    """The panels and Filon rules are cached across calls (a fit reuses them); a warm call
    must return exactly what a cold one does for the same case."""
    import granheat.mpr.forward as forward

    case = paper_case("hsp-40-70", 573.15, 0.010)
    other = replace(case, bed=replace(case.bed, conductivity=0.27))
    sweep(case, FREQS)                      # warms the caches with a neighbouring case
    warm = sweep(other, FREQS).phasor
    forward._RULES.clear()
    forward._axis_breaks.cache_clear()
    cold = sweep(other, FREQS).phasor
    np.testing.assert_array_equal(warm, cold)


def _direct(case, omegas, n, level):
    """theta_s on the forward model's own rules with H evaluated node by node for each sign
    of xi and each frequency (the kernel as it was before the even layers were shared)."""
    import granheat.mpr.forward as forward

    s, d = case.source, case.detector
    out = []
    for w in omegas:
        (plus, minus), = forward._branches(case, forward._x_breaks(case, [w], level), n)
        if s.beam_length is None:
            total = sum(np.dot(ax.weights, surface_response(case, w, sign * ax.nodes))
                        for sign, ax in ((1.0, plus), (-1.0, minus)))
            out.append(total / (2 * math.pi))
            continue
        breaks = [forward._axis_breaks(s.beam_length, s.shape, 0.0, d.width, (), level,
                                       forward._k_max(case))]
        across = forward._axes(s.beam_length, s.shape, 0.0, d.width, 1.0, breaks, n)[0]
        total = sum(ax.weights @ surface_response(case, w, sign * ax.nodes[:, None],
                                                  across.nodes[None, :]) @ across.weights
                    for sign, ax in ((1.0, plus), (-1.0, minus)))
        out.append(2 * total / (4 * math.pi**2))
    return np.array(out)


@pytest.mark.parametrize("variant", ["flowing", "stationary", "moving layer", "spot"])
def test_shared_even_layers_and_cached_factors_change_nothing_but_round_off(variant):
    """The kernel shares a stationary layer's quadrupole factors between +xi and -xi (its
    beta is even in xi), caches them across calls, and evaluates the spot for several
    frequencies at once. That is algebra, not approximation: on the same rules the sums
    agree with H evaluated node by node to round-off (1e-12, far below the rtol 1e-3..1e-4
    of a sweep), also after a fit-like change of k_eff and D_air reuses the cached factors."""
    import granheat.mpr.forward as forward

    case = paper_case("hsp-40-70", 573.15, 0.010)
    if variant == "stationary":
        case = replace(case, bed=replace(case.bed, velocity=0.0))
    elif variant == "moving layer":
        case = case.with_layer("air_gap", velocity=0.01)
    elif variant == "spot":
        case = replace(case, source=replace(case.source, beam_length=case.source.beam_width))
    omegas = 2 * math.pi * (FREQS[:2] if variant == "spot" else FREQS)
    for step in range(2):
        changed = replace(case.with_layer("air_gap", thickness=31e-6 * (1 + 0.01 * step)),
                          bed=replace(case.bed, conductivity=0.26 * (1 + 0.01 * step)))
        for n, level in ((8, 0), (6, 1)):
            if variant == "spot":
                ours = forward._spot_values(changed, omegas, n, level)
            else:
                breaks = forward._x_breaks(changed, omegas, level)
                ours = forward._strip_values(changed, omegas, n, breaks)
            np.testing.assert_allclose(ours, _direct(changed, omegas, n, level), rtol=1e-12)
