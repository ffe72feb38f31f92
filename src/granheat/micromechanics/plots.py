"""Figures in the form of the paper's: Figs. 3d, 3e, 4a-d, 5, S5 and S11.

Each ``plot_x(analyses, ax=None) -> ax`` takes a list of
:class:`~granheat.micromechanics.RunAnalysis` (one curve per run, labelled with its bed
velocity) and draws with error bars; :func:`save_all` writes them.
"""

import numpy as np
from matplotlib.figure import Figure

from granheat.outputs import save_figure
from granheat.plotting import span_from_zero


def _axes(ax):
    if ax is None:
        ax = Figure(figsize=(4.5, 3.4), layout="constrained").subplots()
    return ax


def _label(a):
    return f"{a.label} (U = {a.velocity * 1e3:.3g} mm/s)"


def _profile(analyses, name, ax, scale=1.0, ylabel="", **kw):
    ax = _axes(ax)
    for a in analyses:
        r = a.profiles
        ax.errorbar(r.y_dp, r.value(name) * scale, yerr=r.error(name) * scale, fmt="o-",
                    ms=2.5, lw=1, capsize=1.5, label=_label(a), **kw)
    ax.set_xlabel("y / D_p")
    ax.set_ylabel(ylabel)
    ax.legend(fontsize=7)
    return ax


def plot_solid_fraction(analyses, ax=None):
    """Fig. 3d: solid fraction against distance from the wall."""
    return _profile(analyses, "solid_fraction", ax, ylabel="solid fraction ν")


def plot_coordination(analyses, axes=None):
    """Fig. 3e: (a) mean coordination number against bed velocity, (b) its distribution
    per run (the contact criterion in the title); returns both axes."""
    if axes is None:
        axes = Figure(figsize=(8, 3.2), layout="constrained").subplots(1, 2)
    u = [a.velocity * 1e3 for a in analyses]
    z = [a.profiles.mean_coordination() for a in analyses]
    axes[0].errorbar(u, [v for v, _ in z], yerr=[e for _, e in z], fmt="s-", capsize=2)
    axes[0].set_xlabel("U (mm/s)")
    axes[0].set_ylabel("average coordination number")
    span_from_zero(axes[0], u)
    width = 0.8 / max(len(analyses), 1)
    for k, a in enumerate(analyses):
        counts, fraction = a.profiles.coordination_distribution()
        axes[1].bar(counts + (k - (len(analyses) - 1) / 2) * width, fraction, width,
                    label=_label(a))
    axes[1].set_xlabel("contacts per particle")
    axes[1].set_ylabel("fraction of particles")
    axes[1].legend(fontsize=7)
    contacts = analyses[0].profiles.contacts if analyses else None
    if contacts is not None:
        axes[0].figure.suptitle(contacts.describe(), fontsize=8)
    return axes


def plot_fluctuation_and_diffusivity(analyses, axes=None):
    """Figs. 4a-b: v'_y (left axis) and D_yy (right) against y / D_p; returns both axes."""
    if axes is None:
        ax1 = Figure(figsize=(5.5, 4.2), layout="constrained").subplots()
        ax2 = ax1.twinx()
    else:
        ax1, ax2 = axes
    for a in analyses:
        r = a.profiles
        line = ax1.errorbar(r.y_dp, r.value("v_fluct_y") * 1e3, yerr=r.error("v_fluct_y") * 1e3,
                            fmt="o-", ms=2.5, lw=1, capsize=1.5, label=f"v'_y, {_label(a)}")
        ax2.errorbar(r.y_dp, r.value("D_yy") * 1e9, yerr=r.error("D_yy") * 1e9, fmt="s--",
                     ms=2.5, lw=1, capsize=1.5, color=line[0].get_color(), alpha=0.7,
                     label=f"D_yy, {_label(a)}")
    ax1.set_xlabel("y / D_p")
    ax1.set_ylabel("v'_y (mm/s), circles")
    ax2.set_ylabel("D_yy (10⁻⁹ m²/s), squares")
    # one legend for the series of both axes, below them: inside, the right axis's data
    # would be drawn over it
    h1, l1 = ax1.get_legend_handles_labels()
    h2, l2 = ax2.get_legend_handles_labels()
    ax1.legend(h1 + h2, l1 + l2, fontsize=7, frameon=False, loc="upper center",
               bbox_to_anchor=(0.5, -0.16), ncol=2)
    return ax1, ax2


def plot_first_layer_diffusivity(analyses, ax=None):
    """Fig. 4c: D_yy of the first wall-adjacent layer against U (both T readings, and the
    MSD value where available)."""
    ax = _axes(ax)
    u = np.array([a.velocity * 1e3 for a in analyses])
    for name, fmt in (("D_yy_transverse", "o-"), ("D_yy_isotropic", "^--")):
        v = np.array([a.first_layer[name] for a in analyses])
        ax.errorbar(u, v[:, 0] * 1e9, yerr=v[:, 1] * 1e9, fmt=fmt, capsize=2,
                    label=f"kinetic theory, T {name.split('_')[-1]}")
    msd = np.array([a.summary()["first_layer_D_yy_msd"] for a in analyses])
    msd_err = np.array([a.summary()["first_layer_D_yy_msd_err"] for a in analyses])
    if np.any(np.isfinite(msd)):
        ax.errorbar(u, msd * 1e9, yerr=msd_err * 1e9, fmt="D:", capsize=2,
                    label="mean-square displacement")
    ax.set_xlabel("U (mm/s)")
    ax.set_ylabel("first-layer D_yy (10⁻⁹ m²/s)")
    span_from_zero(ax, u)
    ax.legend(fontsize=7)
    return ax


