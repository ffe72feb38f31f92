"""The command line starts quickly: its import loads no heavy library, and its version is a
string in the package that matches pyproject.toml (docs/performance.md, "Start-up")."""

import json
import os
import resource
import subprocess
import sys
import tomllib
from pathlib import Path

import pytest

import granheat
from granheat.cli.mpr_inverse import BLAS_THREAD_VARIABLES as BLAS_THREADS

ROOT = Path(__file__).resolve().parents[1]

# libraries that cost from 0.1 s (scipy.optimize, matplotlib) to 0.3 s (pint with its registry)
# to import, and that only some commands use
HEAVY = ("pint", "scipy", "matplotlib", "h5py", "CoolProp", "lammps", "pyamg", "numpy")


#: what ``granheat mpr fit`` may not load: each costs 0.05-0.5 s of CPU, and the fit of a sweep
#: in SI columns needs none (rich renders help; pint reads units; the rest read other files)
NOT_FOR_A_FIT = ("pint", "matplotlib", "h5py", "CoolProp", "pandas", "lammps", "pyamg",
                 "nptdms", "rich")


def _import_cpu(module: str) -> float:
    """CPU time [s] of ``import module`` in a fresh interpreter, best of 3 (the best is the
    least disturbed by other work on the machine)."""
    code = (f"import time; t = time.process_time(); import {module}; "
            "print(time.process_time() - t)")
    return min(float(subprocess.run([sys.executable, "-c", code], check=True,
                                    capture_output=True, text=True).stdout)
               for _ in range(3))


def test_version_is_pyprojects():
    with open(ROOT / "pyproject.toml", "rb") as f:
        assert granheat.__version__ == tomllib.load(f)["project"]["version"]


def test_cli_import_loads_no_heavy_library():
    code = ("import json, sys; import granheat.cli; "
            "print(json.dumps(sorted({m.split('.')[0] for m in sys.modules})))")
    loaded = set(json.loads(subprocess.run([sys.executable, "-c", code], check=True,
                                           capture_output=True, text=True).stdout))
    assert not loaded & set(HEAVY), f"granheat.cli imports {sorted(loaded & set(HEAVY))}"


def test_cli_import_costs_at_most_twice_numpys():
    # `granheat --help` should take under 0.3 s of CPU: about 0.02 s of interpreter start
    # and 0.08 s of rendering the help (rich) leave 0.2 s for the import, twice numpy's
    # 0.1 s on the development machine. Measured: 0.06 s, a ratio of about 0.6, so the
    # bound leaves a factor 3 for the scatter of a loaded machine; pint imported at the
    # top of granheat.cli alone (0.2-0.3 s) breaks it.
    cli, numpy = _import_cpu("granheat.cli"), _import_cpu("numpy")
    assert cli <= 2.0 * numpy, f"import granheat.cli {cli:.3f} s CPU, numpy {numpy:.3f} s"


def test_version_option_prints_the_packages_version():
    out = subprocess.run([sys.executable, "-m", "granheat", "--version"], check=True,
                         capture_output=True, text=True).stdout
    assert out.strip() == f"granheat {granheat.__version__}"


def test_units_build_the_registry_on_the_first_string():
    code = ("import json, sys; from granheat.units import to_si; "
            "a = 'pint' in sys.modules; x = to_si(0.5, 'm', 'x'); b = 'pint' in sys.modules; "
            "y = to_si('300 degC', 'K', 'y'); c = 'pint' in sys.modules; "
            "print(json.dumps([a, b, c, x, y]))")
    out = json.loads(subprocess.run([sys.executable, "-c", code], check=True,
                                    capture_output=True, text=True).stdout)
    assert out == [False, False, True, 0.5, 573.15]


def test_units_ureg_is_the_one_registry():
    from granheat import units

    assert units.ureg is units.registry()
    assert units.ureg.Quantity("10 um").to("m").magnitude == pytest.approx(1e-5)


