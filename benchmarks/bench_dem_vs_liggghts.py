"""DEM throughput of granheat's LAMMPS deck against LIGGGHTS, the paper's engine, on one bed.

    python benchmarks/bench_dem_vs_liggghts.py [--steps 4000] [--repeat 3]

The settled bed of ``bench_dem.py`` (10 x 10 D_p, 1,386 HSP 40/70 spheres at E = 2.4 MPa) is
written once as a data file (positions, velocities and spins; no contact histories, which
the two engines store differently). Both engines start from that file with the same moduli,
Poisson ratios, restitution, friction and rolling friction, the same walls, gravity and time
step: LAMMPS with granheat's own commands (``pair granular``: Hertz, Mindlin, SDS rolling
matched to EPSD2, :mod:`granheat.dem.deck`), LIGGGHTS 3.x with the paper's ``pair_style gran
model hertz tangential history rolling_friction epsd2`` (``hard_particles yes`` lets it take
moduli above 1e9 Pa, ``soft_particles yes`` below 5e6 Pa). Each engine runs ``--steps``
steps and, to remove start-up and reading, 0 steps; the rate is atoms x steps per
CPU-second of the difference (user + system of the child process), best of ``--repeat``
interleaved runs, on 1 rank. Without the ``liggghts`` executable (Debian:
``apt-get install liggghts``) it says so and measures nothing.
"""

import argparse
import os
import resource
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

from bench_dem import BED, prepare
from performance_tables import Row, Table

from granheat.dem import contact, deck
from granheat.dem.engine import library_path, lmp_executable
from granheat.dem.recipe import recipe_from_dict


def lammps_lines(data: Path, steps: int, variant: str = "deck") -> list[str]:
    """granheat's deck (box settings and interactions) started from ``data``. ``variant``:
    "deck" as it is; "skin" a neighbour skin of 0.1 D_p instead of 0.5 D_p with the deck's
    bins kept (0.5 x (D_max + 0.5 D_p)); "no rolling" without the rolling resistance (not
    the paper's law: it shows what the rolling model costs); "specialised" LAMMPS's
    ``gran/hertz/history``, a pair style written for one law (Hertz with history, no
    rolling resistance, its own damping: not the paper's law either), to show what
    ``pair granular``'s general model classes cost against a specialised loop."""
    recipe = recipe_from_dict(BED)
    pl = deck.plan(recipe)
    law = pl.pair_law.lammps_args()
    lines = deck.interaction_commands(recipe, pl)
    if variant == "skin":
        lines += [f"neighbor {deck.num(0.1 * pl.diameter)} bin",
                  f"neigh_modify binsize {deck.num(0.5 * (pl.max_diameter + 0.5 * pl.diameter))}"]
    elif variant == "no rolling":
        lines = [line.replace(law, law.split(" rolling ")[0]) for line in lines]
    elif variant == "specialised":
        # Hertz stiffness 4/3 E*, LAMMPS's default k_t = 2/7 k_n and a damping chosen only to
        # keep the bed at rest: what the pair loop of a specialised style costs
        estar = pl.pair_law.youngs_modulus / (2.0 * (1.0 - pl.pair_law.poisson_ratio**2))
        lines = [f"pair_style gran/hertz/history {4.0 / 3.0 * estar:.10g} NULL 1000 NULL "
                 f"{pl.pair_law.friction:.10g} 1" if line.startswith("pair_style") else
                 "pair_coeff * *" if line.startswith("pair_coeff") else line for line in lines]
    return (deck.box_commands(recipe, pl)[:6] + [f"read_data {data}"] + lines
            + [f"run {steps}"])


