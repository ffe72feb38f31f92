"""Files granheat reads and writes: one gate for every reader, the umask for every output.

Each reader (TOML configs and material files, the CSVs, dumps, trajectories) gets a missing
file, a folder, a non-UTF-8 file, a binary file and a truncated one, and must raise a
:class:`GranheatError` with one line naming the file; each output takes the umask's mode.
"""

import os

import numpy as np
import pytest

from granheat import outputs
from granheat.dem.recipe import load_recipe
from granheat.errors import GranheatError
from granheat.hx.design import read_design
from granheat.materials import read_material
from granheat.micromechanics.lammps_dump import read_dump
from granheat.mpr.calibration import read_detector_pairs
from granheat.mpr.campaign import read_manifest
from granheat.mpr.case import read_case
from granheat.mpr.lockin import read_time_series
from granheat.mpr.sweep_data import read_sweep
from granheat.packing import read_packing
from granheat.study.config import read_study
from granheat.trajectory import read_frames

READERS = {
    "case.toml": read_case, "recipe.toml": load_recipe, "design.toml": read_design,
    "study.toml": read_study, "material.toml": read_material, "campaign.toml": read_manifest,
    "sweep.csv": read_sweep, "pairs.csv": read_detector_pairs,
    "record.csv": read_time_series, "packing.csv": read_packing, "packing.npz": read_packing,
    "run.dump": lambda p: list(read_dump(p)), "frames.h5": lambda p: list(read_frames(p)),
}

BAD = {
    "missing": None,
    "folder": "dir",
    "latin-1": "name = \"caf\xe9\"\n".encode("latin-1"),
    "binary": b"\x89HDF\r\n\x1a\n\0\0\0\x01\x02",
    "truncated": b"[material]\nname = \"x",
}


def _make(path, content):
    if content == "dir":
        path.mkdir()
    elif content is not None:
        path.write_bytes(content)
    return path


@pytest.mark.parametrize("bad", list(BAD))
@pytest.mark.parametrize("name", list(READERS))
def test_every_reader_refuses_a_bad_file_in_one_line_naming_it(tmp_path, name, bad):
    path = _make(tmp_path / name, BAD[bad])
    with pytest.raises(GranheatError) as exc:
        READERS[name](path)
    message = str(exc.value)
    assert str(path) in message
    assert "\n" not in message


@pytest.mark.parametrize("argv", [
    ["mpr", "simulate", "{bad}"], ["mpr", "fit", "{bad}", "--case", "{bad}"],
    ["mpr", "calibrate-detector", "{bad}"], ["mpr", "lockin", "{bad}", "--out", "{tmp}/s.csv"],
    ["mpr", "fit-campaign", "{bad}"], ["keff", "{bad}.csv"], ["hx", "rate", "{bad}"],
    ["dem", "status", "{bad}"], ["materials", "{bad}.toml"],
])
def test_commands_refuse_non_utf8_input_with_exit_2(tmp_path, cli, argv):
    bad = tmp_path / "bad"
    bad.write_bytes(b"\xff\xfe\x00x = 1\n")
    (tmp_path / "bad.csv").write_bytes(b"\xff\xfe\x00x = 1\n")
    (tmp_path / "bad.toml").write_bytes(b"\xff\xfe\x00x = 1\n")
    (tmp_path / "state.json").write_bytes(b"\xff")
    code, _, err = cli(*(a.format(bad=bad, tmp=tmp_path) for a in argv))
    assert code == 2, err
    assert len(err.strip().splitlines()) == 1 and "Traceback" not in err


def test_dem_resume_with_a_corrupt_state_is_one_line(tmp_path, cli):
    from granheat.dem.presets import preset
    from granheat.dem.run import prepare_run

    folder = prepare_run(preset("demo"), tmp_path / "run")
    for text in ("{", "[]", '{"phase": "flying", "step": 0, "frames": 0}',
                 '{"phase": "settle", "step": -1, "frames": 0}',
                 '{"phase": "settle", "step": 0, "frames": 0, "restart": "../../etc/x"}'):
        (folder / "state.json").write_text(text)
        for argv in (["dem", "resume", folder], ["dem", "status", folder],
                     ["dem", "stop", folder, "--out", tmp_path / "bed"]):
            code, _, err = cli(*argv)
            assert code == 2, (text, argv, err)
            assert "state.json" in err and len(err.strip().splitlines()) == 1
    assert not (tmp_path / "bed").exists()


def test_trajectory_without_a_time_attribute_is_one_line(tmp_path, cli):
    import h5py

    from granheat.trajectory import Frame, write_frames

    frame = Frame(time=0.0, step=0, ids=np.arange(2), types=np.ones(2, int),
                  positions=np.zeros((2, 3)), velocities=np.zeros((2, 3)), radii=np.full(2, 1e-4),
                  box=np.array([[0, 0, 0], [1e-3, 1e-3, 1e-3]], float),
                  periodic=np.array([True, True, False]))
    path = tmp_path / "frames.h5"
    write_frames(path, [frame], {"kind": "bed"})
    with h5py.File(path, "a") as h5:
        del h5["frames"]["00000000"].attrs["time"]
    for argv in (["dem", "export", path, "--out", tmp_path / "x.dump"],
                 ["analyze", path, "--out", tmp_path / "p.csv"]):
        code, _, err = cli(*argv)
        assert code == 2, err
        assert "frames.h5" in err and len(err.strip().splitlines()) == 1
    assert not (tmp_path / "x.dump").exists() and not (tmp_path / "p.csv").exists()


@pytest.mark.parametrize("umask", [0o022, 0o002, 0o077])
def test_outputs_take_the_umask(tmp_path, umask):
    import matplotlib.pyplot as plt

    old = os.umask(umask)
    try:
        text = outputs.write_text(tmp_path / "a" / "x.csv", "a\n")
        fig, _ = plt.subplots()
        figure = outputs.save_figure(fig, tmp_path / "f.png")
        plt.close(fig)
        with outputs.transaction():
            both = outputs.write_text(tmp_path / "y.json", "{}")
        table = outputs.write_csv(tmp_path / "t.csv", "a,b\n1,2\n", "test", {"x": 1})
    finally:
        os.umask(old)
    for path in (text, figure, both, table, outputs.sidecar_path(table)):
        assert path.stat().st_mode & 0o777 == 0o666 & ~umask, path
