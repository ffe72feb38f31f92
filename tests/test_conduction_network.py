"""Thermal network: exact lattice and chain answers, heat balance, checks, ZBS and voxel."""

import math
from dataclasses import replace

import numpy as np
import pytest

from granheat.conduction import bed_properties, effective_conductivity
from granheat.conduction.network import Graph, ThermalNetwork, pair_network, solve_fixed
from granheat.conduction.properties import BedProperties
from granheat.errors import DataError
from granheat.packing import Packing
from granheat.testing import random_packing, simple_cubic, two_spheres

R = 2.0e-4


def continuum(ks, kg=1.0):
    """Properties with continuum gas and no radiation (for closed forms and the voxel)."""
    return BedProperties(573.15, 101325.0, ks, kg, 0.0, 0.0, 0.0, 2 * R)


def test_two_sphere_chain_is_its_pair_and_two_cut_faces_in_series():
    # the fixed faces are cuts through the bed, tangent to the two spheres: Q = dT/(1/g_c +
    # 1/g + 1/g_c) and L = the box length, so k A/L must equal that series (machine
    # precision), with both cut edges equal by symmetry
    props = bed_properties(573.15)
    pk = two_spheres(R, 2e-6)
    res = ThermalNetwork(props).compute(pk, "x").result
    faces = Packing(pk.centres, pk.radii, pk.lo, pk.hi, pk.periodic,
                    ((0, pk.lo[0], 1), (0, pk.hi[0], -1)))
    net = pair_network(faces, props, cuts=(0, 1))
    g, (g_hot, g_cold) = net.total[0], net.total_wall
    assert res.boundary == "faces"
    assert res.length == pytest.approx(4 * R + 2e-6, rel=1e-12)
    # (to 1e-6 only: round-off in the box length leaves one sphere 1e-20 m into its face,
    # a cut circle of 2e-12 m, whose 4 a k_s is 1.5e-7 of the edge)
    assert g_hot == pytest.approx(g_cold, rel=1e-6)
    series = 1.0 / (1.0 / g_hot + 1.0 / g + 1.0 / g_cold)
    assert res.value * res.area / res.length == pytest.approx(series, rel=1e-12)
    assert res.heat_balance_error < 1e-12


def test_simple_cubic_periodic_and_faces_give_the_exact_lattice_value():
    # The array's mid-planes are planes of symmetry, so cutting it there and holding the
    # cuts leaves the periodic solution unchanged: each cut edge is half of a pair (the
    # gas columns from a centre to the plane, no temperature jump at the cut, twice the pair
    # radiation coefficient, the geometric circle of the cut). The network reproduces that
    # to the accuracy of its 24-point quadrature of the gas columns, whose grid differs
    # between a pair and a half pair (2 G_half/G_pair - 1 = 1.3e-4 at 300 degC, 5e-4 at
    # 650 degC; 3e-6 with 96 points): tolerance 1e-3.
    for temperature, overlap, contact in ((923.15, -0.01 * R, "hertz"),
                                          (573.15, 0.05 * R, "geometric")):
        props = bed_properties(temperature)
        lattice = simple_cubic(4, R, overlap=overlap)
        a = 2 * R - overlap
        exact = pair_network(lattice, props, contact=contact).total[0] / a  # k = G/a
        for axis in "xyz":
            periodic = ThermalNetwork(props, contact=contact).compute(lattice, axis).result
            assert periodic.boundary == "periodic"
            assert periodic.value == pytest.approx(exact, rel=1e-10)
        cut = Packing(lattice.centres, lattice.radii, lattice.lo, lattice.hi,
                      [True, True, False])
        faces = ThermalNetwork(props, contact=contact).compute(cut, "z").result
        assert faces.boundary == "faces"
        assert faces.length == pytest.approx(4 * a, rel=1e-12)
        assert faces.value == pytest.approx(exact, rel=1e-3)


def test_walls_as_isothermal_faces_add_the_wall_gaps_in_series():
    props = bed_properties(573.15)
    lattice = simple_cubic(3, R, overlap=0.01 * R, wall_axis=2)
    net = pair_network(lattice, props)
    g_pp = net.total[0]
    g_w = net.total_wall[0]
    res = ThermalNetwork(props).compute(lattice, "z").result
    columns = 9  # 3 x 3 columns of spheres between the two walls
    series = 1.0 / (2.0 / g_w + 2.0 / g_pp)  # wall, 2 pair gaps, wall
    assert res.value == pytest.approx(columns * series * res.length / res.area, rel=1e-10)
    # without the walls as faces the held layers are the outer spheres: a pure lattice value
    inner = ThermalNetwork(props, wall_boundary=False).compute(lattice, "z").result
    assert inner.value > res.value