def plot_air_gap(analyses, ax=None):
    """Fig. 4d: L_D and the predicted D_air(U) = D_air(0) + L_D against U, with the L_D of
    the MSD's D_yy where available (beyond the paper)."""
    ax = _axes(ax)
    u = np.array([a.velocity * 1e3 for a in analyses])
    ax.errorbar(u, [a.diffusion_length * 1e6 for a in analyses],
                yerr=[a.diffusion_length_err * 1e6 for a in analyses], fmt="o-", capsize=2,
                label="L_D (Eq. 6)")
    msd = np.array([a.diffusion_length_msd for a in analyses]).reshape(-1, 2)
    if np.any(np.isfinite(msd[:, 0])):
        ax.errorbar(u, msd[:, 0] * 1e6, yerr=msd[:, 1] * 1e6, fmt="D:", mfc="none",
                    capsize=2, label="L_D with the MSD's D_yy")
    gap = np.array([a.air_gap for a in analyses])
    if np.any(np.isfinite(gap)):
        ax.errorbar(u, gap * 1e6, yerr=[a.air_gap_err * 1e6 for a in analyses], fmt="s-",
                    capsize=2, label="D_air(0) + L_D")
    ax.set_xlabel("U (mm/s)")
    ax.set_ylabel("length (µm)")
    span_from_zero(ax, u)
    ax.legend(fontsize=7)
    return ax


def plot_p_center(analyses, ax=None):
    """Fig. 5: P_center (Eq. 7) against y / D_p, with the unbiased value 0.5."""
    ax = _profile(analyses, "P_center", ax, ylabel="P_center")
    ax.axhline(0.5, color="k", lw=0.7, ls=":")
    return ax


def plot_velocity(analyses, ax=None):
    """Fig. S5: the flow velocity against y / D_p (the plug-flow check) as in the paper, a
    speed in the direction of each run's mean flow (the bed's downward flow reads positive,
    where the flow axis ``v_mean_z`` keeps the lab's sign), each run's bed velocity U dotted."""
    ax = _axes(ax)
    for a in analyses:
        r = a.profiles
        v, err = r.value("v_mean_z") * 1e3, r.error("v_mean_z") * 1e3
        along = -1.0 if np.nanmean(v) < 0 else 1.0
        line = ax.errorbar(r.y_dp, along * v, yerr=err, fmt="o-", ms=2.5, lw=1, capsize=1.5,
                           label=_label(a))
        ax.axhline(a.velocity * 1e3, color=line[0].get_color(), lw=0.7, ls=":")
    ax.set_xlabel("y / D_p")
    ax.set_ylabel("speed along the mean flow (mm/s)")
    ax.legend(fontsize=7)
    return ax


def plot_kinetic_energy(analyses, axes=None):
    """Fig. S11: (a) mean translational and (b) rotational kinetic energy per particle; beyond
    the paper, (c) the translational energy of the fluctuations in the x-y plane of Fig. 3a
    (without the mean flow and the streamwise scatter) and (d) the rotational energy about
    the bin's mean spin. Returns the four axes."""
    if axes is None:
        axes = Figure(figsize=(8, 6.2), layout="constrained").subplots(2, 2)
    axes = np.ravel(axes)
    _profile(analyses, "E_trans", axes[0], ylabel="E_k,t per particle (J)")
    _profile(analyses, "E_rot", axes[1], ylabel="E_k,r per particle (J)")
    _profile(analyses, "E_trans_fluct_xy", axes[2],
             ylabel="fluctuating E_k,t in x-y (J)")
    _profile(analyses, "E_rot_fluct", axes[3], ylabel="fluctuating E_k,r (J)")
    for ax, tag in zip(axes, "abcd", strict=True):
        ax.set_title(f"({tag})", loc="left", fontsize=9)
    return axes


def save_all(analyses, folder, suffix: str = ".png") -> list:
    """Write every figure for ``analyses`` into ``folder``; returns the paths."""
    from pathlib import Path

    folder = Path(folder)
    makers = {"fig3d_solid_fraction": plot_solid_fraction,
              "fig3e_coordination": plot_coordination,
              "fig4ab_fluctuation_diffusivity": plot_fluctuation_and_diffusivity,
              "fig4c_first_layer_diffusivity": plot_first_layer_diffusivity,
              "fig4d_air_gap": plot_air_gap, "fig5_p_center": plot_p_center,
              "figS5_velocity": plot_velocity, "figS11_kinetic_energy": plot_kinetic_energy}
    paths = []
    for name, make in makers.items():
        out = make(analyses)
        first = out[0] if isinstance(out, (tuple, list, np.ndarray)) else out
        paths.append(save_figure(first.figure, folder / f"{name}{suffix}"))
    return paths
