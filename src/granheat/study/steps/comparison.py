"""The comparison step: the DEM results beside the MPR fits. Writes ``fig3c.csv``,
``figures/fig3c.png``; ``fig4d.csv``, ``figures/fig4d.png``; ``keff_T.csv``,
``figures/keff_T.png``; ``wall_gap.csv``, ``figures/wall_gap.png``."""

import math
from pathlib import Path

import numpy as np

from granheat.outputs import save_figure
from granheat.plotting import span_from_zero
from granheat.study import tables
from granheat.study.steps.conduction import group_means
from granheat.study.steps.context import StepContext
from granheat.study.tables import read_table, temperature_key, write_table


def run(ctx: StepContext) -> None:
    """Fig. 3c (k_eff of DEM samples vs the MPR fits, against U) and Fig. 4d (L_D against the
    measured D_air increment)."""
    from matplotlib.figure import Figure

    study, folder = ctx.study, ctx.folder
    mpr = read_table(folder, tables.MPR_SUMMARY)
    keff = read_table(folder, tables.KEFF)
    dem = read_table(folder, tables.DEM_SUMMARY)
    t_ref = min(study.conduction.temperatures)
    packing_gap = _wall_gap_figure(ctx, mpr, t_ref)

    # Fig. 3c, and (beyond the paper) the bed at rest against T
    means = {**group_means(keff, "k_eff"),
             **_extra_means(folder, tables.WALL_RESISTANCE, "k_first_1.3Dp", "first_1.3Dp"),
             **_extra_means(folder, tables.MPR_VIEW, "k_eff", "mpr_view", at_rest=True)}
    _keff_figure(ctx, mpr, means, "fig3c", "U")
    _keff_figure(ctx, mpr, means, "keff_T", "T")

    # Fig. 4d
    rows = []
    for p in study.particles:
        d = {}
        for r in mpr:
            if r["fit"] == "individual" and r["material"] == p and r["parameter"] == "d_air":
                d.setdefault(r["velocity_m_s"], []).append(r["mean"])
        if 0.0 not in d:
            continue
        d0, e0 = _mean_se(d[0.0])
        g0 = packing_gap.get((p, 0.0), (math.nan, math.nan))
        for r in dem:
            u = r["U_target_m_s"]
            if r["particles"] == p and u > 0 and u in d:
                g = packing_gap.get((p, u), (math.nan, math.nan))
                du, eu = _mean_se(d[u])
                rows.append({"particles": p, "U_m_s": u, "L_D_m": r["L_D_m"],
                             "dD_air_packing_m": g[0] - g0[0],
                             "dD_air_packing_m_err": math.hypot(g[1], g0[1]),
                             "L_D_m_err": r["L_D_m_err"], "L_D_msd_m": r["L_D_msd_m"],
                             "L_D_msd_m_err": r["L_D_msd_m_err"],
                             "dD_air_m": du - d0, "dD_air_m_err": math.hypot(eu, e0),
                             "notes": r.get("notes", "")})
    band = _reading_band(read_table(folder, tables.READINGS))
    fig = Figure(figsize=(5, 4.8))
    ax = fig.subplots()
    for i, p in enumerate(study.particles):
        pts = [r for r in rows if r["particles"] == p]
        colour = f"C{i}"
        if p in band:
            bu, lo, hi = band[p]
            label = f"{p}: L_D, the readings of Eq. 4"
            if len(bu) > 1:
                ax.fill_between(bu * 1e3, lo * 1e6, hi * 1e6, color=colour, alpha=0.15, lw=0,
                                label=label)
            else:  # one flowing velocity: the range as a bar of its own
                ax.bar(bu * 1e3, (hi - lo) * 1e6, bottom=lo * 1e6, width=0.1 * bu[0] * 1e3,
                       color=colour, alpha=0.15, lw=0, label=label)
        if pts:
            u = np.array([r["U_m_s"] for r in pts]) * 1e3
            ax.errorbar(u, [r["L_D_m"] * 1e6 for r in pts],
                        yerr=[np.nan_to_num(r["L_D_m_err"]) * 1e6 for r in pts], fmt="o-",
                        color=colour, capsize=2, label=f"{p}: L_D (DEM, Eq. 6)")
            ax.errorbar(u, [r["L_D_msd_m"] * 1e6 for r in pts],
                        yerr=[np.nan_to_num(r["L_D_msd_m_err"]) * 1e6 for r in pts],
                        fmt="D:", color=colour, capsize=2, mfc="none",
                        label=f"{p}: L_D with the MSD's D_yy at D_p/U (DEM)")
            ax.errorbar(u, [r["dD_air_m"] * 1e6 for r in pts],
                        yerr=[np.nan_to_num(r["dD_air_m_err"]) * 1e6 for r in pts], fmt="s--",
                        color=colour, capsize=2, label=f"{p}: ΔD_air (MPR)")
            ax.errorbar(u, [r["dD_air_packing_m"] * 1e6 for r in pts],
                        yerr=[np.nan_to_num(r["dD_air_packing_m_err"]) * 1e6 for r in pts],
                        fmt="v-.", color=colour, capsize=2, mfc="none",
                        label=f"{p}: ΔD_air of the packing's wall resistance (DEM)")
    ratio = _cross_particle_text(rows)
    if ratio:
        ax.set_title(ratio, fontsize=7)
    ax.set_xlabel("U (mm/s)")
    ax.set_ylabel("length (µm)")
    span_from_zero(ax, [r["U_m_s"] * 1e3 for r in rows]
                   + [u * 1e3 for bu, _, _ in band.values() for u in bu])
    if rows or band:
        ax.legend(fontsize=6, frameon=False, loc="upper center", bbox_to_anchor=(0.5, -0.2))
    fig.tight_layout()
    save_figure(fig, folder / "figures" / "fig4d.png")
    write_table(folder, tables.FIG4D, rows)


