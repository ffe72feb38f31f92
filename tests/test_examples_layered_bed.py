"""docs/examples/mpr_of_a_layered_bed.py builds beds of the same steady resistance."""

import sys
from pathlib import Path

import numpy as np

from granheat.mpr.forward import sweep

sys.path.insert(0, str(Path(__file__).parents[1] / "docs" / "examples"))
from mpr_of_a_layered_bed import D_P, gap_model, layered  # noqa: E402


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