def test_a_sweep_in_si_columns_is_read_without_pint(tmp_path):
    """A sweep whose columns are in the SI units (frequency_Hz, amplitude_K) or in degrees
    (phase_deg) loads no pint: its numbers, the unit factors and the bounds checks need
    none (pint costs about 0.25 s of CPU). A header in mK must load it, which shows the
    check can fail."""
    si = tmp_path / "si.csv"
    si.write_text("frequency_Hz,amplitude_K,amplitude_std_K,phase_deg\n"
                  "0.1,1.5,0.01,-20\n1,0.5,0.01,-40\n10,0.1,0.01,-60\n")
    milli = tmp_path / "mk.csv"
    milli.write_text("Frequency (Hz),Amplitude (mK)\n0.1,1500\n1,500\n10,100\n")
    code = ("import sys; from granheat.mpr.sweep_data import read_sweep; "
            "read_sweep(sys.argv[1]); print('pint' in sys.modules)")
    loaded = [subprocess.run([sys.executable, "-c", code, str(p)], capture_output=True,
                             text=True, check=True).stdout.strip() for p in (si, milli)]
    assert loaded == ["False", "True"]


@pytest.fixture(scope="module")
def fit_inputs(tmp_path_factory):
    """``case.toml`` (paper HSP 40/70, 300 degC, 10 mm/s) and its 20-frequency ``sweep.csv``
    in SI columns with 1 % noise, as benchmarks/bench_startup.py times them."""
    import numpy as np

    from granheat.mpr.case import case_to_toml
    from granheat.mpr.fit import model_phasor
    from granheat.mpr.presets import paper_case
    from granheat.mpr.sweep_data import sweep_from_phasor, write_sweep

    folder = tmp_path_factory.mktemp("fit")
    case = paper_case("hsp-40-70", 573.15, 0.010)
    freq = np.geomspace(0.03, 20.0, 20)
    amplitude = np.abs(model_phasor(case, freq, 1e-5))
    noisy = amplitude * (1 + 0.01 * np.random.default_rng(0).standard_normal(20))
    (folder / "case.toml").write_text(case_to_toml(case))
    write_sweep(folder / "sweep.csv", sweep_from_phasor(freq, noisy,
                                                        amplitude_std=0.01 * amplitude))
    return folder


def _fit_argv(folder: Path) -> list[str]:
    return ["mpr", "fit", str(folder / "sweep.csv"), "--case", str(folder / "case.toml"),
            "--out", str(folder / "fit.json"), "--no-budget"]


def _user_env(**extra) -> dict:
    """The environment without the suite's BLAS thread settings (tests/conftest.py), as a
    user's shell has it, plus ``extra``."""
    env = {k: v for k, v in os.environ.items() if k not in BLAS_THREADS}
    return env | extra


def _fit_in_fresh_interpreter(folder: Path, env: dict) -> dict:
    """Run ``granheat mpr fit`` through the entry point in a fresh interpreter; returns the
    modules it loaded and the thread counts of the OpenBLAS libraries loaded."""
    code = ("import json, sys; from granheat.cli import main\n"
            "try:\n    main(sys.argv[1:])\nexcept SystemExit as exc:\n    assert not exc.code\n"
            "from threadpoolctl import threadpool_info\n"
            "print(json.dumps({'modules': sorted(sys.modules), 'threads': [i['num_threads'] "
            "for i in threadpool_info() if i['internal_api'] == 'openblas']}))")
    out = subprocess.run([sys.executable, "-c", code, *_fit_argv(folder)], check=True,
                         capture_output=True, text=True, env=env).stdout
    return json.loads(out.splitlines()[-1])


