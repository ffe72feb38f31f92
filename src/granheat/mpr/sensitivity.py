"""Sensitivity of the MPR signal to each case parameter, and experiment design (S6 II, Fig. S9).

The normalised sensitivity of Eq. S9 is

    S_A(P, f) = (Delta|theta_s| / |theta_s|) / (Delta P / P)

computed in the paper by one forward step Delta P = 0.01 P. granheat uses central
differences with the same 1 % step by default (error O(step^2) instead of O(step); the
paper's one-sided form is ``scheme="forward"``), for every numeric parameter of the case,
and also the phase sensitivity S_phi(P, f) = Delta phi / (Delta P / P) [rad] (not divided by
phi, which may cross zero).

Beyond the paper: with a relative amplitude noise sigma_A/|theta_s| = n_A (and optionally
a phase noise sigma_phi [rad]), the Fisher matrix of the log-parameters is F = J^T J with
J_ij = S_A(P_j, f_i)/n_A (and S_phi/sigma_phi rows), so the predicted relative standard
errors are sqrt(diag(F^-1)). :func:`d_optimal_frequencies` picks the N distinct frequencies
of a log-spaced candidate grid that maximise det F (D-optimal design), by Fedorov exchange.
"""

import math
from dataclasses import dataclass

import numpy as np

from granheat.errors import ConfigError
from granheat.mpr.case import Case
from granheat.mpr.fit import ALIASES, get_value, model_phasor, resolve, set_values

_NAMES = {v: k for k, v in ALIASES.items()}


def display_name(path: str) -> str:
    """``bed.conductivity`` -> ``k_eff``, ``layers.air_gap.thickness`` -> ``d_air``."""
    return _NAMES.get(path, path)


def case_parameters(case: Case) -> list[str]:
    """The dotted paths of every numeric case input with a non-zero value that can change
    |theta_s|: bed and layer properties, heat flux, beam width, surface loss, velocity."""
    paths = ["bed.conductivity", "bed.density", "bed.specific_heat"]
    if math.isfinite(case.bed.depth) and case.bed.back != "semi-infinite":
        paths.append("bed.depth")
    if case.bed.velocity != 0:
        paths.append("bed.velocity")
    for layer in case.layers:
        for attr in ("thickness", "conductivity", "density", "specific_heat"):
            paths.append(f"layers.{layer.name}.{attr}")
    paths.append("source.heat_flux")
    if math.isfinite(case.source.beam_width):
        paths.append("source.beam_width")
    if case.surface.emissivity > 0:
        paths.append("surface.emissivity")
    if case.surface.convection > 0:
        paths.append("surface.convection")
    return paths


@dataclass(frozen=True, eq=False)
class Sensitivity:
    """Normalised sensitivities at ``frequency`` [Hz] (rows) for ``paths`` (columns):
    ``amplitude`` (Eq. S9, dimensionless) and ``phase`` [rad per unit relative change];
    ``theta`` the nominal phasors [K]; ``step`` and ``scheme`` of the differences."""

    frequency: np.ndarray
    paths: tuple
    amplitude: np.ndarray
    phase: np.ndarray
    theta: np.ndarray
    step: float
    scheme: str

    @property
    def names(self) -> list[str]:
        return [display_name(p) for p in self.paths]

    def column(self, name: str, phase: bool = False) -> np.ndarray:
        j = list(self.paths).index(resolve(name))
        return (self.phase if phase else self.amplitude)[:, j]

    def table(self) -> str:
        """Text table of S_A (Eq. S9): one row per parameter, one column per frequency."""
        names = self.names
        width = max(len(n) for n in names)
        rows = [f"{'S_A at f [Hz]':{width}s} " + " ".join(f"{f:>7.3g}" for f in self.frequency)]
        for j, n in enumerate(names):
            rows.append(f"{n:{width}s} " + " ".join(f"{v:7.3f}" for v in self.amplitude[:, j]))
        return "\n".join(rows)

    def to_dataframe(self):
        """The sensitivities as a pandas DataFrame indexed by frequency [Hz], columns
        ``S_amplitude[NAME]`` and ``S_phase_rad[NAME]`` as in :meth:`to_csv` (needs pandas)."""
        from granheat.mpr.fit import dataframe

        rows = [{"frequency_Hz": f,
                 **{f"S_amplitude[{n}]": a for n, a in zip(self.names, self.amplitude[i],
                                                           strict=True)},
                 **{f"S_phase_rad[{n}]": p for n, p in zip(self.names, self.phase[i],
                                                           strict=True)}}
                for i, f in enumerate(self.frequency)]
        return dataframe(rows).set_index("frequency_Hz")

    def to_csv(self) -> str:
        cols = ["frequency_Hz"] + [f"S_amplitude[{n}]" for n in self.names] + \
               [f"S_phase_rad[{n}]" for n in self.names]
        lines = [",".join(cols)]
        for i, f in enumerate(self.frequency):
            vals = [f, *self.amplitude[i], *self.phase[i]]
            lines.append(",".join(f"{v:.8g}" for v in vals))
        return "\n".join(lines) + "\n"


