"""DEM runs on LAMMPS: checkpoints and resume, killing a run, MPI ranks, a tiny channel."""

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("lammps")

from granheat.dem.recipe import recipe_from_dict  # noqa: E402
from granheat.dem.run import DemRun, prepare_run, resume_run, run_recipe  # noqa: E402
from granheat.errors import ConfigError  # noqa: E402
from granheat.trajectory import read_frames, read_metadata  # noqa: E402

# a holder of 4 x 4 D_p and ~100 soft particles: seconds per run
TINY_BED = {"kind": "bed", "seed": 3,
            "geometry": {"width_dp": 4, "depth_dp": 4, "height_dp": 5},
            "stiffness": {"modulus_factor": 1e-5},
            "sampling": {"settle_energy": 1e-5, "frames": 4, "interval": 0.002,
                         "checkpoint_frames": 2}}


def _frames(folder):
    return list(read_frames(folder / "frames.h5"))


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    folder = tmp_path_factory.mktemp("dem") / "reference"
    run_recipe(recipe_from_dict(TINY_BED), folder, progress=False)
    return folder


def test_bed_run_writes_the_trajectory_contract(reference):
    frames = _frames(reference)
    meta = read_metadata(reference / "frames.h5")
    assert len(frames) == 4
    assert meta["flow_axis"] == 2 and meta["wall_axis"] == 0
    assert meta["walls"][1] == {"axis": 0, "position": pytest.approx(4 * 404e-6), "normal": -1}
    assert meta["lammps_version"] >= 20240000 and meta["seed"] == 3
    # a 5 D_p bed has no room for a section 3 D_p clear of floor and surface
    assert meta["measurement_section"] is None
    f = frames[-1]
    assert np.all(np.diff(f.ids) > 0)  # gathered across ranks and sorted by id
    # particles stay inside the walls: x in [R, W - R] up to the overlap (< 1 % of D_p)
    assert f.positions[:, 0].min() > 0.99 * f.radii.min()
    assert f.positions[:, 0].max() < 4 * 404e-6 - 0.99 * f.radii.min()
    # contacts: every listed pair overlaps, and a settled bed has several per particle
    assert np.all(f.contact_overlap > 0)
    assert 2 * len(f.contact_overlap) / f.n > 2.0


def test_run_folder_holds_lammps_log_input_deck_citations_and_versions(reference):
    """A LAMMPS user finds in the run folder LAMMPS's own log and every command granheat
    sent, in input-script form: each later LAMMPS instance (one per checkpoint) starts with
    ``clear`` and reads the restart file the checkpoint wrote."""
    import granheat
    from granheat.dem.run import citation_reminder
    from granheat.outputs import file_mode

    deck = (reference / "in.lammps").read_text().splitlines()
    commands = [line for line in deck if not line.startswith("#")]
    assert commands[:2] == ["clear", f"log {reference.resolve() / 'log.lammps'} append"]
    assert "boundary f p f" in commands and any(c.startswith("read_data") for c in commands)
    restarts = [c for c in commands if c.startswith("read_restart")]
    assert len(restarts) == commands.count("clear") - 1 >= 2
    written = [c.split()[1] for c in commands if c.startswith("write_restart")]
    assert len(written) == len(restarts) + 1  # the last checkpoint is not read again
    moved = [line for line in deck if line.startswith("# granheat: shell mv")]
    assert [line.split()[-2] for line in moved] == [Path(w).name for w in written]
    log = (reference / "log.lammps").read_text()
    assert log.count("Loop time of") >= 4 and "read_restart" in log
    meta = read_metadata(reference / "frames.h5")
    assert meta["granheat_version"] == granheat.__version__
    for name in ("log.lammps", "in.lammps", "citations.lammps"):  # the umask's permissions
        assert (reference / name).stat().st_mode & 0o777 == file_mode(), name
    assert (reference / "citations.lammps").is_file()
    assert "Comput. Phys. Commun. 271" in citation_reminder(reference)