def test_fit_loads_no_library_it_does_not_use(fit_inputs):
    """The fit loads none of NOT_FOR_A_FIT, and no part of scipy beyond what
    ``import scipy.optimize`` loads by itself (scipy.stats, for one, costs 0.3 s)."""
    loaded = _fit_in_fresh_interpreter(fit_inputs, _user_env())["modules"]
    tops = {m.split(".")[0] for m in loaded}
    assert not tops & set(NOT_FOR_A_FIT), f"the fit imports {sorted(tops & set(NOT_FOR_A_FIT))}"
    code = "import json, sys, scipy.optimize; print(json.dumps(sorted(sys.modules)))"
    optimize = json.loads(subprocess.run([sys.executable, "-c", code], check=True,
                                         capture_output=True, text=True).stdout)

    def scipy_packages(modules):
        return {".".join(m.split(".")[:2]) for m in modules if m.startswith("scipy.")}

    extra = scipy_packages(loaded) - scipy_packages(optimize)
    assert not extra, f"the fit imports {sorted(extra)} beyond scipy.optimize's own"


@pytest.mark.skipif((os.cpu_count() or 1) < 2, reason="OpenBLAS has one thread on one core")
def test_fit_starts_openblas_with_one_thread_unless_the_user_chose(fit_inputs):
    """Each OpenBLAS (numpy's and scipy's) starts one thread per core, which spin at load
    (0.1 s of a fit's 0.6 s on 2 cores) and do nothing for a 20 x 2 Jacobian; the fit starts
    them with one thread. A number the user set is kept: that run shows the check can fail."""
    threads = _fit_in_fresh_interpreter(fit_inputs, _user_env())["threads"]
    if not threads:
        pytest.skip("numpy and scipy use no OpenBLAS here")
    assert set(threads) == {1}, threads  # numpy's and scipy's, or one that both share
    chosen = _fit_in_fresh_interpreter(fit_inputs, _user_env(OPENBLAS_NUM_THREADS="2"))
    assert set(chosen["threads"]) == {2}, chosen["threads"]


def _child_cpu(argv: list[str]) -> float:
    """CPU time [s] (user + system) of the child process running ``argv``."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    subprocess.run(argv, check=True, stdout=subprocess.DEVNULL)
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    return (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)


def test_fit_costs_at_most_twice_importing_scipy_optimize(fit_inputs):
    # The baseline is the library the fit cannot do without: `import scipy.optimize` (with
    # numpy) is 0.3 s of CPU, 60-70 % of a whole `granheat mpr fit` process (0.45-0.5 s).
    # The rest is typer with pydantic (0.08 s), granheat's modules (0.03 s; 0.07 s where
    # bytecode is not written) and the fit (0.035 s). Measured: ratios 1.44-1.69 (best of 3
    # each, interleaved, 16 times at load 2-5.7 on 2 cores, no bytecode written); with pint
    # in the fit's path, as before it read SI columns without it, 1.92-2.21; matplotlib
    # (0.5 s) would make it about 3. The module test above catches those two for certain;
    # this one catches other costs of their size (about 0.15 s and more).
    fit = [sys.executable, "-m", "granheat", *_fit_argv(fit_inputs)]
    optimize = [sys.executable, "-c", "import scipy.optimize"]
    times = {"fit": [], "optimize": []}
    for _ in range(3):
        times["optimize"].append(_child_cpu(optimize))
        times["fit"].append(_child_cpu(fit))
    best = {k: min(v) for k, v in times.items()}
    assert best["fit"] <= 2.0 * best["optimize"], (
        f"granheat mpr fit {best['fit']:.3f} s CPU, import scipy.optimize "
        f"{best['optimize']:.3f} s")


def test_the_blas_setting_leaves_a_session_with_numpy_alone(monkeypatch):
    """In a Python session that has imported numpy (a notebook calling the command), OpenBLAS
    has started already: the command changes nothing in the session's environment."""
    import numpy  # noqa: F401

    from granheat.cli.mpr_inverse import _one_blas_thread_at_load

    for name in BLAS_THREADS:
        monkeypatch.delenv(name, raising=False)
    _one_blas_thread_at_load()
    assert not any(name in os.environ for name in BLAS_THREADS)
