"""Where a flowing channel's time goes, and what the conveyor's dynamic group saves.

    python benchmarks/bench_dem_flow.py [RUN/] [--steps 400] [--repeat 3] [--ranks 2]

RUN/ is a channel run folder with a checkpoint in its flow phase (state.json phase
"transient" or "sample"), e.g. one inside ``reproduce --preset paper``; without it the demo
channel is run to its end in a temporary folder first (about a minute) and continued.

Prints LAMMPS's timing breakdown (Pair, Neigh, Modify, ...) of ``--steps`` steps of the
flowing run with and without its flow fixes (conveyor, outflow, feed), then the wall time of
the same steps with the conveyor's drag force on a dynamic group of the conveyor layer
(granheat's deck) against the baseline ``fix addforce`` on group ``all``, which makes
LAMMPS evaluate the three atom-style variables for every atom, alternating ``--repeat``
times, and checks that both give bitwise the same positions and velocities.

With ``--ranks N`` (N > 1) it then runs the same steps under ``mpirun -np N`` with the
deck's dynamic load balancing (``fix balance``) against LAMMPS's uniform sub-domains,
alternating in one process, and prints both times, their ratio and the imbalance factor
(particles on the busiest rank over the mean) before balancing.
"""

import argparse
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from granheat.dem import deck
from granheat.dem import run as dem_run
from granheat.dem.engine import Session, library_path
from granheat.dem.folder import RECIPE, STATE, RunState
from granheat.dem.presets import preset

SECTIONS = ("Pair", "Neigh", "Comm", "Modify", "Output", "Other")
DECK_OUTLET = deck.outlet_commands


def baseline_outlet(*args, **kwargs) -> list[str]:
    """The conveyor as first written: ``fix addforce`` on group all."""
    cmds = [c for c in DECK_OUTLET(*args, **kwargs) if not c.startswith("group conveyor")]
    return [c.replace("fix conveyor conveyor", "fix conveyor all") for c in cmds]


def flowing_copy(source: Path | None, folder: Path) -> Path:
    """A copy of a flowing run's recipe, state, grains and last checkpoint in ``folder``."""
    if source is None:
        source = folder / "demo-run"
        dem_run.run_recipe(preset("demo"), source, progress=False)
    state = RunState.read(source / STATE)
    if state.phase == "done":
        state.phase = "sample"
    if state.phase not in ("transient", "sample"):
        raise SystemExit(f"{source}: no checkpoint in the flow phase yet")
    copy = folder / "flow"
    copy.mkdir()
    for name in [RECIPE, state.restart, *[p.name for p in source.glob("grain-*.mol")]]:
        shutil.copy(source / name, copy / name)
    state.write(copy / STATE)
    return copy


def session_on(copy: Path, log: Path | None = None) -> dem_run.DemRun:
    d = dem_run.DemRun(copy, progress=False)
    d.session = Session(log=str(log) if log else None)
    d._start()
    d.session.command("run 10 pre yes post no")
    return d


def breakdown(copy: Path, steps: int, flow: bool, log: Path) -> dict:
    d = session_on(copy, log)
    if not flow:
        d.session.run(["unfix conveyor", "unfix outflow", "unfix inflow"])
    d.session.command(f"run {steps} post yes")
    natoms = d.session.natoms
    d.session.close()
    text = log.read_text()
    rows = {line.split("|")[0].strip(): line.split("|") for line in text.splitlines()
            if line.count("|") >= 3}
    out = {name: float(rows[name][2]) for name in SECTIONS}  # the "avg time" column
    out["loop"] = float(re.findall(r"Loop time of (\S+)", text)[-1])
    out["natoms"] = natoms
    return out


def timed(copy: Path, steps: int, outlet) -> tuple[float, np.ndarray]:
    deck.outlet_commands = outlet
    try:
        d = session_on(copy)
        start = time.perf_counter()
        d.session.command(f"run {steps} pre no post no")
        seconds = time.perf_counter() - start
        g = d.session.gather(("id", "x", "v"))
        d.session.close()
    finally:
        deck.outlet_commands = DECK_OUTLET
    order = np.argsort(g["id"])
    return seconds, np.hstack([g["x"][order], g["v"][order]])


def balance_worker(copy: Path, steps: int, repeat: int) -> None:
    """Under mpirun: ``steps`` steps balanced (the deck) and on uniform sub-domains."""
    d = session_on(copy)
    s = d.session
    times = {"balanced": [], "uniform": []}
    imbalance = s.lmp.extract_fix("balance", 0, 1, 2)  # before the setup's rebalancing
    for k in range(repeat):
        for name in times:
            if name == "uniform":
                s.run(["unfix balance", "balance 1.0 x uniform y uniform z uniform"])
            elif k > 0:
                s.run(deck.balance_commands())
            s.command("run 10 pre yes post no")
            start = time.perf_counter()
            s.command(f"run {steps} pre no post no")
            times[name].append(time.perf_counter() - start)
    if s.rank == 0:
        bal, uni = np.mean(times["balanced"]), np.mean(times["uniform"])
        print(f"{s.size} ranks, {s.natoms} atoms: uniform sub-domains {uni:.2f} s "
              f"(imbalance {imbalance:.2f}), balanced {bal:.2f} s (mean of {repeat}); "
              f"ratio {bal / uni:.3f}")
    s.close()


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("run", nargs="?", type=Path)
    ap.add_argument("--steps", type=int, default=400)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--ranks", type=int, default=1)
    ap.add_argument("--balance-worker", type=Path, help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.balance_worker:
        balance_worker(args.balance_worker, args.steps, args.repeat)
        return
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        copy = flowing_copy(args.run, folder)
        for flow in (True, False):
            b = breakdown(copy, args.steps, flow, folder / f"log-{flow}.lammps")
            parts = ", ".join(f"{k} {100 * b[k] / b['loop']:.0f} %" for k in SECTIONS)
            rate = b["natoms"] * args.steps / b["loop"]
            print(f"{'with' if flow else 'without'} flow fixes: {b['loop']:.2f} s for "
                  f"{args.steps} steps of {b['natoms']} atoms ({rate:.3g} atom-steps/s): {parts}")
        times = {"baseline": [], "granheat": []}
        states = {}
        for _ in range(args.repeat):
            for name, outlet in (("baseline", baseline_outlet), ("granheat", DECK_OUTLET)):
                seconds, states[name] = timed(copy, args.steps, outlet)
                times[name].append(seconds)
        base, new = np.mean(times["baseline"]), np.mean(times["granheat"])
        same = np.array_equal(states["baseline"], states["granheat"])
        print(f"conveyor on group all (baseline): {base:.2f} s, on the dynamic group: "
              f"{new:.2f} s (mean of {args.repeat}); ratio {new / base:.3f}; "
              f"bitwise the same state: {same}")
        if args.ranks > 1:
            mpirun = shutil.which("mpirun") or str(Path(sys.executable).parent / "mpirun")
            subprocess.run([mpirun, "-np", str(args.ranks), sys.executable, __file__,
                            "--balance-worker", str(copy), "--steps", str(args.steps),
                            "--repeat", str(args.repeat)], check=True,
                           env={**os.environ, "LD_LIBRARY_PATH": library_path()})


if __name__ == "__main__":
    main()