def test_lammps_files_of_a_run_take_the_umask(tmp_path):
    """LAMMPS's log, the input deck and the citations are created under the process's
    umask, as every output of granheat (src/granheat/outputs.py)."""
    old = os.umask(0o027)
    try:
        folder = run_recipe(recipe_from_dict(dict(TINY_BED, sampling=dict(
            TINY_BED["sampling"], frames=1))), tmp_path / "run", progress=False)
    finally:
        os.umask(old)
    for name in ("log.lammps", "in.lammps", "citations.lammps", "frames.h5"):
        assert (folder / name).stat().st_mode & 0o777 == 0o640, name


def test_interrupted_run_resumes_without_lost_or_duplicated_frames(reference, tmp_path):
    folder = prepare_run(recipe_from_dict(TINY_BED), tmp_path / "run")
    # stop after the 3rd frame: frames 1-2 were checkpointed, frame 3 was only buffered
    with pytest.raises(KeyboardInterrupt):
        DemRun(folder, progress=False, stop_after_frames=3).run()
    assert json.loads((folder / "state.json").read_text())["frames"] == 2
    deck, log = (folder / "in.lammps").read_text(), (folder / "log.lammps").read_text()
    resume_run(folder, progress=False)
    # the resume appends to the input deck and to LAMMPS's log, and marks its new instance
    assert (folder / "in.lammps").read_text().startswith(deck + "# granheat: a new LAMMPS")
    assert (folder / "log.lammps").read_text().startswith(log)
    a, b = _frames(reference), _frames(folder)
    assert [f.step for f in b] == [f.step for f in a]  # same steps, none lost or repeated
    # the same trajectory to the last bit, before and after the restart: an uninterrupted
    # run also continues from each checkpoint's restart file, and with newton on LAMMPS
    # restores every contact history exactly (a still-settling bed amplifies any round-off
    # difference, by ~1e-7 m in 300 steps, so bitwise equality is a sharp test)
    for fa, fb in zip(a, b, strict=True):
        for name in ("positions", "velocities", "angular_velocities", "radii", "ids"):
            assert np.array_equal(getattr(fa, name), getattr(fb, name)), name


def test_status_counts_every_step_across_an_interruption(tmp_path):
    """``wall_steps`` counts the steps between checkpoints, across sessions: the steps a
    killed session ran past its last checkpoint are run again after the resume and counted
    once, so a finished run has counted exactly its final step; ``dem status`` reports the
    throughput and nothing left."""
    from granheat.dem.status import run_status

    folder = prepare_run(recipe_from_dict(TINY_BED), tmp_path / "run")
    start = run_status(folder)  # before the first checkpoint
    assert start["phase"] == "settle" and start["steps_per_second"] is None
    with pytest.raises(KeyboardInterrupt):
        DemRun(folder, progress=False, stop_after_frames=3).run()
    middle = run_status(folder)
    assert middle["phase"] == "sample" and middle["frames"] == 2
    assert middle["remaining_seconds"] > 0
    resume_run(folder, progress=False)
    state = json.loads((folder / "state.json").read_text())
    assert state["wall_steps"] == state["step"]
    assert 0 < state["recent_steps_per_second"] < 1e7
    done = run_status(folder)
    assert done["phase"] == "done" and done["frames"] == done["frames_wanted"] == 4
    assert done["steps_per_second"] > 0 and done["remaining_seconds"] == 0


