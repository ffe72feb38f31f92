"""Benchmark of the command line's start-up (python benchmarks/bench_startup.py).

CPU time (user + system, of the child process) of fresh interpreters: ``python -c pass``,
``import numpy`` (the baseline), ``import granheat.cli``, ``granheat --version``,
``granheat --help`` and ``granheat mpr fit`` of one 20-frequency sweep of the paper's
flowing HSP 40/70 case (2D strip). Best of ``--repeat`` runs, as a ratio to the baseline.
"""

import argparse
import resource
import subprocess
import sys
import tempfile
from pathlib import Path

from performance_tables import Row, Table

# targets of issue 27 [s of CPU]
TARGETS = {"granheat --help": 0.3, "granheat --version": 0.3, "granheat mpr fit": 0.6}


def child_cpu(argv, cwd=None) -> float:
    """CPU time [s] (user + system) of the child process running ``argv``."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    subprocess.run(argv, cwd=cwd, check=True, stdout=subprocess.DEVNULL)
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    return (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)


def write_fit_inputs(folder: Path) -> None:
    """``case.toml`` (paper HSP 40/70, 300 degC, 10 mm/s) and ``sweep.csv`` (its 20-frequency
    sweep with 1 % noise) in ``folder``."""
    import numpy as np

    from granheat.mpr.case import case_to_toml
    from granheat.mpr.fit import model_phasor
    from granheat.mpr.presets import paper_case
    from granheat.mpr.sweep_data import sweep_from_phasor, write_sweep

    case = paper_case("hsp-40-70", 573.15, 0.010)
    freq = np.geomspace(0.03, 20.0, 20)
    amplitude = np.abs(model_phasor(case, freq, 1e-5))
    noisy = amplitude * (1 + 0.01 * np.random.default_rng(0).standard_normal(20))
    (folder / "case.toml").write_text(case_to_toml(case))
    write_sweep(folder / "sweep.csv", sweep_from_phasor(freq, noisy,
                                                        amplitude_std=0.01 * amplitude))


def tables(repeat: int = 5) -> list[Table]:
    python, granheat = [sys.executable], [sys.executable, "-m", "granheat"]
    with tempfile.TemporaryDirectory() as tmp:
        write_fit_inputs(Path(tmp))
        runs = {
            "python -c pass": python + ["-c", "pass"],
            "python -c 'import numpy' (baseline)": python + ["-c", "import numpy"],
            "python -c 'import granheat.cli'": python + ["-c", "import granheat.cli"],
            "granheat --version": granheat + ["--version"],
            "granheat --help": granheat + ["--help"],
            "granheat mpr fit": granheat + ["mpr", "fit", "sweep.csv", "--case", "case.toml",
                                            "--out", "fit.json", "--no-budget"],
            # the default report adds the uncertainty budget (12 more fits)
            "granheat mpr fit (with its budget)": granheat + [
                "mpr", "fit", "sweep.csv", "--case", "case.toml", "--out", "fit.json"],
        }
        rows, baseline = [], None
        for name, argv in runs.items():
            best = min(child_cpu(argv, cwd=tmp) for _ in range(repeat))
            baseline = baseline or (best if "baseline" in name else None)
            target = f"< {TARGETS[name]} s" if name in TARGETS else ""
            rows.append(Row.now(f"`{name}`", f"{best:.3f} s",
                                f"{best / baseline:.2f}" if baseline else "", target))
    return [Table("startup", ("command", f"CPU, best of {repeat}", "vs import numpy",
                              "target"), tuple(rows))]


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=5)
    args = parser.parse_args(argv)
    for table in tables(args.repeat):
        print(table.text())


if __name__ == "__main__":
    main()