def test_heat_balance_with_amg_on_a_cut_random_packing():
    pk = random_packing(500, R, seed=11)
    cube = pk.crop(pk.lo, pk.hi)  # the same spheres, every face fixed/adiabatic
    res = ThermalNetwork(bed_properties(573.15), solver="amg-cg",
                         tolerance=1e-12).compute(cube, "y").result
    assert res.details["solver"] == "amg-cg"
    assert res.heat_balance_error < 1e-8  # flux in = flux out to the solver tolerance
    direct = ThermalNetwork(bed_properties(573.15), solver="direct").compute(cube, "y").result
    assert res.value == pytest.approx(direct.value, rel=1e-8)  # independent solvers agree


def test_periodic_heat_balance_across_planes():
    res = effective_conductivity(random_packing(300, R, seed=2), 573.15, "x")
    assert res.heat_balance_error < 1e-10


def test_isolated_particle_is_reported_and_ignored():
    base = simple_cubic(3, R)
    walled = Packing(base.centres, base.radii, base.lo, base.hi, [True, True, False])
    lonely = Packing(np.vstack([walled.centres, [[2.0 * R, 2.0 * R, 2.0 * R]]]),
                     np.append(walled.radii, 0.1 * R), walled.lo, walled.hi, walled.periodic)
    props = bed_properties(573.15)
    a = ThermalNetwork(props, cutoff=0.2).compute(walled, "z").result
    b = ThermalNetwork(props, cutoff=0.2).compute(lonely, "z").result
    assert b.details["isolated_particles"] == 1
    # the extra sphere raises the solid fraction (so the facet areas) by 4e-5 relative
    assert b.value == pytest.approx(a.value, rel=1e-4)


def test_network_rejects_nan_and_disconnected_faces():
    graph = Graph(3, np.array([0, 1]), np.array([1, 2]), np.array([1.0, np.nan]),
                  np.zeros(2), np.zeros(3))
    with pytest.raises(DataError, match="invalid conductance"):
        solve_fixed(graph, [0], [2])
    apart = Graph(4, np.array([0, 2]), np.array([1, 3]), np.array([1.0, 1.0]),
                  np.zeros(2), np.zeros(4))
    with pytest.raises(DataError, match="no conducting path"):
        solve_fixed(apart, [0], [3])


@pytest.mark.parametrize("temperature", [573.15, 923.15])
def test_random_hsp_packing_against_zbs(temperature):
    # issue evidence: network vs ZBS within 25 % for a random dense HSP 40/70 packing
    pk = random_packing(400, 202e-6, seed=7)
    net = effective_conductivity(pk, temperature, "z")
    zbs = effective_conductivity(pk, temperature, "z", model="zbs")
    assert net.value == pytest.approx(zbs.value, rel=0.25)
    assert 0.2 < net.value < 1.0  # W/m/K, the range of Fig. 2/3c and THW data


def test_network_against_voxel_on_simple_cubic():
    # resolved reference: SC array, overlap 0.05 r (geometric neck), k_s/k_g = 10 and 100;
    # voxel at 32/D is within ~2 % of its converged value (test_conduction_voxel), 10 % target
    from granheat.conduction.voxel import VoxelConduction

    lattice = simple_cubic(1, R, overlap=0.05 * R)
    for ratio in (10.0, 100.0):
        vox = VoxelConduction(ratio, 1.0, resolution=32).compute(lattice, "z").result.value
        net = ThermalNetwork(continuum(ratio), contact="geometric").compute(
            simple_cubic(3, R, overlap=0.05 * R), "z").result.value
        assert net == pytest.approx(vox, rel=0.10)


def test_softened_dem_modulus_shrinks_contacts():
    pk = replace(simple_cubic(3, R, overlap=0.02 * R))
    stiff = ThermalNetwork(bed_properties(573.15)).compute(pk, "x").result
    soft = ThermalNetwork(bed_properties(573.15, modulus_ratio=1e-3)).compute(pk, "x").result
    assert soft.value < stiff.value
    # a ~ (E_sim/E_real)^(1/3): a ratio of 1e-3 makes every contact conductance 10 x smaller
    props_soft = bed_properties(573.15, modulus_ratio=1e-3)
    np.testing.assert_allclose(pair_network(pk, props_soft).contact,
                               0.1 * pair_network(pk, bed_properties(573.15)).contact,
                               rtol=1e-12)
    assert math.isfinite(soft.details["gas_share"])


