"""The DEM step: one run folder per case, ``dem/<particles>_<U>mm_s/`` (``frames.h5``);
with ``--executor parsl``, ``parsl/``: Parsl's run information and each case's output."""

from granheat.dem.batch import WATCH_SECONDS, CaseWatch, DemJob, raise_failed, run_batch
from granheat.study.plan import STOPPED_SAMPLING, dem_recipe, estimate_seconds, stop_source
from granheat.study.steps.context import StepContext


def jobs(ctx: StepContext) -> list[DemJob]:
    """The study's DEM cases as jobs, the sources before the cases forked from them: the
    stationary case of each particle type is forked from its flowing source
    (:func:`stop_source`) and sampled as a bed at rest (:data:`STOPPED_SAMPLING`)."""
    dem = ctx.folder / "dem"
    out = []
    for p, u, name in ctx.dem_cases:
        source = stop_source(ctx.study, p) if u == 0.0 else None
        out.append(DemJob(dem_recipe(ctx.study, p, u), dem / name,
                          None if source is None else dem / source,
                          None if source is None else STOPPED_SAMPLING, ctx.ranks))
    return sorted(out, key=lambda job: job.source is not None)


def time_left(ctx: StepContext) -> float:
    """The study's estimated DEM time left [s] (:func:`estimate_seconds` with its folder)."""
    return estimate_seconds(ctx.study, ctx.ranks, ctx.workers, ctx.folder, ctx.cluster)["dem"]


def run(ctx: StepContext) -> None:
    """One DEM run per (particles, velocity) (:func:`granheat.dem.run_batch`): one
    after the other, or with one MPI rank per run ``ctx.workers`` side by side, the bar over
    the cases showing the study's estimated DEM time left; the stationary case of each
    particle type after its flowing source. With ``ctx.cluster``, as Parsl tasks there."""
    if ctx.cluster is not None:
        _on_cluster(ctx, jobs(ctx))
        return
    run_batch(jobs(ctx), workers=ctx.workers, progress=ctx.progress,
              time_left=lambda: time_left(ctx))


def _on_cluster(ctx: StepContext, cases: list[DemJob]) -> None:
    """The DEM cases as Parsl tasks on ``ctx.cluster``
    (:class:`granheat.study.cluster.ParslCases`, Parsl's files in ``parsl/``), shown as
    the side-by-side cases are."""
    from granheat.progress import progress
    from granheat.study.cluster import ParslCases, wait_message

    with progress("{task.fields[left]}", enabled=ctx.progress) as bar:
        watch = CaseWatch(bar, len(cases), lambda: time_left(ctx), show=ctx.progress)
        watch.say(wait_message(ctx.cluster))
        failed = ParslCases(ctx.cluster, ctx.folder / "parsl", WATCH_SECONDS).run(
            cases, watch)
    raise_failed(failed, len(cases))
