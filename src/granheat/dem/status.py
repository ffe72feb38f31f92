"""Where a DEM run stands, read from its folder (``granheat dem status RUN/``).

A long run (the paper's channels take hours per velocity) is best followed from its files,
while it runs or after it stopped: :func:`run_status` reads ``state.json`` and the recipe
and returns the phase, the simulated time, the velocity of the last flow blocks against the
target, the frames written, the load balance and the throughput of the last checkpoint
interval, with the least remaining wall time that follows from them.
"""

from pathlib import Path

from granheat.dem import deck
from granheat.dem.folder import RECIPE, RunState, run_state
from granheat.dem.presets import estimate_run_time, estimated_steps
from granheat.dem.recipe import load_recipe


def _least_steps_left(state: RunState, recipe, plan) -> int:
    """The fewest steps the run still needs: the frames not yet written and, for a channel
    before sampling, the flow blocks the steadiness test needs at the least (two windows)."""
    s = recipe.sampling
    steps = (s.frames - state.frames) * max(1, round(s.interval / plan.timestep))
    if recipe.kind == "channel" and state.phase in ("settle", "transient"):
        blocks_left = max(0, 2 * s.window - len(state.blocks))
        steps += blocks_left * max(1, round(s.block_time / plan.timestep))
    return steps


def steps_left(folder) -> tuple[int, int]:
    """(steps done, steps left) of the run in ``folder``: left is the whole estimate
    (:func:`granheat.dem.presets.estimated_steps`) less the steps done, at least the steps
    the run still needs (frames not written; flow blocks the steadiness test needs at the
    least); 0 once it is done."""
    folder = Path(folder)
    state = run_state(folder)
    if state.phase == "done":
        return state.step, 0
    recipe = load_recipe(folder / RECIPE)
    least = _least_steps_left(state, recipe, deck.plan(recipe))
    return state.step, max(estimated_steps(recipe) - state.step, least)


def measured_rate(folder) -> float | None:
    """The run's own throughput [steps/s]: that of its last checkpoint interval (the ranks
    and load it runs with now), else the mean over every session that ran it; None before
    its first checkpoint."""
    state = run_state(folder)
    rate = state.recent_steps_per_second
    if not rate and state.wall_seconds and state.wall_steps:
        rate = state.wall_steps / state.wall_seconds
    return float(rate) if rate else None


def remaining_run_time(folder, ranks: int = 1) -> float:
    """Wall time [s] left to the run in ``folder``: its :func:`steps_left` at the run's own
    :func:`measured_rate` once it has one (then ``ranks`` plays no part: the rate is that of
    the ranks and load it ran with), else at the throughput that
    :func:`~granheat.dem.estimate_run_time` assumes on ``ranks`` ranks; 0 once it is
    done."""
    _, left = steps_left(folder)
    if not left:
        return 0.0
    rate = measured_rate(folder)
    if rate:
        return left / rate
    return estimate_run_time(load_recipe(Path(folder) / RECIPE), ranks, steps=left)


def run_phase(folder) -> str:
    """The phase of the run in ``folder``: settle, transient, stop (a stopped channel coming
    to rest), sample or done."""
    return run_state(folder).phase


def run_status(folder) -> dict:
    """The state of the run in ``folder``, in SI units.

    Keys: ``name``, ``phase`` (settle, transient, stop, sample, done), ``step``, ``time`` [s]
    simulated, ``frames`` written and ``frames_wanted``, ``target_velocity`` of the flow
    and ``last_velocities`` [m/s] (the last ``window`` flow blocks, then the frames), ``blocks``,
    ``steps_per_second`` over the last checkpoint interval (None before the first; the whole
    run's mean is ``wall_steps / wall_seconds``) and
    ``remaining_seconds``: the least wall time left at that rate (settling and the steady-
    flow test can take longer; None if unknown), ``load_imbalance`` (MPI runs, or None),
    ``stop`` (True for a channel whose outlet is shut once the flow is steady),
    ``wall_seconds`` [s] the run has taken over every session that ran it, counted for its
    last ``wall_steps`` steps (runs begun before the count existed cover fewer than all),
    and ``forked_from`` (the source run's folder of a forked stopped channel, or None).
    """
    folder = Path(folder)
    state = run_state(folder)
    recipe = load_recipe(folder / RECIPE)
    plan = deck.plan(recipe)
    s = recipe.sampling
    dt = plan.timestep
    rate = state.recent_steps_per_second
    phase = state.phase
    remaining = None
    if phase == "done":
        remaining = 0.0
    elif rate and phase != "settle":
        remaining = _least_steps_left(state, recipe, plan) / rate
    velocities = [b["velocity"] for b in state.blocks][-s.window:]
    if state.frame_velocity:
        velocities = [f[1] for f in state.frame_velocity][-s.window:]
    return {"name": recipe.name, "phase": phase, "step": state.step,
            "time": state.step * dt, "frames": state.frames, "frames_wanted": s.frames,
            "target_velocity": recipe.flow.velocity if recipe.flow else 0.0,
            "stop": bool(recipe.flow and recipe.flow.stop),
            "last_velocities": velocities, "blocks": len(state.blocks),
            "steps_per_second": rate, "remaining_seconds": remaining,
            "load_imbalance": state.load_imbalance,
            "wall_seconds": float(state.wall_seconds),
            "wall_steps": int(state.wall_steps or 0),
            "forked_from": state.forked_from["run"] if state.forked_from else None}


def status_text(folder) -> str:
    """:func:`run_status` as a few lines for the terminal."""
    st = run_status(folder)
    lines = [f"{folder}: phase {st['phase']}, step {st['step']} "
             f"(t = {st['time']:.4f} s), frames {st['frames']}/{st['frames_wanted']}"]
    if st["target_velocity"]:
        last = ", ".join(f"{u * 1e3:.2f}" for u in st["last_velocities"])
        last = f"last blocks or frames {last} mm/s" if last else "no flow block yet"
        shut = ", then the outlet is shut" if st["stop"] else ""
        lines.append(f"  velocity: target {st['target_velocity'] * 1e3:.2f} mm/s{shut}; {last} "
                     f"({st['blocks']} flow blocks)")
    if st["load_imbalance"]:
        b = st["load_imbalance"]
        lines.append(f"  load imbalance (busiest rank / mean): {b['after']:.2f} "
                     f"(before the last rebalancing {b['before']:.2f})")
    if st["steps_per_second"]:
        lines.append(f"  {st['steps_per_second']:.0f} steps/s over the last checkpoint interval")
    if st["remaining_seconds"] is not None and st["phase"] != "done":
        more = (" (more if the flow needs more blocks to become steady)"
                if st["phase"] == "transient" else "")
        lines.append(f"  at least {st['remaining_seconds'] / 3600:.2f} h left at that rate{more}")
    return "\n".join(lines)