def test_killed_process_resumes(tmp_path):
    folder = prepare_run(recipe_from_dict(dict(TINY_BED, sampling=dict(
        TINY_BED["sampling"], frames=6, checkpoint_frames=1))), tmp_path / "killed")
    proc = subprocess.Popen([sys.executable, "-m", "granheat.dem.run", str(folder), "--quiet"])
    state = folder / "state.json"
    deadline = time.time() + 120
    while time.time() < deadline and proc.poll() is None:
        if state.exists() and json.loads(state.read_text())["frames"] >= 2:
            break
        time.sleep(0.02)
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait()
    # what a checkpoint cut short leaves (a frames copy, a restart file not yet in
    # state.json) is cleared on resume; the recorded checkpoint is kept
    (folder / ".frames.h5.abc123.h5").write_bytes(b"partial")
    (folder / "checkpoint-9999999999.restart").write_bytes(b"unrecorded")
    resume_run(folder, progress=False)
    assert not (folder / ".frames.h5.abc123.h5").exists()
    assert not (folder / "checkpoint-9999999999.restart").exists()
    assert [p.name for p in folder.glob("checkpoint-*")] == [
        json.loads(state.read_text())["restart"]]
    steps = [f.step for f in _frames(folder)]
    interval = steps[1] - steps[0]
    assert len(steps) == 6 and np.all(np.diff(steps) == interval)


def test_two_ranks_give_the_statistics_of_one(reference, tmp_path):
    folder = run_recipe(recipe_from_dict(TINY_BED), tmp_path / "mpi", np=2, progress=False)
    assert read_metadata(folder / "frames.h5")["mpi_ranks"] == 2
    # one input deck, written by rank 0 only: every rank issued the same commands
    deck = (folder / "in.lammps").read_text().splitlines()
    assert sum(line.startswith("read_data") for line in deck) == 1
    assert deck.count("clear") == sum(line.startswith("read_restart") for line in deck) + 1
    # the settled bed fills the lower part of its box, so equal sub-domains would give one
    # rank most of it (1.70 here); the deck's fix balance evens the counts out to its
    # threshold of 1.05 (docs/dem.md)
    balance = json.loads((folder / "state.json").read_text())["load_imbalance"]
    assert balance["before"] > 1.05
    assert balance["after"] <= 1.05
    one, two = _frames(reference)[-1], _frames(folder)[-1]
    assert one.n == two.n
    # a different rank count reorders force sums, so the settled bed is another sample of
    # the same packing. From the random fill, seeds 1-8 on one and two ranks gave mean
    # heights 1.278-1.420 mm (1.278-1.404 mm among the 93-particle beds: 9.9 %) and
    # 3.29-3.65 contacts per particle: 10 % and 15 % cover that spread
    assert two.positions[:, 2].mean() == pytest.approx(one.positions[:, 2].mean(), rel=0.10)
    contacts_one = 2 * len(one.contact_overlap) / one.n
    contacts_two = 2 * len(two.contact_overlap) / two.n
    assert contacts_two == pytest.approx(contacts_one, rel=0.15)


TINY_CHANNEL = {"kind": "channel", "seed": 2,
                "geometry": {"width_dp": 5, "depth_dp": 5, "height_dp": 14},
                "stiffness": {"modulus_factor": 1e-5}, "flow": {"velocity": "20 mm/s"},
                "sampling": {"block_time": 0.03, "window": 4, "max_transient_time": 1.0,
                             "frames": 6, "interval": 0.01, "checkpoint_frames": 6}}


@pytest.fixture(scope="module")
def channel(tmp_path_factory):
    folder = tmp_path_factory.mktemp("dem") / "channel"
    return run_recipe(recipe_from_dict(TINY_CHANNEL), folder, progress=False)


