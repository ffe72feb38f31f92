"""``granheat dem ...``: DEM of stationary beds and channel flows on LAMMPS."""

import logging
import sys
from pathlib import Path

import typer

from granheat.bounds import DEM_TIME, argument

log = logging.getLogger(__name__)

#: the most MPI ranks a run may ask for
MAX_RANKS = 4096

app = typer.Typer(help="DEM on LAMMPS: recipes, runs with checkpoints, resume, export.",
                  no_args_is_help=True)


def _recipe(source: str, velocity: str | None):
    from granheat.dem.presets import PRESETS, preset
    from granheat.dem.recipe import load_recipe

    if source in PRESETS:
        u = (argument(velocity, "m/s", "--velocity", positive=True) if velocity is not None
             else None)
        return preset(source, u)
    if velocity is not None:
        from granheat.errors import ConfigError

        raise ConfigError("--velocity applies to presets only; edit flow.velocity in the file")
    return load_recipe(source)


def _duration(seconds: float) -> str:
    """``seconds`` [s] in seconds below two minutes, minutes below two hours, else hours."""
    if seconds < 120:
        return f"{seconds:.0f} s"
    return f"{seconds / 60:.0f} min" if seconds < 7200 else f"{seconds / 3600:.1f} h"


def _finished(folder: Path) -> None:
    """Print the trajectory's path, and log LAMMPS's citation reminder."""
    from granheat.dem.folder import FRAMES
    from granheat.dem.run import citation_reminder

    log.info(citation_reminder(folder))
    typer.echo(str(folder / FRAMES))


@app.command("run")
def run_command(
    recipe: str = typer.Argument(..., help="Recipe TOML file or preset name (demo, "
                                           "paper-hsp-40-70, paper-cp-40-100, bed-hsp-40-70)."),
    out: Path = typer.Option(..., "--out", help="New run folder."),
    np_ranks: int = typer.Option(1, "--np", min=1, max=MAX_RANKS,
                                  help="MPI ranks (mpirun -np N)."),
    velocity: str = typer.Option(None, help="Target velocity of a channel preset, "
                                            "e.g. '5 mm/s'."),
):
    """Run RECIPE into a new folder OUT (frames.h5, checkpoints, state.json).

    OUT is locked while the run goes on: a second process on it is refused."""
    from granheat.dem.presets import estimate_run_time
    from granheat.dem.run import prepare_run, resume_run
    from granheat.locks import folder_lock
    from granheat.outputs import check_folder

    check_folder(out)
    r = _recipe(recipe, velocity)
    with folder_lock(out):
        folder = prepare_run(r, out)
        estimate = estimate_run_time(r, ranks=np_ranks)
        log.info(f"dem: {r.name}: estimated run time {_duration(estimate)} on {np_ranks} "
                 "rank(s) at the assumed rate (docs/performance.md); once it runs, the ETA "
                 "of its progress is at its own rate")
        resume_run(folder, np=np_ranks)
    _finished(folder)


@app.command("resume")
def resume_command(
    run_dir: Path = typer.Argument(..., help="Run folder of an interrupted run."),
    np_ranks: int = typer.Option(1, "--np", min=1, max=MAX_RANKS,
                                  help="MPI ranks (use the same as before for the same "
                                       "trajectory)."),
):
    """Continue the run in RUN_DIR from its last checkpoint.

    RUN_DIR is locked while the run goes on: a second process on it is refused."""
    from granheat.dem.run import resume_run

    folder = resume_run(run_dir, np=np_ranks)
    _finished(folder)


