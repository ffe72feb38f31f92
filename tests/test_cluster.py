"""The study's DEM cases on a cluster through Parsl (issue 26): CLUSTER.toml, the example
files, and the executor on the real engine (HighThroughputExecutor with a LocalProvider:
real interchange and worker processes, each case under ``mpirun -np 1``), with a worker
killed mid-case and retried."""

import json
import os
import shlex
import shutil
import signal
import threading
import time
from pathlib import Path

import numpy as np
import pytest

from granheat.errors import ConfigError
from granheat.study.cluster import read_cluster

EXAMPLES = Path(__file__).resolve().parents[1] / "docs" / "examples" / "cluster"


def _write(tmp_path, text, name="cluster.toml"):
    path = tmp_path / name
    path.write_text(text)
    return path


@pytest.mark.parametrize("text, key", [
    ('provider = "slurm"\npartitoin = "x"\n', "partitoin"),
    ('provider = "lsf"\n', "provider"),
    ('provider = "slurm"\nranks_per_case = "8"\n', "ranks_per_case"),
    ('provider = "slurm"\nranks_per_case = 0\n', "ranks_per_case"),
    ('provider = "slurm"\nwalltime = "12h"\n', "walltime"),
    ('provider = "slurm"\nwalltime = 3600\n', "walltime"),
    ('provider = "slurm"\npartition = "x; rm -rf ~"\n', "partition"),
    ('provider = "slurm"\naccount = "$(id)"\n', "account"),
    ('provider = "slurm"\nlauncher = "aprun"\n', "launcher"),
    ('provider = "slurm"\nnodes_per_case = 4\nranks_per_case = 2\n', "ranks_per_case"),
    ('provider = "local"\nnodes_per_case = 2\nranks_per_case = 2\n', "nodes_per_case"),
    ('provider = "slurm"\nworker_init = "module load x"\n', "worker_init"),
    ('provider = "slurm"\nworker_init = ["module load \'x"]\n', "worker_init"),
    ('provider = "slurm"\npython = "python3"\n', "python"),
    ('provider = "slurm"\nmax_retries = -1\n', "max_retries"),
])
def test_a_bad_cluster_file_names_file_and_key(tmp_path, text, key):
    path = _write(tmp_path, text)
    with pytest.raises(ConfigError) as err:
        read_cluster(path)
    assert str(path) in str(err.value) and key in str(err.value)


def test_the_command_line_refuses_a_bad_cluster_file_in_one_line(cli, tmp_path):
    path = _write(tmp_path, 'provider = "slurm"\nwalltime = "1 day"\n')
    out = tmp_path / "study"
    code, _, err = cli("reproduce", "--preset", "quick", "--out", out, "--executor", "parsl",
                       "--config", path)
    assert code == 2 and len(err.strip().splitlines()) == 1 and "Traceback" not in err
    assert f"{path}: walltime" in err and not out.exists()
    code, _, err = cli("reproduce", "--preset", "quick", "--out", out, "--executor", "parsl")
    assert code == 2 and "--config" in err and not out.exists()
    code, _, err = cli("reproduce", "--preset", "quick", "--out", out, "--executor", "parsl",
                       "--config", EXAMPLES / "local.toml", "--np", "4")
    assert code == 2 and "--np" in err and "ranks_per_case" in err and not out.exists()


def test_shell_syntax_in_the_file_reaches_no_shell_unquoted(tmp_path):
    cluster = read_cluster(_write(tmp_path, 'provider = "slurm"\nworker_init = '
                                  '["module load lammps; touch /tmp/x", "echo $HOME"]\n'))
    lines = cluster.worker_init_text().splitlines()
    assert lines[1:] == ["module load 'lammps;' touch /tmp/x", "echo '$HOME'"]
    assert [shlex.split(line) for line in lines[1:]] == [list(c) for c in cluster.worker_init]
    assert cluster.launch_words() == ["srun", "--nodes", "1", "--ntasks", "1"]


