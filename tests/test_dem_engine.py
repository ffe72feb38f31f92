"""The LAMMPS session: library loading, style checks, error translation, gather by id."""

import numpy as np
import pytest

pytest.importorskip("lammps")

from granheat.dem.engine import REQUIRED_STYLES, Session, library_path, missing_styles  # noqa
from granheat.errors import EngineError  # noqa: E402


class _Build:
    def __init__(self, lacking):
        self.lacking = lacking

    def has_style(self, category, name):
        return (category, name) not in self.lacking


def test_missing_styles_are_named():
    assert missing_styles(_Build(set())) == []
    assert missing_styles(_Build({("pair", "granular")})) == ["pair granular"]


def test_this_build_has_every_required_style_and_an_mpi_library_path():
    with Session() as s:
        assert missing_styles(s.lmp) == []
        assert s.size == 1 and s.rank == 0
    assert len(REQUIRED_STYLES) >= 5
    assert "lib" in library_path()


def test_lammps_errors_become_engine_errors_naming_the_command():
    with Session() as s, pytest.raises(EngineError, match="pair_style"):
        s.command("pair_style no_such_style")


def test_gather_returns_arrays_sorted_by_id_after_lammps_reorders_atoms():
    with Session() as s:
        s.run(["units si", "atom_style sphere", "atom_modify map yes sort 1 1e-3",
               "region b block 0 0.01 0 0.01 0 0.01 units box", "create_box 1 b",
               "create_atoms 1 random 60 7 NULL units box", "velocity all create 1e17 3",
               "fix 1 all nve/sphere", "timestep 1e-5", "run 20"])
        g = s.gather(("x", "v"))
        n = s.natoms
        local_ids = s.lmp.numpy.extract_atom("id")[:n].copy()
        local = {int(i): tuple(x) for i, x in zip(local_ids, s.lmp.numpy.extract_atom("x")[:n],
                                                   strict=True)}
    assert not np.all(np.diff(local_ids) > 0)  # LAMMPS did reorder its local arrays
    assert np.array_equal(g["id"], np.arange(1, 61))
    # the same position belongs to the same id as in LAMMPS's own (reordered) arrays
    assert all(tuple(g["x"][k]) == local[int(i)] for k, i in enumerate(g["id"]))


RANK_SCRIPT = """
import sys, time
from granheat.dem.engine import Session

session = Session()
if session.rank == 0:  # the last checkpoint's writes, which only rank 0 does
    time.sleep(2.0)
    open(sys.argv[1], "w").write("written")
session.close(finalize_mpi=True)
"""


def test_an_mpirun_rank_that_finishes_first_waits_for_the_others(tmp_path):
    """Under ``mpirun -np 2`` rank 1 is done while rank 0 still writes. With
    ``close(finalize_mpi=True)`` rank 1 waits in MPI_Finalize and rank 0's file is written.
    Without it (observed with the mpich 5.0.2 wheel) rank 1 exits, the launcher kills
    rank 0 silently and returns 0: a paper channel lost its last checkpoint that way."""
    import os
    import shutil
    import subprocess
    import sys
    from pathlib import Path

    script = tmp_path / "ranks.py"
    script.write_text(RANK_SCRIPT)
    target = tmp_path / "written.txt"
    mpirun = shutil.which("mpirun") or str(Path(sys.executable).parent / "mpirun")
    result = subprocess.run([mpirun, "-np", "2", sys.executable, str(script), str(target)],
                            env=dict(os.environ, LD_LIBRARY_PATH=library_path()),
                            capture_output=True, text=True, timeout=120)
    assert result.returncode == 0, result.stderr
    assert target.read_text() == "written"