@app.command("stop")
def stop_command(
    flowing: Path = typer.Argument(..., help="Run folder of a channel whose flow is steady "
                                             "(phase sample or done)."),
    out: Path = typer.Option(..., "--out", help="New run folder for the stopped bed."),
    frames: int = typer.Option(None, min=1, max=10 ** 6,
                               help="Frames of the bed at rest (default: the "
                                    "flowing run's)."),
    interval: str = typer.Option(None, help="Time between those frames, e.g. '5 ms'."),
    np_ranks: int = typer.Option(1, "--np", min=1, max=MAX_RANKS,
                                  help="MPI ranks (mpirun -np N)."),
):
    """Stop the steady channel FLOWING into a bed at rest in OUT.

    Shuts the outlet at FLOWING's last checkpoint, lets the bed come to rest and samples it:
    a stationary bed with the flow's packing history."""
    from granheat.dem.run import fork_stopped, resume_run
    from granheat.locks import folder_lock
    from granheat.outputs import check_folder

    check_folder(out)
    sampling = {}
    if frames is not None:
        sampling["frames"] = frames
    if interval is not None:
        sampling["interval"] = argument(interval, "s", "--interval", positive=True,
                                        bound=DEM_TIME)
    with folder_lock(out):  # (one lock from the fork to the last frame)
        folder = fork_stopped(flowing, out, sampling)
        resume_run(folder, np=np_ranks)
    _finished(folder)


@app.command("status")
def status_command(
    run_dirs: list[Path] = typer.Argument(..., help="Run folders (running or stopped)."),
):
    """Where each run stands.

    Phase, velocity against target, frames, load balance, throughput and the least wall
    time left."""
    from granheat.dem.status import status_text

    for folder in run_dirs:
        typer.echo(status_text(folder))


@app.command("preset")
def preset_command(name: str = typer.Argument(..., help="Preset name.")):
    """Print preset NAME as an editable recipe TOML (SI numbers)."""
    import tomli_w

    from granheat.dem.presets import preset
    from granheat.dem.recipe import recipe_to_data

    sys.stdout.write(tomli_w.dumps(recipe_to_data(preset(name))))


EXPORT_FORMATS = ("dump", "vtk")


@app.command("export")
def export_command(
    run_dir: Path = typer.Argument(..., help="Run folder (or a frames.h5 file)."),
    out: Path = typer.Option(..., "--out", help="File to write: a LAMMPS text dump, or with "
                                                "--format vtk a ParaView collection (.pvd) "
                                                "whose .vtu frames go to a folder beside "
                                                "it named after it."),
    fmt: str = typer.Option(None, "--format", help="dump (LAMMPS text dump: OVITO, VMD, "
                                                   "granheat analyze) or vtk (ParaView); "
                                                   "default: vtk for a .pvd OUT, else "
                                                   "dump."),
    contacts: Path = typer.Option(None, "--contacts",
                                  help="Also write the contacts of each frame as a LAMMPS "
                                       "'dump local' file (ids, overlap, force; OVITO: "
                                       "Load trajectory)."),
):
    """Export the frames as a LAMMPS text dump (OVITO) or VTK files (ParaView), SI units."""
    from granheat.dem.export import vtk_paths, write_contacts_dump, write_lammps_dump, write_vtk
    from granheat.dem.folder import FRAMES
    from granheat.errors import ConfigError
    from granheat.outputs import transaction
    from granheat.trajectory import count_frames

    fmt = fmt or ("vtk" if out.suffix.lower() == ".pvd" else "dump")
    if fmt not in EXPORT_FORMATS:
        raise ConfigError(f"--format: expected one of {', '.join(EXPORT_FORMATS)}, got "
                          f"{fmt!r}")
    if fmt == "vtk" and out.suffix.lower() != ".pvd":
        raise ConfigError(f"--out {out}: a VTK export is a ParaView collection; name it .pvd")
    source = run_dir / FRAMES if run_dir.is_dir() else run_dir
    planned = [out] + (vtk_paths(out, count_frames(source)) if fmt == "vtk" else [])
    with transaction(files=planned + [contacts]):
        if fmt == "vtk":
            written = write_vtk(source, out)
            lines = [f"{out} ({len(written) - 1} .vtu frames in {out.with_suffix('')})"]
        else:
            lines = [str(write_lammps_dump(source, out))]
        if contacts is not None:
            lines.append(str(write_contacts_dump(source, contacts)))
    typer.echo("\n".join(lines))


@app.command("demo")
def demo_command(out: Path = typer.Option(Path("dem-demo"), "--out", help="New run folder.")):
    """Run the demo channel (840 particles, to steady flow on 1 core; docs/performance.md)."""
    run_command("demo", out=out, np_ranks=1, velocity=None)
