"""``granheat hx ...``: wall-to-bed heat transfer and sizing of moving-bed channels."""

import json
from pathlib import Path

import typer

app = typer.Typer(help="Moving packed bed in a channel: rate (h(x), T(x), outlet), size "
                       "(length or channel count for a duty), sensitivity to D_air and k_eff.",
                  no_args_is_help=True)

_OUT = typer.Option(Path("hx-output"), "--out", help="Folder for figures and JSON.")
_METHOD = typer.Option(None, "--method", help="series or numerical (default: the file's).")
_POINTS = typer.Option(None, "--points", min=11, max=20001,
                       help="Points along the channel, 11 to 20001 (default: file's).")
_DESIGN = typer.Argument(..., help="Design file (TOML); `hx size` needs its [size] table.")


def _load(design_file: Path, out: Path, method, points):
    from granheat.hx.design import read_design
    from granheat.outputs import check_folder

    loaded = read_design(design_file)
    check_folder(out)
    return loaded, method or loaded.method, points or loaded.points


def _write(out: Path, name: str, summary: dict, figures: dict) -> None:
    from granheat.outputs import save_figure, transaction, write_text

    with transaction(folders=[out]):
        write_text(out / f"{name}.json", json.dumps(summary, indent=2) + "\n")
        for filename, fig in figures.items():
            save_figure(fig, out / filename)


def _rating_figures(rating):
    from granheat.hx.figures import plot_heat_transfer_coefficient, plot_temperature

    figures = {}
    for filename, plot in (("h_x.png", plot_heat_transfer_coefficient),
                           ("T_x.png", plot_temperature)):
        fig = plot(rating).figure
        fig.tight_layout()
        figures[filename] = fig
    return figures


@app.command("rate")
def rate_command(design_file: Path = _DESIGN,
                 out: Path = _OUT, method: str = _METHOD, points: int = _POINTS):
    """Rate a design: local and mean h, Nusselt number, bulk temperature, outlet."""
    from granheat.hx.channel import rate

    loaded, method, points = _load(design_file, out, method, points)
    rating = rate(loaded.design, method=method, points=points)
    typer.echo(rating.report())
    _write(out, "rating", rating.summary(), _rating_figures(rating))
    typer.echo(f"  wrote {out}/rating.json, h_x.png, T_x.png")


@app.command("size")
def size_command(design_file: Path = _DESIGN,
                 out: Path = _OUT, method: str = _METHOD, points: int = _POINTS):
    """Size a design: the length or number of channels for the [size] duty."""
    from granheat.errors import ConfigError
    from granheat.hx.sizing import size

    loaded, method, points = _load(design_file, out, method, points)
    if loaded.size is None:
        raise ConfigError(f"{design_file}: size: missing [size] table (solve_for and "
                          "outlet_temperature or duty)")
    request = loaded.size
    result = size(loaded.design, outlet_temperature=request.outlet_temperature,
                  duty=request.duty, solve_for=request.solve_for, method=method, points=points)
    typer.echo(result.report())
    _write(out, "sizing", result.summary(), _rating_figures(result.rating))
    typer.echo(f"  wrote {out}/sizing.json, h_x.png, T_x.png")


@app.command("sensitivity")
def sensitivity_command(design_file: Path = _DESIGN,
                        out: Path = _OUT, method: str = _METHOD, points: int = _POINTS):
    """Sensitivity of h, T_out (and the length, given [size]) to D_air and k_eff."""
    from granheat.hx.design import paper_d_air
    from granheat.hx.figures import plot_sensitivity
    from granheat.hx.sensitivity import default_gaps, sensitivity
    from granheat.hx.sizing import target_temperature

    loaded, method, points = _load(design_file, out, method, points)
    design = loaded.design
    particles = design.bed.name
    gaps = default_gaps(design, paper_d_air(particles, "stationary"),
                        paper_d_air(particles, "flowing"))
    target = None
    if loaded.size is not None:
        target = target_temperature(design, outlet_temperature=loaded.size.outlet_temperature,
                                    duty=loaded.size.duty)
    from granheat.progress import progress

    with progress(transient=True) as bar:
        task = bar.add_task("sensitivity cases", total=None)

        def advance(done, total):
            bar.update(task, completed=done, total=total)

        result = sensitivity(design, gaps, target=target, method=method, points=points,
                             progress=advance)
    typer.echo(result.report())
    fig = plot_sensitivity(result)[0].figure
    fig.tight_layout()
    _write(out, "sensitivity", {"target_K": target, "cases": result.table()},
           {"sensitivity.png": fig})
    typer.echo(f"  wrote {out}/sensitivity.json, sensitivity.png")
