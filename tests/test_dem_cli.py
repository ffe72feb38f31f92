"""The documented CLI example of docs/dem.md runs: recipe -> run -> export; bad input exits 2."""

import re
from pathlib import Path

import pytest

pytest.importorskip("lammps")

from granheat.cli import main  # noqa: E402
from granheat.trajectory import count_frames  # noqa: E402

DOC = Path(__file__).resolve().parents[1] / "docs" / "dem.md"


def _exit_code(argv) -> int:
    try:
        main(argv)
    except SystemExit as exc:
        return exc.code or 0
    return 0


def _example_recipe() -> str:
    return re.search(r"```toml\n(.*?)```", DOC.read_text(), re.S).group(1)


def test_documented_example_runs_and_exports(tmp_path):
    recipe = tmp_path / "tiny-bed.toml"
    recipe.write_text(_example_recipe())
    assert _exit_code(["--quiet", "dem", "run", str(recipe), "--out",
                       str(tmp_path / "run")]) == 0
    assert count_frames(tmp_path / "run" / "frames.h5") == 2
    assert _exit_code(["dem", "export", str(tmp_path / "run"), "--out",
                       str(tmp_path / "bed.dump")]) == 0
    text = (tmp_path / "bed.dump").read_text()
    # two frames in LAMMPS dump form (OVITO reads "ITEM: ATOMS id type x y z ...")
    assert text.count("ITEM: TIMESTEP") == 2 and "ITEM: ATOMS id type x y z" in text
    # a finished run resumes to no effect; a second run into the same folder is refused
    assert _exit_code(["--quiet", "dem", "resume", str(tmp_path / "run")]) == 0
    assert count_frames(tmp_path / "run" / "frames.h5") == 2
    assert _exit_code(["--quiet", "dem", "run", str(recipe), "--out",
                       str(tmp_path / "run")]) == 2


def test_injection_through_the_cli_exits_2(tmp_path, capsys):
    recipe = tmp_path / "evil.toml"
    recipe.write_text('kind = "channel"\n[flow]\nvelocity = "0.5\\nshell rm -rf /"\n')
    assert _exit_code(["--quiet", "dem", "run", str(recipe), "--out",
                       str(tmp_path / "run")]) == 2
    assert "flow.velocity" in capsys.readouterr().err
    assert not (tmp_path / "run").exists()


def test_status_of_a_folder_that_is_not_a_run_exits_2(tmp_path, capsys):
    assert _exit_code(["dem", "status", str(tmp_path)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "not a DEM run folder" in err[0]
    (tmp_path / "state.json").write_text("{not json")
    assert _exit_code(["dem", "status", str(tmp_path)]) == 2
    assert "state.json: not valid JSON" in capsys.readouterr().err


def test_stopping_a_flow_that_is_not_steady_exits_2_and_writes_nothing(tmp_path, capsys):
    from granheat.dem.recipe import recipe_from_dict
    from granheat.dem.run import prepare_run

    flowing = prepare_run(recipe_from_dict({"kind": "channel"}), tmp_path / "flowing")
    assert _exit_code(["--quiet", "dem", "stop", str(flowing), "--out",
                       str(tmp_path / "stopped")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "not steady yet" in err[0]
    assert not (tmp_path / "stopped").exists()
    assert _exit_code(["dem", "stop", str(flowing), "--out", str(tmp_path / "stopped"),
                       "--interval", "5 parsec"]) == 2
    assert "--interval" in capsys.readouterr().err