def test_channel_flow_reaches_the_target_velocity(channel):
    folder = channel
    state = json.loads((folder / "state.json").read_text())
    # the criterion, mean velocity within 5 % of the target, over the last window
    # of 0.03 s blocks (each a transit velocity of the measurement section over the block)
    blocks = np.array([b["velocity"] for b in state["blocks"][-TINY_CHANNEL["sampling"]
                                                              ["window"]:]])
    assert blocks.mean() == pytest.approx(0.02, rel=0.05)
    # and over the sampled frames, each the transit velocity since the previous frame (a
    # time average: single velocity snapshots of this channel scattered by ~30 %)
    u = np.array([f[1] for f in state["frame_velocity"]])
    assert u.mean() == pytest.approx(0.02, rel=0.05)
    frames = _frames(folder)
    meta = read_metadata(folder / "frames.h5")
    assert meta["target_velocity"] == 0.02 and len(frames) == 6
    # plug-like flow: in the measurement section the first layer (x < D_p) moves at least
    # 80 % as fast as the core (2-3 D_p from the walls); S5 shows plug flow below 17 mm/s
    d = 404e-6
    lo, hi = 6 * d, state["surface"] - 3 * d
    vz, x = [], []
    for f in frames:
        m = (f.positions[:, 2] > lo) & (f.positions[:, 2] < hi)
        vz.append(-f.velocities[m, 2])
        x.append(np.minimum(f.positions[m, 0], 5 * d - f.positions[m, 0]))
    vz, x = np.concatenate(vz), np.concatenate(x)
    assert vz[x < d].mean() > 0.8 * vz[(x > 2 * d) & (x < 3 * d)].mean()
    # the run records that section (3 D_p clear of the outlet layer and of the surface),
    # and the micromechanics analysis restricts itself to it unless told otherwise
    section = meta["measurement_section"]
    assert section["axis"] == 2
    assert section["limits"] == pytest.approx([lo, hi])
    from granheat.micromechanics.pipeline import AnalysisOptions, analyze_run

    quick = dict(msd_max_lag=0, contacts=None)
    default = analyze_run(folder, AnalysisOptions(**quick))
    explicit = analyze_run(folder, AnalysisOptions(window={2: (lo, hi)}, **quick))
    everything = analyze_run(folder, AnalysisOptions(window={}, **quick))
    assert default.velocity == explicit.velocity != everything.velocity


def test_analyze_cuts_samples_sized_to_a_small_channel(channel, tmp_path, cli):
    """The documented route analyze -> keff / wall-gap on a channel 5 D_p across (periodic
    spanwise): the samples fit its period and its measurement section."""
    from granheat.packing import read_packing

    d = 404e-6
    section = read_metadata(channel / "frames.h5")["measurement_section"]["limits"]
    code, out, err = cli("analyze", channel, "--out", tmp_path / "p.csv", "--msd-lag", "0",
                         "--samples", tmp_path / "samples")
    assert code == 0, err
    assert "reduced to fit: slab flow " in out
    # the default sizes keep the margins of the study's samples: 0.999 of the period across
    assert "slab lateral 5 D_p (0.999 of the period along y)" in out
    slab = read_packing(tmp_path / "samples" / "channel_near_wall_slab.npz")
    assert slab.size[1] == pytest.approx(0.999 * 5 * d) and slab.size[0] == pytest.approx(1.3 * d)
    assert section[0] - 1e-12 <= slab.lo[2] < slab.hi[2] <= section[1] + 1e-12
    across = read_packing(tmp_path / "samples" / "channel_wall_to_wall_slab.npz")
    assert len(across.walls) == 2 and across.n > slab.n


def test_interrupted_channel_resumes_on_the_same_trajectory(channel, tmp_path):
    """The feed and the outflow draw random numbers; they are re-seeded from the step at
    every checkpoint in an uninterrupted run as in a resumed one, so a channel stopped in
    the middle of its sampling and resumed gives the uninterrupted frames to the last bit."""
    folder = prepare_run(recipe_from_dict(TINY_CHANNEL), tmp_path / "channel")
    with pytest.raises(KeyboardInterrupt):
        DemRun(folder, progress=False, stop_after_frames=3).run()
    resume_run(folder, progress=False)
    a, b = _frames(channel), _frames(folder)
    assert [f.step for f in b] == [f.step for f in a]
    for fa, fb in zip(a, b, strict=True):
        assert np.array_equal(fa.ids, fb.ids)
        assert np.array_equal(fa.positions, fb.positions)
        assert np.array_equal(fa.velocities, fb.velocities)