@pytest.mark.parametrize("name", ["slurm", "pbs", "local"])
def test_the_example_cluster_files_build_their_providers(name, tmp_path):
    """Each example parses, and its Parsl provider and configuration are built (nothing is
    submitted: the objects only)."""
    pytest.importorskip("parsl")
    from parsl.providers import LocalProvider, PBSProProvider, SlurmProvider

    cluster = read_cluster(EXAMPLES / f"{name}.toml")
    provider = cluster.provider_object()
    expected = {"slurm": SlurmProvider, "pbs": PBSProProvider, "local": LocalProvider}[name]
    assert isinstance(provider, expected)
    if name != "local":
        assert provider.walltime == cluster.walltime == "12:00:00"
        assert provider.nodes_per_block == cluster.nodes_per_case
        assert provider.max_blocks == cluster.parallel_cases == 10
        assert "source /home/me/granheat-venv/bin/activate" in provider.worker_init
    if name == "slurm":
        assert (provider.partition, provider.account) == ("compute", "my-project")
    if name == "pbs":
        assert (provider.queue, provider.account) == ("workq", "my-project")
        assert provider.cpus_per_node == 8
    config = cluster.parsl_config(tmp_path / "runinfo")
    assert config.retries == cluster.max_retries
    assert config.executors[0].provider is not None


def test_the_estimate_on_a_cluster_runs_the_cases_side_by_side(tmp_path, monkeypatch):
    """Each case on the ranks its particles keep busy (all 4 here, with one particle a rank
    enough), the stationary case after its source, the chains side by side: the longest
    chain sets the DEM time. (The quick study: planning the paper's channels takes 2 s
    each.)"""
    from granheat.dem import presets
    from granheat.study.config import preset_study
    from granheat.study.plan import dem_recipe, dem_runs, estimate_seconds, stop_source

    monkeypatch.setattr(presets, "MIN_ATOMS_PER_RANK", 1)
    study = preset_study("quick")
    cluster = read_cluster(_write(tmp_path, 'provider = "slurm"\nranks_per_case = 4\n'
                                  'nodes_per_case = 2\nparallel_cases = 10\n'))
    here = estimate_seconds(study, workers=1)
    there = estimate_seconds(study, cluster=cluster)
    assert there["serial"] == pytest.approx(here["serial"] / 4)
    chains = {}
    for p, u, name in dem_runs(study):
        r = dem_recipe(study, p, u)
        forked = u == 0.0 and stop_source(study, p) is not None
        key = stop_source(study, p) if forked else name
        chains[key] = chains.get(key, 0.0) + presets.estimate_run_time(
            r, steps=presets.estimated_steps(r, forked=forked)) / 4
    assert len(chains) < len(dem_runs(study))  # a stationary case waits for its source
    assert there["dem"] == pytest.approx(max(chains.values()))
    assert there["side_by_side"] == len(chains)


# test_dem_run's tiny bed with 30 frames, each checkpointed: a settled bed samples its
# frames in milliseconds each, so a kill after the second one needs the others to land
TINY_BED = {"kind": "bed", "seed": 3,
            "geometry": {"width_dp": 4, "depth_dp": 4, "height_dp": 5},
            "stiffness": {"modulus_factor": 1e-5},
            "sampling": {"settle_energy": 1e-5, "frames": 30, "interval": 0.002,
                         "checkpoint_frames": 1}}
TINY_CHANNEL = {"kind": "channel", "seed": 2,
                "geometry": {"width_dp": 5, "depth_dp": 5, "height_dp": 14},
                "stiffness": {"modulus_factor": 1e-5}, "flow": {"velocity": "20 mm/s"},
                "sampling": {"block_time": 0.03, "window": 4, "max_transient_time": 1.0,
                             "frames": 3, "interval": 0.01, "checkpoint_frames": 3}}


