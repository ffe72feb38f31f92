"""Outputs are checked before the work and written all or none (issue 23, classes 2 and 3).

An output that cannot be written (a parent that is a file, an output that is a folder, a
figure format matplotlib does not write, a full disk) is one line and exit 2, and no output
of the command is left behind, temporaries included.
"""

import dataclasses
import errno
import math

import numpy as np
import pytest

from granheat import outputs
from granheat.errors import OutputError
from granheat.inputs import read_sidecar
from granheat.mpr.calibration import reference_case
from granheat.mpr.case import case_to_toml
from granheat.mpr.fit import model_phasor
from granheat.mpr.presets import paper_case
from granheat.mpr.sweep_data import sweep_from_phasor, write_sweep
from granheat.packing import write_packing
from granheat.testing import simple_cubic

F = (0.03, 0.1, 0.3, 1.0, 3.0, 10.0)


def _files_in(folder):
    return sorted(p.relative_to(folder).as_posix() for p in folder.rglob("*"))


def _one_line_exit_2(code, err):
    assert code == 2, err
    assert len(err.strip().splitlines()) == 1 and "Traceback" not in err


@pytest.fixture()
def inputs(tmp_path):
    c = paper_case("hsp-40-70", 573.15, 0.010)
    c = dataclasses.replace(c, source=dataclasses.replace(c.source, beam_width=math.inf))
    (tmp_path / "case.toml").write_text(case_to_toml(c))
    theta = model_phasor(c, F, 1e-6)
    write_sweep(tmp_path / "sweep.csv", sweep_from_phasor(F, np.abs(theta),
                                                          amplitude_std=0.01 * np.abs(theta)))
    f = np.array([0.5, 1.0, 1.5, 2.0, 3.0])
    write_sweep(tmp_path / "ref.csv", sweep_from_phasor(f, model_phasor(reference_case(), f,
                                                                        1e-6)))
    write_packing(tmp_path / "bed.npz", simple_cubic(3, 1e-3, 1e-5, wall_axis=1))
    (tmp_path / "afile").write_text("not a folder\n")
    (tmp_path / "adir").mkdir()
    return tmp_path


BAD_OUTPUTS = {
    "simulate --plot .xyz": ["mpr", "simulate", "--preset", "hsp-40-70", "--out", "{t}/a.csv",
                             "--plot", "{t}/a.xyz"],
    "simulate --out folder": ["mpr", "simulate", "--preset", "hsp-40-70", "--out", "{t}/adir",
                              "--plot", "{t}/a.png"],
    "simulate parent a file": ["mpr", "simulate", "--preset", "hsp-40-70", "--plot",
                               "{t}/a.png", "--out", "{t}/afile/a.csv"],
    "fit --plot .xyz": ["mpr", "fit", "{t}/sweep.csv", "--case", "{t}/case.toml", "--out",
                        "{t}/r.json", "--plot", "{t}/fit.xyz"],
    "calibrate --write-case under a file": [
        "mpr", "calibrate", "{t}/ref.csv", "--case", "{t}/case.toml", "--out", "{t}/y.json",
        "--write-case", "{t}/afile/x.toml"],
    "calibrate --case missing": [
        "mpr", "calibrate", "{t}/ref.csv", "--case", "{t}/nocase.toml", "--out", "{t}/y.json",
        "--write-case", "{t}/x.toml"],
    "sensitivity --plot .xyz": ["mpr", "sensitivity", "{t}/case.toml", "--out", "{t}/s.csv",
                                "--plot", "{t}/s.xyz"],
    "lockin --out folder": ["mpr", "lockin", "{t}/sweep.csv", "--out", "{t}/adir"],
    "calibrate-detector --out folder": ["mpr", "calibrate-detector", "{t}/sweep.csv",
                                        "--out", "{t}/adir"],
    "keff --figure .xyz": ["keff", "{t}/bed.npz", "--model", "zbs", "--table", "{t}/k.csv",
                           "--figure", "{t}/k.xyz"],
    "wall-gap --table folder": ["wall-gap", "{t}/bed.npz", "--table", "{t}/adir"],
    "hx rate --out a file": ["hx", "rate", "docs/examples/hx/plates_wall_temperature.toml",
                             "--out", "{t}/afile"],
    "dem export --out folder": ["dem", "export", "{t}/frames.h5", "--out", "{t}/adir"],
    "dem run --out under a file": ["dem", "run", "demo", "--out", "{t}/afile/run"],
    "analyze --plot a file": ["analyze", "{t}/frames.h5", "--out", "{t}/p.csv", "--plot",
                              "{t}/afile"],
}


