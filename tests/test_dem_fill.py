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


def _settled_phi_amplitudes(fill, folder):
    """Settle the paper's stationary bed (15 x 15 x 30 D_p between walls in x, periodic in
    y; 7,700 spheres; E x 1e-5, about a minute) from ``fill`` and return the Fourier
    amplitude of phi(x) beyond 3 D_p from the walls at the fill spacing 1.1 D_p, and the
    largest at other periods (0.7-2 D_p, away from the spacing)."""
    from granheat.dem.presets import PRESETS
    from granheat.dem.run import run_recipe
    from granheat.micromechanics.slab_volume import binned_solid_volume
    from granheat.trajectory import read_frames

    data = {**PRESETS["bed-hsp-40-70"], "fill": fill}
    data["stiffness"] = {**data.get("stiffness", {}), "modulus_factor": 1e-5}
    recipe = recipe_from_dict(data)
    run_recipe(recipe, folder, progress=False)
    frame = list(read_frames(folder / "frames.h5"))[-1]
    d = recipe.particles.diameter
    x, z, r, box = frame.positions[:, 0], frame.positions[:, 2], frame.radii, frame.box
    top = np.percentile(z, 95)
    inside = (z > 2 * d) & (z < top - 2 * d)  # clear of the floor and the free surface
    width = box[1][0] - box[0][0]
    edges = np.linspace(0.0, width, int(round(width / d * 20)) + 1)
    volume = (top - 4 * d) * (box[1][1] - box[0][1]) * np.diff(edges)
    phi = binned_solid_volume(x[inside], r[inside], edges) / volume
    c = 0.5 * (edges[1:] + edges[:-1])
    core = (c > 3 * d) & (c < width - 3 * d)
    dev = phi[core] - phi[core].mean()

    def amplitude(period_dp):
        return 2 * abs(np.mean(dev * np.exp(2j * np.pi * c[core] / (period_dp * d))))

    return amplitude(1.1), max(amplitude(a) for a in (0.7, 0.8, 1.3, 1.5, 1.7, 2.0))


@pytest.mark.parametrize("fill", ["random", "lattice"])
def test_a_settled_bed_keeps_the_lattice_period_only_from_the_lattice_fill(fill, tmp_path):
    """Poured from the lattice, the settled bed of the paper's cross-section keeps phi(x)'s
    period of 1.1 D_p beyond 3 D_p from the walls (measured 0.029, against at most 0.007 at
    other periods); from the random fill the amplitude at 1.1 D_p is that of any other
    period (measured 0.004 against 0.005). The bounds: the random fill within twice the
    spectrum's own largest amplitude elsewhere; the lattice above three times it."""
    at_spacing, elsewhere = _settled_phi_amplitudes(fill, tmp_path / fill)
    if fill == "random":
        assert at_spacing < 2 * elsewhere
    else:
        assert at_spacing > 3 * elsewhere
