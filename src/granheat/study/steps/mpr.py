"""The MPR step: sweeps -> campaign fits (Fig. 2), Fig. 1d / S8 per case, and Fig. S9.

Writes ``mpr/`` (the sweeps, the campaign manifest, ``results.csv``, ``summary.csv``,
``fig2.png``), ``figures/fig1d_*.png`` with ``fig1d.csv`` and ``figures/figS9.png`` with
``figS9.csv``.
"""

import math
from dataclasses import replace
from pathlib import Path

import numpy as np

from granheat.outputs import save_figure
from granheat.study import tables
from granheat.study.steps.context import StepContext
from granheat.study.tables import condition_key, write_table


def run(ctx: StepContext) -> None:
    """Sweeps -> campaign fits (Fig. 2), Fig. 1d / S8 per case, and Fig. S9."""
    from granheat.mpr.campaign import run_campaign, summarise, write_manifest, write_outputs
    from granheat.study.measurements import campaign_of, write_sweeps

    study, folder = ctx.study, ctx.folder
    mpr = folder / "mpr"
    sweeps = mpr / "sweeps"
    entries = write_sweeps(study, sweeps)
    campaign = campaign_of(entries, sweeps, mpr, ctx.workers)
    write_manifest(campaign, campaign.source)  # for the user: granheat mpr fit-campaign
    outcome = run_campaign(campaign, progress=ctx.progress)
    write_outputs(campaign, outcome)
    summary = summarise(outcome["rows"])
    write_table(folder, tables.MPR_ENTRIES, entries)
    _fig1d(ctx, sweeps, entries, summary)
    _figs9(ctx, summary)


def _fig1d(ctx: StepContext, sweeps: Path, entries, summary) -> None:
    from granheat.study.measurements import fitted_values, plot_sweeps_and_fits

    fitted = fitted_values(summary)
    figures = ctx.folder / "figures"
    rows = []
    for p in ctx.study.particles:
        for t in ctx.study.mpr.temperatures:
            ax = plot_sweeps_and_fits(ctx.study, sweeps, entries, fitted, p, t)
            save_figure(ax.figure, figures / f"fig1d_{p}_{t - 273.15:.0f}C.png")
            for u in ctx.study.mpr.velocities:
                fit = fitted.get((p, *condition_key(t, u)), {})
                rows.append({"particles": p, "temperature_K": t, "velocity_m_s": u,
                             "k_eff_fit": fit.get("k_eff", (math.nan,))[0],
                             "d_air_fit_m": fit.get("d_air", (math.nan,))[0]})
    write_table(ctx.folder, tables.FIG1D, rows)


def _figs9(ctx: StepContext, summary) -> None:
    """Fig. S9 for the first particle type: the sensitivities at the paper's reported k_eff
    and D_air, or at the fitted ones for particles the paper did not measure."""
    from matplotlib.figure import Figure

    from granheat.mpr.presets import PARTICLES, paper_case
    from granheat.mpr.sensitivity import plot_sensitivity, sensitivities
    from granheat.study.measurements import fitted_values

    study = ctx.study
    p = study.particles[0]
    fitted = fitted_values(summary) if p not in PARTICLES else {}
    u = 0.010 if 0.010 in study.mpr.velocities else max(study.mpr.velocities)
    rows = []
    temps = study.mpr.temperatures
    fig = Figure(figsize=(4.2 * len(temps), 3.6))
    axes = fig.subplots(1, len(temps), squeeze=False)
    freqs = np.geomspace(0.03, 10.0, 16)  # the range of Fig. S9
    for ax, t in zip(axes[0], temps, strict=True):
        fit = fitted.get((p, *condition_key(t, u)), {})
        case = replace(paper_case(p, t, u, k_eff=fit.get("k_eff", (None,))[0],
                                  d_air=fit.get("d_air", (None,))[0]),
                       frequencies=tuple(freqs))
        sens = sensitivities(case, ("k_eff", "d_air"))
        plot_sensitivity(sens, ax=ax, others=False)
        ax.set_title(f"{p}, {t - 273.15:.0f} °C, U = {u * 1e3:g} mm/s", fontsize=9)
        for i, f in enumerate(sens.frequency):
            rows.append({"particles": p, "temperature_K": t, "velocity_m_s": u,
                         "frequency_Hz": f, "S_k_eff": sens.column("k_eff")[i],
                         "S_d_air": sens.column("d_air")[i]})
    fig.tight_layout()
    save_figure(fig, ctx.folder / "figures" / "figS9.png")
    write_table(ctx.folder, tables.FIGS9, rows)


