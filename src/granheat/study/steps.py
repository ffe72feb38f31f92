"""The steps of a study (see :class:`granheat.study.runner.StudyRun`), one function each.

Outputs, relative to the study folder:

- ``mpr/``: synthetic (or the user's) sweeps, the campaign manifest, ``results.csv``,
  ``summary.csv``, ``fig2.png``; ``figures/fig1d_*.png`` with ``fig1d.csv``;
  ``figures/figS9.png`` with ``figS9.csv``
- ``dem/<particles>_<U>mm_s/``: one DEM run folder each (``frames.h5``); with
  ``--executor parsl``, ``parsl/``: Parsl's run information and each case's output
- ``micromechanics/``: ``profiles.csv``, ``summary.csv`` and the figures of Figs. 3d, 3e, 4a-c,
  5, S5, S11
- ``conduction/``: ``keff.csv`` (bulk cube and near-wall slabs of every run, per
  temperature), ``wall_resistance.csv`` (R_NW, D_air, interior k of the wall-to-wall slabs),
  ``mpr_view.csv`` (the packings seen through the MPR model) and ``voxel_check.csv`` (the
  near-wall slabs of each run's last frame, network against the resolved voxel solution)
- ``fig3c.csv``, ``figures/fig3c.png``; ``fig4d.csv``, ``figures/fig4d.png``;
  ``wall_gap.csv``, ``figures/wall_gap.png``
- ``claims.csv`` and ``report.html``
"""

import math
import time
from dataclasses import replace
from pathlib import Path

import numpy as np

from granheat.errors import ConfigError, EngineError, GranheatError
from granheat.outputs import csv_text as _csv
from granheat.outputs import save_figure, write_text
from granheat.plotting import span_from_zero


def _case_name(particles: str, velocity: float) -> str:
    return f"{particles}_{velocity * 1e3:g}mm_s"


def dem_runs(study):
    """(particles, target velocity [m/s], folder name) of every DEM run of the study."""
    return [(p, u, _case_name(p, u)) for p in study.particles for u in study.dem.velocities]


def _stop_velocity(study) -> float | None:
    """The slowest flowing DEM velocity of the study [m/s], the flow its stationary cases
    stop (None without one)."""
    return min((u for u in study.dem.velocities if u > 0), default=None)


def stop_source(study, particles: str) -> str | None:
    """Folder name of the flowing case that the study's U = 0 case of ``particles`` is
    forked from (:func:`granheat.dem.run.fork_stopped`): the slowest flowing DEM velocity,
    the one :func:`dem_recipe` stops. None when the study has no flowing DEM case."""
    u = _stop_velocity(study)
    return None if u is None else _case_name(particles, u)


#: How a study samples its stationary beds: three frames 5 ms apart (a bed at rest).
STOPPED_SAMPLING = {"frames": 3, "interval": 0.005, "checkpoint_frames": 3,
                    "tail_frames": 0}


def dem_recipe(study, particles: str, velocity: float):
    """The DEM recipe of one study run: the study's channel
    (:func:`granheat.study.config.channel_data`: the ``demo`` or ``paper`` preset with its
    [dem.channel] changes) for these particles at ``velocity`` [m/s]. For U = 0 it is the
    same channel stopped (``flow.stop``) once its flow is steady at the study's slowest DEM
    velocity: a stationary bed with the packing history of the flow, so that the flowing
    and the stationary cases differ only in the flow (a bed poured from the fill lattice is
    looser, docs/reproduce.md)."""
    from granheat.dem.recipe import recipe_from_dict
    from granheat.study.config import channel_data

    family = study.dem.preset
    data = channel_data(family, study.dem.channel)
    data["particles"]["material"] = particles
    if velocity == 0.0:
        if _stop_velocity(study) is not None:
            data["flow"]["velocity"] = _stop_velocity(study)
        data["flow"]["stop"] = True
        data["sampling"] = {**data["sampling"], **STOPPED_SAMPLING}
    else:
        data["flow"]["velocity"] = velocity
    return recipe_from_dict(data, name=f"{family}-{particles}-{velocity * 1e3:g}mm_s")


def estimate_seconds(study, ranks: int = 1, workers: int = 1, folder=None,
                     cluster=None) -> dict:
    """Estimated wall time [s] of a study: ``total``, the DEM part ``dem`` and its one-rank
    ``serial`` sum, and ``fits``. The DEM runs go one after another on ``ranks`` MPI ranks
    each (ideal scaling), or with one rank each ``workers`` of them side by side, as
    :func:`step_dem` runs them (the stationary case only from where its flowing source
    stops, :func:`stop_source`); a fit takes about 0.5 s. On a ``cluster``
    (:class:`granheat.study.cluster.Cluster`) its ``parallel_cases`` run side by side on
    its ``ranks_per_case`` each, as far as a case's particles keep them busy
    (:func:`granheat.dem.presets.useful_ranks`), and a stationary case after its source.
    With the study's output ``folder``, the runs it holds count with the time they have
    left (:func:`granheat.dem.status.remaining_run_time`: at their own measured rate once
    they have one; ``dem_done`` of them are done)."""
    from granheat.dem.presets import estimate_run_time, estimated_steps, useful_ranks
    from granheat.dem.run import RECIPE
    from granheat.dem.status import measured_rate, remaining_run_time

    n_fits = len(study.particles) * len(study.mpr.temperatures) * len(study.mpr.velocities)
    n_fits *= study.mpr.replicates
    runs, chains = [], {}
    for p, u, name in dem_runs(study):
        run_folder = Path(folder) / "dem" / name if folder is not None else None
        started = run_folder is not None and (run_folder / RECIPE).is_file()
        recipe = dem_recipe(study, p, u)
        forked = u == 0.0 and stop_source(study, p) is not None
        each = 1 if cluster is None else useful_ranks(recipe, cluster.ranks_per_case)
        if started and measured_rate(run_folder):  # at its own rate, on its own ranks
            runs.append(remaining_run_time(run_folder))
        else:
            runs.append((remaining_run_time(run_folder) if started else
                         estimate_run_time(recipe, steps=estimated_steps(recipe,
                                                                         forked=forked)))
                        / each)
        chain = stop_source(study, p) if forked else name  # a fork runs after its source
        chains[chain] = chains.get(chain, 0.0) + runs[-1]
    serial = sum(runs)
    if cluster is not None:
        side = max(1, min(cluster.parallel_cases, len(chains)))
        dem = max(serial / side, max(chains.values(), default=0.0))
    else:
        side = 1 if ranks > 1 else max(1, min(workers, len(runs)))
        dem = serial / ranks if ranks > 1 else max(serial / side, max(runs, default=0.0))
    return {"total": 0.5 * n_fits + dem + 30, "dem": dem, "serial": serial,
            "fits": n_fits, "dem_runs": len(runs), "dem_done": runs.count(0.0),
            "side_by_side": side}


