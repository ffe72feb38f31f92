"""Micromechanics statistics: Welford merging, block errors, synthetic velocities with known
per-bin moments, P_center, kinetic energies, MSD diffusivity."""

import math
from dataclasses import replace

import numpy as np
import pytest
from scipy.stats import norm

from granheat.errors import ConfigError
from granheat.micromechanics import TransverseMSD, WallGeometry, WallProfiles
from granheat.micromechanics.block_statistics import (
    block_error,
    block_slices,
    frame_moments,
    merge_moments,
)
from granheat.micromechanics.synthetic import lattice_flow, random_walk
from granheat.testing import simple_cubic

R = 2.0e-4
DENSITY = 3480.0


def test_merged_moments_equal_two_pass_and_stay_stable():
    rng = np.random.default_rng(3)
    # a fast plug flow with tiny fluctuations: E[x^2] - E[x]^2 loses every digit here
    x = 1e8 + rng.normal(0.0, 1e-3, 5000)
    chunks = np.array_split(x, 37)
    n = np.array([len(c) for c in chunks], float)
    mean = np.array([[c.mean()] for c in chunks])
    m2 = np.array([[np.sum((c - c.mean()) ** 2)] for c in chunks])
    total, mu, M2 = merge_moments(n, mean, m2, axis=0)
    exact_var = np.var(x - 1e8)          # shifted two-pass reference
    assert total == len(x)
    assert M2[0] / total == pytest.approx(exact_var, rel=1e-6)  # 1e8 offset costs ~8 digits
    naive = np.mean(x**2) - np.mean(x) ** 2
    assert abs(naive - exact_var) > 0.5 * exact_var      # the naive form loses it all


def test_frame_moments_by_bin():
    bins = np.array([0, 1, 1, 2, 2, 2, 5])      # 5 is outside 3 bins: ignored
    v = np.array([[1.0], [2.0], [4.0], [1.0], [2.0], [3.0], [99.0]])
    n, mean, m2 = frame_moments(bins, v, 3)
    np.testing.assert_array_equal(n, [1, 2, 3])
    np.testing.assert_allclose(mean[:, 0], [1.0, 3.0, 2.0])
    np.testing.assert_allclose(m2[:, 0], [0.0, 2.0, 2.0])


def test_block_error_of_independent_samples():
    rng = np.random.default_rng(11)
    x = rng.normal(0.0, 1.0, 4000)
    blocks = [x[s].mean() for s in block_slices(len(x), 40)]
    # error of the mean of 4000 unit normals is 1/sqrt(4000); 40 blocks estimate it to ~11 %
    assert block_error(blocks) == pytest.approx(1 / math.sqrt(4000), rel=0.35)
    assert np.isnan(block_error([1.0]))


def _channel(sigma_y, mean_y=0.0, n_frames=40, seed=2):
    p = simple_cubic((8, 6, 8), R, wall_axis=1)
    geometry = WallGeometry(1, tuple((w.position, w.normal) for w in p.walls), 2, fold=False)
    U = -0.01
    frames = lattice_flow(
        p, n_frames, seed=seed,
        mean=lambda y: np.column_stack([np.zeros_like(y), np.full_like(y, mean_y),
                                        U * (1 - 0.2 * np.exp(-y / R))]),
        std=lambda y: np.column_stack([np.full_like(y, 1e-3), sigma_y(y),
                                       np.full_like(y, 2e-3)]),
        angular_std=5.0)
    return p, geometry, frames, U