def _inflated_random(seed=4):
    """A 40-sphere periodic random packing with radii inflated 3 %: necks of 0.2-0.35 r that
    a voxel grid resolves (mean overlap 0.057 r, 6.5 contacts per sphere)."""
    pk = random_packing(40, R, seed=seed, solid_fraction=0.58)
    return replace(pk, radii=pk.radii * 1.03)


def test_voxel_reference_is_converged_on_the_random_packing_at_low_contrast():
    # at k_s/k_g = 10 the voxel value of this packing moves by < 1.5 % from 8 to 16 voxels/D
    # (measured 4.69-4.83 for 8-32/D with centre or 4^3 sampling, docs/conduction.md): the
    # network's former +28 % there (6.11, above even the Hashin-Shtrikman upper bound, with
    # an unshared body resistance per pair) was a model error, not an unresolved reference
    from granheat.conduction.voxel import VoxelConduction

    pk = _inflated_random()
    values = [VoxelConduction(10.0, 1.0, resolution=n, solver="amg-cg").compute(pk, "x")
              .result.value for n in (8, 12, 16)]
    assert max(values) / min(values) - 1.0 < 0.015
    phi = pk.solid_fraction()
    hs_upper = 10.0 * (1.0 - 3.0 * (1.0 - phi) * 9.0 / (30.0 - 9.0 * phi))  # HS, k_g = 1
    assert max(values) < hs_upper
    net = ThermalNetwork(continuum(10.0), contact="geometric").compute(pk, "x").result.value
    assert net < hs_upper
    # issue evidence: network within 10 % of the converged voxel value (measured +7 %)
    assert net == pytest.approx(values[-1], rel=0.10)


@pytest.mark.slow
def test_network_against_voxel_on_random_packing_high_contrast():
    # k_s/k_g = 100: the voxel value is not converged at practical resolutions (33.0, 32.2,
    # 31.1, 30.4 at 12, 16, 24, 32 voxels/D: staircase necks, first-order error). Reference:
    # Richardson extrapolation with order 1 from 12 and 16/D (29.8), an upper estimate (the
    # 24 and 32/D values lie below its line); network 28.1, 10 % target
    from granheat.conduction.voxel import VoxelConduction

    pk = _inflated_random()
    v12, v16 = (VoxelConduction(100.0, 1.0, resolution=n, solver="amg-cg").compute(pk, "x")
                .result.value for n in (12, 16))
    extrapolated = (16 * v16 - 12 * v12) / (16 - 12)
    net = ThermalNetwork(continuum(100.0), contact="geometric").compute(pk, "x").result.value
    assert net == pytest.approx(extrapolated, rel=0.10)


@pytest.mark.slow
def test_cut_faces_add_no_error_to_the_network_against_the_voxel():
    # A cube cut from a random packing (radii inflated 3 %, k_s/k_g = 10), its x faces held,
    # as the voxel solver (and the paper's COMSOL model, Fig. 3b) holds them: isothermal
    # planes through the bed. Holding the faces must not take the network further from the
    # voxel than it is on the same packing made periodic, its interior accuracy (measured:
    # +3.4 % cut, +5.5 % periodic). Holding the particles that touch the faces instead, as
    # the network did until the ninth session, gave +14 % and failed this.
    from granheat.conduction.voxel import VoxelConduction

    pk = random_packing(300, R, seed=3, solid_fraction=0.58)
    pk = replace(pk, radii=pk.radii * 1.03)
    cube = pk.crop(pk.lo, pk.hi)
    error = {}
    for name, sample in (("cut", cube), ("periodic", pk)):
        net = ThermalNetwork(continuum(10.0), contact="geometric").compute(sample, "x").result
        vox = VoxelConduction(10.0, 1.0, resolution=12, solver="amg-cg").compute(sample, "x")
        error[name] = abs(net.value / vox.result.value - 1.0)
    assert error["cut"] < error["periodic"]


