"""The channel's velocity measurement and control: pure functions of granheat.dem.flow_control
and granheat.dem.deck."""

import math

import numpy as np
import pytest

from granheat.dem import deck, flow_control
from granheat.dem.contact import GRAVITY
from granheat.dem.flow_control import conveyor_update, steady
from granheat.dem.recipe import recipe_from_dict
from granheat.trajectory import transit_velocity


def test_transit_velocity_is_the_time_average_of_a_ringing_column():
    """A column moving down at U with an elastic ringing of amplitude A (period P): every
    snapshot of its velocity is U + A sin(2 pi t / P), but its displacement over T is
    U T - A P / (2 pi) (cos(2 pi T / P) - 1), exactly; the transit velocity is that over T.
    The particles are given in shuffled order, one has left (deleted at the outlet) and one
    has arrived (fed at the top) during the interval: only the common ones count."""
    rng = np.random.default_rng(1)
    u, a, period, t = 5e-3, 2.3e-3, 0.02, 0.1 + 0.005  # ends on a crest of the ringing
    n = 200
    ids = np.arange(1, n + 1)
    z0 = rng.uniform(0.0, 0.05, n)
    shift = u * t - a * period / (2 * math.pi) * (math.cos(2 * math.pi * t / period) - 1)
    z1 = z0 - shift
    snapshot = u + a * math.sin(2 * math.pi * t / period)
    assert snapshot == pytest.approx(u + a)  # a snapshot at the end reads U + A, 46 % high
    keep = ids != 7                        # particle 7 has left, particle n + 1 arrived
    end_ids = np.append(ids[keep], n + 1)
    end_z = np.append(z1[keep], 0.06)
    order = rng.permutation(len(end_ids))
    measured = -transit_velocity(ids, z0, end_ids[order], end_z[order], t)  # + downwards
    assert measured == pytest.approx(shift / t, rel=1e-12)
    # the ringing adds only A P / (2 pi T) at most to the time average: under 2 % here
    assert abs(measured / u - 1) < a * period / (math.pi * t * u)
    assert math.isnan(transit_velocity(ids[:3], z0[:3], np.array([n + 5]), [0.0], t))
    assert math.isnan(transit_velocity(ids[:3], z0[:3], np.array([], int), np.array([]), t))
    assert math.isnan(transit_velocity(ids[:0], z0[:0], ids, z1, t))


def test_steady_needs_the_window_mean_on_target_and_no_drift():
    target = 5e-3
    on = [{"velocity": target * f} for f in (1.02, 0.98, 1.01, 0.99, 1.03, 0.97)]
    assert steady(on, target, 0.05)
    # 6 % fast on average: not within the 5 % tolerance
    assert not steady([{"velocity": b["velocity"] * 1.06} for b in on], target, 0.05)
    # on target on average, but rising from 0.85 U to 1.15 U: the halves differ by 0.3 U,
    # more than twice their noise plus 5 %
    ramp = [{"velocity": target * f} for f in np.linspace(0.85, 1.15, 6)]
    assert abs(np.mean([b["velocity"] for b in ramp]) / target - 1) < 1e-12
    assert not steady(ramp, target, 0.05)


def test_steady_packing_is_tested_only_when_asked():
    """The velocity of the short study's HSP 5 mm/s channel was steady while its section's
    solid fraction still rose by 0.002 a block (docs/reproduce.md): with packing_tolerance
    the window is not steady, without it is; a level solid fraction with scatter passes."""
    target = 5e-3
    u = (1.02, 0.98, 1.01, 0.99, 1.03, 0.97, 1.0, 1.0, 0.99, 1.01)
    phi = (0.5051, 0.5082, 0.5105, 0.5126, 0.5145, 0.5161, 0.5175, 0.5193, 0.5207, 0.5221)
    blocks = [{"velocity": target * f, "solid_fraction": p} for f, p in zip(u, phi, strict=True)]
    assert steady(blocks, target, 0.05)
    # halves 0.0090 apart, their noise 0.0020: more than 2 x 0.0020 + 0.002
    assert not steady(blocks, target, 0.05, packing_tolerance=0.002)
    level = [dict(b, solid_fraction=0.52 + 0.002 * (-1) ** i) for i, b in enumerate(blocks)]
    assert steady(level, target, 0.05, packing_tolerance=0.002)
    # the velocity test still comes first
    fast = [dict(b, velocity=b["velocity"] * 1.06) for b in level]
    assert not steady(fast, target, 0.05, packing_tolerance=0.002)