def estimate_text(study, ranks: int = 1, workers: int = 1, folder=None, cluster=None) -> str:
    """The study's estimated run time (:func:`estimate_seconds`), printed before it starts
    or resumes (then the time left)."""
    e = estimate_seconds(study, ranks, workers, folder, cluster)
    if cluster is not None:
        how = (f"{e['side_by_side']} side by side on up to {cluster.ranks_per_case} "
               f"rank{'s' if cluster.ranks_per_case > 1 else ''} each ({cluster.provider})")
        one = "their ranks one after another"
    else:
        how = f"{ranks} ranks each" if ranks > 1 else f"{e['side_by_side']} side by side"
        one = "one rank"
    left = " left" if folder is not None and (Path(folder) / "dem").is_dir() else ""
    done = f", {e['dem_done']} done" if left else ""
    finish = time.strftime("%Y-%m-%d %H:%M %Z", time.localtime(time.time() + e["total"]))
    return (f"estimated run time{left}: {e['total'] / 60:.0f} min ({e['fits']} fits; "
            f"{e['dem_runs']} DEM runs{done}, {e['serial'] / 60:.0f} min on {one}, about "
            f"{e['dem'] / 60:.0f} min with {how}); done about {finish} if run without a "
            "break")


# --------------------------------------------------------------------------- MPR

def step_mpr(run) -> None:
    """Sweeps -> campaign fits (Fig. 2), Fig. 1d / S8 per case, and Fig. S9."""
    from granheat.mpr.campaign import read_manifest, run_campaign, summarise, write_outputs
    from granheat.study.measurements import manifest_text, write_sweeps

    study, folder = run.study, run.folder
    mpr = folder / "mpr"
    sweeps = mpr / "sweeps"
    entries = write_sweeps(study, sweeps)
    manifest = write_text(sweeps / "manifest.toml",
                          manifest_text(entries, "..", run.workers))
    campaign = read_manifest(manifest)
    outcome = run_campaign(campaign, progress=run.progress)
    write_outputs(campaign, outcome)
    summary = summarise(outcome["rows"])
    write_text(mpr / "entries.csv", _csv(entries))
    _fig1d(run, sweeps, entries, summary)
    _figs9(run, summary)


def _fig1d(run, sweeps: Path, entries, summary) -> None:
    from granheat.study.measurements import fitted_values, plot_sweeps_and_fits

    fitted = fitted_values(summary)
    figures = run.folder / "figures"
    rows = []
    for p in run.study.particles:
        for t in run.study.mpr.temperatures:
            ax = plot_sweeps_and_fits(run.study, sweeps, entries, fitted, p, t)
            save_figure(ax.figure, figures / f"fig1d_{p}_{t - 273.15:.0f}C.png")
            for u in run.study.mpr.velocities:
                fit = fitted.get((p, round(t, 3), round(u, 6)), {})
                rows.append({"particles": p, "temperature_K": t, "velocity_m_s": u,
                             "k_eff_fit": fit.get("k_eff", (math.nan,))[0],
                             "d_air_fit_m": fit.get("d_air", (math.nan,))[0]})
    write_text(run.folder / "fig1d.csv", _csv(rows))


def _figs9(run, summary) -> None:
    """Fig. S9 for the first particle type: the sensitivities at the paper's reported k_eff
    and D_air, or at the fitted ones for particles the paper did not measure."""
    from matplotlib.figure import Figure

    from granheat.mpr.presets import PARTICLES, paper_case
    from granheat.mpr.sensitivity import plot_sensitivity, sensitivities
    from granheat.study.measurements import fitted_values

    study = run.study
    p = study.particles[0]
    fitted = fitted_values(summary) if p not in PARTICLES else {}
    u = 0.010 if 0.010 in study.mpr.velocities else max(study.mpr.velocities)
    rows = []
    temps = study.mpr.temperatures
    fig = Figure(figsize=(4.2 * len(temps), 3.6))
    axes = fig.subplots(1, len(temps), squeeze=False)
    freqs = np.geomspace(0.03, 10.0, 16)  # the range of Fig. S9
    for ax, t in zip(axes[0], temps, strict=True):
        fit = fitted.get((p, round(t, 3), round(u, 6)), {})
        case = replace(paper_case(p, t, u, k_eff=fit.get("k_eff", (None,))[0],
                                  d_air=fit.get("d_air", (None,))[0]),
                       frequencies=tuple(freqs))
        sens = sensitivities(case, ("k_eff", "d_air"))
        plot_sensitivity(sens, ax=ax, others=False)
        ax.set_title(f"{p}, {t - 273.15:.0f} °C, U = {u * 1e3:g} mm/s", fontsize=9)
        for i, f in enumerate(sens.frequency):
            rows.append({"particles": p, "temperature_K": t, "velocity_m_s": u,
                         "frequency_Hz": f, "S_k_eff": sens.column("k_eff")[i],
                         "S_d_air": sens.column("d_air")[i]})
    fig.tight_layout()
    save_figure(fig, run.folder / "figures" / "figS9.png")
    write_text(run.folder / "figS9.csv", _csv(rows))


# --------------------------------------------------------------------------- DEM

def prepare_case(recipe, folder: Path, source: Path | None) -> None:
    """Make ``folder`` ready to run (or resume) one DEM case of a study: a folder with a
    state is kept as it is (its run resumes from its checkpoint); otherwise the folder is
    set up anew, from ``recipe`` or, for a stationary case with a ``source`` folder, forked
    from the source's last checkpoint (which must be done). A folder holding a run of
    another recipe (made by an older granheat, or by hand) is refused, not mixed in. The
    folder's lock file (:mod:`granheat.locks`), held by the caller, is kept."""
    from granheat.dem.recipe import load_recipe, recipe_to_data
    from granheat.dem.run import RECIPE, fork_stopped, prepare_run
    from granheat.locks import LOCK

    if (folder / "state.json").exists():
        if recipe_to_data(load_recipe(folder / RECIPE)) != recipe_to_data(recipe):
            raise ConfigError(f"{folder}: holds a DEM run of another recipe than this study's "
                              f"{recipe.name}; move the folder away to run the study's case")
        return
    if folder.exists():
        import shutil

        for left in folder.iterdir():  # a folder without state holds nothing to resume
            if left.is_dir() and not left.is_symlink():
                shutil.rmtree(left)
            elif left.name != LOCK:
                left.unlink()
    if source is None:
        prepare_run(recipe, folder)
    else:
        fork_stopped(source, folder, STOPPED_SAMPLING)


def _dem_case(job) -> str:
    """Run (or resume from its checkpoints) one DEM case (:func:`prepare_case`); returns its
    folder name. A top-level function so that it can run in a worker process. The case's
    folder is locked meanwhile (another process running it is refused,
    :mod:`granheat.locks`)."""
    from granheat.dem.run import resume_run
    from granheat.locks import folder_lock

    recipe, folder, ranks, progress, source = job
    with folder_lock(folder):
        prepare_case(recipe, folder, source)
        resume_run(folder, np=ranks, progress=progress)
    return folder.name


