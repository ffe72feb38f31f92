"""DEM throughput: granheat-driven LAMMPS vs the same input run by plain ``lmp``.

    python benchmarks/bench_dem.py [--steps 3000] [--ranks 1 2]

A settled bed (10 x 10 D_p, 1,386 soft HSP 40/70 spheres, Table I contact model at
E = 2.4 MPa) is written to a restart file once. Then the same interaction commands and the
same number of steps run (a) in ``lmp -in bench.in`` (the wheel's executable; its own
"Loop time" is the baseline) and (b) through granheat's Session in chunks of 1/10 of the
steps with a full gather by id after each chunk (what a frame loop does), both started by
mpirun as separate processes. Prints atom-steps/s for both and their ratio, for 1 and 2 MPI
ranks, best of ``--repeat`` alternating runs.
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

from granheat.dem import deck
from granheat.dem.engine import Session, library_path, lmp_executable
from granheat.dem.recipe import recipe_from_dict

BED = {"kind": "bed", "seed": 11, "geometry": {"width_dp": 10, "depth_dp": 10, "height_dp": 12},
       "stiffness": {"modulus_factor": 1e-5}}


def prepare(folder: Path) -> Path:
    recipe = recipe_from_dict(BED)
    pl = deck.plan(recipe)
    restart = folder / "bed.restart"
    fill = folder / "fill.data"
    fill.write_text(deck.fill_data_text(recipe, pl))
    with Session() as s:
        s.run(deck.box_commands(recipe, pl) + deck.interaction_commands(recipe, pl) +
              deck.fill_commands(recipe, pl, fill))
        s.command("run 12000")
        s.command(f"write_restart {restart}")
        s.command(f"write_data {restart.with_suffix('.data')}")
    return restart


def input_lines(restart: Path, steps: int, replicate: int = 1) -> list[str]:
    """The benchmark deck; ``replicate`` copies of the bed stacked along z (24: about the
    paper channel's size)."""
    recipe = recipe_from_dict(BED)
    pl = deck.plan(recipe)
    if replicate > 1:
        # replicate refuses per-atom fix data (the restart's contact histories), so stack
        # copies of the data file: the same packing without its histories
        start = deck.box_commands(recipe, pl)[:6] + [
            f"read_data {restart.with_suffix('.data')}", f"replicate 1 1 {replicate}"]
    else:
        start = deck.restart_commands(restart)
    return start + deck.interaction_commands(recipe, pl) + ["thermo 1000", f"run {steps}"]


def plain(restart: Path, steps: int, ranks: int, folder: Path, replicate: int = 1) -> float:
    infile = folder / "bench.in"
    infile.write_text("\n".join(input_lines(restart, steps, replicate)) + "\n")
    cmd = [str(lmp_executable()), "-in", str(infile), "-log", "none", "-nocite"]
    if ranks > 1:
        cmd = [_mpirun(), "-np", str(ranks)] + cmd
    out = subprocess.run(cmd, capture_output=True, text=True, check=True,
                         env=_env()).stdout
    match = re.search(r"Loop time of ([0-9.eE+-]+) on (\d+) procs for (\d+) steps with (\d+)",
                      out)
    loop, _, nsteps, natoms = match.groups()
    return int(natoms) * int(nsteps) / float(loop)


def _mpirun() -> str:
    """The mpirun granheat's runs use (:func:`granheat.dem.run._mpirun`): the first on PATH,
    else the one of the mpich wheel next to this Python."""
    return shutil.which("mpirun") or str(Path(sys.executable).parent / "mpirun")


def _env() -> dict:
    """This process's environment (its PYTHONPATH included: the worker must import the same
    granheat) with the MPI library's folder on LD_LIBRARY_PATH."""
    return {**os.environ, "LD_LIBRARY_PATH": library_path()}


def driven(restart: Path, steps: int, replicate: int = 1) -> float:
    """granheat Session: the same commands, chunked with a gather per chunk (rank-SPMD)."""
    lines = input_lines(restart, steps, replicate)[:-1]
    chunk = steps // 10
    with Session() as s:
        s.run(lines)
        s.command("run 0 post no")
        t0 = time.perf_counter()
        for _ in range(10):
            s.command(f"run {chunk} pre no post no")
            s.gather()
        elapsed = time.perf_counter() - t0
        rate = s.natoms * chunk * 10 / elapsed
        if s.rank == 0:
            print(f"RATE {rate:.6g}")
    return rate


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--steps", type=int, default=3000)
    parser.add_argument("--ranks", type=int, nargs="+", default=[1, 2])
    parser.add_argument("--repeat", type=int, default=2)
    parser.add_argument("--replicate", type=int, default=1,
                        help="stack this many copies of the settled bed along z (24: about "
                             "the 45 000 particles of the paper's channel)")
    parser.add_argument("--driven-worker", nargs=2, metavar=("RESTART", "STEPS"))
    args = parser.parse_args()
    if args.driven_worker:
        driven(Path(args.driven_worker[0]), int(args.driven_worker[1]), args.replicate)
        return
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        t0 = time.perf_counter()
        restart = prepare(folder)
        print(f"prepared a settled bed in {time.perf_counter() - t0:.1f} s")
        for ranks in args.ranks:
            # alternate the two, best of ``repeat``: the machine is shared, and the fastest
            # run of each is the least disturbed one
            base = ours = 0.0
            for _ in range(args.repeat):
                base = max(base, plain(restart, args.steps, ranks, folder, args.replicate))
                ours = max(ours, _driven_ranks(restart, args.steps, ranks, args.replicate))
            print(f"{ranks} rank(s): plain lmp {base:.3g} atom-steps/s, granheat {ours:.3g} "
                  f"atom-steps/s, granheat/lmp = {ours / base:.3f} (best of {args.repeat})")


def _driven_ranks(restart: Path, steps: int, ranks: int, replicate: int = 1) -> float:
    out = subprocess.run(
        [_mpirun(), "-np", str(ranks), sys.executable, __file__, "--driven-worker",
         str(restart), str(steps), "--replicate", str(replicate)], capture_output=True, text=True,
        check=True, env=_env()).stdout
    return float(re.search(r"RATE ([0-9.eE+-]+)", out).group(1))


if __name__ == "__main__":
    main()
