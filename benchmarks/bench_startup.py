"""Benchmark of the command line's start-up (python benchmarks/bench_startup.py).

CPU time (user + system, of the child process) of fresh interpreters: ``python -c pass``,
``import numpy`` (the baseline), ``import granheat.cli``, ``granheat --version``,
``granheat --help`` and ``granheat mpr fit`` of one 20-frequency sweep of the paper's
flowing HSP 40/70 case (2D strip). Best of ``--repeat`` runs, as a ratio to the baseline.

A second table splits one ``granheat mpr fit`` process into the stages it passes through,
each timed with ``time.process_time`` in one child (median of ``--repeat``): the modules in
the order the command imports them, then the command itself; and it gives what OpenBLAS
would add with one thread per core (the fit starts it with one).

The children write their bytecode to a temporary cache (``PYTHONPYCACHEPREFIX``, with
``PYTHONDONTWRITEBYTECODE`` removed) and each command runs once before it is timed: an
installed package has its bytecode, so a user's command does not compile granheat's
sources (about 0.04 s of a fit).
"""

import argparse
import json
import os
import resource
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

from performance_tables import Row, Table

from granheat.cli.mpr_inverse import BLAS_THREAD_VARIABLES

# targets of issue 27 [s of CPU]
TARGETS = {"granheat --help": 0.3, "granheat --version": 0.3, "granheat mpr fit": 0.6}

#: one ``granheat mpr fit`` in stages: (name, statement), timed in this order in one process
FIT_STAGES = (
    ("`import typer` (the CLI framework)", "import typer"),
    ("`import granheat.cli` (its commands)", "import granheat.cli"),
    ("`import pydantic` (typer converts each option's value with it)", "import pydantic"),
    ("`import numpy`", "import numpy"),
    ("granheat's MPR modules (case, sweep reader, fit, forward model)",
     "import granheat.mpr.case, granheat.mpr.sweep_data, granheat.mpr.fit"),
    ("`import scipy.optimize` (for `least_squares`)", "import scipy.optimize"),
    ("the command: parse the options, read, fit, report, write JSON",
     "from granheat.cli import main\ntry:\n    main(sys.argv[1:])\nexcept SystemExit as exc:"
     "\n    assert not exc.code"),
)


def child_cpu(argv, cwd=None, env=None) -> float:
    """CPU time [s] (user + system) of the child process running ``argv``."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    subprocess.run(argv, cwd=cwd, env=env, check=True, stdout=subprocess.DEVNULL)
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    return (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)


def child_env(pycache: Path) -> dict:
    """This process's environment with bytecode written to ``pycache``."""
    env = {k: v for k, v in os.environ.items() if k != "PYTHONDONTWRITEBYTECODE"}
    return env | {"PYTHONPYCACHEPREFIX": str(pycache)}


def fit_stages(argv_tail, cwd, env) -> list[tuple[str, float]]:
    """CPU time [s] of each of :data:`FIT_STAGES` in one child running ``granheat mpr fit``
    with ``argv_tail``; the first entry is the interpreter's start before the first stage."""
    lines = ["import json, sys, time", "t = [time.process_time()]"]
    for _, statement in FIT_STAGES:
        lines += [statement, "t.append(time.process_time())"]
    lines.append("print(json.dumps([b - a for a, b in zip([0.0] + t, t)]))")
    out = subprocess.run([sys.executable, "-c", "\n".join(lines), *argv_tail], cwd=cwd,
                         env=env, check=True, capture_output=True, text=True).stdout
    names = ["interpreter start (`python -c`)"] + [name for name, _ in FIT_STAGES]
    return list(zip(names, json.loads(out.splitlines()[-1]), strict=True))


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
    fit_args = ["mpr", "fit", "sweep.csv", "--case", "case.toml", "--out", "fit.json",
                "--no-budget"]
    with tempfile.TemporaryDirectory() as tmp:
        write_fit_inputs(Path(tmp))
        env = child_env(Path(tmp) / "pycache")
        runs = {
            "python -c pass": python + ["-c", "pass"],
            "python -c 'import numpy' (baseline)": python + ["-c", "import numpy"],
            "python -c 'import granheat.cli'": python + ["-c", "import granheat.cli"],
            "granheat --version": granheat + ["--version"],
            "granheat --help": granheat + ["--help"],
            "granheat mpr fit": granheat + fit_args,
            # the default report adds the uncertainty budget (12 more fits)
            "granheat mpr fit (with its budget)": granheat + [
                "mpr", "fit", "sweep.csv", "--case", "case.toml", "--out", "fit.json"],
        }
        rows, baseline = [], None
        for name, argv in runs.items():
            child_cpu(argv, cwd=tmp, env=env)  # writes the bytecode
            best = min(child_cpu(argv, cwd=tmp, env=env) for _ in range(repeat))
            baseline = baseline or (best if "baseline" in name else None)
            target = f"< {TARGETS[name]} s" if name in TARGETS else ""
            rows.append(Row.now(f"`{name}`", f"{best:.3f} s",
                                f"{best / baseline:.2f}" if baseline else "", target))
        stages = stage_rows(fit_args, tmp, Path(tmp) / "pycache", repeat)
    return [Table("startup", ("command", f"CPU, best of {repeat}", "vs import numpy",
                              "target"), tuple(rows)),
            Table("startup_fit", ("stage of `granheat mpr fit`", f"CPU, median of {repeat}",
                                  "share"), stages)]


def stage_rows(fit_args, cwd, pycache: Path, repeat: int) -> tuple[Row, ...]:
    """The rows of the fit's stages (see :func:`fit_stages`), their total, and what OpenBLAS
    started with a thread per core would add to ``import numpy, scipy.optimize``. The
    children run without the user's BLAS thread settings, with one OpenBLAS thread as the
    command sets it."""
    plain = {k: v for k, v in child_env(pycache).items() if k not in BLAS_THREAD_VARIABLES}
    one = plain | {"OPENBLAS_NUM_THREADS": "1"}
    fit_stages(fit_args, cwd, one)  # writes the bytecode
    runs = [fit_stages(fit_args, cwd, one) for _ in range(repeat)]
    medians = [(name, statistics.median(run[i][1] for run in runs))
               for i, (name, _) in enumerate(runs[0])]
    total = statistics.median(sum(t for _, t in run) for run in runs)
    rows = [Row.now(name, f"{t:.3f} s", f"{t / total:.0%}") for name, t in medians]
    rows.append(Row.now("total (to the end of the command)", f"{total:.3f} s", "100%"))
    both = [sys.executable, "-c", "import numpy, scipy.optimize"]
    pairs = [(child_cpu(both, cwd=cwd, env=plain), child_cpu(both, cwd=cwd, env=one))
             for _ in range(repeat)]  # interleaved
    threaded = statistics.median(p[0] for p in pairs)
    single = statistics.median(p[1] for p in pairs)
    rows.append(Row.now(f"not spent: OpenBLAS with one thread per core ({os.cpu_count()}), "
                        "numpy's and scipy's, would add", f"{threaded - single:+.3f} s",
                        f"{(threaded - single) / total:+.0%}"))
    return tuple(rows)


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=5)
    args = parser.parse_args(argv)
    for table in tables(args.repeat):
        print(table.text())


if __name__ == "__main__":
    main()