def step_dem(run) -> None:
    """One DEM run per (particles, velocity). The stationary case of each particle type is
    forked from its flowing source once that is done (:func:`stop_source`): one after the
    other, it runs right after its source; with one MPI rank per run and several
    ``workers`` side by side in worker processes (spawned, so each loads its own LAMMPS,
    with a progress bar over the cases), as soon as its source is done."""
    dem = run.folder / "dem"
    jobs, forks = [], []
    for p, u, name in run.dem_cases:
        source = stop_source(run.study, p) if u == 0.0 else None
        job = (dem_recipe(run.study, p, u), dem / name, run.ranks, run.progress,
               None if source is None else dem / source)
        (forks if source is not None else jobs).append(job)
    if run.cluster is not None:
        _on_cluster(run, jobs + forks)
        return
    parallel = min(run.workers, len(jobs)) if run.ranks == 1 else 1
    if parallel <= 1:
        after = {fork[4]: fork for fork in forks}  # source folder -> its stationary case
        for job in jobs:
            _dem_case(job)
            if job[1] in after:
                _dem_case(after[job[1]])
        return
    import multiprocessing
    from concurrent.futures import ProcessPoolExecutor

    from granheat.progress import progress

    context = multiprocessing.get_context("spawn")
    with ProcessPoolExecutor(parallel, mp_context=context) as pool, progress(
            "{task.fields[left]}", enabled=run.progress) as bar:
        failed = _side_by_side(pool, jobs + forks, _CaseWatch(run, bar, len(jobs) + len(forks)))
    if failed:
        raise EngineError(f"{len(failed)} of {len(jobs) + len(forks)} DEM cases did not "
                          "finish (the others did; fix and run the study again to resume): "
                          + "; ".join(f"{f.name}: {m}" for f, m in failed.items()))


def _on_cluster(run, jobs) -> None:
    """The DEM cases as Parsl tasks on ``run.cluster``
    (:class:`granheat.study.cluster.ParslCases`, Parsl's files in ``parsl/``), shown as
    the side-by-side cases are."""
    from granheat.progress import progress
    from granheat.study.cluster import ParslCases, wait_message

    cases = [(job[0], job[1], job[4]) for job in jobs]
    with progress("{task.fields[left]}", enabled=run.progress) as bar:
        watch = _CaseWatch(run, bar, len(cases))
        watch.say(wait_message(run.cluster))
        failed = ParslCases(run.cluster, run.folder / "parsl", WATCH_SECONDS).run(
            cases, watch)
    if failed:
        raise EngineError(f"{len(failed)} of {len(cases)} DEM cases did not finish (the "
                          "others did; fix and run the study again to resume): "
                          + "; ".join(f"{f.name}: {m}" for f, m in failed.items()))


def _side_by_side(pool, jobs, watch) -> dict:
    """Run the DEM jobs in ``pool``, ``watch`` (:class:`_CaseWatch`) showing them; returns
    {folder: why} of the cases that did not finish. A job with a source (a stationary case
    forked from a flowing one, which must be among the jobs) is submitted as soon as its
    source has finished, so that no worker waits for the last flowing case. A case's own
    error (:class:`GranheatError`) stops that case and the fork of it, not the others. A
    worker process that dies (a crash of the engine, memory) breaks the pool: the cases it
    held are reported, the ones not yet started are not run."""
    from concurrent.futures import FIRST_COMPLETED, wait
    from concurrent.futures.process import BrokenProcessPool

    failed: dict = {}
    broken = False
    waiting = [job for job in jobs if job[4] is not None]
    pending = {pool.submit(_dem_case, job[:3] + (False,) + job[4:]): job[1]
               for job in jobs if job[4] is None}
    while pending:
        done, _ = wait(pending, timeout=WATCH_SECONDS, return_when=FIRST_COMPLETED)
        finished = []
        for future in done:
            folder = pending.pop(future)
            try:
                future.result()
            except (GranheatError, BrokenProcessPool) as exc:
                broken |= isinstance(exc, BrokenProcessPool)
                failed[folder] = (str(exc) if isinstance(exc, GranheatError) else
                                  f"its worker process died ({exc}); the run resumes "
                                  "from its last checkpoint")
                watch.finished(folder, f"FAILED: {failed[folder]}")
            else:
                finished.append(folder)
                watch.finished(folder)
        for job in [job for job in waiting if job[4] in finished or job[4] in failed
                    or (broken and not pending)]:
            waiting.remove(job)
            if job[4] in failed or broken:
                failed[job[1]] = (f"not run: its source {job[4].name} failed"
                                  if job[4] in failed else "not run: a worker process died")
                watch.finished(job[1], failed[job[1]])
            else:
                pending[pool.submit(_dem_case, job[:3] + (False,) + job[4:])] = job[1]
        watch.update(pending.values())
    return failed


WATCH_SECONDS = 30.0  # how often the side-by-side DEM step reads its cases' state files


class _CaseWatch:
    """The progress of DEM cases running side by side in worker processes (whose own bars
    are off), read from their run folders: a bar over the cases with the study's estimated
    DEM time left (:func:`estimate_seconds`), and one bar per running case over its steps
    (:func:`granheat.dem.status.steps_left`), named with its phase and frames. A case that
    changes phase or finishes also prints a line, which is what a log file keeps."""

    def __init__(self, run, bar, n_cases: int):
        self.run, self.bar = run, bar
        self.total = bar.add_task("DEM cases", total=n_cases, left=self._left())
        self.cases: dict = {}   # folder -> (task, last phase)

    def say(self, text: str) -> None:
        if self.run.progress:
            self.bar.console.print(text)

    def update(self, folders) -> None:
        from granheat.dem.status import run_status, steps_left

        for folder in folders:
            try:
                st = run_status(folder)
                done, left = steps_left(folder)
            except (ConfigError, OSError):  # not started, or being set up: next time
                continue
            name = f"  {folder.name}: {st['phase']}, frames {st['frames']}/{st['frames_wanted']}"
            if folder not in self.cases:
                self.cases[folder] = (self.bar.add_task(name, total=done + left, left=""), None)
            task, phase = self.cases[folder]
            self.bar.update(task, description=name, completed=done, total=done + left)
            if st["phase"] != phase:
                self.say(f"{time.strftime('%H:%M')} {folder.name}: {st['phase']}, step "
                          f"{done}, frames {st['frames']}/{st['frames_wanted']}; DEM "
                          f"{self._left()}")
                self.cases[folder] = (task, st["phase"])
        self.bar.update(self.total, left=self._left())

    def _left(self) -> str:
        try:
            dem = estimate_seconds(self.run.study, self.run.ranks, self.run.workers,
                                   self.run.folder, self.run.cluster)["dem"]
        except (ConfigError, OSError):  # a case folder being set up: no estimate this time
            return "time left not known yet"
        left = f"{dem / 3600:.1f} h" if dem >= 7200 else f"{dem / 60:.0f} min"
        return f"about {left} left (estimate)"

    def finished(self, folder, outcome: str = "done") -> None:
        if folder in self.cases:
            self.bar.remove_task(self.cases.pop(folder)[0])
        self.bar.advance(self.total)
        self.say(f"{time.strftime('%H:%M')} {folder.name}: {outcome}")


# --------------------------------------------------------------------------- micromechanics

def _stationary_air_gap(run, particles: str) -> tuple[float, float]:
    """D_air(0) [m] from the MPR fits of the stationary bed (mean and spread over
    temperatures), the reference of Fig. 4d."""
    from granheat.study.claims import read_csv

    rows = [r for r in read_csv(run.folder / "mpr" / "summary.csv")
            if r["fit"] == "individual" and r["material"] == particles
            and r["parameter"] == "d_air" and float(r["velocity_m_s"]) == 0.0]
    values = np.array([float(r["mean"]) for r in rows])
    if not len(values):
        return math.nan, math.nan
    return float(values.mean()), float(values.std(ddof=1)) if len(values) > 1 else 0.0


