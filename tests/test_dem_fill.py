"""The fill a bed is poured from: no overlaps, inside the walls, as many spheres as the
plan says, and (random fill) no lattice left for the settled bed to remember."""

import numpy as np
import pytest
from scipy.spatial import cKDTree

from granheat.dem import deck
from granheat.dem.recipe import recipe_from_dict

BED = {"kind": "bed", "seed": 7, "geometry": {"width_dp": 9, "depth_dp": 6, "height_dp": 8,
                                              "spanwise": "walls"}}


def _fill(fill, spanwise="walls", seed=7, height_dp=8):
    recipe = recipe_from_dict({**BED, "seed": seed, "fill": fill,
                               "geometry": {**BED["geometry"], "spanwise": spanwise,
                                            "height_dp": height_dp}})
    pl = deck.plan(recipe)
    n_target = deck.PACKING_GUESS * pl.width * pl.depth * pl.bed_height \
        / recipe.particles.mean_volume
    return recipe, pl, deck.fill_positions(recipe, pl.width, pl.depth, pl.lattice, n_target)


@pytest.mark.parametrize("fill", ["random", "lattice"])
@pytest.mark.parametrize("spanwise", ["walls", "periodic"])
def test_fill_has_no_overlaps_and_stays_inside(fill, spanwise):
    """Every pair at least the largest diameter apart (across the periodic boundary too),
    every sphere clear of the x walls, the floor and (walled) the y walls, and as many
    spheres as the plan counts."""
    recipe, pl, xyz = _fill(fill, spanwise)
    dmax = recipe.particles.max_diameter
    periodic = spanwise == "periodic"
    if periodic:
        tree = cKDTree(np.column_stack([xyz[:, 0] + 10 * pl.width, xyz[:, 1],
                                        xyz[:, 2]]), boxsize=[20 * pl.width, pl.depth,
                                                              100 * pl.box_top])
    else:
        tree = cKDTree(xyz)
    assert not tree.query_pairs(dmax * (1 - 1e-9))
    r = dmax / 2
    assert xyz[:, 0].min() >= r and xyz[:, 0].max() <= pl.width - r
    assert xyz[:, 2].min() >= r
    if not periodic:
        assert xyz[:, 1].min() >= r and xyz[:, 1].max() <= pl.depth - r
    assert len(xyz) == pl.n_particles


def test_random_fill_leaves_no_period_across_the_channel():
    """The distance from the wall of the fill's centres, folded on the lattice spacing a:
    the lattice puts every centre at one phase; the random fill draws every centre
    independently and uniformly (up to the exclusion, which only evens the phases out).
    Measured by the mean resultant length R = |<exp(2 pi i x / a)>| (1: one phase). For N
    independent uniform phases P(R > r) = exp(-N r^2) (Rayleigh); with N > 1,000 spheres,
    R > 0.1 has a chance below 5e-5. The lattice's R = 1 shows that the measure can fail."""
    def resultant(xyz, a):
        return abs(np.mean(np.exp(2j * np.pi * xyz[:, 0] / a)))

    _, pl, lattice = _fill("lattice", height_dp=40)
    assert resultant(lattice, pl.lattice) == pytest.approx(1.0)
    _, pl, rand = _fill("random", height_dp=40)
    assert len(rand) > 1000 and np.exp(-len(rand) * 0.1**2) < 5e-5
    assert resultant(rand, pl.lattice) < 0.1
    # seeded: the same recipe gives the same fill, another seed another
    np.testing.assert_array_equal(rand, _fill("random", height_dp=40)[2])
    assert not np.array_equal(rand, _fill("random", seed=8, height_dp=40)[2])
