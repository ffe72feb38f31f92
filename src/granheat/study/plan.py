"""The plan of a study's DEM cases: which runs, their recipes, and the time they take."""

import time
from dataclasses import replace
from functools import lru_cache
from pathlib import Path
from typing import NamedTuple


def _case_name(particles: str, velocity: float) -> str:
    return f"{particles}_{velocity * 1e3:g}mm_s"


class DemCase(NamedTuple):
    """One DEM case of a study.

    Attributes
    ----------
    particles : str
        The particle material's name.
    velocity : float
        The target velocity [m/s]; 0 for the stationary bed.
    name : str
        The case's run folder name under the study's ``dem/``.
    """

    particles: str
    velocity: float
    name: str


def dem_runs(study) -> list[DemCase]:
    """The DEM cases of the study.

    Parameters
    ----------
    study : Study
        The study.

    Returns
    -------
    list of DemCase
        Every particle type at every DEM velocity.
    """
    return [DemCase(p, u, _case_name(p, u)) for p in study.particles
            for u in study.dem.velocities]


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


@lru_cache(maxsize=16)
def _channel_recipe(preset: str, changes: tuple):
    """The channel of a study, its ``preset`` family with the [dem.channel] ``changes``
    (:func:`granheat.study.config.channel_data`), read once per process; each case's recipe
    is made from it (:func:`dem_recipe`)."""
    from granheat.dem.recipe import recipe_from_dict
    from granheat.study.config import channel_data

    return recipe_from_dict(channel_data(preset, changes), name="study channel")


def dem_recipe(study, particles: str, velocity: float):
    """The DEM recipe of one study run: the study's channel
    (:func:`granheat.study.config.channel_data`: the ``demo`` or ``paper`` preset with its
    [dem.channel] changes) with these particles (:meth:`Particles.of_material
    <granheat.dem.recipe.Particles.of_material>`; the wall's contact values that
    [dem.channel] does not set are theirs) at ``velocity`` [m/s]. For U = 0 it is the same
    channel stopped once its flow is steady at the study's slowest DEM velocity
    (:func:`granheat.dem.recipe.stopped_channel`, sampled as :data:`STOPPED_SAMPLING`): a
    stationary bed with the packing history of the flow, so that the flowing and the
    stationary cases differ only in the flow (a bed poured from the fill lattice is looser,
    docs/reproduce.md)."""
    from granheat.dem.recipe import Particles, Wall, stopped_channel

    channel = _channel_recipe(study.dem.preset, study.dem.channel)
    own = Particles.of_material(particles)
    wall_set = dict(dict(study.dem.channel).get("wall", ()))
    wall = Wall.of_material(channel.wall.material, own,
                            **{key: getattr(channel.wall, key) for key in wall_set
                               if key != "material"})
    name = f"{study.dem.preset}-{particles}-{velocity * 1e3:g}mm_s"
    flow_velocity = (velocity or _stop_velocity(study)) or channel.flow.velocity
    recipe = replace(channel, particles=own, wall=wall, name=name,
                     flow=replace(channel.flow, velocity=flow_velocity))
    return stopped_channel(recipe, STOPPED_SAMPLING) if velocity == 0.0 else recipe


def estimate_seconds(study, ranks: int = 1, workers: int = 1, folder=None,
                     cluster=None) -> dict:
    """Estimated wall time [s] of a study: ``total``, the DEM part ``dem`` and its one-rank
    ``serial`` sum, and ``fits``. The DEM runs go one after another on ``ranks`` MPI ranks
    each (ideal scaling), or with one rank each ``workers`` of them side by side, as
    :func:`granheat.dem.run_batch` runs them (the stationary case only from where its
    flowing source stops, :func:`stop_source`); a fit takes about 0.5 s. On a ``cluster``
    (:class:`granheat.study.cluster.Cluster`) its ``parallel_cases`` run side by side on
    its ``ranks_per_case`` each, as far as a case's particles keep them busy
    (:func:`granheat.dem.presets.useful_ranks`), and a stationary case after its source.
    With the study's output ``folder``, the runs it holds count with the time they have
    left (:func:`granheat.dem.status.remaining_run_time`: at their own measured rate once
    they have one; ``dem_done`` of them are done)."""
    from granheat.dem.folder import RECIPE
    from granheat.dem.presets import estimate_run_time, estimated_steps, useful_ranks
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