def test_conveyor_step_is_the_damped_ratio_within_its_limits():
    u = 5e-3
    # measured 4 % slow: the conveyor speeds up by sqrt(1/0.96)
    assert conveyor_update(u, u, 0.96 * u) == pytest.approx(u / math.sqrt(0.96))
    # far too fast: the step is limited to x0.8; a stalled bed gets x1.25
    assert conveyor_update(u, u, 4 * u) == pytest.approx(0.8 * u)
    assert conveyor_update(u, u, 0.0) == pytest.approx(1.25 * u)
    assert conveyor_update(u, u, float("nan")) == pytest.approx(1.25 * u)
    # the speed stays within 0.5-3 U whatever the history
    assert conveyor_update(2.9 * u, u, 0.1 * u) == pytest.approx(3 * u)
    assert conveyor_update(0.55 * u, u, 10 * u) == pytest.approx(0.5 * u)


def test_status_of_a_channel_in_its_transient(tmp_path):
    """``dem status`` of the paper channel 7 blocks into its transient: 5 more blocks at
    least (the steady test needs 2 windows of 6) and 50 frames, at the recorded rate; the
    last window's velocities against the target."""
    import json

    from granheat.dem import deck
    from granheat.dem.presets import preset
    from granheat.dem.run import prepare_run
    from granheat.dem.status import run_status, status_text

    recipe = preset("paper-hsp-40-70", velocity=5e-3)
    folder = prepare_run(recipe, tmp_path / "hsp-5")
    velocities = [25.8e-3, 5.7e-3, 5.04e-3, 6.53e-3, 3.61e-3, 6.17e-3, 4.3e-3]
    state = {"phase": "transient", "step": 359652, "frames": 0,
             "blocks": [{"step": 0, "velocity": u, "solid_fraction": 0.51} for u in velocities],
             "recent_steps_per_second": 40.0,
             "load_imbalance": {"step": 1, "before": 1.49, "after": 1.0}}
    (folder / "state.json").write_text(json.dumps(state))
    st = run_status(folder)
    dt = deck.plan(recipe).timestep
    steps = 5 * round(0.1 / dt) + 50 * round(0.02 / dt)  # blocks of 0.1 s, frames 0.02 s
    assert st["remaining_seconds"] == pytest.approx(steps / 40.0)
    assert st["last_velocities"] == velocities[-6:]
    assert st["time"] == pytest.approx(359652 * dt)
    text = status_text(folder)
    assert "phase transient" in text and "target 5.00 mm/s" in text
    assert "5.70, 5.04, 6.53, 3.61, 6.17, 4.30 mm/s (7 flow blocks)" in text
    assert "1.00 (before the last rebalancing 1.49)" in text
    assert "left at that rate (more if the flow needs more blocks" in text
    # sampling: only the frames left count, and the frames' velocities are shown
    state.update(phase="sample", frames=20, frame_velocity=[[1, 5.1e-3, 0.5]])
    (folder / "state.json").write_text(json.dumps(state))
    st = run_status(folder)
    assert st["remaining_seconds"] == pytest.approx(30 * round(0.02 / dt) / 40.0)
    assert st["last_velocities"] == [5.1e-3]
    assert "more blocks" not in status_text(folder)  # sampling needs no more blocks


def test_remaining_run_time_counts_what_is_left(tmp_path):
    """The estimate left to a run: all of it before the first checkpoint; the estimated
    steps less those done early on; once the run has outlived its estimate, the steps it
    needs at the least (here the 50 frames of a run already sampling); nothing when done.
    Each is particles x steps / the assumed throughput."""
    import json

    from granheat.dem import deck
    from granheat.dem.presets import (
        ATOM_STEPS_PER_SECOND,
        estimate_run_time,
        estimated_steps,
        preset,
    )
    from granheat.dem.run import prepare_run
    from granheat.dem.status import remaining_run_time

    recipe = preset("paper-hsp-40-70", velocity=5e-3)
    folder = prepare_run(recipe, tmp_path / "hsp-5")
    plan = deck.plan(recipe)
    per_step = plan.n_particles / ATOM_STEPS_PER_SECOND
    assert remaining_run_time(folder) == pytest.approx(estimate_run_time(recipe))
    assert remaining_run_time(folder, ranks=2) == pytest.approx(estimate_run_time(recipe) / 2)

    def write(**state):
        base = {"phase": "transient", "step": 0, "frames": 0, "blocks": []}
        (folder / "state.json").write_text(json.dumps(base | state))

    write(step=50_000, blocks=[{"step": 0, "velocity": 5e-3, "solid_fraction": 0.5}])
    assert remaining_run_time(folder) == pytest.approx(
        (estimated_steps(recipe) - 50_000) * per_step)
    # the paper channel at 5 mm/s needed 13 blocks: past its estimate, only the frames count
    late = estimated_steps(recipe) - 50 * round(0.02 / plan.timestep) + 1
    write(phase="sample", step=late, blocks=[{"step": 0, "velocity": 5e-3}] * 13)
    assert remaining_run_time(folder) == pytest.approx(
        50 * round(0.02 / plan.timestep) * per_step)
    write(phase="done", step=1_052_932, frames=50)
    assert remaining_run_time(folder) == 0.0


