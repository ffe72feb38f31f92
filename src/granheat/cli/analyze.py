"""``granheat analyze RUN_OR_DUMP [RUN2 ...] --out profiles.csv [--plot DIR]``.

A thin layer over :func:`granheat.micromechanics.analyze_run`: every option maps onto a field
of :class:`granheat.micromechanics.AnalysisOptions`; quantities (a bare number in SI or a
number with a unit) are read by :func:`granheat.bounds.argument`.
"""

from pathlib import Path
from typing import Annotated

import typer

from granheat.bounds import GAP_TOLERANCE, argument
from granheat.errors import ConfigError

HELP = {
    'runs': 'granheat runs (frames.h5 or its folder) or LAMMPS/LIGGGHTS dump custom files.',
    'out': 'Tidy CSV table of the profiles.',
    'summary': 'Summary CSV (first layer, L_D, D_air, coordination); default: <out>_summary.csv.',
    'plot': 'Folder for the figures (Figs. 3d-e, 4, 5, S5, S11).',
    'samples': 'Folder for the near-wall slab and bulk cube of Fig. 3a and, with two walls, '
               'the wall-to-wall slab for `granheat wall-gap` (last frame, .npz), sized to '
               'the box (periodic axes wrapped).',
    'slab_size': "Near-wall slab 'FLOWxLATERALxNORMAL' in D_p (default: the paper's 10x8x1.3, "
                 "each edge that does not fit reduced to 0.8 of the section or gap, 0.999 "
                 "across); refused if it does not fit.",
    'cube_edge': 'Bulk cube edge in D_p (default: 5, reduced likewise); refused if it '
                 'does not fit.',
    'wall_axis': "Wall-normal axis x|y|z (default: metadata or the dump's single 'ff' axis).",
    'flow_axis': 'Flow axis x|y|z (default: metadata, else z).',
    'wall': "A wall 'POSITION:NORMAL' (normal +1|-1 into the bed); repeat for two; "
            "overrides the run's walls.",
    'fold': 'Fold both walls onto one profile.',
    'bin_width': "Bin width, e.g. '20 um' (default D_p/20).",
    'y_max': 'Profile extent from the wall (default: half gap).',
    'diameter': 'Particle diameter D_p (default: mean).',
    'density': 'Particle density (Table I).',
    'restitution': 'Coefficient of restitution e_p (Table I).',
    'temperature': "Granular temperature for D_yy: transverse (v'_y^2) or isotropic.",
    'contacts': "Contacts from 'geometry' or the 'run'.",
    'gap_tolerance': 'Geometric contact when the surface gap is at most this.',
    'window': "Restrict centres 'AXIS:LO:HI' (repeatable; replaces the run's "
              "measurement section and the clearance of spanwise walls).",
    'lateral_clearance': 'Distance from spanwise walls kept out of the profiles, in D_p.',
    'blocks': 'Blocks for the standard errors.',
    'start': 'First frame.',
    'stop': 'Stop before this frame.',
    'step': 'Take every STEP-th frame.',
    'msd_lag': 'Longest MSD lag in frames (0: no MSD); D_yy is read at D_p/U.',
    'units': 'Dump units style: si, cgs, micro, nano.',
    'length_unit': 'Dump length unit overriding the style, e.g. mm.',
    'time_unit': 'Dump time unit overriding the style.',
    'dt': 'DEM time step for dumps without ITEM: TIME.',
    'radius': 'Constant radius for dumps without a size column.',
    'velocity': 'Bed velocity U for L_D (default: measured).',
    'd_air0': "Stationary air gap D_air(0), e.g. '20.5 um'.",
    'd_air0_err': 'Standard error of D_air(0).',
}


def _si(value, unit, where):
    return None if value is None else argument(value, unit, where)


def _walls(specs):
    walls = []
    for spec in specs:
        position, sep, normal = spec.rpartition(":")
        if not sep or normal.strip() not in ("+1", "-1", "1"):
            raise ConfigError(f"--wall {spec!r}: expected POSITION:NORMAL, e.g. '0 mm:+1'")
        walls.append((argument(position, "m", "--wall"), int(normal)))
    return tuple(walls)


def _windows(specs):
    from granheat.axes import axis_index

    window = {}
    for spec in specs:
        parts = spec.split(":")
        if len(parts) != 3:
            raise ConfigError(f"--window {spec!r}: expected AXIS:LO:HI, e.g. 'z:10 mm:40 mm'")
        window[axis_index(parts[0].strip(), "--window")] = (
            argument(parts[1], "m", "--window"), argument(parts[2], "m", "--window"))
    return window


