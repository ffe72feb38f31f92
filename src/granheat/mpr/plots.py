"""Figures of the forward model in the paper's form (Fig. 1d: |theta_s| vs 1/sqrt(omega))."""

import numpy as np
from matplotlib.figure import Figure


def inverse_sqrt_omega(frequencies) -> np.ndarray:
    """1/sqrt(omega) [s^0.5] for frequencies [Hz], the abscissa of Fig. 1d."""
    return 1.0 / np.sqrt(2.0 * np.pi * np.asarray(frequencies, dtype=float))


def plot_sweeps(sweeps, labels, ax=None, *, title: str | None = None):
    """|theta_s| [K] against 1/sqrt(omega) [s^0.5] for several :class:`Sweep` results, one
    line each (Fig. 1d form); the upper axis gives the frequency in Hz. Returns the axes."""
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