def test_a_started_run_estimates_its_time_left_at_its_own_rate(tmp_path):
    """Once a run has checkpointed, its time left is its steps left at its own measured
    rate (the last checkpoint interval's, else its mean), whatever the assumed throughput
    and ranks say: a loaded machine gives a later ETA (`dem run demo` printed 0.01 h at
    the assumed rate and took 4.9 min with both cores busy)."""
    import json

    from granheat.dem.presets import preset
    from granheat.dem.run import prepare_run
    from granheat.dem.status import measured_rate, remaining_run_time, steps_left

    folder = prepare_run(preset("demo"), tmp_path / "demo")
    assert measured_rate(folder) is None
    base = {"phase": "transient", "step": 20_000, "frames": 0, "blocks": []}
    (folder / "state.json").write_text(json.dumps(base | {"wall_seconds": 100.0,
                                                          "wall_steps": 20_000}))
    left = steps_left(folder)[1]
    assert measured_rate(folder) == pytest.approx(200.0)
    assert remaining_run_time(folder) == pytest.approx(left / 200.0)
    (folder / "state.json").write_text(json.dumps(base | {
        "wall_seconds": 100.0, "wall_steps": 20_000, "recent_steps_per_second": 50.0}))
    assert remaining_run_time(folder) == remaining_run_time(folder, ranks=4) \
        == pytest.approx(left / 50.0)


def test_a_study_counts_a_started_run_at_its_own_rate(tmp_path):
    """The study's estimate takes each started DEM run's time left at the run's measured
    rate (not divided by any ranks: the rate is that of the ranks it runs on)."""
    import json

    from granheat.dem.presets import estimate_run_time, estimated_steps
    from granheat.dem.run import prepare_run
    from granheat.dem.status import remaining_run_time
    from granheat.study.config import preset_study
    from granheat.study.plan import dem_recipe, dem_runs, estimate_seconds

    study = preset_study("demo")
    (p, u, name), *rest = dem_runs(study)
    folder = prepare_run(dem_recipe(study, p, u), tmp_path / "dem" / name)
    (folder / "state.json").write_text(json.dumps(
        {"phase": "transient", "step": 10_000, "frames": 0, "blocks": [],
         "recent_steps_per_second": 20.0}))
    others = sum(estimate_run_time(r, steps=estimated_steps(r, forked=v == 0.0))
                 for r, v in ((dem_recipe(study, q, v), v) for q, v, _ in rest))
    e = estimate_seconds(study, folder=tmp_path)
    assert e["serial"] == pytest.approx(remaining_run_time(folder) + others)
    assert remaining_run_time(folder) > 60 * others  # 20 steps/s: far slower than assumed


def _seam_pairs(x, r, period, allowed):
    """Brute force: pairs (i, j) overlapping by more than ``allowed`` through the seam."""
    out = []
    for i in range(len(x)):
        for j in range(len(x)):
            d = x[j] - x[i] + [0.0, 0.0, period]  # j's image one period above i
            if i != j and r[i] + r[j] - np.linalg.norm(d) > allowed:
                out.append((i, j))
    return out


@pytest.mark.parametrize("seed", range(5))
def test_seam_deletions_leave_no_deep_overlap_through_the_seam(seed):
    """deck.seam_overlaps against a brute-force search: after its deletions no pair
    overlaps by more than ``allowed`` through the new seam, and pairs inside the slice
    (which keep their contacts) cost no particle."""
    rng = np.random.default_rng(seed)
    period, r = 6e-3, np.full(60, 2e-4)
    x = rng.uniform([0, 0, 0], [2e-3, 2e-3, period], (60, 3))
    allowed = 1e-6
    gone = deck.seam_overlaps(x, r, period, allowed)
    keep = np.setdiff1d(np.arange(60), gone)
    assert not _seam_pairs(x[keep], r[keep], period, allowed)
    # each deletion was needed: a particle deleted overlaps someone through the seam
    pairs = _seam_pairs(x, r, period, allowed)
    assert all(any(k in p for p in pairs) for k in gone)
    assert len(gone) <= len(pairs)