#: largest sample edge [D_p] the options take
MAX_SAMPLE_DP = 1000.0


def _sample_dp(text, where: str, count: int):
    """``count`` sample edges [D_p] from 'AxBxC' (or one number), each in (0, 1000]."""
    if text is None:
        return None
    parts = text.lower().replace(",", "x").split("x")
    try:
        values = [float(v) for v in parts]
    except ValueError:
        values = []
    if len(values) != count or not all(0 < v <= MAX_SAMPLE_DP for v in values):
        form = "x".join(["N"] * count)
        raise ConfigError(f"{where} {text!r}: expected {form} in D_p, each above 0 and at most "
                          f"{MAX_SAMPLE_DP:g}")
    return tuple(values) if count > 1 else values[0]


def analyze(
    runs: Annotated[list[Path], typer.Argument(help=HELP['runs'])],
    out: Annotated[Path, typer.Option("--out", help=HELP['out'])],
    summary: Annotated[Path | None, typer.Option(help=HELP['summary'])] = None,
    plot: Annotated[Path | None, typer.Option(help=HELP['plot'])] = None,
    samples: Annotated[Path | None, typer.Option(help=HELP['samples'])] = None,
    slab_size: Annotated[str | None, typer.Option(help=HELP['slab_size'])] = None,
    cube_edge: Annotated[str | None, typer.Option(help=HELP['cube_edge'])] = None,
    wall_axis: Annotated[str | None, typer.Option(help=HELP['wall_axis'])] = None,
    flow_axis: Annotated[str | None, typer.Option(help=HELP['flow_axis'])] = None,
    wall: Annotated[list[str], typer.Option(help=HELP['wall'])] = (),
    fold: Annotated[bool, typer.Option(help=HELP['fold'])] = True,
    bin_width: Annotated[str | None, typer.Option(help=HELP['bin_width'])] = None,
    y_max: Annotated[str | None, typer.Option(help=HELP['y_max'])] = None,
    diameter: Annotated[str | None, typer.Option(help=HELP['diameter'])] = None,
    density: Annotated[str, typer.Option(help=HELP['density'])] = "3480 kg/m^3",
    restitution: Annotated[float, typer.Option(help=HELP['restitution'])] = 0.5,
    temperature: Annotated[str, typer.Option(help=HELP['temperature'])] = "transverse",
    contacts: Annotated[str, typer.Option(help=HELP['contacts'])] = "geometry",
    gap_tolerance: Annotated[str, typer.Option(help=HELP['gap_tolerance'])] = "0 m",
    window: Annotated[list[str], typer.Option(help=HELP['window'])] = (),
    lateral_clearance: Annotated[float, typer.Option(help=HELP['lateral_clearance'])] = 2.0,
    blocks: Annotated[int, typer.Option(help=HELP['blocks'])] = 5,
    start: Annotated[int, typer.Option(help=HELP['start'])] = 0,
    stop: Annotated[int | None, typer.Option(help=HELP['stop'])] = None,
    step: Annotated[int, typer.Option(help=HELP['step'])] = 1,
    msd_lag: Annotated[int, typer.Option(help=HELP['msd_lag'])] = 200,
    units: Annotated[str, typer.Option(help=HELP['units'])] = "si",
    length_unit: Annotated[str | None, typer.Option(help=HELP['length_unit'])] = None,
    time_unit: Annotated[str | None, typer.Option(help=HELP['time_unit'])] = None,
    dt: Annotated[str | None, typer.Option(help=HELP['dt'])] = None,
    radius: Annotated[str | None, typer.Option(help=HELP['radius'])] = None,
    velocity: Annotated[str | None, typer.Option(help=HELP['velocity'])] = None,
    d_air0: Annotated[str | None, typer.Option(help=HELP['d_air0'])] = None,
    d_air0_err: Annotated[str, typer.Option(help=HELP['d_air0_err'])] = "0 m",
):
    """Wall-region micromechanics of DEM runs: profiles, L_D and the predicted air gap."""
    from granheat.micromechanics import (
        AnalysisOptions,
        ContactCriterion,
        DumpUnits,
    )
    from granheat.outputs import transaction

    summary = summary or out.with_name(f"{out.stem}_summary.csv")
    sizes = (_sample_dp(slab_size, "--slab-size", 3), _sample_dp(cube_edge, "--cube-edge", 1))
    if samples is None and sizes != (None, None):
        raise ConfigError("--slab-size and --cube-edge size the samples: give --samples DIR")
    with transaction(files=[out, summary], folders=[plot, samples]):
        _analyze(runs, out, summary, plot, samples, sizes, AnalysisOptions(
            wall_axis=wall_axis, flow_axis=flow_axis, walls=_walls(wall) if wall else None,
            fold=fold, bin_width=_si(bin_width, "m", "--bin-width"),
            y_max=_si(y_max, "m", "--y-max"), diameter=_si(diameter, "m", "--diameter"),
            density=argument(density, "kg/m^3", "--density", positive=True),
            restitution=restitution, temperature=temperature,
            contacts=ContactCriterion(contacts, argument(gap_tolerance, "m", "--gap-tolerance",
                                                         nonnegative=True, bound=GAP_TOLERANCE)),
            window=_windows(window) or None, lateral_clearance=lateral_clearance,
            n_blocks=blocks, start=start, stop=stop, step=step,
            msd_max_lag=msd_lag, units=DumpUnits.parse(units, length_unit, time_unit),
            dt=_si(dt, "s", "--dt"), radius=_si(radius, "m", "--radius"),
            velocity=_si(velocity, "m/s", "--velocity"),
            d_air_stationary=_si(d_air0, "m", "--d-air0"),
            d_air_stationary_err=argument(d_air0_err, "m", "--d-air0-err", nonnegative=True)))