def _kill_worker_when(folder: Path, frames: int, timeout: float, killed: list) -> None:
    """SIGKILL the Parsl worker process running the case in ``folder`` and the case's
    processes below it (mpirun, its proxy, the rank: what a walltime kill or a lost node
    does to them) once the case has checkpointed ``frames`` frames."""
    import psutil

    state = folder / "state.json"
    deadline = time.time() + timeout
    while time.time() < deadline:
        try:
            if json.loads(state.read_text())["frames"] >= frames:
                break
        except (OSError, ValueError, KeyError):
            pass
        time.sleep(0.05)
    else:
        return
    while time.time() < deadline:
        try:
            rank = next(p for p in psutil.process_iter(["cmdline"])
                        if "granheat.dem.run" in (p.info["cmdline"] or [])
                        and str(folder) in p.info["cmdline"])
            worker = rank
            while worker.parent() is not None and not any(
                    "process_worker_pool" in w for w in worker.parent().cmdline()):
                worker = worker.parent()
            tree = [worker] + worker.children(recursive=True)
        except (StopIteration, psutil.Error):  # between two processes: look again
            time.sleep(0.05)
            continue
        for p in tree:
            p.send_signal(signal.SIGKILL)
        killed.append(json.loads(state.read_text())["frames"])
        return


@pytest.mark.slow
def test_parsl_runs_cases_and_a_fork_and_retries_a_killed_worker(tmp_path):
    """Two cases side by side through a HighThroughputExecutor on this machine, each under
    ``mpirun -np 1``: a tiny channel, whose stopped fork starts when it is done, and a tiny
    bed whose worker is killed after its second checkpointed frame. The bed's task is
    retried, resumes from its checkpoint, and its frames equal those of an uninterrupted
    run to the last bit. A fourth case, whose folder holds another recipe's run, fails at
    once and is not retried. A second run of the finished cases submits none of them."""
    pytest.importorskip("parsl")
    pytest.importorskip("psutil")
    pytest.importorskip("lammps")
    from granheat.dem.batch import DemJob
    from granheat.dem.recipe import recipe_from_dict
    from granheat.dem.run import prepare_run, run_recipe
    from granheat.study.cluster import ParslCases
    from granheat.study.plan import STOPPED_SAMPLING
    from granheat.trajectory import read_frames

    shutil.copy(EXAMPLES / "local.toml", tmp_path / "local.toml")
    cluster = read_cluster(tmp_path / "local.toml")
    bed, channel = recipe_from_dict(TINY_BED), recipe_from_dict(TINY_CHANNEL)
    dem = tmp_path / "dem"
    cases = [DemJob(channel, dem / "channel"), DemJob(bed, dem / "bed"),
             DemJob(recipe_from_dict({**TINY_CHANNEL, "flow": {"velocity": "20 mm/s",
                                                               "stop": True},
                                      "sampling": {**TINY_CHANNEL["sampling"],
                                                   **STOPPED_SAMPLING}},
                                     name="channel-stopped"), dem / "stopped", dem / "channel",
                    STOPPED_SAMPLING)]
    other = prepare_run(channel, dem / "other")  # a folder holding another recipe's run
    (other / "state.json").write_text(json.dumps(
        {"phase": "settle", "step": 0, "frames": 0, "blocks": []}))
    cases.append(DemJob(bed, other))
    killed: list = []
    killer = threading.Thread(target=_kill_worker_when, args=(dem / "bed", 2, 120, killed),
                              daemon=True)
    killer.start()
    failed = ParslCases(cluster, tmp_path / "parsl", poll=1.0).run(cases)
    killer.join(1)
    # a case's own error is reported and not retried; the others run to their end
    assert list(failed) == [other] and "another recipe" in failed[other]
    log = (tmp_path / "parsl" / "000" / "parsl.log").read_text()
    assert log.count("failed with exception of type ConfigError") == 1
    cases.pop()
    assert killed and killed[0] < 30  # killed mid-case, then retried
    reference = run_recipe(bed, tmp_path / "reference", progress=False)
    a = list(read_frames(reference / "frames.h5"))
    b = list(read_frames(dem / "bed" / "frames.h5"))
    assert [f.step for f in b] == [f.step for f in a]
    for fa, fb in zip(a, b, strict=True):
        for name in ("positions", "velocities", "angular_velocities", "radii", "ids"):
            assert np.array_equal(getattr(fa, name), getattr(fb, name)), name
    source = json.loads((dem / "channel" / "state.json").read_text())
    fork = json.loads((dem / "stopped" / "state.json").read_text())
    assert source["phase"] == fork["phase"] == "done"
    assert fork["forked_from"]["run"] == str((dem / "channel").resolve())
    # the fork started from the source's last checkpoint: its source had finished
    assert fork["forked_from"]["step"] == source["step"]
    # a driver started again finds every case done and submits nothing (starts no Parsl)
    before = {p: p.stat().st_mtime_ns for p in dem.rglob("state.json")}
    assert ParslCases(cluster, tmp_path / "parsl", poll=1.0).run(cases) == {}
    assert {p: p.stat().st_mtime_ns for p in dem.rglob("state.json")} == before
    assert sorted(p.name for p in (tmp_path / "parsl").glob("0*")) == ["000"]


