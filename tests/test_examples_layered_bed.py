"""docs/examples/mpr_of_a_layered_bed.py builds beds of the same steady resistance."""

import sys
from pathlib import Path

import numpy as np
import pytest

from granheat.mpr.forward import sweep

sys.path.insert(0, str(Path(__file__).parents[1] / "docs" / "examples"))
from mpr_of_a_layered_bed import D_P, gap_model, layered, profile_bed  # noqa: E402


def test_layered_and_gap_beds_meet_in_the_steady_limit():
    # Same steady resistance from the wall to any depth beyond the layer, same bed beyond:
    # as the frequency falls, the thermal wave reaches far past the layer and the two
    # surface responses converge (what remains is the layer's heat capacity, which the gap
    # lacks: of order L/penetration depth, 0.2 mm against 3 cm at 1e-4 Hz).
    f = [1e-4, 1e-3, 1.0]
    gap = sweep(gap_model(0.0, 35.3e-6, 0.453), f).amplitude
    for thickness in (0.5 * D_P, 1.3 * D_P):
        case, k_layer = layered(0.0, 35.3e-6, 0.453, thickness)
        assert k_layer < 0.453   # the layer holds the wall's extra resistance
        diff = np.abs(sweep(case, f).amplitude / gap - 1)
        assert diff[0] < 0.01 and diff[0] < diff[1] < diff[2]
        assert diff[2] > 0.1     # at 1 Hz the wave sees where the resistance sits


def test_a_slab_profile_becomes_moving_layers_that_add_up_to_the_jump(tmp_path):
    # The example's --slab path on a random bed between walls: the layers in front of the
    # first wall telescope to the temperature drop at the last plane, which lies on the
    # interior line up to the scatter of the bins' mean temperatures (a few per cent), so
    # their resistance is R_NW + p/k; they move with the bed and weigh phi rho_s.
    from granheat.packing import write_packing
    from granheat.testing import random_packing

    path = write_packing(tmp_path / "bed.npz", random_packing(400, D_P / 2, seed=2,
                                                              wall_axis=1))
    case, res = profile_bed(path, 0.004, "y")
    layers = case.layers[3:]
    assert len(layers) >= 2 and all(x.velocity == 0.004 for x in layers)
    depth = sum(x.thickness for x in layers)
    assert depth == pytest.approx(res.profile[0].planes[-1], rel=1e-12)
    resistance = sum(x.thickness / x.conductivity for x in layers)
    k_air = case.layer("air_gap").conductivity
    assert resistance == pytest.approx(res.air_gap[0] / k_air + depth / res.conductivity,
                                       rel=0.05)
    assert all(0.2 * 3480 < x.density < 0.8 * 3480 for x in layers)  # phi rho_s (Table I)