def _cut(runs, sizes, options) -> list:
    """[(samples, the edges reduced to fit)] of each run, cut before any analysis or output
    so that a size that does not fit is refused first."""
    from granheat.micromechanics.pipeline import frame_samples, sample_frame

    cuts = []
    for run in runs:
        traj, frame = sample_frame(run, options)
        cuts.append(frame_samples(frame, traj, slab_dp=sizes[0], cube_dp=sizes[1]))
    return cuts


def _analyze(runs, out: Path, summary: Path, plot, samples, sizes, options) -> None:
    from granheat.micromechanics import (
        analyze_run,
        write_profiles_csv,
        write_summary_csv,
    )

    cuts = _cut(runs, sizes, options) if samples is not None else []
    analyses = [analyze_run(run, options, progress=True) for run in runs]
    write_profiles_csv(out, analyses)
    write_summary_csv(summary, analyses)
    for a in analyses:
        fl = a.first_layer["D_yy"]
        z, z_err = a.profiles.mean_coordination()
        line = (f"{a.label}: U = {a.velocity * 1e3:.4g} mm/s, first-layer D_yy = "
                f"{fl[0]:.3e} ± {fl[1]:.1e} m2/s, coordination = {z:.3g} ± {z_err:.2g}")
        if a.diffusion_length == a.diffusion_length:
            line += (f", L_D = {a.diffusion_length * 1e6:.3g} ± "
                     f"{a.diffusion_length_err * 1e6:.2g} um")
        else:
            line += ", L_D: not computed"
        if a.air_gap == a.air_gap:
            line += f", D_air = {a.air_gap * 1e6:.3g} ± {a.air_gap_err * 1e6:.2g} um"
        (d_msd, _), (l_msd, l_msd_err) = a.first_layer_msd, a.diffusion_length_msd
        if l_msd == l_msd:
            line += (f"; from the MSD at D_p/U = {a.passage_time * 1e3:.3g} ms: D_yy = "
                     f"{d_msd:.3e} m2/s, L_D = {l_msd * 1e6:.3g} ± {l_msd_err * 1e6:.2g} um")
        if a.notes:
            line += f" ({'; '.join(a.notes)})"
        typer.echo(line)
    typer.echo(f"wrote {out} and {summary}")
    if plot is not None:
        from granheat.micromechanics.plots import save_all

        paths = save_all(analyses, plot)
        typer.echo(f"wrote {len(paths)} figures to {plot}")
    if samples is not None:
        from granheat.packing import write_packing

        for a, (cut, fitted) in zip(analyses, cuts, strict=True):
            for name, packing in cut.items():
                write_packing(samples / f"{a.label}_{name}.npz", packing)
            size = "x".join(f"{v:.3g}" for v in fitted.slab)
            typer.echo(f"{a.label}: " + ", ".join(f"{name.replace('_', ' ')} {p.n} spheres"
                                                 for name, p in cut.items()) +
                       f" (slab {size} D_p, cube {fitted.cube:.3g} D_p" +
                       (f"; reduced to fit: {', '.join(fitted.reduced)}" if fitted.reduced
                        else "") + f") -> {samples}")
