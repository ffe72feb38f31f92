"""Run-folder locks (issue 23, class 1): one process at a time writes a DEM run folder or a
study's --out; a second is refused in one line naming the holder, exit 2, writing nothing;
the lock of a killed process is taken over. Tested with real processes.
"""

import json
import os
import signal
import socket
import subprocess
import sys
from pathlib import Path

import pytest

from granheat.dem.folder import RECIPE, STATE
from granheat.dem.presets import preset
from granheat.dem.run import prepare_run
from granheat.errors import BusyError
from granheat.locks import LOCK, folder_lock

SRC = str(Path(__file__).resolve().parents[1] / "src")
ENV = dict(os.environ, PYTHONPATH=SRC + os.pathsep + os.environ.get("PYTHONPATH", ""))

# a process that takes a folder's lock through the library and waits to be killed
HOLDER = """
import sys, time
from granheat.locks import folder_lock
with folder_lock(sys.argv[1]):
    print("held", flush=True)
    time.sleep(600)
"""


def _granheat(*argv):
    return subprocess.run([sys.executable, "-m", "granheat", *map(str, argv)], env=ENV,
                          capture_output=True, text=True, timeout=120)


def _files(folder):
    return {p.relative_to(folder).as_posix(): p.read_bytes() for p in folder.rglob("*")
            if p.is_file()}


@pytest.fixture()
def done_run(tmp_path):
    """A DEM run folder whose run is done (a resume of it returns at once)."""
    folder = prepare_run(preset("demo"), tmp_path / "run")
    (folder / STATE).write_text(json.dumps({"phase": "done", "step": 10, "frames": 0}))
    return folder


@pytest.fixture()
def holder():
    """Start a process holding the lock of a folder; yields a starter, kills them after."""
    started = []

    def start(folder):
        proc = subprocess.Popen([sys.executable, "-c", HOLDER, str(folder)], env=ENV,
                                stdout=subprocess.PIPE, text=True)
        started.append(proc)
        assert proc.stdout.readline().strip() == "held"
        return proc

    yield start
    for proc in started:
        if proc.poll() is None:
            proc.kill()
        proc.wait()


def _refused(result, holder_pid):
    assert result.returncode == 2, result.stderr
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1, result.stderr
    assert "Traceback" not in result.stderr
    assert f"PID {holder_pid} on {socket.gethostname()}" in lines[0]
    assert "in use by" in lines[0]


def test_a_second_resume_is_refused_then_takes_the_lock_of_a_killed_holder(done_run,
                                                                            holder):
    proc = holder(done_run)
    before = _files(done_run)
    result = _granheat("dem", "resume", done_run)
    _refused(result, proc.pid)
    assert result.stdout == ""
    assert _files(done_run) == before  # nothing written, not even the holder's record
    # read-only commands do not need the lock
    status = _granheat("dem", "status", done_run)
    assert status.returncode == 0, status.stderr
    # the holder dies without releasing: its lock file stays, stale
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait()
    assert (done_run / LOCK).exists()
    result = _granheat("dem", "resume", done_run)
    assert result.returncode == 0, result.stderr
    assert not (done_run / LOCK).exists()  # taken over, then released


def test_dem_run_and_stop_into_a_held_folder_are_refused(tmp_path, done_run, holder):
    out = tmp_path / "new"
    proc = holder(out)
    for argv in (["dem", "run", "demo", "--out", out],
                 ["dem", "stop", done_run, "--out", out]):
        _refused(_granheat(*argv), proc.pid)
    assert sorted(p.name for p in out.iterdir()) == [LOCK]


def test_a_second_study_on_one_out_is_refused(tmp_path, holder):
    out = tmp_path / "study"
    proc = holder(out)
    result = _granheat("reproduce", "--preset", "quick", "--out", out)
    _refused(result, proc.pid)
    assert result.stdout == ""
    assert sorted(p.name for p in out.iterdir()) == [LOCK]
    # where the study stands is read without the lock
    status = _granheat("reproduce", "--preset", "quick", "--out", out, "--status")
    assert status.returncode == 0, status.stderr


def test_the_lock_is_reentrant_in_a_process_and_exclusive_across(tmp_path):
    folder = tmp_path / "a" / "b"
    with folder_lock(folder), folder_lock(folder):  # dem stop: fork and resume, one lock
        assert (folder / LOCK).is_file()
        record = json.loads((folder / LOCK).read_text())
        assert record["pid"] == os.getpid() and record["host"] == socket.gethostname()
        child = subprocess.run([sys.executable, "-c", HOLDER, str(folder)], env=ENV,
                               capture_output=True, text=True, timeout=60)
        assert child.returncode == 1 and "BusyError" in child.stderr
        assert f"in use by PID {os.getpid()}" in child.stderr
    assert not (tmp_path / "a").exists()  # the folders it made for the lock, empty, go


def test_the_library_raises_busy_naming_the_holder(tmp_path, holder):
    proc = holder(tmp_path / "x")
    with pytest.raises(BusyError, match=f"PID {proc.pid} "), folder_lock(tmp_path / "x"):
        pass
    assert sorted(p.name for p in (tmp_path / "x").iterdir()) == [LOCK]