def test_seam_deletion_takes_the_upper_particle_once_for_two_pairs():
    r = np.full(3, 1e-4)
    period = 1e-3
    # a sits just below the top; b and c just above the bottom, both under a through the
    # seam; b and c overlap each other inside the slice (kept)
    x = np.array([[0.0, 0.0, period - 2e-5], [0.0, 0.0, 5e-5], [1.5e-4, 0.0, 5e-5]])
    assert deck.seam_overlaps(x, r, period, 1e-6).tolist() == [0]
    # a overlaps b and c by 1.3e-4 m through the seam: kept when that is allowed
    assert deck.seam_overlaps(x, r, period, 1.5e-4).size == 0


def test_drive_integral_step_converges_on_the_friction_of_a_plug():
    """A plug of mass m in steady sliding feels g_eff = base - K (v - U) and the walls'
    friction g_f, so it settles at v = U + (base - g_f) / K: the integral step moves base
    by SERVO_DAMPING of the way to g_f each window, converging geometrically."""
    k, u, g_f = 250.0, 0.01, 7.0
    base = GRAVITY
    for n in range(1, 30):
        v = u + (base - g_f) / k
        base = flow_control.drive_update(base, k, u, v)
        assert abs(base - g_f) == pytest.approx((GRAVITY - g_f) * flow_control.SERVO_DAMPING ** n)
    assert flow_control.drive_update(base, k, u, float("nan")) == base
    assert flow_control.drive_update(1.0, k, u, 1.0) == 0.0  # kept within 0-10 g
    assert flow_control.drive_update(1.0, k, u, -1.0) == pytest.approx(10 * GRAVITY)
    # what the walls carried over a window is the window mean of g_eff (linear in v)
    assert flow_control.carried(5.0, k, u, u + 0.001) == pytest.approx(5.0 - 0.25)


def test_stress_servo_raises_the_stress_of_weak_walls_and_holds_a_jammed_bed():
    p, n = 50.0, flow_control.STRESS_DAMPING
    assert flow_control.stress_update(p, GRAVITY, moving=True) == p
    # walls carrying half the weight: the target rises by 2 ** STRESS_DAMPING
    assert flow_control.stress_update(p, 0.5 * GRAVITY, True) == pytest.approx(p * 2 ** n)
    assert flow_control.stress_update(p, 1.44 * GRAVITY, True) == pytest.approx(p / 1.44 ** n)
    # the ratio is kept within 0.5-2: nothing carried is treated as half
    assert flow_control.stress_update(p, 0.0, True) == \
        flow_control.stress_update(p, 0.5 * GRAVITY, True)
    assert flow_control.stress_update(p, 30.0, True) == pytest.approx(p / 2 ** n)
    assert flow_control.stress_update(p, float("nan"), True) == p
    # a jammed bed's friction is static: held while below g, lowered above it
    assert flow_control.stress_update(p, 0.3 * GRAVITY, moving=False) == p
    assert flow_control.stress_update(p, 1.5 * GRAVITY, moving=False) == pytest.approx(0.8 * p)


def test_periodic_cut_and_drive_are_numbers_only():
    recipe = recipe_from_dict({"kind": "channel", "geometry": {"spanwise": "walls"},
                               "flow": {"velocity": "10 mm/s", "driving": "body-force"}})
    pl = deck.plan(recipe)
    cmds = deck.periodic_commands(recipe, pl, 1e-3, 9e-3, np.array([7, 3]))
    assert cmds[-1] == "change_box all z final 0.001 0.009 boundary f f p units box"
    assert "group seam id 7 3" in cmds
    drive = deck.drive_commands(recipe, pl, 9.0)
    # K = U / (SERVO_TIME D_p)
    k = 0.01 / (deck.SERVO_TIME * pl.diameter)
    assert deck.servo_gain(recipe, pl) == pytest.approx(k)
    assert drive[1] == (f"variable drive_a equal 9.81-v_drive_base+{k:.12g}"
                        "*(-vcm(all,z)-0.01)")
    assert "fix floor" not in " ".join(deck.interaction_commands(recipe, pl, floor=False))
    # the barostat's bulk modulus is the Hertz bed's, 1.5 p / (delta / D_p)
    modulus = 1.5 * pl.bed_pressure * pl.diameter / pl.typical_overlap
    assert deck.barostat_commands(pl, 40.0) == [
        f"fix period all press/berendsen z 40 40 {deck.BAROSTAT_STEPS * pl.timestep:.12g} "
        f"modulus {modulus:.12g} dilate all"]
