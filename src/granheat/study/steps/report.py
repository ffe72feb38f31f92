"""The report step: ``claims.csv``, ``dem_run_times.csv`` and the self-contained
``report.html``."""

import math
from pathlib import Path

from granheat.study import tables
from granheat.study.steps.context import StepContext
from granheat.study.tables import write_table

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
DEM_TIMES = tables.DEM_TIMES.path


def _dem_run_times(ctx: StepContext) -> float:
    """Write dem_run_times.csv, one row per DEM case of the report: its phase, steps, the
    wall time [s] its state.json has counted over every session that ran it (a resumed
    study's dem step only times its last session) and the steps that count covers (the
    runs started before the count existed cover fewer than all). Returns the sum [s]."""
    from granheat.dem.status import run_status

    rows = []
    for case in ctx.dem_cases:
        folder = ctx.folder / "dem" / case.name
        if not folder.is_dir():
            continue
        st = run_status(folder)
        seconds, counted = st["wall_seconds"], st["wall_steps"]
        rows.append({"case": case.name, "phase": st["phase"], "steps": st["step"],
                     "counted_steps": counted, "wall_s": seconds,
                     "steps_per_s": counted / seconds if seconds > 0 else math.nan,
                     "forked_from": Path(st["forked_from"]).name if st["forked_from"] else ""})
    if rows:
        write_table(ctx.folder, tables.DEM_TIMES, rows)
    return math.fsum(r["wall_s"] for r in rows)


def run(ctx: StepContext) -> None:
    """claims.csv and the self-contained report.html."""
    from granheat.study.claims import all_claims, conclusions
    from granheat.study.report import Figure, ReportContent, write_report

    folder = ctx.folder
    claims = all_claims(folder)
    write_table(folder, tables.CLAIMS, [c.__dict__ for c in claims])
    mpr = ctx.study.mpr
    synthetic = len(mpr.sweeps) < (len(ctx.study.particles) * len(mpr.temperatures)
                                   * len(mpr.velocities))
    figures = []
    for p in ctx.study.particles:
        for t in ctx.study.mpr.temperatures:
            name = f"fig1d_{p}_{t - 273.15:.0f}C"
            figures.append(Figure(name, f"Fig. 1d / S8: {p} at {t - 273.15:.0f} °C",
                                  f"figures/{name}.png", "fig1d.csv",
                                  "Sweeps (points; synthetic unless the study names "
                                  "measured files, see the title) and fitted model (lines)."))
    for spec in FIGURES[:2] + tuple(_micromechanics_figures(folder)) + FIGURES[2:]:
        figures.append(Figure(*spec))
    figures = [f for f in figures if (folder / f.png).exists()]
    timings = dict(ctx.timings)
    dem_seconds = _dem_run_times(ctx)
    if dem_seconds:
        timings[DEM_TOTAL] = dem_seconds
    title = f"granheat study: {ctx.study.name}" + (" (INTERIM)" if ctx.interim_note else "")
    content = ReportContent(
        title=title, inputs=ctx.inputs_text, figures=figures,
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
        + ([ctx.interim_note] if ctx.interim_note else []))
    content.tables = [(t, c) for t, c in content.tables if (folder / c).exists()]
    write_report(content, folder)