def sensitivities(case: Case, paths=None, frequencies=None, *, step: float = 0.01,
                  scheme: str = "central", rtol: float = 1e-5) -> Sensitivity:
    """Eq. S9 for each parameter in ``paths`` (aliases or dotted paths; default: all of
    :func:`case_parameters`) at ``frequencies`` [Hz] (default: the case's sweep), with a
    relative ``step`` (0.01 as in the paper) and ``scheme`` "central" or "forward" (the
    paper's); ``rtol`` is the forward model's tolerance (kept well below ``step``)."""
    if scheme not in ("central", "forward"):
        raise ConfigError(f"scheme must be 'central' or 'forward', got {scheme!r}")
    if not 0 < step < 0.5:
        raise ConfigError(f"step must be in (0, 0.5), got {step!r}")
    freq = np.asarray(case.frequencies if frequencies is None else frequencies, float)
    paths = tuple(resolve(p) for p in (case_parameters(case) if paths is None else paths))
    theta = model_phasor(case, freq, rtol)
    amp = np.empty((len(freq), len(paths)))
    phase = np.empty_like(amp)
    for j, path in enumerate(paths):
        value = get_value(case, path)
        if value == 0:
            raise ConfigError(f"parameter {path!r} is zero: a relative sensitivity is undefined")
        up = model_phasor(set_values(case, {path: value * (1 + step)}), freq, rtol)
        if scheme == "central":
            down = model_phasor(set_values(case, {path: value * (1 - step)}), freq, rtol)
            amp[:, j] = (np.abs(up) - np.abs(down)) / np.abs(theta) / (2 * step)
            phase[:, j] = np.angle(up / down) / (2 * step)
        else:
            amp[:, j] = (np.abs(up) / np.abs(theta) - 1) / step
            phase[:, j] = np.angle(up / theta) / step
    return Sensitivity(freq, paths, amp, phase, theta, step, scheme)