SLURM = shutil.which("slurmctld") and shutil.which("sbatch")


@pytest.mark.skipif(not SLURM or not os.environ.get("GRANHEAT_SLURM_TEST"),
                    reason="opt-in: sh tests/slurm/run-localhost.sh (docs/reproduce.md)")
def test_a_case_through_a_real_slurm(tmp_path):
    """One tiny case through Slurm on localhost (a partition named by
    ``GRANHEAT_SLURM_PARTITION``, default "debug"), ``srun`` or ``mpirun`` as
    ``GRANHEAT_SLURM_LAUNCHER`` says (default mpirun: the wheel's MPICH)."""
    import sys

    from granheat.dem.batch import DemJob
    from granheat.dem.recipe import recipe_from_dict
    from granheat.study.cluster import ParslCases

    partition = os.environ.get("GRANHEAT_SLURM_PARTITION", "debug")
    launcher = os.environ.get("GRANHEAT_SLURM_LAUNCHER", "mpirun")
    path = _write(tmp_path, f'provider = "slurm"\npartition = "{partition}"\n'
                            f'walltime = "00:10:00"\nlauncher = "{launcher}"\n'
                            f'parallel_cases = 1\npython = "{sys.executable}"\n')
    cluster = read_cluster(path)
    folder = tmp_path / "dem" / "bed"
    assert ParslCases(cluster, tmp_path / "parsl", poll=2.0).run(
        [DemJob(recipe_from_dict(TINY_BED), folder)]) == {}
    assert json.loads((folder / "state.json").read_text())["phase"] == "done"
    scripts = [p for p in (tmp_path / "parsl").rglob("submit_scripts/parsl.*")
               if p.suffix not in (".stdout", ".stderr")]
    assert len(scripts) == 1 and f"#SBATCH --partition={partition}" in scripts[0].read_text()


def test_the_dem_step_hands_sources_before_their_forks_to_parsl(tmp_path, monkeypatch):
    """``reproduce --executor parsl``'s DEM step gives every case to
    :class:`ParslCases` with its source (the stationary case after the flowing one it is
    forked from) and reports the cases that failed in one error. A stand-in records what
    it is given (the real one is tested above)."""
    from granheat.errors import EngineError
    from granheat.study import cluster as cluster_mod
    from granheat.study.config import preset_study
    from granheat.study.runner import StudyRun
    from granheat.study.steps import STEPS

    given = []

    class Cases:
        def __init__(self, cluster, run_dir, poll):
            self.run_dir = run_dir

        def run(self, cases, watch):
            given.extend(cases)
            return {cases[-1].folder: "exit code 1 in each of 4 tries"}

    monkeypatch.setattr(cluster_mod, "ParslCases", Cases)
    cluster = read_cluster(EXAMPLES / "local.toml")
    run = StudyRun(preset_study("quick"), tmp_path, progress=False, cluster=cluster)
    with pytest.raises(EngineError, match="1 of 2 DEM cases did not finish.*_0mm_s: exit"):
        STEPS["dem"](run.context())
    names = [job.folder.name for job in given]
    sources = [None if job.source is None else job.source.name for job in given]
    assert names[-1].endswith("_0mm_s") and sources[-1] == names[0]
    assert sources[:-1] == [None] * (len(given) - 1)


def test_status_reads_the_folders_and_needs_no_parsl(cli, tmp_path, monkeypatch):
    """``--status`` with the cluster file, from anywhere the study folder is (another login
    node): it reads the run folders and prints the estimate for the cluster; it does not
    import Parsl."""
    import sys

    monkeypatch.setitem(sys.modules, "parsl", None)  # importing it would fail
    code, out, err = cli("reproduce", "--preset", "quick", "--out", tmp_path / "study",
                         "--executor", "parsl", "--config", EXAMPLES / "slurm.toml",
                         "--status")
    assert code == 0, err
    assert "(slurm)" in out and "not started" in out
    assert not (tmp_path / "study").exists()


