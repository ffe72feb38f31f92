"""The micromechanics step: profiles, first-layer values, L_D and the predicted D_air of
every DEM run, in ``micromechanics/``: ``profiles.csv``, ``summary.csv``, ``layers.csv``,
``readings.csv`` and the figures of Figs. 3d, 3e, 4a-c, 5, S5, S11."""

import math

import numpy as np

from granheat.study import tables
from granheat.study.steps.context import StepContext
from granheat.study.tables import LAYER_COLUMNS, read_table, write_table


def _stationary_air_gap(ctx: StepContext, particles: str) -> tuple[float, float]:
    """D_air(0) [m] from the MPR fits of the stationary bed (mean and spread over
    temperatures), the reference of Fig. 4d."""
    rows = [r for r in read_table(ctx.folder, tables.MPR_SUMMARY)
            if r["fit"] == "individual" and r["material"] == particles
            and r["parameter"] == "d_air" and r["velocity_m_s"] == 0.0]
    values = np.array([r["mean"] for r in rows])
    if not len(values):
        return math.nan, math.nan
    return float(values.mean()), float(values.std(ddof=1)) if len(values) > 1 else 0.0


def _analyses(ctx: StepContext):
    """The micromechanics of every DEM case (the MSD read at D_p/U wherever the frames
    allow it; the notes say why not elsewhere)."""
    from granheat.materials import material
    from granheat.micromechanics.pipeline import AnalysisOptions, analyze_run

    out = []
    for particles, u, name in ctx.dem_cases:
        d0, d0_err = _stationary_air_gap(ctx, particles)
        mat = material(particles)
        folder = ctx.folder / "dem" / name
        options = AnalysisOptions(density=mat.value("particle_density"),
                                  restitution=mat.value("restitution"),
                                  d_air_stationary=None if math.isnan(d0) else d0,
                                  d_air_stationary_err=0.0 if math.isnan(d0_err) else d0_err)
        out.append((particles, u, analyze_run(folder, options, progress=ctx.progress)))
    return out


def run(ctx: StepContext) -> None:
    """Profiles, first-layer values, L_D and the predicted D_air of every DEM run; the
    layers of every layout (layers.csv) and L_D under every reading of Eq. 4
    (readings.csv)."""
    from granheat.micromechanics.layers import LAYOUTS, layer_table
    from granheat.micromechanics.pipeline import write_profiles_csv
    from granheat.micromechanics.plots import save_all
    from granheat.micromechanics.readings import eq4_readings

    results = _analyses(ctx)
    out = ctx.folder / "micromechanics"
    analyses = [a for _, _, a in results]
    write_profiles_csv(out / "profiles.csv", analyses)
    rows = [{"particles": p, "U_target_m_s": u, **a.summary()} for p, u, a in results]
    write_table(ctx.folder, tables.DEM_SUMMARY, rows)
    layers, readings = [], []
    for p, u, a in results:
        base = {"run": a.label, "particles": p, "U_target_m_s": u}
        for name in LAYOUTS:
            layers += [{**base, "layout": name, **row}
                       for row in layer_table(a.profiles, name, LAYER_COLUMNS)]
        prof = a.profiles
        end = float(prof.edges[-1])
        bulk = prof.layer(end - prof.diameter, end)["solid_fraction"][0]
        readings += [{**base, "U_m_s": a.velocity, **r} for r in eq4_readings(
            a.first_layer, bulk, prof.diameter, prof.restitution,
            a.velocity if math.isfinite(a.diffusion_length) else math.nan, a.velocity_err)]
    write_table(ctx.folder, tables.LAYERS, layers)
    write_table(ctx.folder, tables.READINGS, readings)
    save_all(analyses, out)