def test_fluctuations_and_means_recovered_within_sampling_error():
    sigma_y = lambda y: 1e-3 * (1 + y / (4 * R))           # noqa: E731  known profile
    p, g, frames, U = _channel(sigma_y)
    r = WallProfiles(g, bin_width=2 * R, contacts=None, n_blocks=20).run(frames).result
    n = r.value("particles_per_frame") * len(frames)
    expected = sigma_y(r.y)
    got = r.value("v_fluct_y")
    se = expected / np.sqrt(2 * n)                            # s.e. of a normal sd
    assert np.all(np.abs(got - expected) < 4 * se)            # 4 sigma, fixed seed
    # block errors estimate the same sampling error (20 blocks: within a factor ~1.6)
    ratio = r.error("v_fluct_y") / se
    assert np.all((ratio > 0.4) & (ratio < 1.8))
    mean_z = U * (1 - 0.2 * np.exp(-r.y / R))
    assert np.all(np.abs(r.value("v_mean_z") - mean_z) < 4 * 2e-3 / np.sqrt(n))
    np.testing.assert_allclose(r.value("v_fluct_x"), 1e-3, rtol=4 / np.sqrt(2 * n.min()))
    # E_trans = 1/2 m (|mean|^2 + sum sigma^2), E_rot = 1/2 (2/5 m R^2) 3 omega_sd^2
    m = DENSITY * 4 / 3 * math.pi * R**3
    e_t = 0.5 * m * (mean_z**2 + 1e-6 + expected**2 + 4e-6)
    np.testing.assert_allclose(r.value("E_trans"), e_t, rtol=0.05)   # 5 %: ~800 samples/bin
    e_r = 0.5 * 0.4 * m * R**2 * 3 * 25.0
    # |omega|^2 / omega_sd^2 is chi-squared with 3 dof: relative s.e. sqrt(2/3 / n); 4 sigma
    assert np.all(np.abs(r.value("E_rot") / e_r - 1) < 4 * np.sqrt(2 / 3 / n))
    e_f = 0.5 * m * (1e-6 + expected**2 + 4e-6)
    np.testing.assert_allclose(r.value("E_trans_fluct"), e_f, rtol=0.08)
    # the x-y (cross-section) part leaves out the streamwise 4e-6 m2/s2
    np.testing.assert_allclose(r.value("E_trans_fluct_xy"), 0.5 * m * (1e-6 + expected**2),
                               rtol=0.08)
    # no mean spin here: the fluctuating rotational energy is all of it (the same samples;
    # they differ only by |<omega>|^2, of relative size 1/n)
    np.testing.assert_allclose(r.value("E_rot_fluct"), r.value("E_rot"), rtol=5 / n.min())
    # kinetic-theory D_yy at the exact lattice fraction pi/6 and the known v'_y
    d_expected = (2 * R * np.sqrt(np.pi * expected**2)
                  / (8 * 1.5 * (np.pi / 6) * ((2 - np.pi / 6) / (2 * (1 - np.pi / 6) ** 3))))
    assert np.all(np.abs(r.value("D_yy") - d_expected) < 4 * d_expected / np.sqrt(2 * n))
    assert np.all(r.value("D_yy_isotropic") != r.value("D_yy_transverse"))


def test_p_center_symmetric_and_shifted():
    p, g, frames, _ = _channel(lambda y: np.full_like(y, 1e-3))
    r = WallProfiles(g, bin_width=2 * R, contacts=None, n_blocks=10).run(frames).result
    n = r.value("particles_per_frame") * len(frames)
    assert np.all(np.abs(r.value("P_center") - 0.5) < 4 * 0.5 / np.sqrt(n))
    # a mean drift mu away from the wall: P_center = Phi(mu / sigma) exactly in expectation
    p, g, frames, _ = _channel(lambda y: np.full_like(y, 1e-3), mean_y=5e-4, seed=8)
    r = WallProfiles(g, bin_width=2 * R, contacts=None, n_blocks=10).run(frames).result
    expected = norm.cdf(0.5)
    se = math.sqrt(expected * (1 - expected)) / np.sqrt(n)
    assert np.all(np.abs(r.value("P_center") - expected) < 4 * se)


def test_folding_flips_the_upper_wall_normal_velocity():
    p = simple_cubic((4, 6, 4), R, wall_axis=1)
    g = WallGeometry(1, tuple((w.position, w.normal) for w in p.walls), 2, fold=True)
    # every particle moves +y in the lab: towards the centre at the lower wall, towards the
    # wall at the upper one
    frames = lattice_flow(p, 2, mean=(0.0, 1e-3, 0.0))
    r = WallProfiles(g, bin_width=2 * R, contacts=None).run(frames).result
    np.testing.assert_allclose(r.value("v_mean_y"), 0.0, atol=1e-18)
    np.testing.assert_allclose(r.value("P_center"), 0.5)


def test_first_layer_merges_bins_exactly():
    p, g, frames, _ = _channel(lambda y: np.full_like(y, 1e-3))
    fine = WallProfiles(g, bin_width=R / 10, contacts=None).run(frames).result
    coarse = WallProfiles(g, edges=[0.5 * R, 1.5 * R, 4 * R], contacts=None).run(frames).result
    layer = fine.first_layer()
    for name in ("solid_fraction", "v_fluct_y", "v_mean_z", "P_center", "D_yy"):
        assert layer[name][0] == pytest.approx(coarse.value(name)[0], rel=1e-12)


# --- MSD -----------------------------------------------------------------------------------