@pytest.mark.skipif(not SLURM or not os.environ.get("GRANHEAT_SLURM_TEST"),
                    reason="opt-in: sh tests/slurm/run-localhost.sh (docs/reproduce.md)")
def test_a_case_cut_off_at_its_walltime_resumes_in_a_new_real_slurm_job(tmp_path,
                                                                        monkeypatch):
    """A case longer than its job's walltime (1 min, Slurm's least): Slurm kills the job,
    Parsl finds its worker lost and submits the task again in a new job, which resumes from
    the checkpoint; the frames come out whole, each step once. Parsl's heartbeat is
    shortened so that the lost worker is noticed in seconds, not 2 min."""
    import sys

    from granheat.dem.batch import DemJob
    from granheat.dem.recipe import recipe_from_dict
    from granheat.study.cluster import Cluster, ParslCases
    from granheat.trajectory import read_frames

    original = Cluster.parsl_config

    def quick_heartbeat(self, run_dir):
        config = original(self, run_dir)
        config.executors[0].heartbeat_period, config.executors[0].heartbeat_threshold = 2, 10
        return config

    monkeypatch.setattr(Cluster, "parsl_config", quick_heartbeat)
    partition = os.environ.get("GRANHEAT_SLURM_PARTITION", "debug")
    path = _write(tmp_path, f'provider = "slurm"\npartition = "{partition}"\n'
                            'walltime = "00:01:00"\nlauncher = "mpirun"\nparallel_cases = 1\n'
                            f'max_retries = 5\npython = "{sys.executable}"\n')
    long_bed = recipe_from_dict({**TINY_BED, "sampling": {
        **TINY_BED["sampling"], "frames": 3000, "interval": 0.01, "checkpoint_frames": 50}})
    folder = tmp_path / "dem" / "bed"
    start = time.time()
    assert ParslCases(read_cluster(path), tmp_path / "parsl", poll=2.0).run(
        [DemJob(long_bed, folder)]) == {}
    scripts = [p for p in (tmp_path / "parsl").rglob("submit_scripts/parsl.*")
               if p.suffix not in (".stdout", ".stderr")]
    assert len(scripts) >= 2, f"one job did it all in {time.time() - start:.0f} s"
    steps = [f.step for f in read_frames(folder / "frames.h5")]
    assert len(steps) == 3000 and len(set(np.diff(steps))) == 1


DRIVER = """
import sys
from pathlib import Path
from granheat.dem.batch import DemJob
from granheat.dem.recipe import recipe_from_dict
from granheat.study.cluster import ParslCases, read_cluster
tmp, bed = Path(sys.argv[1]), recipe_from_dict({bed!r})
ParslCases(read_cluster(tmp / "local.toml"), tmp / "parsl", poll=1.0).run(
    [DemJob(bed, tmp / "dem" / "bed")])
"""