def liggghts_lines(data: Path, steps: int) -> list[str]:
    """The same bed in LIGGGHTS: atom type 1 the particles, type 2 the walls' material."""
    recipe = recipe_from_dict(BED)
    pl = deck.plan(recipe)
    p, w = recipe.particles, recipe.wall
    y = "p" if recipe.geometry.spanwise == "periodic" else "f"
    model = "model hertz tangential history rolling_friction epsd2"

    def pairs(particle, wall):
        return f"peratomtypepair 2 {particle:.10g} {wall:.10g} {wall:.10g} {wall:.10g}"

    lines = ["atom_style granular", "atom_modify map array", f"boundary f {y} f",
             "newton off", "communicate single vel yes", "units si", f"read_data {data}",
             f"neighbor {deck.num(0.5 * pl.diameter)} bin", "neigh_modify delay 0",
             f"fix m1 all property/global youngsModulus peratomtype {pl.youngs_modulus:.10g} "
             f"{pl.wall_modulus:.10g}",
             f"fix m2 all property/global poissonsRatio peratomtype {p.poisson_ratio:.10g} "
             f"{w.poisson_ratio:.10g}",
             "fix m3 all property/global coefficientRestitution "
             + pairs(p.restitution, w.restitution),
             "fix m4 all property/global coefficientFriction " + pairs(p.friction, w.friction),
             "fix m5 all property/global coefficientRollingFriction "
             + pairs(p.rolling_friction, w.rolling_friction),
             f"pair_style gran {model}", "pair_coeff * *",
             f"timestep {deck.num(pl.timestep)}",
             f"fix gravity all gravity {deck.num(contact.GRAVITY)} vector 0 0 -1",
             f"fix side0 all wall/gran {model} primitive type 2 xplane 0",
             f"fix side1 all wall/gran {model} primitive type 2 xplane {deck.num(pl.width)}",
             f"fix floor all wall/gran {model} primitive type 2 zplane 0",
             "fix integrate all nve/sphere", "thermo 1000", f"run {steps}"]
    # LIGGGHTS refuses moduli outside 5e6..1e9 Pa in SI units unless told
    moduli = (pl.youngs_modulus, pl.wall_modulus)
    if min(moduli) < 5e6:
        lines.insert(9, "soft_particles yes")
    if max(moduli) > 1e9:
        lines.insert(9, "hard_particles yes")
    if recipe.geometry.spanwise == "walls":
        lines.insert(-2, f"fix span0 all wall/gran {model} primitive type 2 yplane 0")
        lines.insert(-2, f"fix span1 all wall/gran {model} primitive type 2 yplane "
                         f"{deck.num(pl.depth)}")
    return lines


def liggghts_data(lammps_data: Path, out: Path) -> Path:
    """LAMMPS's data file for LIGGGHTS: two atom types (the walls' material is type 2) and
    section names without LAMMPS's style comment."""
    text = lammps_data.read_text().replace("1 atom types", "2 atom types")
    out.write_text(text.replace("Atoms # sphere", "Atoms"))
    return out


def child_cpu(argv, infile: Path, lines) -> float:
    """CPU time [s] (user + system) of the child ``argv -in infile`` running ``lines``."""
    infile.write_text("\n".join(lines) + "\n")
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    subprocess.run(argv + ["-in", str(infile)], check=True, capture_output=True,
                   cwd=infile.parent, env={"LD_LIBRARY_PATH": library_path(),
                                           "PATH": os.environ.get("PATH", "")})
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    return (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)


def rate(argv, infile: Path, make_lines, steps: int, natoms: int) -> float:
    """Atom-steps per CPU-second of ``steps`` steps, without start-up (the 0-step run's CPU)."""
    busy = child_cpu(argv, infile, make_lines(steps))
    idle = child_cpu(argv, infile, make_lines(0))
    return natoms * steps / (busy - idle)


def tables(steps: int = 4000, repeat: int = 3) -> list[Table]:
    liggghts = shutil.which("liggghts")
    if liggghts is None:
        print("liggghts is not installed (Debian: apt-get install liggghts): nothing measured")
        return []
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        data = prepare(folder).with_suffix(".data")
        natoms = int(data.read_text().split(" atoms", 1)[0].split()[-1])
        ldata = liggghts_data(data, folder / "liggghts.data")
        lmp = [str(lmp_executable()), "-log", "none", "-nocite", "-screen", "none"]
        engines = {
            "LAMMPS, granheat's deck (`lmp`)": (lmp, lambda n: lammps_lines(data, n)),
            "LIGGGHTS, the paper's model": ([liggghts, "-log", "none", "-screen", "none"],
                                            lambda n: liggghts_lines(ldata, n)),
            "tried: the deck with a skin of 0.1 D_p, bins kept": (
                lmp, lambda n: lammps_lines(data, n, "skin")),
            "tried: the deck without rolling resistance (not the paper's law)": (
                lmp, lambda n: lammps_lines(data, n, "no rolling")),
            "tried: `gran/hertz/history`, a specialised style (no rolling; not the paper's law)": (
                lmp, lambda n: lammps_lines(data, n, "specialised")),
        }
        best = dict.fromkeys(engines, 0.0)
        for _ in range(repeat):
            for name, (argv, lines) in engines.items():
                best[name] = max(best[name], rate(argv, folder / "in.txt", lines, steps, natoms))
    ours, theirs = list(best.values())[:2]
    rows = [Row.now(name, f"{natoms}", f"{value:.3g}", f"{value / theirs:.2f}")
            for name, value in best.items()]
    print(f"granheat / LIGGGHTS = {ours / theirs:.2f}")
    return [Table("dem_vs_liggghts", ("engine (1 rank)", "atoms",
                                      f"atom-steps per CPU-s, best of {repeat}",
                                      "vs LIGGGHTS"), tuple(rows))]


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=4000)
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args(argv)
    for table in tables(args.steps, args.repeat):
        print(table.text())


if __name__ == "__main__":
    sys.exit(main())