@pytest.mark.parametrize("name", list(BAD_OUTPUTS))
def test_an_output_that_cannot_be_written_is_one_line_and_leaves_nothing(inputs, cli, name):
    before = _files_in(inputs)
    code, _, err = cli(*(a.format(t=inputs) for a in BAD_OUTPUTS[name]))
    _one_line_exit_2(code, err)
    assert _files_in(inputs) == before


def test_a_full_disk_while_writing_the_second_output_leaves_neither(inputs, cli, monkeypatch):
    from matplotlib.figure import Figure

    def full(self, *args, **kwargs):
        raise OSError(errno.ENOSPC, "No space left on device")

    monkeypatch.setattr(Figure, "savefig", full)
    before = _files_in(inputs)
    code, _, err = cli("mpr", "simulate", "--preset", "hsp-40-70", "--out", inputs / "a.csv",
                       "--plot", inputs / "new" / "a.png")
    _one_line_exit_2(code, err)
    assert "No space left" in err
    assert _files_in(inputs) == before


def test_a_transaction_renames_all_at_the_end_or_nothing(tmp_path):
    with outputs.transaction(files=[tmp_path / "a.txt", tmp_path / "deep" / "b.txt"]):
        outputs.write_text(tmp_path / "a.txt", "a")
        outputs.write_text(tmp_path / "deep" / "b.txt", "b")
        assert not (tmp_path / "a.txt").exists()  # not before the end
    assert (tmp_path / "a.txt").read_text() == "a" and (tmp_path / "deep/b.txt").exists()
    with pytest.raises(RuntimeError), outputs.transaction():
        outputs.write_text(tmp_path / "c.txt", "c")
        outputs.write_text(tmp_path / "new" / "d.txt", "d")
        raise RuntimeError("the second step failed")
    assert _files_in(tmp_path) == ["a.txt", "deep", "deep/b.txt"]


def test_a_csv_and_its_sidecar_are_written_together_or_not_at_all(tmp_path):
    (tmp_path / "t.csv.json").mkdir()  # the sidecar cannot be written: no CSV either
    with pytest.raises(OutputError, match="t.csv.json: is a folder"):
        outputs.write_csv(tmp_path / "t.csv", "a\n1\n", "test", {})
    assert _files_in(tmp_path) == ["t.csv.json"]
    (tmp_path / "t.csv.json").rmdir()
    outputs.write_csv(tmp_path / "t.csv", "a\n1\n", "test", {"x": [1.5]})
    assert (tmp_path / "t.csv").read_text() == "a\n1\n"
    assert read_sidecar(tmp_path / "t.csv", "test") == {"x": [1.5]}


def test_outputs_are_checked_before_the_work(tmp_path):
    (tmp_path / "f").write_text("")
    for bad, kind in ((tmp_path, "file"), (tmp_path / "f" / "x.csv", "file"),
                      (tmp_path / "x.notaformat", "figure"), (tmp_path / "f", "folder")):
        with pytest.raises(OutputError) as exc:
            if kind == "folder":
                outputs.check_folder(bad)
            else:
                outputs.check_file(bad, figure=kind == "figure")
        assert str(bad) in str(exc.value)
    outputs.check_file(tmp_path / "new" / "deeper" / "x.svg", figure=True)
    outputs.check_folder(tmp_path / "new")
