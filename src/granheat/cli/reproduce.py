"""``granheat reproduce``: the paper's whole study, or yours, in one command."""

import logging
from pathlib import Path

import typer

log = logging.getLogger(__name__)


def reproduce(
    study_file: Path = typer.Argument(None, help="Study TOML (or use --preset)."),
    preset: str = typer.Option(None, help="Built-in study: 'paper' or 'quick'."),
    quick: bool = typer.Option(False, "--quick", help="Run the reduced version of the study "
                                                      "(one particle type, small DEM)."),
    out: Path = typer.Option(..., "--out", help="Output folder (re-running resumes)."),
    workers: int = typer.Option(2, min=1, max=256, help="Parallel processes for the fits."),
    np_ranks: int = typer.Option(1, "--np", min=1, max=4096,
                                 help="MPI ranks for each DEM run."),
    interim: bool = typer.Option(False, "--interim", help="Report on the DEM cases finished "
                                 "so far into OUT/interim/ (the study may be running)."),
    status: bool = typer.Option(False, "--status", help="Print where the study in OUT stands "
                                "(steps, time left, each DEM case) and run nothing."),
    executor: str = typer.Option("local", help="Where the DEM cases run: 'local' (worker "
                                 "processes here) or 'parsl' (Parsl tasks, --config)."),
    config: Path = typer.Option(None, "--config", help="CLUSTER.toml of --executor parsl "
                                "(docs/examples/cluster/)."),
):
    """Run a study end to end and write report.html plus the CSV behind every figure."""
    from granheat.errors import ConfigError
    from granheat.inputs import read_text
    from granheat.outputs import check_folder
    from granheat.study.config import preset_study, quick_version, read_study
    from granheat.study.runner import StudyRun

    check_folder(out)
    if (study_file is None) == (preset is None):
        raise ConfigError("give a STUDY file or --preset"
                          + (", not both" if study_file is not None else ""))
    if preset is not None:
        study = preset_study(preset)
        text = f"preset {preset}\n"
    else:
        study = read_study(study_file)
        text = read_text(study_file, ConfigError)
    if quick:
        study = quick_version(study)
        text += "\n(--quick: reduced version)\n"
    if interim and status:
        raise ConfigError("give --interim or --status, not both")
    cluster = _cluster(executor, config, runs=not (status or interim))
    if cluster is not None and np_ranks != 1:
        raise ConfigError("--np: with --executor parsl each DEM case runs on the cluster "
                          "file's ranks_per_case")
    run = StudyRun(study, out, workers=workers, ranks=np_ranks, inputs_text=text,
                   cluster=cluster)
    if status:
        run.status(log=typer.echo)
        return
    if interim:
        folder = run.interim(log=typer.echo)
        typer.echo(f"interim report: {folder / 'report.html'}")
        return
    run.run(log=log.info)
    typer.echo(f"report: {out / 'report.html'} ({run.total_seconds:.0f} s)")


def _cluster(executor: str, config: Path | None, runs: bool):
    """The :class:`granheat.study.cluster.Cluster` of ``--executor parsl --config FILE``, or
    None for the local executor. Parsl must be installed where the study ``runs``, not
    where ``--status`` or ``--interim`` read its folders."""
    from granheat.errors import ConfigError

    if executor not in ("local", "parsl"):
        raise ConfigError(f"--executor: expected 'local' or 'parsl', got {executor!r}")
    if executor == "local":
        if config is not None:
            raise ConfigError("--config applies to --executor parsl only")
        return None
    if config is None:
        raise ConfigError("--executor parsl needs --config CLUSTER.toml "
                          "(examples in docs/examples/cluster/)")
    from granheat.study.cluster import parsl_missing, read_cluster

    cluster = read_cluster(config)
    if not runs:
        return cluster
    try:
        import parsl  # noqa: F401
    except ImportError:
        raise parsl_missing() from None
    return cluster