def _analyses(run):
    """The micromechanics of every DEM case (the MSD read at D_p/U wherever the frames
    allow it; the notes say why not elsewhere)."""
    from granheat.materials import material
    from granheat.micromechanics.pipeline import AnalysisOptions, analyze_run

    out = []
    for particles, u, name in run.dem_cases:
        d0, d0_err = _stationary_air_gap(run, particles)
        mat = material(particles)
        folder = run.folder / "dem" / name
        options = AnalysisOptions(density=mat.value("particle_density"),
                                  restitution=mat.value("restitution"),
                                  d_air_stationary=None if math.isnan(d0) else d0,
                                  d_air_stationary_err=0.0 if math.isnan(d0_err) else d0_err)
        out.append((particles, u, analyze_run(folder, options, progress=run.progress)))
    return out


#: The layer columns of micromechanics/layers.csv (each with ``_err``).
LAYER_COLUMNS = ("solid_fraction", "v_fluct_x", "v_fluct_y", "v_fluct_z", "D_yy",
                 "D_yy_isotropic", "P_center", "E_trans", "E_rot", "E_trans_fluct_xy",
                 "E_rot_fluct", "coordination", "particles_per_frame")


def step_micromechanics(run) -> None:
    """Profiles, first-layer values, L_D and the predicted D_air of every DEM run; the
    layers of every layout (layers.csv) and L_D under every reading of Eq. 4
    (readings.csv)."""
    from granheat.micromechanics.layers import LAYOUTS, layer_table
    from granheat.micromechanics.pipeline import write_profiles_csv
    from granheat.micromechanics.plots import save_all
    from granheat.micromechanics.readings import eq4_readings

    results = _analyses(run)
    out = run.folder / "micromechanics"
    analyses = [a for _, _, a in results]
    write_profiles_csv(out / "profiles.csv", analyses)
    rows = [{"particles": p, "U_target_m_s": u, **a.summary()} for p, u, a in results]
    write_text(out / "summary.csv", _csv(rows))
    layers, readings = [], []
    for p, u, a in results:
        base = {"run": a.label, "particles": p, "U_target_m_s": u}
        for name in LAYOUTS:
            layers += [{**base, "layout": name, **row}
                       for row in layer_table(a.profiles, name, LAYER_COLUMNS)]
        prof = a.profiles
        end = float(prof.edges[-1])
        bulk = prof.layer(end - prof.diameter, end)["solid_fraction"][0]
        readings += [{**base, "U_m_s": a.velocity, **r} for r in eq4_readings(
            a.first_layer, bulk, prof.diameter, prof.restitution,
            a.velocity if math.isfinite(a.diffusion_length) else math.nan, a.velocity_err)]
    write_text(out / "layers.csv", _csv(layers))
    write_text(out / "readings.csv", _csv(readings))
    save_all(analyses, out)


# --------------------------------------------------------------------------- conduction