def test_stopped_channel_comes_to_rest_on_a_frozen_outlet_layer(tmp_path):
    """``flow.stop``: the channel flows until steady, then its outlet is shut. The frames
    are of a bed at rest: the conveyor layer's particles do not move at all (fix freeze,
    re-issued after every checkpoint reload), and the bed above has stopped."""
    data = dict(TINY_CHANNEL, flow={"velocity": "20 mm/s", "stop": True},
                sampling=dict(TINY_CHANNEL["sampling"], frames=3, interval=0.005,
                              checkpoint_frames=1))
    folder = run_recipe(recipe_from_dict(data), tmp_path / "stopped", progress=False)
    state = json.loads((folder / "state.json").read_text())
    assert state["phase"] == "done" and state["stopped_step"] == state["steady_step"]
    assert state["interval"] is None and state["steady_step"] < state["step"]
    meta = read_metadata(folder / "frames.h5")
    assert meta["target_velocity"] == 0.0 and meta["stopped_from_velocity"] == 0.02
    frames = _frames(folder)
    d = 404e-6
    outlet_top = 3 * d
    first = frames[0]
    held = first.ids[first.positions[:, 2] < outlet_top - d]
    assert len(held) > 10
    for f in frames[1:]:  # 1 checkpoint per frame: each frame follows a reload
        assert np.array_equal(f.ids, first.ids)  # no outflow, no feed
        i = np.searchsorted(f.ids, held)
        j = np.searchsorted(first.ids, held)
        assert np.array_equal(f.positions[i], first.positions[j])
    # at rest: the mean kinetic energy per particle is below settle_energy m g D when the
    # sampling starts, so the mean speed of the N_s section particles is below
    # sqrt(2 e m g D / m * N / N_s) (Jensen; frozen and outside particles have E >= 0)
    e = recipe_from_dict(data).sampling.settle_energy
    lo, hi = meta["measurement_section"]["limits"]
    section = (first.positions[:, 2] > lo) & (first.positions[:, 2] < hi)
    bound = np.sqrt(2 * e * 9.81 * d * first.n / section.sum())
    assert bound < 0.1 * 0.02  # a sharp test: at most a tenth of the flow it stopped
    u = np.array([f[1] for f in state["frame_velocity"]])
    assert np.all(np.abs(u) < bound)


def test_a_stopped_channel_forks_from_the_end_of_a_flowing_run(channel, tmp_path):
    """fork_stopped: the flowing channel's last checkpoint, shut and brought to rest. The
    stopped run starts where the flowing one ended (same step, same particles), records
    where it came from, and its frames are of a bed at rest on a frozen outlet layer."""
    from granheat.dem.run import fork_stopped

    source = json.loads((channel / "state.json").read_text())
    folder = fork_stopped(channel, tmp_path / "stopped", {"frames": 3, "interval": 0.005})
    resume_run(folder, progress=False)
    state = json.loads((folder / "state.json").read_text())
    assert state["forked_from"]["step"] == source["step"]
    # its input deck says where the commands before its restart file are
    assert (folder / "in.lammps").read_text().startswith(
        f"# granheat: forked from {channel.resolve()} at step {source['step']}")
    assert state["stopped_step"] == source["step"] and state["phase"] == "done"
    assert state["blocks"] == source["blocks"]  # the flow history comes along
    meta = read_metadata(folder / "frames.h5")
    assert meta["recipe"]["flow"]["stop"] and meta["target_velocity"] == 0.0
    frames = _frames(folder)
    last = _frames(channel)[-1]
    assert len(frames) == 3 and frames[0].step > last.step
    assert np.array_equal(frames[0].ids, last.ids)
    u = np.array([f[1] for f in state["frame_velocity"]])
    assert np.all(np.abs(u) < 0.05 * 0.02)  # the 20 mm/s flow has stopped
    with pytest.raises(ConfigError, match="not a flowing channel"):
        fork_stopped(folder, tmp_path / "again")
    # the same through the command line, with its own sampling of the bed at rest
    from granheat.cli import main

    main(["--quiet", "dem", "stop", str(channel), "--out", str(tmp_path / "cli"), "--frames",
          "2", "--interval", "5 ms"])
    assert len(_frames(tmp_path / "cli")) == 2
    assert read_metadata(tmp_path / "cli" / "frames.h5")["recipe"]["sampling"]["interval"] \
        == pytest.approx(0.005)
    with pytest.raises(ConfigError, match="block_time: a fork keeps the source's"):
        fork_stopped(channel, tmp_path / "again", {"block_time": 0.01})
    unfinished = prepare_run(recipe_from_dict(TINY_CHANNEL), tmp_path / "unfinished")
    with pytest.raises(ConfigError, match="not steady yet"):
        fork_stopped(unfinished, tmp_path / "again")


