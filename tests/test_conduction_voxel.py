"""Voxel finite-volume reference: homogeneous, Maxwell, Rayleigh, convergence, face BCs."""

import math

import numpy as np
import pytest

from granheat.conduction.voxel import (
    VoxelConduction,
    convergence_study,
    mixed_conductivity,
    sphere_means,
    voxelise,
)
from granheat.errors import ConfigError
from granheat.packing import Packing
from granheat.testing import random_packing, simple_cubic


def rayleigh(phi, ks, km):
    """Rayleigh (1892) simple cubic array of spheres, k_eff/k_m to O(phi^(10/3))."""
    beta = (ks + 2 * km) / (ks - km)
    return 1 + 3 * phi / (beta - phi - 0.525 * (ks - km) / (ks + 4 / 3 * km) * phi ** (10 / 3))


def one_sphere(phi):
    """One sphere in a periodic unit cube at solid fraction phi (a simple cubic array)."""
    r = (3 * phi / (4 * math.pi)) ** (1 / 3)
    return Packing([[0.5, 0.5, 0.5]], [r], np.zeros(3), np.ones(3))


def test_equal_conductivities_give_the_gas_value():
    pk = random_packing(30, 1e-3, seed=1, solid_fraction=0.5)
    res = VoxelConduction(0.7, 0.7, resolution=6).compute(pk, "x").result
    assert res.value == pytest.approx(0.7, rel=1e-9)  # homogeneous: exact to solver tolerance
    assert res.heat_balance_error < 1e-9


def test_maxwell_dilute_limit():
    # phi = 0.03, k_s/k_m = 10: Maxwell 1 + 3 phi (k_s - k_m)/(k_s + 2 k_m) + O(phi^2) = 1.0675;
    # Maxwell-Garnett (exact to O(phi^2) for a cubic array) 1.0698; 1 % covers staircase error
    phi = 0.03
    res = VoxelConduction(10.0, 1.0, resolution=24).compute(one_sphere(phi), "z").result
    beta = 9.0 / 12.0
    assert res.value == pytest.approx((1 + 2 * beta * phi) / (1 - beta * phi), rel=0.01)


@pytest.mark.parametrize("phi", [0.2, 0.3])
def test_rayleigh_simple_cubic(phi):
    # issue evidence: within 2 % of Rayleigh (k_s/k_m = 10, 40 voxels/D, centre sampling);
    # at phi = 0.4 the extrapolated voxel value is 2.2-3.7 % above the truncated formula (docs)
    res = VoxelConduction(10.0, 1.0, resolution=40, subsamples=1).compute(one_sphere(phi),
                                                                         "x").result
    assert res.value == pytest.approx(rayleigh(phi, 10.0, 1.0), rel=0.02)


def test_convergence_order_is_about_one():
    # staircase surfaces: first-order convergence expected; accept an observed 0.5-2.5
    values, order, extrapolated = convergence_study(one_sphere(0.3), 10.0, 1.0, [10, 20, 40],
                                                    direction="z", subsamples=1)
    assert 0.5 < order < 2.5
    assert extrapolated == pytest.approx(rayleigh(0.3, 10.0, 1.0), rel=0.01)


def test_fixed_faces_match_periodic_on_a_lattice():
    # the planes between simple cubic layers are isothermal by symmetry: faces = periodic
    lattice = simple_cubic(3, 1e-3, overlap=0.05e-3)
    open_z = Packing(lattice.centres, lattice.radii, lattice.lo, lattice.hi, [True, True, False])
    a = VoxelConduction(10.0, 1.0, resolution=8).compute(lattice, "z").result
    b = VoxelConduction(10.0, 1.0, resolution=8).compute(open_z, "z").result
    assert (a.boundary, b.boundary) == ("periodic", "faces")
    assert b.value == pytest.approx(a.value, rel=1e-6)
    assert b.heat_balance_error < 1e-8


def test_voxelise_volume_fraction():
    pk = one_sphere(0.3)
    # 4^3 subsamples of 40^3 voxels: the sampled solid fraction is within 0.5 % of exact
    assert voxelise(pk, 1 / 40, subsamples=4).mean() == pytest.approx(0.3, rel=5e-3)


def test_tensor_mixing_is_the_laminate_rule_at_a_flat_interface():
    # a flat solid/gas interface through the middle layer (normal x): series mixture along
    # the normal and parallel across it, exactly (Farjadpour et al. 2006); pure voxels kept
    solid = np.zeros((5, 3, 3))
    solid[:2] = 1.0
    solid[2] = 0.5
    k = mixed_conductivity(solid, 10.0, 1.0, [False, True, True], "tensor")
    assert k.shape == (3, 5, 3, 3)
    np.testing.assert_allclose(k[0, 2], 1.0 / (0.5 / 10.0 + 0.5), rtol=1e-12)
    np.testing.assert_allclose(k[1:, 2], 5.5, rtol=1e-12)
    np.testing.assert_allclose(k[:, 0], 10.0, rtol=1e-12)
    np.testing.assert_allclose(k[:, 4], 1.0, rtol=1e-12)
    with pytest.raises(ConfigError, match="mixing"):
        VoxelConduction(10.0, 1.0, mixing="average")


def test_sphere_means_average_the_voxels_inside_each_sphere():
    # a field linear in z averages to the z of the voxel centres inside a sphere: its centre
    # when the grid is symmetric about it (exact), less where a box face clips it
    pk = Packing([[0.25, 0.25, 0.5], [0.75, 0.75, 0.1], [0.5, 0.5, 0.85]],
                 [0.2, 0.2, 0.004], np.zeros(3), np.ones(3), [True, True, False])
    n = 40
    z = np.broadcast_to((np.arange(n) + 0.5) / n, (n, n, n))
    means = sphere_means(pk, z)
    assert means[0] == pytest.approx(0.5, abs=1e-12)
    # the second sphere (r = 0.2 at z = 0.1) reaches 0.1 below the bottom face: only the
    # part above it counts. That part's centroid is 0.1 + z_c V_c/(V - V_c) = 0.125, with the
    # cut cap's volume V_c = pi h^2 (3 r - h)/3 and centroid depth z_c = 3 (2r - h)^2/(4 (3r -
    # h)) for h = 0.1. Measured 0.12549 at 40 voxels per edge (0.12511 at 80: second order
    # in the staircase); 2e-3 holds that and is a tenth of the 0.025 the clipping moves it
    r, h = 0.2, 0.1
    cap = math.pi * h * h * (3 * r - h) / 3
    depth = 3 * (2 * r - h) ** 2 / (4 * (3 * r - h))
    assert means[1] == pytest.approx(0.1 + depth * cap / (4 / 3 * math.pi * r**3 - cap),
                                     abs=2e-3)
    assert np.isnan(means[2])  # radius 0.004 < half a voxel: no voxel centre inside