def _mean_se(values) -> tuple[float, float]:
    """Mean and standard error of replicate fits (0 for a single one)."""
    v = np.asarray(values, float)
    return float(v.mean()), float(v.std(ddof=1) / math.sqrt(v.size)) if v.size > 1 else 0.0


def _reading_band(readings: list[dict]) -> dict:
    """{particles: (U [m/s], lowest L_D [m], highest L_D [m])} over the readings of Eq. 4
    (the rows of readings.csv), per flowing velocity (the band of Fig. 4d)."""
    by: dict = {}
    for r in readings:
        L = r["L_D_m"]
        if math.isfinite(L) and r["U_target_m_s"] > 0:
            by.setdefault(r["particles"], {}).setdefault(r["U_target_m_s"], []).append(L)
    return {p: (np.array(sorted(v)), np.array([min(v[u]) for u in sorted(v)]),
                np.array([max(v[u]) for u in sorted(v)])) for p, v in by.items()}


def _cross_particle_text(rows: list[dict]) -> str:
    """The title of Fig. 4d: L_D and ΔD_air of one particle type over another's at each
    common velocity (the cross-particle claim)."""
    by = {(r["particles"], r["U_m_s"]): r for r in rows}
    parts = []
    for u in sorted({u for _, u in by}):
        types = sorted(p for p, uu in by if uu == u)
        for b in types[1:]:
            ra, rb = by[(types[0], u)], by[(b, u)]
            parts.append(f"{u * 1e3:g} mm/s: L_D {types[0]}/{b} = "
                         f"{ra['L_D_m'] / rb['L_D_m']:.2f}, ΔD_air "
                         f"{ra['dD_air_m'] / rb['dD_air_m']:.2f}")
    return "; ".join(parts)


#: The series of the k_eff(T) figure: (sample of the means, marker, colour), as in Fig. 3c.
SERIES = (("bulk", "s-", "C0"), ("near_wall", "o-", "C1"), ("mpr_depth", "D-", "C2"),
          ("first_1.3Dp", "v:", "C3"), ("mpr_view", "P--", "C5"))


def _keff_figure(ctx: StepContext, mpr: list[dict], means: dict, name: str, against: str) -> None:
    """k_eff of the DEM samples (``means``: group means keyed (run, particles, U, T,
    sample)) beside the MPR fits, one panel per particle type: against U at the lowest
    conduction temperature (``against`` "U": Fig. 3c) or, beyond the paper, the bed at
    rest against T ("T"). Writes ``figures/NAME.png`` and ``NAME.csv``."""
    from matplotlib.figure import Figure

    study = ctx.study
    t_ref = min(study.conduction.temperatures)
    if against == "U":
        column, shown = "U_m_s", lambda x: x * 1e3

        def at(u, t):
            return u if temperature_key(t) == temperature_key(t_ref) else None
    else:
        column, shown = "temperature_K", lambda x: x - 273.15

        def at(u, t):
            return t if u == 0.0 else None
    rows = []
    fig = Figure(figsize=(5 * len(study.particles), 4.6))
    axes = fig.subplots(1, len(study.particles), squeeze=False)
    for ax, p in zip(axes[0], study.particles, strict=True):
        series = [(f"DEM {sample}", f"DEM + network, {sample}", marker, color,
                   sorted((x, m, e) for (_, pp, u, t, smp), (m, e, _) in means.items()
                          if pp == p and smp == sample and (x := at(u, t)) is not None))
                  for sample, marker, color in SERIES]
        fits = sorted((x, r["mean"], r["std"]) for r in mpr
                      if r["fit"] == "individual" and r["material"] == p
                      and r["parameter"] == "k_eff"
                      and (x := at(r["velocity_m_s"], r["temperature_K"])) is not None)
        drawn = []
        for source, label, marker, color, pts in series + [("MPR fit", "MPR fit", "^-", "C4",
                                                            fits)]:
            rows += [{"particles": p, "source": source, column: x, "k_eff": k,
                      "k_eff_std": e} for x, k, e in pts]
            drawn += [shown(x) for x, _, _ in pts]
            if pts:
                x, k, e = np.array(pts).T
                ax.errorbar(shown(x), k, yerr=np.nan_to_num(e), fmt=marker, color=color,
                            capsize=2, label=label)
        if against == "U":
            _velocity_panel(ax, r"$k_{eff}$ (W/m/K)", p, t_ref)
        else:
            _panel(ax, "T (°C)", r"$k_{eff}$ (W/m/K)", f"{p}, bed at rest")
        span_from_zero(ax, drawn)
    _save_figure_and_table(fig, ctx.folder, tables.TABLES[f"{name}.csv"], rows)