def test_polydisperse_bed_between_four_walls(tmp_path):
    data = dict(TINY_BED, geometry=dict(TINY_BED["geometry"], spanwise="walls"),
                particles={"size_class": [{"diameter": "360 um", "fraction": 0.5},
                                          {"diameter": "440 um", "fraction": 0.5}]},
                sampling=dict(TINY_BED["sampling"], frames=1, checkpoint_frames=1))
    folder = run_recipe(recipe_from_dict(data), tmp_path / "poly", progress=False)
    frame = _frames(folder)[-1]
    meta = read_metadata(folder / "frames.h5")
    assert len(meta["walls"]) == 4 and not frame.periodic[1]
    # both classes present in the requested number fractions: types 1 and 2 carry the two
    # radii; 0.5 +- 0.2 allows binomial scatter of ~100 particles (3 sigma = 0.15)
    assert set(np.round(frame.radii * 1e6).astype(int)) == {180, 220}
    assert np.all(frame.radii[frame.types == 2] == pytest.approx(220e-6))
    assert np.mean(frame.types == 2) == pytest.approx(0.5, abs=0.2)
    width = frame.box[1, 1]
    assert frame.positions[:, 1].min() > 0.99 * 180e-6
    assert frame.positions[:, 1].max() < width - 0.99 * 180e-6


def test_engine_failure_stops_with_a_clear_error_and_an_intact_checkpoint(tmp_path,
                                                                         monkeypatch):
    from granheat.dem import run as run_module
    from granheat.errors import EngineError

    folder = prepare_run(recipe_from_dict(TINY_BED), tmp_path / "fail")
    calls = {"n": 0}
    original = run_module.DemRun._frame

    def blow_up(self, g, contacts):
        calls["n"] += 1
        if calls["n"] == 3:  # the 3rd frame: a NaN position, as a blown-up contact gives
            g = dict(g, x=np.full_like(g["x"], np.nan))
            self._gather_check(g)
        return original(self, g, contacts)

    monkeypatch.setattr(run_module.DemRun, "_frame", blow_up)
    with pytest.raises(EngineError, match="non-finite positions"):
        DemRun(folder, progress=False).run()
    state = json.loads((folder / "state.json").read_text())
    assert state["frames"] == 2 and (folder / state["restart"]).exists()
    monkeypatch.setattr(run_module.DemRun, "_frame", original)
    resume_run(folder, progress=False)
    assert len(_frames(folder)) == 4


