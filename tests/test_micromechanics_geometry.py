"""Micromechanics geometry and kinetic theory: sphere-slab volumes, lattices with walls,
g0 and D_yy against hand values, units, cutting samples."""

import math
from dataclasses import replace

import numpy as np
import pint
import pytest

from granheat.errors import ConfigError, DataError, NotRunError
from granheat.micromechanics import (
    ContactCriterion,
    WallGeometry,
    WallProfiles,
    binned_solid_volume,
    bulk_cube,
    carnahan_starling_g0,
    contact_pairs,
    coordination_numbers,
    diffusion_length,
    flowing_air_gap,
    granular_temperature,
    near_wall_slab,
    packing_to_frame,
    savage_dai_self_diffusivity,
    sphere_slab_volume,
)
from granheat.micromechanics.kinetic_theory import diffusion_length_error
from granheat.packing import Packing
from granheat.testing import fcc, simple_cubic

R = 2.0e-4                       # HSP 40/70 scale: D_p = 400 um
TOUCH = ContactCriterion(gap_tolerance=1e-12)   # lattice contacts are exact up to round-off


def geometry_of(packing, flow_axis=2, fold=True):
    walls = [(w.position, w.normal) for w in packing.walls]
    return WallGeometry(packing.walls[0].axis, tuple(walls), flow_axis, fold)


def still_frame(packing):
    zeros = np.zeros((packing.n, 3))
    return packing_to_frame(packing, velocities=zeros, angular_velocities=zeros)


# --- sphere-slab intersection --------------------------------------------------------------

def test_slab_volume_closed_forms():
    v = 4.0 / 3.0 * math.pi * R**3
    # whole sphere, half sphere, nothing: exact
    assert sphere_slab_volume(0.0, R, -2 * R, 2 * R) == pytest.approx(v, rel=1e-14)
    assert sphere_slab_volume(0.0, R, 0.0, 5 * R) == pytest.approx(v / 2, rel=1e-14)
    assert sphere_slab_volume(0.0, R, 1.5 * R, 2 * R) == 0.0
    # a cap of height h: pi h^2 (3R - h) / 3
    h = 0.3 * R
    cap = math.pi * h**2 * (3 * R - h) / 3
    assert sphere_slab_volume(0.0, R, R - h, R) == pytest.approx(cap, rel=1e-12)


def test_slab_volume_against_monte_carlo():
    rng = np.random.default_rng(5)
    n = 400_000
    p = rng.uniform(-R, R, (n, 3))
    inside = np.sum(p**2, axis=1) <= R**2
    lo, hi = -0.2 * R, 0.55 * R
    hit = inside & (p[:, 2] >= lo) & (p[:, 2] <= hi)
    frac = hit.mean()
    mc = frac * (2 * R) ** 3
    sigma = math.sqrt(frac * (1 - frac) / n) * (2 * R) ** 3
    exact = sphere_slab_volume(0.0, R, lo, hi)
    assert abs(mc - exact) < 4 * sigma   # 4 sigma: binomial sampling error, fixed seed


def test_binned_volume_sums_and_matches_direct():
    rng = np.random.default_rng(1)
    c = rng.uniform(0.0, 10 * R, 300)
    r = R * rng.uniform(0.8, 1.2, 300)
    edges = np.sort(np.concatenate([[-2 * R, 12 * R], rng.uniform(-2 * R, 12 * R, 60)]))
    binned = binned_solid_volume(c, r, edges, chunk=77)   # chunking must not matter
    direct = sphere_slab_volume(c[:, None], r[:, None], edges[None, :-1], edges[None, 1:])
    np.testing.assert_allclose(binned, direct.sum(0), rtol=1e-11, atol=1e-30)
    # bins that cover every sphere hold all the volume (conservation)
    assert binned.sum() == pytest.approx(np.sum(4 / 3 * np.pi * r**3), rel=1e-12)


# --- lattices with walls -------------------------------------------------------------------