def _extra_means(folder: Path, table: tables.Table, column: str, sample: str,
                 at_rest: bool = False) -> dict:
    """:func:`group_means` of ``column`` of a per-wall ``table`` of the study ``folder``
    (wall_resistance.csv, mpr_view.csv), keyed like keff.csv's with the name ``sample``; {}
    without the file. ``at_rest``: only the rows of mpr_view.csv that see the structure
    alone."""
    rows = read_table(folder, table)
    if at_rest:
        rows = [r for r in rows if r["seen_at_m_s"] == 0.0]
    return {k + (sample,): v for k, v in group_means(rows, column, sample=False,
                                                     table=table).items()}


def _wall_gap_figure(ctx: StepContext, mpr: list[dict], t_ref: float) -> dict:
    """The air gap of the packings' wall resistance (D_air = R_NW k_air, mean over walls
    and frames) against U at ``t_ref`` [K], beside the MPR fits (beyond the paper):
    ``figures/wall_gap.png`` and ``wall_gap.csv``. Returns {(particles, U [m/s]): (mean
    [m], standard error [m])}."""
    from matplotlib.figure import Figure

    study, folder = ctx.study, ctx.folder
    means = {**_extra_means(folder, tables.WALL_RESISTANCE, "D_air_m", "DEM packing"),
             **_extra_means(folder, tables.MPR_VIEW, "D_air_m", "DEM through the MPR model",
                            at_rest=True)}
    at_t = {(p, u, source): (m, e) for (_, p, u, t, source), (m, e, _) in means.items()
            if temperature_key(t) == temperature_key(t_ref)}
    out = {(p, u): v for (p, u, source), v in at_t.items() if source == "DEM packing"}
    rows = [{"particles": p, "source": source, "U_m_s": u, "D_air_m": m, "D_air_std": e}
            for (p, u, source), (m, e) in sorted(at_t.items())]
    rows += [{"particles": r["material"], "source": "MPR fit",
              "U_m_s": r["velocity_m_s"], "D_air_m": r["mean"], "D_air_std": r["std"]}
             for r in mpr
             if r["fit"] == "individual" and r["parameter"] == "d_air"
             and temperature_key(r["temperature_K"]) == temperature_key(t_ref)]
    fig = Figure(figsize=(5 * len(study.particles), 4.6))
    axes = fig.subplots(1, len(study.particles), squeeze=False)
    for ax, p in zip(axes[0], study.particles, strict=True):
        for source, marker, color in (("DEM packing", "v-", "C0"), ("MPR fit", "^-", "C1"),
                                      ("DEM through the MPR model", "P--", "C5")):
            pts = sorted((r["U_m_s"], r["D_air_m"], r["D_air_std"]) for r in rows
                         if r["particles"] == p and r["source"] == source)
            if pts:
                u, d, e = np.array(pts).T
                ax.errorbar(u * 1e3, d * 1e6, yerr=np.nan_to_num(e) * 1e6, fmt=marker,
                            color=color, capsize=2,
                            label={"DEM packing": "R_NW k_air of the DEM packing"}.get(
                                source, source))
        span_from_zero(ax, [r["U_m_s"] * 1e3 for r in rows if r["particles"] == p])
        _velocity_panel(ax, r"$D_{air}$ (µm)", p, t_ref)
    _save_figure_and_table(fig, folder, tables.WALL_GAP, rows)
    return out


def _velocity_panel(ax, ylabel: str, particles: str, t_ref: float) -> None:
    """Axis labels, title and legend of a panel against U, for ``particles`` at ``t_ref``."""
    _panel(ax, "U (mm/s)", ylabel, f"{particles}, {t_ref - 273.15:.0f} °C")


def _panel(ax, xlabel: str, ylabel: str, title: str) -> None:
    """Axis labels, title and legend of a comparison panel."""
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.set_title(title, fontsize=9)
    # below the axes: with six series on a panel no corner inside it is free
    ax.legend(fontsize=7, frameon=False, loc="upper center", bbox_to_anchor=(0.5, -0.18),
              ncol=2)


def _save_figure_and_table(fig, folder: Path, table: tables.Table, rows) -> None:
    """figures/NAME.png and the data behind it, ``table`` (NAME.csv)."""
    fig.tight_layout()
    save_figure(fig, folder / "figures" / f"{Path(table.path).stem}.png")
    write_table(folder, table, rows)