def test_a_study_holds_its_out_while_worker_processes_lock_its_dem_cases(tmp_path):
    """The study's lock and its cases' locks do not block each other, with the cases in
    spawned worker processes (``reproduce --workers 2``) or in the study's own process."""
    import multiprocessing
    from concurrent.futures import ProcessPoolExecutor
    from functools import partial

    from granheat.dem.batch import DemJob, run_case

    out = tmp_path / "study"
    recipe = preset("demo")
    jobs = []
    for name in ("a", "b"):
        folder = prepare_run(recipe, out / "dem" / name)
        (folder / STATE).write_text(json.dumps({"phase": "done", "step": 1, "frames": 0}))
        jobs.append(DemJob(recipe, folder))
    with folder_lock(out):
        context = multiprocessing.get_context("spawn")
        with ProcessPoolExecutor(2, mp_context=context) as pool:
            assert sorted(pool.map(partial(run_case, progress=False), jobs)) == ["a", "b"]
        assert run_case(jobs[0], progress=False) == "a"  # one after the other, in this process
    assert not list(out.rglob(LOCK))
    assert sorted(p.name for p in (out / "dem" / "a").iterdir()) == [RECIPE, STATE]


def test_a_failed_checkpoint_leaves_no_temporary_and_no_restart_file(tmp_path):
    """A checkpoint whose restart file cannot be written (a full disk) leaves neither the
    temporary LAMMPS wrote part of nor a restart file; state.json is unchanged."""
    from granheat.dem.run import DemRun
    from granheat.errors import EngineError

    folder = prepare_run(preset("demo"), tmp_path / "run")

    class FullDisk:
        step, size = 500, 1

        def command(self, text):
            path = Path(text.split()[1])
            path.write_bytes(b"half a restart")
            raise EngineError(f"LAMMPS: Cannot open restart file {path}: No space left")

    run = DemRun(folder, progress=False)
    run.session = FullDisk()
    with pytest.raises(EngineError):
        run._checkpoint()
    assert sorted(p.name for p in folder.iterdir()) == [RECIPE]


def test_a_checkpoint_whose_state_cannot_be_written_removes_its_restart(tmp_path,
                                                                        monkeypatch):
    from granheat.dem import folder as dem_folder
    from granheat.dem import run as dem_run
    from granheat.errors import OutputError

    folder = prepare_run(preset("demo"), tmp_path / "run")

    class Session:
        step, size = 500, 1

        def command(self, text):
            Path(text.split()[1]).write_bytes(b"a restart")

        def note(self, text):  # a comment in in.lammps
            pass

    def full(path, text):
        raise OutputError(f"{path}: cannot write (No space left on device)")

    run = dem_run.DemRun(folder, progress=False)
    run.session = Session()
    monkeypatch.setattr(dem_folder, "write_text", full)
    with pytest.raises(OutputError):
        run._checkpoint()
    assert sorted(p.name for p in folder.iterdir()) == [RECIPE]
    assert run.state.restart is None and run.state.frames == 0


def test_a_resume_drops_unrecorded_frames_on_a_copy(tmp_path):
    """Frames beyond state.json's count (a checkpoint cut short after frames.h5 was renamed)
    are dropped on a copy that is then renamed over frames.h5, not in the file itself: a
    kill while they are dropped leaves frames.h5 whole."""
    import numpy as np

    from granheat.dem.folder import FRAMES
    from granheat.dem.run import DemRun
    from granheat.trajectory import Frame, count_frames, write_frames

    folder = prepare_run(preset("demo"), tmp_path / "run")
    frames = [Frame(time=k * 1e-3, step=k, ids=np.arange(2), types=np.ones(2, int),
                    positions=np.zeros((2, 3)), velocities=np.zeros((2, 3)),
                    radii=np.full(2, 1e-4), box=np.array([[0, 0, 0], [1e-3] * 3], float),
                    periodic=np.array([True, True, False])) for k in range(3)]
    write_frames(folder / FRAMES, frames, {"kind": "bed"})
    (folder / STATE).write_text(json.dumps({"phase": "sample", "step": 1, "frames": 2}))
    inode = (folder / FRAMES).stat().st_ino
    DemRun(folder, progress=False)._drop_after_checkpoint()
    assert count_frames(folder / FRAMES) == 2
    assert (folder / FRAMES).stat().st_ino != inode  # replaced whole, not edited
    assert sorted(p.name for p in folder.iterdir()) == [FRAMES, RECIPE, STATE]


def test_a_fork_whose_checkpoint_goes_while_it_is_copied_leaves_nothing(tmp_path,
                                                                        monkeypatch):
    """The source of ``dem stop`` may go on sampling and replace its checkpoint meanwhile:
    one line, and the new folder is gone."""
    import shutil

    from granheat.dem import run as dem_run
    from granheat.errors import ConfigError

    source = prepare_run(preset("demo"), tmp_path / "flow")
    (source / "checkpoint-0000000010.restart").write_bytes(b"restart")
    (source / STATE).write_text(json.dumps({"phase": "sample", "step": 10, "frames": 0,
                                            "restart": "checkpoint-0000000010.restart"}))
    real = shutil.copyfile

    def replaced(src, dst, *args, **kwargs):
        if Path(src).name.startswith("checkpoint-"):
            raise FileNotFoundError(2, "No such file or directory", str(src))
        return real(src, dst, *args, **kwargs)

    monkeypatch.setattr(dem_run.shutil, "copyfile", replaced)
    with pytest.raises(ConfigError, match="was replaced while it was copied"):
        dem_run.fork_stopped(source, tmp_path / "bed")
    assert not (tmp_path / "bed").exists()