def test_simple_cubic_with_walls_exact_profiles():
    p = simple_cubic((4, 6, 4), R, wall_axis=1)
    wp = WallProfiles(geometry_of(p), bin_width=2 * R, contacts=TOUCH).run([still_frame(p)] * 3)
    r = wp.result
    # one layer per bin of one spacing: pi/6 in every bin (exact up to round-off)
    np.testing.assert_allclose(r.value("solid_fraction"), math.pi / 6, rtol=1e-12)
    # wall layer loses its neighbour across the wall: 5, inner layers 6
    np.testing.assert_array_equal(r.value("coordination"), [5.0, 6.0, 6.0])
    for name in ("v_fluct_x", "v_fluct_y", "v_fluct_z", "D_yy", "E_trans", "E_rot"):
        np.testing.assert_array_equal(r.value(name), 0.0)
    assert r.error("solid_fraction") == pytest.approx(0.0, abs=1e-15)


def test_fcc_with_walls_fine_bins_and_coordination():
    p = fcc((3, 5, 3), R, wall_axis=1)
    g = geometry_of(p)
    frame = still_frame(p)
    # the bin-volume average of a D_p/20 profile is the overall solid fraction (exact)
    fine = WallProfiles(g, bin_width=2 * R / 20, contacts=None).run([frame]).result
    nu = fine.value("solid_fraction")
    volume = p.n * 4 / 3 * math.pi * R**3
    overall = volume / p.volume
    widths = np.diff(fine.edges)
    assert np.sum(nu * widths) / np.sum(widths) == pytest.approx(overall, rel=1e-10)
    assert fine.y[1] - fine.y[0] == pytest.approx(R / 10)
    # first bin [0, R/10]: caps of the wall layer, 2 spheres per (2 sqrt2 R)^2 of wall
    h = R / 10
    cap = math.pi * h**2 * (3 * R - h) / 3
    assert nu[0] == pytest.approx(2 / (8 * R**2) * cap / h, rel=1e-10)
    # layers of (100) planes are sqrt(2) R apart: wall layer 8 neighbours, inner layers 12
    layer = math.sqrt(2.0) * R
    coarse = WallProfiles(g, edges=np.arange(0, 5) * layer, contacts=TOUCH).run([frame])
    np.testing.assert_array_equal(coarse.result.value("coordination"), [8, 12, 12, 12])
    z = coordination_numbers(frame, TOUCH)
    periodic = fcc(3, R)
    assert np.all(coordination_numbers(still_frame(periodic), TOUCH) == 12)
    assert z.max() == 12
    # independent check of the overall fraction: Packing's own (lens and cap) computation
    assert p.solid_fraction() == pytest.approx(overall, rel=1e-12)


def test_unfolded_profile_spans_the_gap():
    p = simple_cubic((3, 4, 3), R, wall_axis=1)
    r = WallProfiles(geometry_of(p, fold=False), bin_width=2 * R, contacts=None
                     ).run([still_frame(p)]).result
    assert len(r.y) == 4
    np.testing.assert_allclose(r.value("solid_fraction"), math.pi / 6, rtol=1e-12)


def test_result_before_run_raises():
    p = simple_cubic(3, R, wall_axis=1)
    with pytest.raises(NotRunError, match=r"WallProfiles: no result yet; call run\(frames\)"):
        _ = WallProfiles(geometry_of(p)).result


# --- kinetic theory ------------------------------------------------------------------------

def test_carnahan_starling_hand_values():
    # (2 - nu) / (2 (1 - nu)^3): 1 at nu = 0, 6 at 0.5, 10.9375 at 0.6 (by hand)
    np.testing.assert_allclose(carnahan_starling_g0([0.0, 0.5, 0.6]), [1.0, 6.0, 10.9375],
                               rtol=1e-14)
    assert np.isnan(carnahan_starling_g0(1.0))


def test_savage_dai_hand_value_and_modes():
    # D_p = 400 um, v' = 1 mm/s, e = 0.5, nu = 0.5: 4e-4 sqrt(pi 1e-6) / (8 1.5 0.5 6)
    expected = 4e-4 * math.sqrt(math.pi * 1e-6) / 36.0
    assert expected == pytest.approx(1.969393e-8, rel=1e-6)
    assert savage_dai_self_diffusivity(4e-4, 1e-6, 0.5, 0.5) == pytest.approx(expected,
                                                                              rel=1e-14)
    v = np.array([2e-3, 1e-3, 3e-3])
    assert granular_temperature(v, "transverse") == pytest.approx(1e-6)
    assert granular_temperature(v, "isotropic") == pytest.approx(14e-6 / 3)
    with pytest.raises(ConfigError):
        granular_temperature(v, "printed")
    with pytest.raises(ConfigError):
        savage_dai_self_diffusivity(4e-4, 1e-6, 1.5, 0.5)


