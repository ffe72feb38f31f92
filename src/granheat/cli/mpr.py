"""``granheat mpr ...``: the MPR measurement model and inverse analysis."""

import sys
from pathlib import Path

import typer

app = typer.Typer(help="MPR measurement model: simulate, fit, calibrate, sensitivity.",
                  no_args_is_help=True)


@app.command("case")
def case_command(
    preset: str = typer.Option("hsp-40-70", help="Particles: hsp-40-70 or cp-40-100."),
    temperature: str = typer.Option("300 degC", help="Bed temperature, e.g. '300 degC'."),
    velocity: str = typer.Option("0 mm/s", help="Bed velocity, e.g. '10 mm/s'."),
):
    """Write the paper's case for PRESET as an editable case file to stdout."""
    from granheat.mpr.case import case_to_toml
    from granheat.mpr.presets import paper_case
    from granheat.units import to_si

    t = to_si(temperature, "K", "--temperature")
    u = to_si(velocity, "m/s", "--velocity")
    case = paper_case(preset, t, u)
    sys.stdout.write(case_to_toml(case, f"granheat MPR case: preset {preset}, T = {t:.2f} K, "
                                        f"U = {u:g} m/s (Table S1 of the paper)"))


@app.command("simulate")
def simulate_command(
    case_file: Path = typer.Argument(None, help="Case TOML file (or use --preset).",
                                     exists=False, dir_okay=False),
    preset: str = typer.Option(None, help="Paper preset instead of a file: hsp-40-70, "
                                          "cp-40-100."),
    temperature: str = typer.Option("300 degC", help="Preset temperature, e.g. '450 degC'."),
    velocity: str = typer.Option("0 mm/s", help="Preset bed velocity, e.g. '10 mm/s'."),
    out: Path = typer.Option(None, help="Write frequency_Hz,amplitude_K,phase_deg CSV here."),
    plot: Path = typer.Option(None, help="Write the Fig. 1d figure (.png or .svg)."),
    rtol: float = typer.Option(1e-4, help="Target relative quadrature error."),
):
    """Compute the surface-temperature response of a case over its frequency sweep."""
    from granheat.errors import ConfigError
    from granheat.mpr.case import read_case
    from granheat.mpr.forward import sweep
    from granheat.mpr.presets import paper_case
    from granheat.units import to_si

    if (case_file is None) == (preset is None):
        raise ConfigError("give a CASE file or --preset"
                          + (", not both" if case_file is not None else ""))
    if preset is not None:
        t = to_si(temperature, "K", "--temperature")
        u = to_si(velocity, "m/s", "--velocity")
        case = paper_case(preset, t, u)
        label = f"{preset}, {t - 273.15:.0f} degC, {u * 1e3:g} mm/s"
    else:
        case = read_case(case_file)
        label = case_file.stem
    result = sweep(case, rtol=rtol)
    _print_sweep(result, label)
    if out is not None:
        _write_sweep_csv(out, result)
    if plot is not None:
        from granheat.mpr.plots import plot_sweeps
        from granheat.outputs import save_figure

        ax = plot_sweeps([result], [label])
        save_figure(ax.figure, plot)


def _print_sweep(result, label: str) -> None:
    from rich.console import Console
    from rich.table import Table as RichTable

    table = RichTable(title=f"MPR surface temperature: {label}")
    for col in ("frequency (Hz)", "|theta_s| (K)", "phase (deg)", "quad. error (K)"):
        table.add_column(col, justify="right")
    for f, a, p, e in zip(result.frequencies, result.amplitude, result.phase_deg, result.error,
                          strict=True):
        table.add_row(f"{f:g}", f"{a:.5g}", f"{p:.3f}", f"{e:.1e}")
    Console().print(table)


def _write_sweep_csv(path: Path, result) -> None:
    from granheat.outputs import write_text

    lines = ["frequency_Hz,amplitude_K,phase_deg"]
    lines += [f"{f:.10g},{a:.10g},{p:.10g}" for f, a, p in
              zip(result.frequencies, result.amplitude, result.phase_deg, strict=True)]
    write_text(path, "\n".join(lines) + "\n")


# --------------------------------------------------------------------------- inverse analysis
# (issue 3: commands defined in granheat.cli.mpr_inverse)
from granheat.cli.mpr_inverse import (  # noqa: E402
    calibrate_command,
    calibrate_detector_command,
    fit_campaign_command,
    fit_command,
    lockin_command,
    sensitivity_command,
)

app.command("fit")(fit_command)
app.command("calibrate")(calibrate_command)
app.command("calibrate-detector")(calibrate_detector_command)
app.command("lockin")(lockin_command)
app.command("sensitivity")(sensitivity_command)
app.command("fit-campaign")(fit_campaign_command)
