"""The command line starts quickly: its import loads no heavy library, and its version is a
string in the package that matches pyproject.toml (docs/performance.md, "Start-up")."""

import json
import subprocess
import sys
import tomllib
from pathlib import Path

import pytest

import granheat

ROOT = Path(__file__).resolve().parents[1]

# libraries that cost from 0.1 s (scipy.optimize, matplotlib) to 0.3 s (pint with its registry)
# to import, and that only some commands use
HEAVY = ("pint", "scipy", "matplotlib", "h5py", "CoolProp", "lammps", "pyamg", "numpy")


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
