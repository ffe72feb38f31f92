"""A layered near-wall zone in the MPR model (beyond the paper): identities and checks."""

import pytest

from granheat.errors import ConfigError
from granheat.mpr.forward import sweep
from granheat.mpr.layered_bed import NO_GAP, apparent_parameters, layered_case
from granheat.mpr.presets import paper_case

RHO_S = 3480.0  # kg/m3, HSP 40/70 (Table I)


def test_a_layer_of_the_bed_itself_is_invisible():
    # Thermal quadrupoles: a layer with the bed's k, rho c and velocity in front of the bed
    # is the bed. So the layered case must give the sweep of the gap model with no gap;
    # the two stacks are integrated on different panels, so they agree to the forward
    # model's tolerance (rtol 1e-4 per panel sum), checked here at 1e-3.
    for u in (0.0, 0.01):
        case = paper_case("hsp-40-70", 573.15, u)
        phi = case.bed.density / RHO_S
        same = layered_case(case, [0.0, 2e-4, 7e-4], [case.bed.conductivity] * 2, [phi] * 2,
                            case.bed.conductivity, RHO_S, case.bed.specific_heat)
        assert [x.velocity for x in same.layers[3:]] == [u, u]
        assert same.layer("air_gap").thickness == NO_GAP
        plain = case.with_layer("air_gap", thickness=NO_GAP)
        assert sweep(same).amplitude == pytest.approx(sweep(plain).amplitude, rel=1e-3)


def test_the_gap_model_fitted_to_itself_returns_its_values():
    # With no layers beyond the gap the "layered" bed is the gap model, so the noise-free
    # fit must return the true k_eff and D_air from another starting point (to the fit's
    # tolerance) with a misfit at the forward model's tolerance.
    truth = paper_case("hsp-40-70", 573.15, 0.005, k_eff=0.45, d_air=35e-6)
    start = paper_case("hsp-40-70", 573.15, 0.005, k_eff=0.3, d_air=20e-6)
    fit, misfit = apparent_parameters(truth, start)
    assert fit["k_eff"] == pytest.approx(0.45, rel=1e-3)
    assert fit["d_air"] == pytest.approx(35e-6, rel=1e-3)
    assert misfit < 1e-3


def test_layered_case_rejects_what_is_not_a_layering():
    case = paper_case("hsp-40-70", 573.15, 0.0)
    for planes, k, phi in (([0.0], [], []), ([0.0, 1e-4], [-0.2], [0.5]),
                           ([0.0, 1e-4], [0.2], [1.2]), ([1e-4, 0.0], [0.2], [0.5])):
        with pytest.raises(ConfigError, match="layered bed"):
            layered_case(case, planes, k, phi, 0.4, RHO_S, 800.0)


def test_a_slab_profile_becomes_moving_layers_that_add_up_to_the_jump():
    # A random bed between walls: the layers in front of the first wall telescope to the
    # temperature drop at the last plane, which lies on the interior line up to the scatter
    # of the bins' mean temperatures (a few per cent), so their resistance is R_NW + p/k;
    # they move with the bed and weigh phi rho_s.
    from granheat.conduction.wall_resistance import wall_resistance
    from granheat.testing import random_packing

    d_p = 404e-6
    bed = random_packing(400, d_p / 2, seed=2, wall_axis=1)
    gap = bed.hi[1] - bed.lo[1]
    res = wall_resistance(bed, 573.15, "y", interior=(2 * d_p, gap - 2 * d_p))
    zone = res.profile[0]
    case = layered_case(paper_case("hsp-40-70", 573.15, 0.004), zone.planes,
                        zone.conductivity, zone.solid_fraction, res.conductivity, RHO_S, 800.0)
    layers = case.layers[3:]
    assert len(layers) >= 2 and all(x.velocity == 0.004 for x in layers)
    depth = sum(x.thickness for x in layers)
    assert depth == pytest.approx(zone.planes[-1], rel=1e-12)
    resistance = sum(x.thickness / x.conductivity for x in layers)
    k_air = case.layer("air_gap").conductivity
    assert resistance == pytest.approx(res.air_gap[0] / k_air + depth / res.conductivity,
                                       rel=0.05)
    assert all(0.2 * RHO_S < x.density < 0.8 * RHO_S for x in layers)
    assert case.bed.conductivity == res.conductivity