@pytest.mark.slow
def test_a_driver_killed_mid_case_is_resumed_by_the_next(tmp_path):
    """The driver and everything it started (interchange, worker pool, the case's ranks)
    SIGKILLed after the case's second checkpointed frame, as when the machine of a local
    run goes down; the same cases given to a new driver: the unfinished case is submitted
    again and resumes from its checkpoint, its frames bitwise those of an uninterrupted
    run."""
    pytest.importorskip("parsl")
    psutil = pytest.importorskip("psutil")
    pytest.importorskip("lammps")
    import sys

    from granheat.dem.batch import DemJob
    from granheat.dem.recipe import recipe_from_dict
    from granheat.dem.run import run_recipe
    from granheat.study.cluster import ParslCases
    from granheat.trajectory import read_frames

    shutil.copy(EXAMPLES / "local.toml", tmp_path / "local.toml")
    folder = tmp_path / "dem" / "bed"
    driver = psutil.Popen([sys.executable, "-c", DRIVER.format(bed=TINY_BED), str(tmp_path)])
    state = folder / "state.json"
    deadline = time.time() + 120
    while time.time() < deadline and driver.poll() is None:
        try:
            if json.loads(state.read_text())["frames"] >= 2:
                break
        except (OSError, ValueError, KeyError):
            pass
        time.sleep(0.05)
    everything = [driver] + driver.children(recursive=True) + [
        p for p in psutil.process_iter(["cmdline"])
        if any(str(tmp_path) in w for w in p.info["cmdline"] or [])]
    for p in everything:
        try:
            tree = [p] + p.children(recursive=True)
        except psutil.NoSuchProcess:  # killed with its parent already
            continue
        for q in tree:
            try:
                q.send_signal(signal.SIGKILL)
            except psutil.NoSuchProcess:
                pass
    driver.wait()
    frames = json.loads(state.read_text())["frames"]
    assert 2 <= frames < 30
    time.sleep(1)  # nothing of the first driver writes the folder any more
    assert json.loads(state.read_text())["frames"] == frames
    bed = recipe_from_dict(TINY_BED)
    assert ParslCases(read_cluster(tmp_path / "local.toml"), tmp_path / "parsl",
                      poll=1.0).run([DemJob(bed, folder)]) == {}
    reference = run_recipe(bed, tmp_path / "reference", progress=False)
    a = list(read_frames(reference / "frames.h5"))
    b = list(read_frames(folder / "frames.h5"))
    assert [f.step for f in b] == [f.step for f in a]
    for fa, fb in zip(a, b, strict=True):
        for name in ("positions", "velocities", "angular_velocities", "radii", "ids"):
            assert np.array_equal(getattr(fa, name), getattr(fb, name)), name


def test_a_finished_folder_of_another_recipe_is_refused_without_parsl(tmp_path,
                                                                      monkeypatch):
    """A case whose folder says done is not submitted, but it must hold this case's recipe
    (as the local executor checks): one of another recipe is reported, and so is the fork
    of it, without starting Parsl (nothing is left to submit)."""
    import sys

    from granheat.dem.batch import DemJob
    from granheat.dem.recipe import recipe_from_dict
    from granheat.dem.run import prepare_run
    from granheat.study.cluster import ParslCases

    monkeypatch.setitem(sys.modules, "parsl", None)
    monkeypatch.setitem(sys.modules, "parsl.app.app", None)
    channel, bed = recipe_from_dict(TINY_CHANNEL), recipe_from_dict(TINY_BED)
    folder = prepare_run(bed, tmp_path / "dem" / "channel")
    (folder / "state.json").write_text(json.dumps(
        {"phase": "done", "step": 1, "frames": 30, "blocks": []}))
    cluster = read_cluster(EXAMPLES / "local.toml")
    with pytest.raises(ImportError):  # Parsl is imported only when there is work
        ParslCases(cluster, tmp_path / "parsl").run([DemJob(channel, folder),
                                                     DemJob(bed, tmp_path / "dem" / "new")])
    failed = ParslCases(cluster, tmp_path / "parsl").run(
        [DemJob(channel, folder), DemJob(channel, tmp_path / "dem" / "stopped", folder)])
    assert "another recipe" in failed[folder]
    assert failed[tmp_path / "dem" / "stopped"] == "not run: its source failed"
    assert not (tmp_path / "parsl").exists()


def test_a_case_task_runs_its_ranks_under_the_folder_lock(tmp_path):
    """The task's command line holds the folder's lock file with flock(1), the lock of
    granheat.locks (both flock(2)): while a granheat command holds the folder, the task's
    ranks wait; once it is released they start."""
    import subprocess
    import sys

    from granheat.dem.batch import DemJob
    from granheat.dem.recipe import recipe_from_dict as recipe_of
    from granheat.locks import LOCK, folder_lock
    from granheat.study.cluster import case_command

    folder = tmp_path / "bed"
    line = case_command(DemJob(recipe_of(TINY_BED), folder), ["true"], sys.executable)
    words = shlex.split(line)
    assert words[:2] == ["flock", str(folder / LOCK)] and (folder / "recipe.toml").is_file()
    waiting = ["flock", str(folder / LOCK), "true"]
    with folder_lock(folder):
        held = subprocess.Popen(waiting)
        time.sleep(1.0)
        assert held.poll() is None  # still waiting for the lock
    assert held.wait(timeout=30) == 0
