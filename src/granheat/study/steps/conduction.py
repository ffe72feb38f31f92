"""The conduction step: k_eff of the DEM packings' samples, in ``conduction/``:
``keff.csv`` (bulk cube and near-wall slabs of every run, per temperature),
``wall_resistance.csv`` (R_NW, D_air, interior k of the wall-to-wall slabs),
``mpr_view.csv`` (the packings seen through the MPR model) and ``voxel_check.csv`` (the
near-wall slabs of each run's last frame, network against the resolved voxel solution)."""

from pathlib import Path

import numpy as np

from granheat.study import tables
from granheat.study.steps.context import StepContext
from granheat.study.tables import typed_rows, write_table


def samples_of(folder: Path, n_frames: int = 3, positions: int | None = None):
    """The samples of the last ``n_frames`` frames of a run, each frame's as
    :func:`~granheat.micromechanics.sample_plan` sizes and places them (the rule of
    ``granheat analyze --samples`` too): the near-wall slabs (at each wall) and bulk cubes
    of Fig. 3a (10 x 8 x 1.3 D_p and 5 D_p), and (beyond the paper) slabs as thick as the
    MPR probing depth (``mpr_depth``: 10 x 8 x 3 D_p) and, in a channel, the
    ``wall_to_wall`` slab (10 x 8 D_p across the whole gap) of the wall resistance, at up to
    ``positions`` positions (None: ``SAMPLE_POSITIONS``) spread evenly along the
    measurement section that do not overlap. Returns a list of (sample, frame, position,
    wall, packing, size)."""
    from collections import deque

    from granheat.micromechanics.pipeline import AnalysisOptions, open_trajectory
    from granheat.micromechanics.samples import SAMPLE_POSITIONS, sample_plan

    traj = open_trajectory(folder, AnalysisOptions())
    g, o = traj.geometry, traj.options
    out = []
    for index, frame in deque(enumerate(traj.frames()), maxlen=n_frames):
        plan = sample_plan(frame, g, diameter=o.diameter, window=o.window,
                           positions=SAMPLE_POSITIONS if positions is None else positions)
        out += [(p.kind, index, p.position, p.wall,
                 p.cut(frame, g, diameter=o.diameter, contacts=o.contacts), p.label)
                for p in plan.samples]
    return out


def run(ctx: StepContext) -> None:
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
    with progress(enabled=ctx.progress, transient=True) as bar:
        task = bar.add_task("conduction samples", total=len(ctx.dem_cases))
        for particles, u, name in ctx.dem_cases:
            folder = ctx.folder / "dem" / name
            wall_axis = _wall_axis(folder)
            samples = samples_of(folder)
            last = max(s[1] for s in samples)
            for sample, frame, position, wall, packing, size in samples:
                head = {"run": name, "particles": particles, "U_target_m_s": u,
                        "sample": sample, "frame": frame, "position": position}
                if sample == "near_wall" and frame == last:
                    checks.append(voxel_check_row(packing, wall_axis, {**head, "wall": wall}))
                for t in ctx.study.conduction.temperatures:
                    if sample == "wall_to_wall":
                        view = (u, ctx.study.mpr.frequencies) if frame == last else None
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
    write_table(ctx.folder, tables.KEFF, rows)
    if walls:
        write_table(ctx.folder, tables.WALL_RESISTANCE, walls)
        write_table(ctx.folder, tables.MPR_VIEW, views)
    if checks:
        write_table(ctx.folder, tables.VOXEL_CHECK, checks)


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


def group_means(rows: list[dict], column: str, sample: bool = True,
                table: tables.Table = tables.KEFF) -> dict:
    """{(run, particles, U [m/s], T [K], sample): (mean, standard error, n)} of ``column``
    over the rows of keff.csv or, with its ``table``, wall_resistance.csv or mpr_view.csv
    (without ``sample``, keys end at T), with one value per independent sample
    (:func:`~granheat.study.claims.independent_samples`)."""
    from granheat.study.claims import independent_samples, mean_and_error

    rows = typed_rows(table, rows)

    def key(r):
        head = (r["run"], r["particles"], r["U_target_m_s"], r["temperature_K"])
        return head + ((r["sample"],) if sample else ())

    return {k: (*mean_and_error(v), len(v))
            for k, v in independent_samples(rows, column, key).items()}


def _wall_axis(folder: Path) -> int:
    from granheat.trajectory import read_metadata

    return int(read_metadata(folder / "frames.h5")["wall_axis"])


