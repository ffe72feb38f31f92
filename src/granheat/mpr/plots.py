"""Figures of the forward model and of fits in the paper's form (Fig. 1d and S8: |theta_s| vs
1/sqrt(omega))."""

import math

import numpy as np
from matplotlib.figure import Figure


def inverse_sqrt_omega(frequencies) -> np.ndarray:
    """1/sqrt(omega) [s^0.5] for frequencies [Hz], the abscissa of Fig. 1d."""
    return 1.0 / np.sqrt(2.0 * np.pi * np.asarray(frequencies, dtype=float))


def plot_sweeps(sweeps, labels, ax=None, *, title: str | None = None):
    """|theta_s| [K] against 1/sqrt(omega) [s^0.5] for several sweeps, one line each (the
    form of Fig. 1d).

    Parameters
    ----------
    sweeps : sequence of Sweep
        The forward sweeps.
    labels : sequence of str
        One legend label per sweep.
    ax : matplotlib.axes.Axes, optional
        Where to draw; None draws on a new figure.
    title : str, optional
        The axes' title.

    Returns
    -------
    matplotlib.axes.Axes
        The axes drawn on.
    """
    if ax is None:
        ax = Figure(figsize=(5.5, 4.2)).subplots()
    for s, label in zip(sweeps, labels, strict=True):
        x = inverse_sqrt_omega(s.frequencies)
        order = np.argsort(x)
        ax.plot(x[order], s.amplitude[order], "o-", ms=4, label=label)
    ax.set_xlabel(r"$1/\sqrt{\omega}$ (s$^{1/2}$)")
    ax.set_ylabel(r"$|\theta_s|$ (K)")
    ax.set_xlim(left=0)
    ax.set_ylim(bottom=0)
    ax.legend(frameon=False)
    if title:
        ax.set_title(title)
    ax.figure.tight_layout()
    return ax


def plot_fit(result, ax=None, residual_ax=None, dataset: int = 0, phase_ax=None,
             phase_residual_ax=None):
    """A fit: |theta_s| data with error bars and the fitted model vs 1/sqrt(omega) (the
    form of Fig. 1d / S8), with normalised residuals below.

    For a fit of amplitude and phase a second column shows the phase. The legend gives the
    fitted values with their standard errors (lengths in µm), the title chi2_red and the
    condition number.

    Parameters
    ----------
    result : FitResult
        The fit (:class:`~granheat.mpr.fit.FitResult`).
    ax : matplotlib.axes.Axes, optional
        Axes of the amplitude; None draws all panels on a new figure.
    residual_ax : matplotlib.axes.Axes, optional
        Axes of the amplitude's residuals.
    dataset : int, optional
        Which sweep of a global fit to draw.
    phase_ax : matplotlib.axes.Axes, optional
        Axes of the phase (a fit with ``use_phase``).
    phase_residual_ax : matplotlib.axes.Axes, optional
        Axes of the phase's residuals.

    Returns
    -------
    matplotlib.axes.Axes
        The amplitude's axes.
    """
    from granheat.mpr.fit import model_phasor, with_error

    phase = result.use_phase
    if ax is None:
        fig = Figure(figsize=(10 if phase else 5.5, 5.5))
        axes = fig.subplots(2, 2 if phase else 1, sharex=True, squeeze=False,
                            gridspec_kw={"height_ratios": [3, 1]})
        ax, residual_ax = axes[0, 0], axes[1, 0]
        if phase:
            phase_ax, phase_residual_ax = axes[0, 1], axes[1, 1]
        fig.set_layout_engine("tight")
    d = result.data[dataset]
    x = 1.0 / np.sqrt(2 * math.pi * d.frequency)
    fine = np.geomspace(d.frequency.min(), d.frequency.max(), 60)
    xf = 1.0 / np.sqrt(2 * math.pi * fine)
    th = model_phasor(result.cases[dataset], fine, result.rtol)
    label = ", ".join(f"{p.name} = {with_error(p.value, result.stderr[i], p.unit)}"
                      for i, p in enumerate(result.params))
    ax.errorbar(x, d.amplitude, yerr=d.amplitude_std, fmt="o", ms=4, capsize=2,
                label="data")
    ax.plot(xf, np.abs(th), "-", label=f"fit: {label}")
    ax.set_ylabel(r"$|\theta_s|$ [K]")
    ax.legend(fontsize=7)
    meta = ", ".join(f"{k} {v}" for k, v in d.metadata.as_dict().items())
    merit = (rf"$\chi^2_{{red}}$ = {result.reduced_chi2:.3g}, condition "
             f"{result.condition_number:.3g}")
    ax.set_title(f"{meta}\n{merit}" if meta else merit, fontsize=8)
    n = d.n_points
    start = sum(dd.n_points for dd in result.data[:dataset])
    weighted = "known" in result.noise_model or phase
    xlabel = r"$1/\sqrt{\omega}$ [s$^{1/2}$]"
    panels = [(ax, residual_ax, result.residuals[start:start + n])]
    if phase and phase_ax is not None:
        total = sum(dd.n_points for dd in result.data)
        phase_ax.errorbar(x, np.degrees(d.phase), yerr=None if d.phase_std is None
                          else np.degrees(d.phase_std), fmt="o", ms=4, capsize=2,
                          label="data")
        phase_ax.plot(xf, np.degrees(np.angle(th)), "-", label="fit")
        phase_ax.set_ylabel(r"phase of $\theta_s$ [deg]")
        phase_ax.legend(fontsize=7)
        panels.append((phase_ax, phase_residual_ax,
                       result.residuals[total + start:total + start + n]))
    for main, below, r in panels:
        if below is None:
            main.set_xlabel(xlabel)
            continue
        below.axhline(0, color="0.5", lw=0.8)
        below.plot(x, r, "o", ms=4)
        below.set_ylabel("residual / sigma" if weighted else "residual [K]")
        below.set_xlabel(xlabel)
    return ax
