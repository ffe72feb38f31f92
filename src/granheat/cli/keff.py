"""``granheat keff PACKING... --temperature 300degC``: effective conductivity of packings."""

import json
from pathlib import Path

import typer

from granheat.bounds import argument


def keff(
    packings: list[Path] = typer.Argument(..., help="Packing files (.csv or .npz)."),
    temperature: str = typer.Option("300degC", "--temperature", "-T",
                                    help="Temperature, or a comma-separated list "
                                         "('300degC,475degC,650degC')."),
    direction: str = typer.Option("y", "--direction", "-d", help="Heat-flow axis: x, y or z."),
    model: str = typer.Option("network", "--model", "-m", help="network, voxel or zbs."),
    particles: str = typer.Option("hsp-40-70", help="Particle material (name or .toml)."),
    resolution: int = typer.Option(24, min=4, max=256,
                                   help="Voxels per particle diameter (voxel model)."),
    as_json: bool = typer.Option(False, "--json", help="Print the result(s) as JSON."),
    table: Path = typer.Option(None, help="Write the k_eff(T) table (CSV) here."),
    figure: Path = typer.Option(None, help="Write the k_eff(T) figure (.png/.svg) here."),
):
    """Effective thermal conductivity (Eq. 2) of each PACKING at each temperature.

    A periodic direction is solved as an infinite bed. Along a direction that is not
    periodic the two box faces are held as isothermal planes, as in the paper's COMSOL
    model (Fig. 3b): a wall at a face is the wall, a face without one cuts the bed, and L
    is the box length along the direction (docs/conduction.md)."""
    from granheat.outputs import transaction

    with transaction(files=[table], figures=[figure]):
        _keff(packings, temperature, direction, model, particles, resolution, as_json,
              table, figure)


def _keff(packings, temperature, direction, model, particles, resolution, as_json, table,
          figure) -> None:
    from granheat.conduction.temperature_dependence import (
        keff_vs_temperature,
        plot_keff_temperature,
    )
    from granheat.outputs import csv_text, save_figure, write_text
    from granheat.packing import read_packing

    temps = [argument(t, "K", "--temperature", positive=True)
             for t in temperature.split(",") if t.strip()]
    samples = {}
    for path in packings:
        label = path.stem
        while label in samples:
            label += "'"
        samples[label] = read_packing(path)
    options = {"resolution": resolution} if model == "voxel" else {}
    sweep = keff_vs_temperature(samples, temps, direction, model, particles=particles,
                                **options)
    if as_json:
        typer.echo(json.dumps([r.to_dict() for row in sweep.results for r in row], indent=2))
    elif len(temps) == 1 and len(samples) == 1:
        typer.echo(sweep.results[0][0].report())
    else:
        typer.echo(csv_text(sweep.table()), nl=False)
    if table is not None:
        write_text(table, csv_text(sweep.table()))
    if figure is not None:
        ax = plot_keff_temperature(sweep)
        save_figure(ax.figure, figure)