def samples_of(folder: Path, n_frames: int = 3):
    """The near-wall slabs (at each wall) and bulk cubes of Fig. 3a (10 x 8 x 1.3 D_p and
    5 D_p) from the last ``n_frames`` frames of a run, at up to ``SAMPLE_POSITIONS``
    positions spread evenly along its measurement section (the middle 90 % of the particles
    where the run records none) that do not overlap, and (beyond the paper)
    slabs as thick as the MPR probing depth (``mpr_depth``: 10 x 8 x 3 D_p) and, in a
    channel, the ``wall_to_wall`` slab (10 x 8 D_p across the whole gap) of the wall
    resistance. Where the box is smaller than those sizes (the small demo channel) each edge
    is reduced to what fits. Returns a list of (sample, frame, position, wall, packing,
    size)."""
    from collections import deque

    from granheat.micromechanics.pipeline import AnalysisOptions, open_trajectory
    from granheat.micromechanics.samples import (
        CUBE_EDGE_DP,
        MPR_DEPTH_DP,
        SAMPLE_POSITIONS,
        SLAB_SIZE_DP,
        bulk_cube,
        near_wall_slab,
        wall_to_wall_slab,
    )

    traj = open_trajectory(folder, AnalysisOptions())
    frames = deque(enumerate(traj.frames()), maxlen=n_frames)
    g = traj.geometry
    section = (traj.options.window or {}).get(g.flow_axis)
    out = []
    for index, frame in frames:
        d = float(np.mean(2 * frame.radii))
        box = np.asarray(frame.box, float)
        centre = box.mean(axis=0)
        flow = frame.positions[:, g.flow_axis]
        lo, hi = section or (np.quantile(flow, 0.05), np.quantile(flow, 0.95))
        filled = (hi - lo) / d
        lateral = (box[1, g.lateral_axis] - box[0, g.lateral_axis]) / d
        gap = ((g.walls[1][0] - g.walls[0][0]) if len(g.walls) == 2
               else box[1, g.axis] - box[0, g.axis]) / d
        slab_size = (min(SLAB_SIZE_DP[0], 0.8 * filled),
                     min(SLAB_SIZE_DP[1], 0.999 * lateral), SLAB_SIZE_DP[2])
        edge = min(CUBE_EDGE_DP, 0.999 * lateral, 0.8 * gap, 0.8 * filled)
        deep_size = slab_size[:2] + (min(MPR_DEPTH_DP, 0.45 * gap),)
        n_positions = max(1, min(SAMPLE_POSITIONS, int(filled // slab_size[0])))
        for position in range(n_positions):
            centre[g.flow_axis] = lo + (position + 0.5) * (hi - lo) / n_positions
            for sample, dims in (("near_wall", slab_size), ("mpr_depth", deep_size)):
                size = "x".join(f"{v:.3g}" for v in dims)
                for wall in range(len(g.walls)):
                    out.append((sample, index, position, wall,
                                near_wall_slab(frame, g, wall=wall, size_dp=dims,
                                               centre=centre), size))
            middle = np.where(np.arange(3) == g.axis, 0.5 * (g.walls[0][0] + g.walls[-1][0]),
                              centre)
            out.append(("bulk", index, position, -1,
                        bulk_cube(frame, g, edge_dp=edge, centre=middle), f"{edge:.3g}"))
            if len(g.walls) == 2:
                size = f"{slab_size[0]:.3g}x{slab_size[1]:.3g}x{gap:.3g}"
                out.append(("wall_to_wall", index, position, -1,
                            wall_to_wall_slab(frame, g, size_dp=slab_size[:2], centre=centre),
                            size))
    return out


def step_conduction(run) -> None:
    """k_eff of the near-wall slabs (heat flow normal to the wall, as MPR measures; both
    walls) and of the bulk cubes (THW-like) of the last three frames of every DEM run, at
    each temperature, with the particle-scale thermal network, one row per sample
    (``keff.csv``); and the wall resistance R_NW of each wall of the wall-to-wall slabs with
    its air gap D_air = R_NW k_air and the interior k (``wall_resistance.csv``, beyond the
    paper), from a line fitted to the particles more than ``WALL_INTERIOR_DP`` from the
    walls, with the mean conductivity of the first 1.3 D_p that it implies (the paper's
    slab thickness, without a held face at 1.3 D_p). The near-wall slabs of each run's last
    frame are also solved by the network and by the voxel solver in the same continuum
    physics (``voxel_check.csv``, :func:`voxel_check_row`)."""
    from granheat.conduction import effective_conductivity
    from granheat.progress import progress

    rows, walls, views, checks = [], [], [], []
    with progress(enabled=run.progress, transient=True) as bar:
        task = bar.add_task("conduction samples", total=len(run.dem_cases))
        for particles, u, name in run.dem_cases:
            folder = run.folder / "dem" / name
            wall_axis = _wall_axis(folder)
            samples = samples_of(folder)
            last = max(s[1] for s in samples)
            for sample, frame, position, wall, packing, size in samples:
                head = {"run": name, "particles": particles, "U_target_m_s": u,
                        "sample": sample, "frame": frame, "position": position}
                if sample == "near_wall" and frame == last:
                    checks.append(voxel_check_row(packing, wall_axis, {**head, "wall": wall}))
                for t in run.study.conduction.temperatures:
                    if sample == "wall_to_wall":
                        view = (u, run.study.mpr.frequencies) if frame == last else None
                        w, v = _wall_rows(packing, t, wall_axis, particles,
                                          {**head, "size_Dp": size}, view)
                        walls, views = walls + w, views + v
                        continue
                    result = effective_conductivity(packing, t, direction=wall_axis,
                                                    particles=particles)
                    rows.append({**head, "wall": wall, "size_Dp": size,
                                 "temperature_K": t, "k_eff": result.value,
                                 "n_particles": packing.n,
                                 "heat_balance_error": result.heat_balance_error})
            bar.advance(task)
    write_text(run.folder / "conduction" / "keff.csv", _csv(rows))
    if walls:
        write_text(run.folder / "conduction" / "wall_resistance.csv", _csv(walls))
        write_text(run.folder / "conduction" / "mpr_view.csv", _csv(views))
    if checks:
        write_text(run.folder / "conduction" / "voxel_check.csv", _csv(checks))


#: The voxel check's contrast k_s/k_g [-] and grid [voxels per D_p]: the lowest contrast at
#: which the network is meant to hold (docs/conduction.md), where 12 voxels/D is within 1 %
#: of 16/D on these slabs (docs/reproduce.md, ninth session)
VOXEL_CHECK_RATIO = 10.0
VOXEL_CHECK_RESOLUTION = 12


def voxel_check_row(packing, wall_axis: int, head: dict, ratio: float = VOXEL_CHECK_RATIO,
                    resolution: int = VOXEL_CHECK_RESOLUTION) -> dict:
    """A row of voxel_check.csv (``head`` and the results): the Eq. 2 k_eff [W/m/K] of a
    near-wall slab by the network (geometric contacts) and by the voxel solver
    (``resolution`` voxels per D_p), in continuum gas of k_g = 1 W/m/K and solid of
    k_s = ``ratio`` k_g without radiation (:func:`~granheat.conduction.properties.
    continuum_properties`), both with the wall as the hot face and the far face held as a
    plane; and their ratio."""
    from granheat.conduction.network import ThermalNetwork
    from granheat.conduction.properties import continuum_properties
    from granheat.conduction.voxel import VoxelConduction

    props = continuum_properties(ratio, 1.0, float(np.mean(2 * packing.radii)))
    net = ThermalNetwork(props, contact="geometric").compute(packing, wall_axis).result
    vox = VoxelConduction(ratio, 1.0, resolution=resolution).compute(packing, wall_axis).result
    return {**head, "k_s_over_k_g": ratio, "resolution": resolution,
            "k_network": net.value, "k_voxel": vox.value, "ratio": net.value / vox.value}


def _wall_rows(packing, temperature: float, wall_axis: int, particles: str, head: dict,
               mpr_view: tuple | None = None) -> tuple[list[dict], list[dict]]:
    """Rows of wall_resistance.csv for a wall-to-wall slab at ``temperature`` [K], one per
    wall: R_NW, D_air, the interior k and the first 1.3 D_p's conductivity; and with
    ``mpr_view`` = (U [m/s], frequencies [Hz]) the rows of mpr_view.csv: the k_eff and
    D_air that the gap model fits to the sweep of the paper's MPR case with this slab's
    near-wall layers (:mod:`granheat.mpr.layered_bed`), with the bed at rest
    (``seen_at_m_s`` = 0: the structure alone) and, for a flowing run, moving at U (the
    moving layers carry heat where the model's stagnant gap cannot)."""
    from granheat.conduction.wall_resistance import wall_resistance
    from granheat.micromechanics.samples import SLAB_SIZE_DP, WALL_INTERIOR_DP

    lo, hi = sorted(w.position for w in packing.walls)
    d_p = float(np.mean(2 * packing.radii))
    margin = WALL_INTERIOR_DP * d_p
    res = wall_resistance(packing, temperature, wall_axis, particles=particles,
                          interior=(margin, hi - lo - margin))
    layer = res.layer_conductivity(SLAB_SIZE_DP[2] * d_p)
    rows = [{**head, "wall": k, "temperature_K": temperature, "R_NW_m2K_W": r, "R_NW_err": e,
             "D_air_m": d, "D_air_err": e * res.gas_conductivity,
             "k_interior": res.conductivity, "k_interior_err": res.conductivity_error,
             "k_first_1.3Dp": kl, "n_interior": res.n_interior}
            for k, (r, e, d, kl) in enumerate(zip(res.resistance, res.resistance_error,
                                                  res.air_gap, layer, strict=True))]
    if mpr_view is None:
        return rows, []
    from granheat.mpr.layered_bed import seen_by_mpr

    u, frequencies = mpr_view
    view = []
    for seen_at in sorted({0.0, u}):   # the structure alone (at rest), and moving at U
        for k, zone in enumerate(res.profile):
            fit, misfit = seen_by_mpr(zone, res.conductivity, particles, temperature, seen_at,
                                      frequencies)
            view.append({**head, "wall": k, "temperature_K": temperature,
                         "seen_at_m_s": seen_at, "D_air_m": fit["d_air"],
                         "k_eff": fit["k_eff"], "rms_misfit": misfit,
                         "layers": len(zone.conductivity)})
    return rows, view


def group_means(rows: list[dict], column: str, sample: bool = True) -> dict:
    """{(run, particles, U [m/s], T [K], sample): (mean, standard error, n)} of ``column``
    over the rows of keff.csv or wall_resistance.csv (without ``sample``, keys end at T),
    with one value per independent sample (:func:`~granheat.study.claims.independent_samples`)."""
    from granheat.study.claims import independent_samples, mean_and_error

    def key(r):
        head = (r["run"], r["particles"], float(r["U_target_m_s"]), float(r["temperature_K"]))
        return head + ((r["sample"],) if sample else ())

    return {k: (*mean_and_error(v), len(v))
            for k, v in independent_samples(rows, column, key).items()}


def _wall_axis(folder: Path) -> int:
    from granheat.trajectory import read_metadata

    return int(read_metadata(folder / "frames.h5")["wall_axis"])


# --------------------------------------------------------------------------- comparison

def step_comparison(run) -> None:
    """Fig. 3c (k_eff of DEM samples vs the MPR fits, against U) and Fig. 4d (L_D against the
    measured D_air increment)."""
    from matplotlib.figure import Figure

    from granheat.study.claims import read_csv

    study, folder = run.study, run.folder
    mpr = read_csv(folder / "mpr" / "summary.csv")
    keff = read_csv(folder / "conduction" / "keff.csv")
    dem = read_csv(folder / "micromechanics" / "summary.csv")
    t_ref = min(study.conduction.temperatures)
    packing_gap = _wall_gap_figure(run, mpr, t_ref)

    # Fig. 3c, and (beyond the paper) the bed at rest against T
    means = {**group_means(keff, "k_eff"),
             **_extra_means(folder / "conduction" / "wall_resistance.csv", "k_first_1.3Dp",
                            "first_1.3Dp"),
             **_extra_means(folder / "conduction" / "mpr_view.csv", "k_eff", "mpr_view",
                            at_rest=True)}
    _keff_figure(run, mpr, means, "fig3c", "U")
    _keff_figure(run, mpr, means, "keff_T", "T")

    # Fig. 4d
    rows = []
    for p in study.particles:
        d = {}
        for r in mpr:
            if r["fit"] == "individual" and r["material"] == p and r["parameter"] == "d_air":
                d.setdefault(float(r["velocity_m_s"]), []).append(float(r["mean"]))
        if 0.0 not in d:
            continue
        d0, e0 = _mean_se(d[0.0])
        g0 = packing_gap.get((p, 0.0), (math.nan, math.nan))
        for r in dem:
            u = float(r["U_target_m_s"])
            if r["particles"] == p and u > 0 and u in d:
                g = packing_gap.get((p, u), (math.nan, math.nan))
                du, eu = _mean_se(d[u])
                rows.append({"particles": p, "U_m_s": u, "L_D_m": _num(r["L_D_m"]),
                             "dD_air_packing_m": g[0] - g0[0],
                             "dD_air_packing_m_err": math.hypot(g[1], g0[1]),
                             "L_D_m_err": _num(r["L_D_m_err"]),
                             "L_D_msd_m": _num(r["L_D_msd_m"]),
                             "L_D_msd_m_err": _num(r["L_D_msd_m_err"]),
                             "dD_air_m": du - d0, "dD_air_m_err": math.hypot(eu, e0),
                             "notes": r.get("notes", "")})
    band = _reading_band(folder / "micromechanics" / "readings.csv")
    fig = Figure(figsize=(5, 4.8))
    ax = fig.subplots()
    for i, p in enumerate(study.particles):
        pts = [r for r in rows if r["particles"] == p]
        colour = f"C{i}"
        if p in band:
            bu, lo, hi = band[p]
            label = f"{p}: L_D, the readings of Eq. 4"
            if len(bu) > 1:
                ax.fill_between(bu * 1e3, lo * 1e6, hi * 1e6, color=colour, alpha=0.15, lw=0,
                                label=label)
            else:  # one flowing velocity: the range as a bar of its own
                ax.bar(bu * 1e3, (hi - lo) * 1e6, bottom=lo * 1e6, width=0.1 * bu[0] * 1e3,
                       color=colour, alpha=0.15, lw=0, label=label)
        if pts:
            u = np.array([r["U_m_s"] for r in pts]) * 1e3
            ax.errorbar(u, [r["L_D_m"] * 1e6 for r in pts],
                        yerr=[np.nan_to_num(r["L_D_m_err"]) * 1e6 for r in pts], fmt="o-",
                        color=colour, capsize=2, label=f"{p}: L_D (DEM, Eq. 6)")
            ax.errorbar(u, [r["L_D_msd_m"] * 1e6 for r in pts],
                        yerr=[np.nan_to_num(r["L_D_msd_m_err"]) * 1e6 for r in pts],
                        fmt="D:", color=colour, capsize=2, mfc="none",
                        label=f"{p}: L_D with the MSD's D_yy at D_p/U (DEM)")
            ax.errorbar(u, [r["dD_air_m"] * 1e6 for r in pts],
                        yerr=[np.nan_to_num(r["dD_air_m_err"]) * 1e6 for r in pts], fmt="s--",
                        color=colour, capsize=2, label=f"{p}: ΔD_air (MPR)")
            ax.errorbar(u, [r["dD_air_packing_m"] * 1e6 for r in pts],
                        yerr=[np.nan_to_num(r["dD_air_packing_m_err"]) * 1e6 for r in pts],
                        fmt="v-.", color=colour, capsize=2, mfc="none",
                        label=f"{p}: ΔD_air of the packing's wall resistance (DEM)")
    ratio = _cross_particle_text(rows)
    if ratio:
        ax.set_title(ratio, fontsize=7)
    ax.set_xlabel("U (mm/s)")
    ax.set_ylabel("length (µm)")
    span_from_zero(ax, [r["U_m_s"] * 1e3 for r in rows]
                   + [u * 1e3 for bu, _, _ in band.values() for u in bu])
    if rows or band:
        ax.legend(fontsize=6, frameon=False, loc="upper center", bbox_to_anchor=(0.5, -0.2))
    fig.tight_layout()
    save_figure(fig, folder / "figures" / "fig4d.png")
    write_text(folder / "fig4d.csv", _csv(rows, ["particles", "U_m_s", "L_D_m", "L_D_m_err",
                                                 "L_D_msd_m", "L_D_msd_m_err", "dD_air_m",
                                                 "dD_air_m_err", "dD_air_packing_m",
                                                 "dD_air_packing_m_err", "notes"]))


def _mean_se(values) -> tuple[float, float]:
    """Mean and standard error of replicate fits (0 for a single one)."""
    v = np.asarray(values, float)
    return float(v.mean()), float(v.std(ddof=1) / math.sqrt(v.size)) if v.size > 1 else 0.0


def _reading_band(path: Path) -> dict:
    """{particles: (U [m/s], lowest L_D [m], highest L_D [m])} over the readings of Eq. 4
    in readings.csv, per flowing velocity (the band of Fig. 4d)."""
    from granheat.study.claims import read_csv

    if not path.exists():
        return {}
    by: dict = {}
    for r in read_csv(path):
        L = _num(r["L_D_m"])
        if math.isfinite(L) and float(r["U_target_m_s"]) > 0:
            by.setdefault(r["particles"], {}).setdefault(float(r["U_target_m_s"]), []).append(L)
    return {p: (np.array(sorted(v)), np.array([min(v[u]) for u in sorted(v)]),
                np.array([max(v[u]) for u in sorted(v)])) for p, v in by.items()}


def _cross_particle_text(rows: list[dict]) -> str:
    """The title of Fig. 4d: L_D and ΔD_air of one particle type over another's at each
    common velocity (the cross-particle claim)."""
    by = {(r["particles"], r["U_m_s"]): r for r in rows}
    parts = []
    for u in sorted({u for _, u in by}):
        types = sorted(p for p, uu in by if uu == u)
        for b in types[1:]:
            ra, rb = by[(types[0], u)], by[(b, u)]
            parts.append(f"{u * 1e3:g} mm/s: L_D {types[0]}/{b} = "
                         f"{ra['L_D_m'] / rb['L_D_m']:.2f}, ΔD_air "
                         f"{ra['dD_air_m'] / rb['dD_air_m']:.2f}")
    return "; ".join(parts)


#: The series of the k_eff(T) figure: (sample of the means, marker, colour), as in Fig. 3c.
SERIES = (("bulk", "s-", "C0"), ("near_wall", "o-", "C1"), ("mpr_depth", "D-", "C2"),
          ("first_1.3Dp", "v:", "C3"), ("mpr_view", "P--", "C5"))


def _keff_figure(run, mpr: list[dict], means: dict, name: str, against: str) -> None:
    """k_eff of the DEM samples (``means``: group means keyed (run, particles, U, T,
    sample)) beside the MPR fits, one panel per particle type: against U at the lowest
    conduction temperature (``against`` "U": Fig. 3c) or, beyond the paper, the bed at
    rest against T ("T"). Writes ``figures/NAME.png`` and ``NAME.csv``."""
    from matplotlib.figure import Figure

    study = run.study
    t_ref = min(study.conduction.temperatures)
    if against == "U":
        column, shown = "U_m_s", lambda x: x * 1e3

        def at(u, t):
            return u if math.isclose(t, t_ref) else None
    else:
        column, shown = "temperature_K", lambda x: x - 273.15

        def at(u, t):
            return t if u == 0.0 else None
    rows = []
    fig = Figure(figsize=(5 * len(study.particles), 4.6))
    axes = fig.subplots(1, len(study.particles), squeeze=False)
    for ax, p in zip(axes[0], study.particles, strict=True):
        series = [(f"DEM {sample}", f"DEM + network, {sample}", marker, color,
                   sorted((x, m, e) for (_, pp, u, t, smp), (m, e, _) in means.items()
                          if pp == p and smp == sample and (x := at(u, t)) is not None))
                  for sample, marker, color in SERIES]
        fits = sorted((x, float(r["mean"]), _num(r["std"])) for r in mpr
                      if r["fit"] == "individual" and r["material"] == p
                      and r["parameter"] == "k_eff"
                      and (x := at(float(r["velocity_m_s"]), float(r["temperature_K"])))
                      is not None)
        drawn = []
        for source, label, marker, color, pts in series + [("MPR fit", "MPR fit", "^-", "C4",
                                                            fits)]:
            rows += [{"particles": p, "source": source, column: x, "k_eff": k,
                      "k_eff_std": e} for x, k, e in pts]
            drawn += [shown(x) for x, _, _ in pts]
            if pts:
                x, k, e = np.array(pts).T
                ax.errorbar(shown(x), k, yerr=np.nan_to_num(e), fmt=marker, color=color,
                            capsize=2, label=label)
        if against == "U":
            _velocity_panel(ax, r"$k_{eff}$ (W/m/K)", p, t_ref)
        else:
            _panel(ax, "T (°C)", r"$k_{eff}$ (W/m/K)", f"{p}, bed at rest")
        span_from_zero(ax, drawn)
    _save_figure_and_table(fig, run.folder, name, rows,
                           ["particles", "source", column, "k_eff", "k_eff_std"])


def _extra_means(path: Path, column: str, sample: str, at_rest: bool = False) -> dict:
    """:func:`group_means` of ``column`` of a per-wall table (wall_resistance.csv,
    mpr_view.csv), keyed like keff.csv's with the name ``sample``; {} without the file.
    ``at_rest``: only the rows of mpr_view.csv that see the structure alone."""
    from granheat.study.claims import read_csv

    if not path.exists():
        return {}
    rows = read_csv(path)
    if at_rest:
        rows = [r for r in rows if float(r["seen_at_m_s"]) == 0.0]
    return {k + (sample,): v for k, v in group_means(rows, column, sample=False).items()}


def _wall_gap_figure(run, mpr: list[dict], t_ref: float) -> dict:
    """The air gap of the packings' wall resistance (D_air = R_NW k_air, mean over walls
    and frames) against U at ``t_ref`` [K], beside the MPR fits (beyond the paper):
    ``figures/wall_gap.png`` and ``wall_gap.csv``. Returns {(particles, U [m/s]): (mean
    [m], standard error [m])}."""
    from matplotlib.figure import Figure

    study, folder = run.study, run.folder
    means = {**_extra_means(folder / "conduction" / "wall_resistance.csv", "D_air_m",
                            "DEM packing"),
             **_extra_means(folder / "conduction" / "mpr_view.csv", "D_air_m",
                            "DEM through the MPR model", at_rest=True)}
    at_t = {(p, u, source): (m, e) for (_, p, u, t, source), (m, e, _) in means.items()
            if math.isclose(t, t_ref)}
    out = {(p, u): v for (p, u, source), v in at_t.items() if source == "DEM packing"}
    rows = [{"particles": p, "source": source, "U_m_s": u, "D_air_m": m, "D_air_std": e}
            for (p, u, source), (m, e) in sorted(at_t.items())]
    rows += [{"particles": r["material"], "source": "MPR fit",
              "U_m_s": float(r["velocity_m_s"]), "D_air_m": float(r["mean"]),
              "D_air_std": _num(r["std"])} for r in mpr
             if r["fit"] == "individual" and r["parameter"] == "d_air"
             and math.isclose(float(r["temperature_K"]), t_ref)]
    fig = Figure(figsize=(5 * len(study.particles), 4.6))
    axes = fig.subplots(1, len(study.particles), squeeze=False)
    for ax, p in zip(axes[0], study.particles, strict=True):
        for source, marker, color in (("DEM packing", "v-", "C0"), ("MPR fit", "^-", "C1"),
                                      ("DEM through the MPR model", "P--", "C5")):
            pts = sorted((r["U_m_s"], r["D_air_m"], r["D_air_std"]) for r in rows
                         if r["particles"] == p and r["source"] == source)
            if pts:
                u, d, e = np.array(pts).T
                ax.errorbar(u * 1e3, d * 1e6, yerr=np.nan_to_num(e) * 1e6, fmt=marker,
                            color=color, capsize=2,
                            label={"DEM packing": "R_NW k_air of the DEM packing"}.get(
                                source, source))
        span_from_zero(ax, [r["U_m_s"] * 1e3 for r in rows if r["particles"] == p])
        _velocity_panel(ax, r"$D_{air}$ (µm)", p, t_ref)
    _save_figure_and_table(fig, folder, "wall_gap", rows,
                           ["particles", "source", "U_m_s", "D_air_m", "D_air_std"])
    return out


def _velocity_panel(ax, ylabel: str, particles: str, t_ref: float) -> None:
    """Axis labels, title and legend of a panel against U, for ``particles`` at ``t_ref``."""
    _panel(ax, "U (mm/s)", ylabel, f"{particles}, {t_ref - 273.15:.0f} °C")


def _panel(ax, xlabel: str, ylabel: str, title: str) -> None:
    """Axis labels, title and legend of a comparison panel."""
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.set_title(title, fontsize=9)
    # below the axes: with six series on a panel no corner inside it is free
    ax.legend(fontsize=7, frameon=False, loc="upper center", bbox_to_anchor=(0.5, -0.18),
              ncol=2)


def _save_figure_and_table(fig, folder: Path, name: str, rows, columns) -> None:
    """figures/NAME.png and the data behind it, NAME.csv."""
    fig.tight_layout()
    save_figure(fig, folder / "figures" / f"{name}.png")
    write_text(folder / f"{name}.csv", _csv(rows, columns))


def _num(text) -> float:
    try:
        return float(text)
    except (TypeError, ValueError):
        return math.nan


# --------------------------------------------------------------------------- report

FIGURES = (
    ("fig2", "Fig. 2: fitted k_eff and D_air vs velocity", "mpr/fig2.png", "mpr/summary.csv",
     "Mean and spread over replicates, one line per temperature."),
    ("figS9", "Fig. S9: sensitivity of |θ_s| to k_eff and D_air", "figures/figS9.png",
     "figS9.csv", "Eq. S9 with a 1 % step, central differences."),
    ("fig3c", "Fig. 3c: k_eff of DEM samples vs the MPR fits", "figures/fig3c.png",
     "fig3c.csv", "Network model on the bulk cube and near-wall slab of each run; the "
     "first 1.3 D_p from the wall-to-wall slab's wall jump and interior k (triangles, beyond "
     "the paper)."),
    ("fig4d", "Fig. 4d: diffusion length L_D vs the measured D_air increment",
     "figures/fig4d.png", "fig4d.csv", "L_D from Eq. 6 with the corrected Eq. 4 (circles) "
     "and with the D_yy of the first layer's mean-square displacement (diamonds); the "
     "increment of the packing's own wall resistance as an air gap (triangles)."),
    ("keff_T", "Beyond the paper: k_eff of the bed at rest vs temperature",
     "figures/keff_T.png", "keff_T.csv", "The MPR fits at U = 0 beside the stationary DEM "
     "run's samples (network model) and its structure seen through the MPR model (crosses)."),
    ("wall_gap", "Beyond the paper: D_air of the DEM packings' wall resistance vs the MPR fits",
     "figures/wall_gap.png", "wall_gap.csv", "D_air = R_NW k_air, R_NW the temperature jump "
     "at each wall of a wall-to-wall slab (network model) per unit heat flux."),
)


def _micromechanics_figures(folder: Path):
    names = {"solid_fraction": "Fig. 3d: solid fraction across the channel",
             "coordination": "Fig. 3e: coordination number",
             "fluctuation_diffusivity": "Fig. 4a-b: v'_y and D_yy profiles",
             "first_layer_diffusivity": "Fig. 4c: first-layer D_yy vs velocity",
             "p_center": "Fig. 5: P_center", "velocity": "Fig. S5: velocity profiles",
             "kinetic_energy": "Fig. S11: translational and rotational kinetic energy "
                               "(a-b); their fluctuating parts, translational in the x-y "
                               "plane (c-d, beyond the paper)",
             "air_gap": "Predicted D_air(U) = D_air(0) + L_D"}
    out = []
    for png in sorted((folder / "micromechanics").glob("*.png")):
        title = next((v for k, v in names.items() if k in png.stem), png.stem)
        out.append((png.stem, title, f"micromechanics/{png.name}",
                    "micromechanics/profiles.csv", ""))
    return out


#: The run-time row of the DEM cases' own wall time, summed over the sessions that ran them.
DEM_TOTAL = "dem cases, all sessions (one rank each; sum)"
DEM_TIMES = "dem_run_times.csv"


def _dem_run_times(run) -> float:
    """Write dem_run_times.csv, one row per DEM case of the report: its phase, steps, the
    wall time [s] its state.json has counted over every session that ran it (a resumed
    study's dem step only times its last session) and the steps that count covers (the
    runs started before the count existed cover fewer than all). Returns the sum [s]."""
    from granheat.dem.status import run_status

    rows = []
    for _, _, name in run.dem_cases:
        folder = run.folder / "dem" / name
        if not folder.is_dir():
            continue
        st = run_status(folder)
        seconds, counted = st["wall_seconds"], st["wall_steps"]
        rows.append({"case": name, "phase": st["phase"], "steps": st["step"],
                     "counted_steps": counted, "wall_s": seconds,
                     "steps_per_s": counted / seconds if seconds > 0 else math.nan,
                     "forked_from": Path(st["forked_from"]).name if st["forked_from"] else ""})
    if rows:
        write_text(run.folder / DEM_TIMES, _csv(rows, list(rows[0])))
    return math.fsum(r["wall_s"] for r in rows)


def step_report(run) -> None:
    """claims.csv and the self-contained report.html."""
    from granheat.study.claims import all_claims, conclusions
    from granheat.study.report import Figure, ReportContent, write_report

    folder = run.folder
    claims = all_claims(folder)
    write_text(folder / "claims.csv", _csv([c.__dict__ for c in claims],
                                           ["key", "claim", "found", "verdict", "source",
                                            "rule", "alternatives"]))
    mpr = run.study.mpr
    synthetic = len(mpr.sweeps) < (len(run.study.particles) * len(mpr.temperatures)
                                   * len(mpr.velocities))
    figures = []
    for p in run.study.particles:
        for t in run.study.mpr.temperatures:
            name = f"fig1d_{p}_{t - 273.15:.0f}C"
            figures.append(Figure(name, f"Fig. 1d / S8: {p} at {t - 273.15:.0f} °C",
                                  f"figures/{name}.png", "fig1d.csv",
                                  "Sweeps (points; synthetic unless the study names "
                                  "measured files, see the title) and fitted model (lines)."))
    for spec in FIGURES[:2] + tuple(_micromechanics_figures(folder)) + FIGURES[2:]:
        figures.append(Figure(*spec))
    figures = [f for f in figures if (folder / f.png).exists()]
    timings = dict(run.timings)
    dem_seconds = _dem_run_times(run)
    if dem_seconds:
        timings[DEM_TOTAL] = dem_seconds
    title = f"granheat study: {run.study.name}" + (" (INTERIM)" if run.interim_note else "")
    content = ReportContent(
        title=title, inputs=run.inputs_text, figures=figures,
        claims=claims, conclusions=conclusions(claims, synthetic),
        tables=[("MPR fits (summary over replicates)", "mpr/summary.csv"),
                ("DEM runs: first-layer values, L_D, D_air, coordination",
                 "micromechanics/summary.csv"),
                ("k_eff of DEM samples", "conduction/keff.csv"),
                ("Wall resistance of DEM samples", "conduction/wall_resistance.csv"),
                ("DEM samples seen through the MPR model", "conduction/mpr_view.csv"),
                ("Near-wall slabs, network against the voxel solution",
                 "conduction/voxel_check.csv"),
                ("Fig. 4d data", "fig4d.csv"),
                ("Layers of every layout (the claims use 'paper')",
                 "micromechanics/layers.csv"),
                ("L_D under every reading of Eq. 4", "micromechanics/readings.csv"),
                ("DEM run times, summed over every session that ran them", DEM_TIMES)],
        timings=timings,
        notes=["MPR sweeps are SYNTHETIC unless the study names measured files: the forward "
               "model with the paper's reported k_eff and D_air (for the study's own "
               "particles, its [mpr.expected] values) plus the stated noise (see "
               "mpr/sweeps/*.csv metadata). Verdicts on the MPR claims of synthetic sweeps "
               "therefore test that the inverse analysis recovers those values, not the "
               "physics.",
               "Every verdict is computed from the CSV file linked beside it."]
        + ([run.interim_note] if run.interim_note else []))
    content.tables = [(t, c) for t, c in content.tables if (folder / c).exists()]
    write_report(content, folder)
