"""Test-suite set-up.

BLAS threads: on the 2-core CI machine, OpenBLAS threads in SuperLU and dense algebra
oversubscribe the cores (a 34k-unknown complex solve took 5.3 s of CPU instead of 0.29 s),
so the suite runs single-threaded BLAS unless the caller set otherwise. This must happen
before numpy is imported, hence at the top of conftest.
"""

import os

for _name in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_name, "1")
os.environ.setdefault("MPLBACKEND", "Agg")


import pytest  # noqa: E402


@pytest.fixture
def cli(capsys):
    """Run ``granheat ARGS...`` in-process; returns (exit code, stdout, stderr)."""
    from granheat.cli import main

    def run(*argv):
        capsys.readouterr()
        try:
            main([str(a) for a in argv])
            code = 0
        except SystemExit as exc:
            code = exc.code if isinstance(exc.code, int) else 1
        out = capsys.readouterr()
        return code, out.out, out.err

    return run