def test_units_of_eq4_with_pint():
    ureg = pint.UnitRegistry()
    d_p = 400 * ureg.um
    v = 1.0 * ureg.mm / ureg.s
    nu, e, g0 = 0.5, 0.5, float(carnahan_starling_g0(0.5))
    printed = d_p * (math.pi * v / 3) ** 0.5 / (8 * (1 + e) * nu * g0)
    assert printed.dimensionality != ureg("m^2/s").dimensionality   # Eq. (4) as printed
    savage_dai = d_p * (math.pi * v**2) ** 0.5 / (8 * (1 + e) * nu * g0)
    assert savage_dai.dimensionality == ureg("m^2/s").dimensionality
    # our SI function gives the same number as pint from non-SI inputs
    ours = savage_dai_self_diffusivity(d_p.to("m").magnitude, v.to("m/s").magnitude ** 2, e, nu)
    assert ours == pytest.approx(savage_dai.to("m^2/s").magnitude, rel=1e-12)


def test_diffusivity_scales_as_length_squared_over_time():
    # lengths x lam, times x tau: D must scale by lam^2 / tau (dimensional homogeneity)
    lam, tau = 3.0, 0.2
    d0 = savage_dai_self_diffusivity(4e-4, 2e-6, 0.5, 0.55)
    d1 = savage_dai_self_diffusivity(4e-4 * lam, 2e-6 * lam**2 / tau**2, 0.5, 0.55)
    assert d1 == pytest.approx(d0 * lam**2 / tau, rel=1e-13)
    L0 = diffusion_length(d0, 4e-4, 0.01)
    L1 = diffusion_length(d0 * lam**2 / tau, 4e-4 * lam, 0.01 * lam / tau)
    assert L1 == pytest.approx(L0 * lam, rel=1e-13)


def test_diffusion_length_and_air_gap():
    # Eq. (6) by hand: sqrt(1e-8 m2/s * 4e-4 m / 0.01 m/s) = 2e-5 m
    assert diffusion_length(1e-8, 4e-4, 0.01) == pytest.approx(2e-5, rel=1e-14)
    # relative error halves through the square root
    assert diffusion_length_error(1e-8, 1e-9, 4e-4, 0.01) == pytest.approx(1e-6, rel=1e-12)
    gap, err = flowing_air_gap(20.5e-6, 2e-5, 3e-6, 4e-6)
    assert gap == pytest.approx(40.5e-6) and err == pytest.approx(5e-6)


# --- cutting samples -----------------------------------------------------------------------

def test_near_wall_slab_and_bulk_cube():
    p = fcc((6, 10, 8), R, wall_axis=1)
    frame = still_frame(p)
    g = geometry_of(p)
    d_p = 2 * R
    slab = near_wall_slab(frame, g, contacts=TOUCH)
    np.testing.assert_allclose(slab.size[[2, 0, 1]] / d_p, [10, 8, 1.3], rtol=1e-12)
    assert slab.walls[0].axis == 1 and slab.walls[0].position == 0.0
    assert np.all((slab.centres >= slab.lo) & (slab.centres < slab.hi))
    # the slab holds the wall layer (centres at R) and the second layer (R + sqrt2 R)
    assert set(np.round(slab.centres[:, 1] / R, 6)) == {1.0, round(1 + math.sqrt(2), 6)}
    assert len(slab.contact_pairs) > 0
    cube = bulk_cube(frame, g, contacts=TOUCH)
    np.testing.assert_allclose(cube.size / d_p, 5.0, rtol=1e-12)
    assert cube.walls == ()
    # contacts carried into the cube are a subset of the lattice's touching pairs: all at
    # centre distance 2R
    i, j = cube.contact_pairs.T
    dist = np.linalg.norm(cube.centres[i] - cube.centres[j], axis=1)
    np.testing.assert_allclose(dist, 2 * R, rtol=1e-9)
    with pytest.raises(DataError):
        bulk_cube(frame, g, edge_dp=50.0)


