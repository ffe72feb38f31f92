"""Test-suite set-up.

BLAS threads: on the 2-core CI machine, OpenBLAS threads in SuperLU and dense algebra
oversubscribe the cores (a 34k-unknown complex solve took 5.3 s of CPU instead of 0.29 s),
so the suite runs single-threaded BLAS unless the caller set otherwise. This must happen
before numpy is imported, hence at the top of conftest.

Hypothesis (tests/test_reliability_properties.py): the ``ci`` profile, the default, derives
its examples from each test's name (``derandomize``) and runs a bounded number of them with
no example database, so every run, on every machine, tries the same inputs in under a
minute. ``pytest --hypothesis-profile=thorough`` draws 20 times as many at random.
"""

import os

for _name in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_name, "1")
os.environ.setdefault("MPLBACKEND", "Agg")


import pytest  # noqa: E402
from hypothesis import HealthCheck, settings  # noqa: E402

_CHECKS = [HealthCheck.function_scoped_fixture, HealthCheck.too_slow,
           HealthCheck.filter_too_much]
settings.register_profile("ci", derandomize=True, max_examples=25, deadline=None,
                          database=None, print_blob=False, suppress_health_check=_CHECKS)
settings.register_profile("thorough", max_examples=500, deadline=None,
                          suppress_health_check=_CHECKS)
settings.load_profile("ci")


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