def test_msd_of_constant_velocity_is_ballistic():
    """Every particle moving at v along the wall normal: MSD(tau) = (v tau)^2 exactly, and
    D_yy read at a lag tau is MSD(tau)/(2 tau) = v^2 tau / 2 (Eq. 6's spreading during tau,
    not a slope): at a measured lag exact to round-off, between two lags the linear
    interpolation of the parabola, (v^2/2) (t1 t2 / tau + ...) computed here by hand."""
    p = simple_cubic((3, 5, 3), R, wall_axis=1)
    g = WallGeometry(1, tuple((w.position, w.normal) for w in p.walls), 2)
    v, dt = 1e-3, 1e-3
    frames = []
    for k in range(8):
        f = lattice_flow(p, 1)[0]
        moved = f.positions + np.array([0.0, v * k * dt, 0.0])
        frames.append(type(f)(**{**f.__dict__, "positions": moved, "time": k * dt, "step": k}))
    m = TransverseMSD(g, [0.0, 3 * R, 6 * R], max_lag=7).run(frames).result
    np.testing.assert_allclose(m.msd(), (v * m.tau[:, None]) ** 2 * np.ones((1, 2)), rtol=1e-9)
    d, err = m.diffusivity_at(3 * dt)
    np.testing.assert_allclose(d, v**2 * 3 * dt / 2, rtol=1e-9)
    np.testing.assert_allclose(err, 0.0, atol=1e-20)   # every block moves the same
    t1, t2, tau = 3 * dt, 4 * dt, 3.5 * dt
    chord = (v * t1) ** 2 + ((v * t2) ** 2 - (v * t1) ** 2) * (tau - t1) / (t2 - t1)
    np.testing.assert_allclose(m.diffusivity_at(tau)[0], chord / (2 * tau), rtol=1e-9)


def test_msd_says_why_a_lag_cannot_be_read():
    """D_p/U outside the measured lags gives NaN and a reason: finer than the frame
    spacing, or longer than the frames span."""
    frames = random_walk(200, 11, diffusivity=2e-8, dt=1e-3, radius=R, seed=1)
    g = WallGeometry(1, ((0.0, 1), (0.01, -1)), 2)
    m = TransverseMSD(g, [0.0, 0.005], max_lag=10).run(frames).result
    assert "coarser than D_p/U" in m.reach(0.5e-3)
    assert "span 10 ms" in m.reach(20e-3)
    assert m.reach(4e-3) is None
    assert np.all(np.isnan(m.diffusivity_at(20e-3)[0]))


def test_msd_recovers_random_walk_diffusivity():
    """Brownian walkers, D = 2e-8 m2/s: MSD(tau)/(2 tau) = D at every lag, read at lags on
    and between the frames. Bounds: 4 standard errors of the blocks of origins, and 10 %
    (about 1500 walkers per bin over 60 origins, relative scatter of MSD(tau)/(2 tau) about
    sqrt(2/1500)/sqrt(60) = 0.5 % from the walkers alone, more from the correlation of
    overlapping origins: 10 % leaves room without letting a factor-of-2 error pass)."""
    D, dt = 2e-8, 1e-3
    frames = random_walk(3000, 61, diffusivity=D, dt=dt, radius=R, seed=4)
    g = WallGeometry(1, ((0.0, 1), (0.01, -1)), 2)
    m = TransverseMSD(g, [0.0, 0.0025, 0.005], max_lag=10).run(frames).result
    assert m.lags.shape[0] == 60                      # every frame but the last is an origin
    for tau in (3e-3, 4.5e-3, 10e-3):
        d, err = m.diffusivity_at(tau)
        assert np.all(np.abs(d - D) < 4 * err)
        np.testing.assert_allclose(d, D, rtol=0.1)
    # pooling both bins exactly: between the two, and within 4 sigma of D
    d_all, err_all = m.layer_diffusivity_at(4.5e-3, 0.0, 0.005)
    assert abs(d_all - D) < 4 * err_all and err_all < err.max()
    # blocks of origins must each span tau: 60 ms of origins give 2 blocks at tau = 30 ms
    assert np.all(np.isfinite(m.diffusivity_at(10e-3)[1]))


def test_msd_follows_only_the_particles_in_the_window():
    """Two random walks side by side along the flow axis, D = 2e-8 m2/s below z = 0.01 m
    and 8e-8 above: with the window z < 0.01 m the MSD gives the slow walk's D (the
    particles are picked at each time origin and followed wherever they go), without it a
    mixture well above it. The same 4-sigma and 10 % bounds as the single walk above."""
    dt = 1e-3
    slow = random_walk(3000, 61, diffusivity=2e-8, dt=dt, radius=R, seed=4)
    fast = random_walk(3000, 61, diffusivity=8e-8, dt=dt, radius=R, seed=5,
                       box=((0.0, 0.0, 0.01), (0.01, 0.01, 0.02)))
    frames = [type(a)(**{**a.__dict__, "ids": np.concatenate([a.ids, b.ids + 3000]),
                         "types": np.concatenate([a.types, b.types]),
                         "positions": np.vstack([a.positions, b.positions]),
                         "radii": np.concatenate([a.radii, b.radii]),
                         "box": np.array([[0.0, 0.0, 0.0], [0.01, 0.01, 0.02]])})
              for a, b in zip(slow, fast, strict=True)]
    g = WallGeometry(1, ((0.0, 1), (0.01, -1)), 2)
    inside = TransverseMSD(g, [0.0, 0.005], max_lag=6, window={2: (0.0, 0.01)})
    d, err = inside.run(frames).result.layer_diffusivity_at(5e-3, 0.0, 0.005)
    assert abs(d - 2e-8) < 4 * err and d == pytest.approx(2e-8, rel=0.1)
    everything = TransverseMSD(g, [0.0, 0.005], max_lag=6).run(frames).result
    assert everything.layer_diffusivity_at(5e-3, 0.0, 0.005)[0] > 1.5 * 2e-8
    with pytest.raises(ConfigError, match="window on axis 1"):
        TransverseMSD(g, [0.0, 0.005], window={1: (0.0, 0.01)})