def test_a_sphere_centred_beyond_a_face_is_held_at_it():
    # a user's sample whose first sphere has its centre 0.2 r outside the hot face: it is
    # held at that face and has no edge to it. The second sphere, 0.8 r from the hot face,
    # reaches it through its pair with the held sphere and its own cut edge in parallel,
    # and the cold face through its other cut edge
    props = bed_properties(573.15)
    pk = two_spheres(R, 2e-6)
    lo = np.array([1.2 * R, 0.0, 0.0])
    shifted = Packing(pk.centres, pk.radii, lo, pk.hi, pk.periodic)
    res = ThermalNetwork(props).compute(shifted, "x").result
    faces = Packing(pk.centres, pk.radii, lo, pk.hi, pk.periodic,
                    ((0, lo[0], 1), (0, pk.hi[0], -1)))
    net = pair_network(faces, props, cuts=(0, 1))
    assert list(net.wall_particles) == [1, 1] and list(net.walls) == [0, 1]
    g_hot, g_cold = net.total_wall
    series = 1.0 / (1.0 / (net.total[0] + g_hot) + 1.0 / g_cold)
    assert np.isfinite(res.value)
    assert res.value * res.area / res.length == pytest.approx(series, rel=1e-12)


def test_two_walls_at_one_face_are_refused_in_one_line():
    pk = two_spheres(R, 2e-6)
    doubled = Packing(pk.centres, pk.radii, pk.lo, pk.hi, pk.periodic,
                      ((0, 0.0, 1), (0, 0.5 * R, 1)))
    with pytest.raises(DataError, match="at most one wall at each face"):
        ThermalNetwork(bed_properties(573.15)).compute(doubled, "x")


@pytest.mark.parametrize("option", ["cutoff", "wall_cutoff"])
def test_cut_offs_must_be_positive(option):
    from granheat.errors import ConfigError

    with pytest.raises(ConfigError, match=f"{option} -0.5 must be positive"):
        pair_network(two_spheres(R, 2e-6), bed_properties(573.15), **{option: -0.5})


def jittered_fcc(cells: int = 6, seed: int = 3) -> tuple:
    """Centres, radii, lo, hi of an FCC array of 4 cells^3 spheres of radius R (+- 2 %),
    nearest neighbours 1.01 diameters apart, each centre moved by up to 2 % of a diameter
    per axis: a fixed packing built without iteration, so the same on every machine to the
    last bit or two, with contacts and near gaps mixed (1.7 contacts, 6 pairs per sphere)."""
    rng = np.random.default_rng(seed)
    a = 2.0 * math.sqrt(2.0) * R * 1.01
    corners = np.stack(np.meshgrid(*[np.arange(cells)] * 3, indexing="ij"), -1).reshape(-1, 1, 3)
    basis = np.array([[0, 0, 0], [0, 0.5, 0.5], [0.5, 0, 0.5], [0.5, 0.5, 0]]) + 0.25
    centres = ((corners + basis) * a).reshape(-1, 3)
    centres = centres + rng.uniform(-0.02, 0.02, centres.shape) * 2 * R
    radii = R * (1.0 + rng.uniform(-0.02, 0.02, len(centres)))
    return centres, radii, np.zeros(3), np.full(3, cells * a)


# k_eff [W/m/K] of jittered_fcc() at 300 degC before issue 27 (direct LU at its 864
# particles, 876905a); the network now solves it with AMG-CG and blocked gas quadrature
KEFF_BEFORE = {"periodic": 0.7379208700312938, "faces": 0.7869074216179457,
               "walls": 0.780921969394385}


@pytest.mark.parametrize("boundary", sorted(KEFF_BEFORE))
def test_keff_of_a_fixed_packing_is_unchanged_by_the_speed_work(boundary):
    from granheat.packing import Wall

    centres, radii, lo, hi = jittered_fcc()
    periodic = (True, boundary == "periodic", True)
    walls = (Wall(1, 0.0, 1), Wall(1, hi[1], -1)) if boundary == "walls" else ()
    packing = Packing(centres, radii, lo, hi, periodic, walls)
    props = bed_properties(573.15)
    auto = ThermalNetwork(props).compute(packing, "y").result
    direct = ThermalNetwork(props, solver="direct").compute(packing, "y").result
    assert auto.details["solver"] == "amg-cg"
    assert auto.value == pytest.approx(KEFF_BEFORE[boundary], rel=1e-10, abs=0.0)
    assert direct.value == pytest.approx(KEFF_BEFORE[boundary], rel=1e-12, abs=0.0)