def plot_sensitivity(sens: Sensitivity, ax=None, names=("k_eff", "d_air"), *,
                     phase: bool = False, others: bool = True):
    """Sensitivity vs frequency in the form of Fig. S9: the ``names`` highlighted, the other
    parameters thin and grey when ``others``; amplitude (Eq. S9) or ``phase`` [rad]."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    if ax is None:
        _, ax = plt.subplots(figsize=(5.5, 4))
    data = sens.phase if phase else sens.amplitude
    wanted = [resolve(n) for n in names]
    for j, path in enumerate(sens.paths):
        if path in wanted:
            ax.semilogx(sens.frequency, data[:, j], "o-", ms=4, label=display_name(path))
        elif others:
            ax.semilogx(sens.frequency, data[:, j], "-", color="0.75", lw=0.8)
    ax.axhline(0, color="0.4", lw=0.6)
    for level in (-0.2, 0.2):
        if not phase:
            ax.axhline(level, color="0.6", lw=0.6, ls=":")
    ax.set_xlabel("frequency [Hz]")
    ax.set_ylabel(r"$\Delta\phi/(\Delta P/P)$ [rad]" if phase
                  else r"$(\Delta|\theta_s|/|\theta_s|)/(\Delta P/P)$")
    ax.legend(fontsize=8, title="grey: other inputs" if others else None, title_fontsize=7)
    return ax


# --------------------------------------------------------------------------- design

def _fisher_rows(sens: Sensitivity, noise: float, phase_noise: float | None) -> np.ndarray:
    for name, value in (("noise", noise), ("phase_noise", phase_noise)):
        if value is not None and not (math.isfinite(value) and value > 0):
            raise ConfigError(f"{name}: expected a finite noise > 0, got {value!r}")
    rows = sens.amplitude / noise
    if phase_noise is not None:
        rows = np.concatenate([rows, sens.phase / phase_noise])
    return rows


def predicted_errors(case: Case, frequencies, params=("k_eff", "d_air"), *,
                     noise: float = 0.01, phase_noise: float | None = None,
                     rtol: float = 1e-5) -> dict:
    """Predicted relative standard errors of ``params`` for a sweep at ``frequencies`` [Hz]
    with relative amplitude noise ``noise`` [-] (and phase noise ``phase_noise`` [rad] if
    the phase is fitted too), from the Fisher matrix of the log-parameters. Returns
    {"relative_stderr": {name: value}, "correlation": [[...]], "log_det": ln det F}."""
    sens = sensitivities(case, params, frequencies, rtol=rtol)
    return _errors_from(sens, np.arange(len(sens.frequency)), noise, phase_noise)


def _errors_from(sens: Sensitivity, index, noise, phase_noise) -> dict:
    sub = Sensitivity(sens.frequency[index], sens.paths, sens.amplitude[index],
                      sens.phase[index], sens.theta[index], sens.step, sens.scheme)
    j = _fisher_rows(sub, noise, phase_noise)
    fisher = j.T @ j
    sign, logdet = np.linalg.slogdet(fisher)
    if sign <= 0:
        cov = np.full_like(fisher, np.inf)
    else:
        cov = np.linalg.inv(fisher)
    sd = np.sqrt(np.diag(cov))
    with np.errstate(invalid="ignore"):
        corr = cov / np.outer(sd, sd)
    return {"frequencies": sub.frequency.tolist(),
            "relative_stderr": {n: float(s) for n, s in zip(sens.names, sd, strict=True)},
            "correlation": corr.tolist(), "log_det": float(logdet) if sign > 0 else -math.inf}


def d_optimal_frequencies(case: Case, n: int, fmin: float = 0.03, fmax: float = 20.0,
                          params=("k_eff", "d_air"), *, noise: float = 0.01,
                          phase_noise: float | None = None, candidates: int = 61,
                          rtol: float = 1e-5) -> dict:
    """The ``n`` distinct frequencies [Hz] from ``candidates`` log-spaced points in
    [``fmin``, ``fmax``] that maximise det F (D-optimal), found by Fedorov exchange from the
    log-spaced start; returns the chosen set with its predicted relative standard errors and
    those of the log-spaced set of the same size for comparison."""
    if not (0 < fmin < fmax):
        raise ConfigError(f"need 0 < fmin < fmax, got {fmin}, {fmax}")
    if n < len(params) or n > candidates:
        raise ConfigError(f"n must be between {len(params)} and {candidates}, got {n}")
    grid = np.geomspace(fmin, fmax, candidates)
    sens = sensitivities(case, params, grid, rtol=rtol)
    rows = _fisher_rows(sens, noise, phase_noise)
    m = len(grid)
    if phase_noise is None:
        per = [rows[i:i + 1] for i in range(m)]
    else:
        per = [np.vstack([rows[i], rows[m + i]]) for i in range(m)]

    def logdet(idx):
        j = np.vstack([per[i] for i in idx])
        sign, val = np.linalg.slogdet(j.T @ j)
        return val if sign > 0 else -math.inf

    start = sorted({int(round(x)) for x in np.linspace(0, m - 1, n)})
    chosen = list(start)
    best = logdet(chosen)
    improved = True
    while improved:
        improved = False
        for a in range(len(chosen)):
            for cand in range(m):
                if cand in chosen:
                    continue
                trial = chosen.copy()
                trial[a] = cand
                val = logdet(trial)
                if val > best + 1e-12:
                    chosen, best, improved = trial, val, True
    chosen = sorted(chosen)
    return {"optimal": _errors_from(sens, np.array(chosen), noise, phase_noise),
            "log_spaced": _errors_from(sens, np.array(start), noise, phase_noise),
            "noise": noise, "phase_noise": phase_noise, "candidates": candidates,
            "range_Hz": [fmin, fmax]}