def test_export_reads_back_in_granheat_without_a_wall_axis_and_in_meshio(reference, tmp_path,
                                                                         cli):
    """``granheat dem export``: the dump reads back through granheat's own reader with
    every column (positions, velocities, angular velocities, radii, box, time) and the walls
    found from the box flags alone; the contacts file has each frame's pairs and forces; the
    VTK frames read back through meshio and the .pvd lists them at their times."""
    import xml.etree.ElementTree as ET

    meshio = pytest.importorskip("meshio")
    from granheat.micromechanics import AnalysisOptions, open_trajectory, read_dump
    from granheat.micromechanics.lammps_dump import dump_walls

    dump, contacts, pvd = tmp_path / "bed.dump", tmp_path / "bed.contacts", tmp_path / "bed.pvd"
    code, out, err = cli("dem", "export", reference, "--out", dump, "--contacts", contacts)
    assert code == 0, err
    frames = _frames(reference)
    back = list(read_dump(dump))
    assert len(back) == len(frames)
    for f, g in zip(frames, back, strict=True):
        assert g.step == f.step and g.time == f.time
        for name in ("ids", "types", "positions", "velocities", "angular_velocities", "radii",
                     "box", "periodic"):
            assert np.array_equal(getattr(g, name), getattr(f, name)), name
    assert dump_walls(dump) == (0, ((0.0, 1), (pytest.approx(4 * 404e-6), -1)))
    assert open_trajectory(dump, AnalysisOptions()).geometry.axis == 0
    # contacts: a dump local block per frame (OVITO's bonds), ids and forces as stored
    text = contacts.read_text().split("ITEM: TIME\n")[1:]
    assert len(text) == len(frames)
    for f, block in zip(frames, text, strict=True):
        lines = block.splitlines()
        assert lines[4] == str(len(f.contact_pairs)) and "NUMBER OF BONDS" in lines[3]
        assert lines[9].split()[2:4] == ["ParticleIdentifiers.A", "ParticleIdentifiers.B"]
        table = np.loadtxt(lines[10:], ndmin=2)
        assert np.array_equal(table[:, :2].astype(np.int64), f.contact_pairs)
        assert np.array_equal(table[:, 2], f.contact_overlap)
        assert np.array_equal(table[:, 3:], f.contact_force)
    # VTK for ParaView
    code, out, err = cli("dem", "export", reference, "--out", pvd)
    assert code == 0, err
    entries = ET.parse(pvd).getroot().find("Collection").findall("DataSet")
    assert [float(e.get("timestep")) for e in entries] == [f.time for f in frames]
    for f, entry in zip(frames, entries, strict=True):
        mesh = meshio.read(tmp_path / entry.get("file"))
        assert mesh.cells[0].type == "vertex" and len(mesh.cells[0].data) == f.n
        assert np.array_equal(mesh.points, f.positions)
        data = mesh.point_data
        assert np.array_equal(data["id"], f.ids) and np.array_equal(data["type"], f.types)
        assert np.array_equal(data["radius"], f.radii)
        assert np.array_equal(data["velocity"], f.velocities)
        assert np.array_equal(data["omega"], f.angular_velocities)
    # a VTK export must be a .pvd; an unknown format is refused; neither writes anything
    assert cli("dem", "export", reference, "--out", tmp_path / "x.vtu",
               "--format", "vtk")[0] == 2
    assert cli("dem", "export", reference, "--out", tmp_path / "x.xyz", "--format", "xyz")[0] == 2
    assert not list(tmp_path.glob("x*"))


def test_the_wheels_mpirun_comes_before_another_on_path(tmp_path, monkeypatch):
    """A system mpirun first on PATH (e.g. OpenMPI, which refuses root and cannot start
    mpich ranks) must not be taken when the mpich wheel's launcher sits beside Python."""
    from granheat.dem.run import mpirun_path

    other = tmp_path / "mpirun"
    other.write_text("#!/bin/sh\nexit 1\n")
    other.chmod(0o755)
    monkeypatch.setenv("PATH", f"{tmp_path}:{os.environ.get('PATH', '')}")
    wheel = Path(sys.executable).parent / "mpirun"
    if wheel.exists():
        assert mpirun_path() == wheel
    else:
        assert mpirun_path() == other


# the paper's cross-section scaled down, flow-periodic: its axial stress held at 30 Pa
# (the Janssen estimate of this channel is 83 Pa; at 30 Pa its walls carry about the weight)
PERIODIC_CHANNEL = {"kind": "channel", "seed": 2,
                    "geometry": {"width_dp": 6, "depth_dp": 5, "height_dp": 20},
                    "stiffness": {"modulus_factor": 1e-5},
                    "flow": {"velocity": "20 mm/s", "driving": "body-force",
                             "axial_stress": "30 Pa"},
                    "sampling": {"block_time": 0.03, "window": 4, "max_transient_time": 1.0,
                                 "frames": 6, "interval": 0.01, "checkpoint_frames": 3}}