def test_box_taller_than_the_bed_and_windows():
    # a lattice in a box twice as tall along the flow axis: the slab area is the extent the
    # spheres occupy, so the solid fraction stays pi/6
    p = simple_cubic((4, 6, 4), R, wall_axis=1)
    hi = np.array(p.hi)
    hi[2] *= 2
    tall = Packing(p.centres, p.radii, p.lo, hi, p.periodic & np.array([True, False, False]),
                   p.walls)
    r = WallProfiles(geometry_of(tall), bin_width=2 * R, contacts=None
                     ).run([still_frame(tall)]).result
    np.testing.assert_allclose(r.value("solid_fraction"), math.pi / 6, rtol=1e-12)
    # a window holding half the columns along x: same fraction, half the particles
    half = WallProfiles(geometry_of(p), bin_width=2 * R, contacts=None,
                        window={0: (0.0, 4 * R)}).run([still_frame(p)]).result
    np.testing.assert_allclose(half.value("solid_fraction"), math.pi / 6, rtol=1e-12)
    full = WallProfiles(geometry_of(p), bin_width=2 * R, contacts=None
                        ).run([still_frame(p)]).result
    np.testing.assert_allclose(half.value("particles_per_frame"),
                               full.value("particles_per_frame") / 2)
    with pytest.raises(ConfigError):
        WallProfiles(geometry_of(p), window={1: (0.0, R)})


def test_contacts_from_the_run_match_geometry():
    p = fcc((3, 4, 3), R, wall_axis=1)
    frame = still_frame(p)
    pairs = contact_pairs(frame, TOUCH)
    wall_contact = np.array([[frame.ids[0], -1]])        # a wall contact carries id -1
    ids = np.vstack([frame.ids[pairs], wall_contact])
    with_run = replace(frame, contact_pairs=ids)
    np.testing.assert_array_equal(coordination_numbers(with_run, ContactCriterion("run")),
                                  coordination_numbers(frame, TOUCH))
    with pytest.raises(DataError, match="contact_pairs"):
        coordination_numbers(frame, ContactCriterion("run"))
    with pytest.raises(ConfigError):
        ContactCriterion("guess")


def test_random_packing_profile_integrates_to_packing_solid_fraction():
    from granheat.testing import random_packing

    p = random_packing(400, R, solid_fraction=0.55, wall_axis=1, seed=3)
    r = WallProfiles(geometry_of(p), contacts=None).run([still_frame(p)]).result
    widths = np.diff(r.edges)
    mean = np.sum(r.value("solid_fraction") * widths) / np.sum(widths)
    # independent: Packing.solid_fraction subtracts pair lenses (overlaps < 1e-4 D_p), so
    # the two agree to ~1e-6
    assert mean == pytest.approx(p.solid_fraction(), rel=1e-5)
    assert r.value("solid_fraction")[0] < 0.2 < r.value("solid_fraction")[10]  # wall dip


@pytest.mark.parametrize("axis,flow", [(a, f) for a in range(3) for f in range(3) if a != f])
@pytest.mark.parametrize("normal", [1, -1])
def test_rolling_spin_in_the_wall_frame(axis, flow, normal):
    # a sphere rolling without slip on a wall of unit normal n (into the bed) has
    # v = r omega x n, so omega = n x v / r (v along the wall). In the wall frame the same
    # law must hold with n = y: omega_w = y x v_w / r for any axes and either wall, which
    # an axial vector transformed like a polar one breaks for every improper map.
    rng = np.random.default_rng(axis * 7 + flow * 3 + normal)
    g = WallGeometry(axis, ((0.0, 1), (1.0, -1)), flow, fold=True)
    n_lab = np.zeros(3)
    n_lab[axis] = normal
    v = rng.normal(size=(5, 3))
    v[:, axis] = 0.0
    r = 1.5e-4
    omega = np.cross(n_lab, v) / r
    normals = np.full(5, normal)
    v_w = g.to_wall_frame(v, normals)
    w_w = g.to_wall_frame_axial(omega, normals)
    np.testing.assert_allclose(w_w, np.cross([0.0, 1.0, 0.0], v_w) / r, rtol=1e-12)