def wall_gap(
    packing: Path = typer.Argument(..., help="Packing file (.csv or .npz) with a wall at both "
                                             "faces along the heat-flow axis."),
    temperature: str = typer.Option("300degC", "--temperature", "-T",
                                    help="Temperature, or a comma-separated list."),
    direction: str = typer.Option("y", "--direction", "-d",
                                  help="Heat-flow (wall-normal) axis: x, y or z."),
    particles: str = typer.Option("hsp-40-70", help="Particle material (name or .toml)."),
    interior: float = typer.Option(2.0, help="Particles further than this many mean "
                                             "diameters from both walls enter the line."),
    model: str = typer.Option("network", "--model", "-m",
                              help="network, or voxel (the resolved check: continuum gas, "
                                   "no radiation)."),
    resolution: int = typer.Option(16, min=4, max=256,
                                   help="Voxels per particle diameter (voxel model)."),
    mpr_view: bool = typer.Option(False, "--mpr-view",
                                  help="Also fit the paper's MPR gap model to the bed with "
                                       "these near-wall layers (hsp-40-70, cp-40-100)."),
    velocity: str = typer.Option("0 m/s", help="Bed velocity for --mpr-view."),
    table: Path = typer.Option(None, help="Write the results (CSV) here."),
):
    """Near-wall resistance R_NW of each wall of PACKING and its air gap D_air = R_NW k_air.

    R_NW is the temperature jump at the wall (beyond the paper, docs/conduction.md). With
    --mpr-view, the D_air and k_eff that MPR's gap model would report for the bed. With
    --model voxel the jump comes from the resolved voxel solution instead of the network."""
    import numpy as np

    from granheat.axes import axis_index
    from granheat.conduction.properties import bed_properties
    from granheat.conduction.wall_resistance import voxel_wall_resistance, wall_resistance
    from granheat.errors import ConfigError
    from granheat.outputs import check_file, write_text
    from granheat.packing import read_packing

    if table is not None:
        check_file(table)
    if not (interior >= 0.0):
        raise ConfigError(f"--interior {interior!r}: expected a number of diameters >= 0")
    if model not in ("network", "voxel"):
        raise ConfigError(f"--model {model!r}: expected network or voxel")
    if model == "voxel" and mpr_view:
        raise ConfigError("--mpr-view needs the network model (the voxel gives no layers)")
    temps = [argument(t, "K", "--temperature", positive=True)
             for t in temperature.split(",") if t.strip()]
    u = argument(velocity, "m/s", "--velocity")
    bed = read_packing(packing)
    axis = axis_index(direction, "direction")
    d_p = float(np.mean(2.0 * bed.radii))
    walls = [w.position for w in bed.walls if w.axis == axis]  # the order of the result
    margin = interior * d_p
    lines = ["T_degC,wall,position_m,R_NW_m2K_W,R_NW_err,D_air_m,D_air_err,"
             "k_interior_W_m_K,k_interior_err"
             + (",mpr_velocity_m_s,mpr_D_air_m,mpr_k_eff_W_m_K,mpr_rms_misfit" if mpr_view
                else "")]
    span = (margin, (max(walls) - min(walls) - margin) if walls else np.inf)
    for t in temps:
        if model == "voxel":
            props = bed_properties(t, particles)
            res = voxel_wall_resistance(bed, props.solid_conductivity, props.gas_conductivity,
                                        axis, interior=span, resolution=resolution)
        else:
            res = wall_resistance(bed, t, axis, interior=span, particles=particles)
        typer.echo(f"T = {t - 273.15:.1f} degC: interior k = {res.conductivity:.4f} "
                   f"+- {res.conductivity_error:.4f} W/m/K ({res.n_interior} particles)")
        for k, (position, r, e, gap) in enumerate(zip(walls, res.resistance,
                                                     res.resistance_error, res.air_gap,
                                                     strict=True)):
            err = e * res.gas_conductivity
            typer.echo(f"  wall {k} at {position:.6g} m: R_NW = {r:.4g} m2K/W, D_air = "
                       f"{gap * 1e6:.2f} +- {err * 1e6:.2f} um ({gap / d_p:.3f} D_p)")
            line = (f"{t - 273.15:.6g},{k},{position:.9g},{r:.9g},{e:.9g},{gap:.9g},"
                    f"{err:.9g},{res.conductivity:.9g},{res.conductivity_error:.9g}")
            if mpr_view:
                from granheat.mpr.layered_bed import seen_by_mpr

                fit, misfit = seen_by_mpr(res.profile[k], res.conductivity, particles, t, u)
                typer.echo(f"    through the MPR gap model at {u * 1e3:g} mm/s: D_air = "
                           f"{fit['d_air'] * 1e6:.2f} um, k_eff = {fit['k_eff']:.4f} W/m/K "
                           f"(rms misfit {100 * misfit:.1f} %)")
                line += f",{u:.9g},{fit['d_air']:.9g},{fit['k_eff']:.9g},{misfit:.9g}"
            lines.append(line)
    if table is not None:
        write_text(table, "\n".join(lines) + "\n")