@pytest.fixture(scope="module")
def periodic_channel(tmp_path_factory):
    folder = tmp_path_factory.mktemp("dem") / "periodic"
    return run_recipe(recipe_from_dict(PERIODIC_CHANNEL), folder, progress=False)


def test_flow_periodic_channel_is_driven_at_u_without_an_outlet(periodic_channel):
    """driving = "body-force": the settled bed's measurement section becomes periodic
    along the flow, no particle is lost or gained, and the servo holds the bed at U: the
    window's block velocities within 2 % of U (the conveyor's own test allows 5 %; a
    proportional servo with a time constant of 1e-3 D_p/U leaves an offset of
    g_eff / K = 20 mm/s x 1e-3 x g_eff / (U^2 / D_p) ~ 0.5 % for g_eff ~ g)."""
    folder = periodic_channel
    state = json.loads((folder / "state.json").read_text())
    lo, hi = state["period"]
    blocks = [b["velocity"] for b in state["blocks"][-4:]]
    assert np.mean(blocks) == pytest.approx(0.02, rel=0.02)
    assert np.mean([f[1] for f in state["frame_velocity"]]) == pytest.approx(0.02, rel=0.02)
    meta = read_metadata(folder / "frames.h5")
    assert meta["driving"] == "body-force" and meta["floor"] is None
    frames = _frames(folder)
    first = frames[0]
    for f in frames:
        assert list(f.periodic) == [False, True, True]  # spanwise and flow axes
        assert f.box[:, 2] == pytest.approx([lo, hi], rel=0.02)  # the barostat moves it
        assert np.array_equal(f.ids, first.ids) and f.n == state["particles"]
        # wrapped into the period (LAMMPS wraps only when it re-neighbours)
        assert np.all((f.positions[:, 2] >= f.box[0, 2])
                      & (f.positions[:, 2] < f.box[1, 2]))
    # the bed travels more than the period's length in the frames only through the seam:
    # every particle's minimum-image displacement between frames is its velocity's
    a, b = frames[-2], frames[-1]
    period = b.box[1, 2] - b.box[0, 2]
    dz = b.positions[:, 2] - a.positions[:, 2]
    dz -= period * np.round(dz / period)
    mean_v = 0.5 * (a.velocities[:, 2] + b.velocities[:, 2])
    assert np.mean(dz) / (b.time - a.time) == pytest.approx(np.mean(mean_v), rel=0.05)
    from granheat.micromechanics.pipeline import AnalysisOptions, analyze_run

    result = analyze_run(folder, AnalysisOptions(msd_max_lag=0, contacts=None))
    assert result.velocity == pytest.approx(0.02, rel=0.02)


def test_interrupted_periodic_channel_resumes_on_the_same_trajectory(periodic_channel,
                                                                     tmp_path):
    """The drive's integral part and the barostat's box are in state.json and the restart
    file, so a flow-periodic run stopped while sampling and resumed gives the
    uninterrupted frames to the last bit (one rank)."""
    folder = prepare_run(recipe_from_dict(PERIODIC_CHANNEL), tmp_path / "periodic")
    with pytest.raises(KeyboardInterrupt):
        DemRun(folder, progress=False, stop_after_frames=2).run()
    resume_run(folder, progress=False)
    a, b = _frames(periodic_channel), _frames(folder)
    assert [f.step for f in b] == [f.step for f in a]
    for fa, fb in zip(a, b, strict=True):
        assert np.array_equal(fa.positions, fb.positions)
        assert np.array_equal(fa.velocities, fb.velocities)
        assert np.array_equal(fa.box, fb.box)