def test_bed_velocity_is_the_transit_velocity_not_the_snapshot_mean():
    """A plug moving at exactly U = 5 mm/s down the periodic z axis (wrapping round the box
    during the run) whose recorded velocities ring at the frame rate, -U + 2 mm/s in every
    snapshot (a soft column sampled in phase with its oscillation): the snapshot mean reads
    3 mm/s, the transit velocity between frames the true 5 mm/s to round-off, because
    the displacements are taken as the minimum image across the periodic boundary."""
    p = simple_cubic((4, 4, 4), R, wall_axis=1)
    dt, u = 1e-2, 5e-3
    frames = lattice_flow(p, 40, mean=(0.0, 0.0, -u), dt=dt, advect=True)
    assert u * 39 * dt > p.hi[2] - p.lo[2]           # it does wrap round the box
    frames = [type(f)(**{**f.__dict__, "velocities": f.velocities + [0.0, 0.0, 2e-3]})
              for f in frames]
    g = WallGeometry(1, tuple((w.position, w.normal) for w in p.walls), 2)
    result = WallProfiles(g, contacts=None).run(frames).result
    assert abs(np.mean(result.frames.flow_velocity)) == pytest.approx(3e-3, rel=1e-9)
    U, err = result.bed_velocity()
    assert U == pytest.approx(u, rel=1e-9) and err < 1e-9 * u
    # one frame has no transit: the snapshot mean stands in
    single = WallProfiles(g, contacts=None).run(frames[:1]).result
    assert single.bed_velocity()[0] == pytest.approx(3e-3, rel=1e-9)


def test_mean_spin_of_two_walls_folds_without_cancelling():
    # every sphere rolls down its nearer wall without slip (omega = n x v / r, lab axes),
    # plus a random spin of known sd. Folded, the mean spin is the rolling rate U / r about
    # x and the fluctuating rotational energy is the random part alone, 1/2 I 3 sd^2; a
    # spin transformed like a velocity would cancel across the fold and count the rolling
    # as fluctuation (E_rot_fluct = E_rot, a factor of ~20 here).
    p = simple_cubic((4, 8, 4), R, wall_axis=1)
    g = WallGeometry(1, tuple((w.position, w.normal) for w in p.walls), 2, fold=True)
    U, sd = -0.01, 5.0
    frames = lattice_flow(p, 60, mean=(0.0, 0.0, U), std=(1e-3, 1e-3, 1e-3),
                          angular_std=sd, seed=4)
    _, normal = g.assign(p.centres)
    n_lab = np.zeros((p.n, 3))
    n_lab[:, 1] = normal
    rolling = np.cross(n_lab, [0.0, 0.0, U]) / R
    frames = [replace(f, angular_velocities=f.angular_velocities + rolling) for f in frames]
    r = WallProfiles(g, bin_width=2 * R, contacts=None, n_blocks=10).run(frames).result
    n = r.value("particles_per_frame") * len(frames)
    np.testing.assert_allclose(r.value("omega_mean_x"), U / R,
                               atol=4 * sd / np.sqrt(n.min()))        # 4 sigma of a mean
    assert np.all(np.abs(r.value("omega_mean_y")) < 4 * sd / np.sqrt(n))
    inertia = 0.4 * DENSITY * 4 / 3 * math.pi * R**3 * R**2
    # sum of 3 n squared normals over n (about the sample mean): relative sd sqrt(2/(3n))
    e_f = 0.5 * inertia * 3 * sd**2
    assert np.all(np.abs(r.value("E_rot_fluct") / e_f - 1) < 4 * np.sqrt(2 / 3 / n))
    # the difference is exactly 1/2 I |<omega>|^2; <omega>_x has sd sd / sqrt(n): 4 sigma
    mean_part = (r.value("E_rot") - r.value("E_rot_fluct")) / (0.5 * inertia * (U / R) ** 2)
    assert np.all(np.abs(mean_part - 1) < 4 * 2 * sd / np.sqrt(n) / abs(U / R))
