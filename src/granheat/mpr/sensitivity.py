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

import itertools
import math
from dataclasses import dataclass

import numpy as np

from granheat.errors import ConfigError
from granheat.mpr.case import Case
from granheat.mpr.fit import ALIASES, get_value, model_phasor, resolve, set_values
from granheat.results import Result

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
class Sensitivity(Result):
    """Normalised sensitivities, one row per frequency and one column per parameter.

    The result face of :mod:`granheat.results`; the figure is :func:`plot_sensitivity`.

    Parameters
    ----------
    frequency : numpy.ndarray
        Modulation frequencies [Hz].
    paths : tuple of str
        Dotted paths of the parameters in the case.
    amplitude : numpy.ndarray
        Sensitivity of the amplitude (Eq. S9) [-].
    phase : numpy.ndarray
        Sensitivity of the phase [rad per unit relative change].
    theta : numpy.ndarray
        Nominal phasors theta_s [K].
    step : float
        Relative step of the differences [-].
    scheme : str
        "central" or "forward" differences.
    """

    frequency: np.ndarray
    paths: tuple[str, ...]
    amplitude: np.ndarray
    phase: np.ndarray
    theta: np.ndarray
    step: float
    scheme: str

    @property
    def names(self) -> list[str]:
        """Display names of the parameters."""
        return [display_name(p) for p in self.paths]

    def column(self, name: str, phase: bool = False) -> np.ndarray:
        """One parameter's sensitivity at every frequency.

        Parameters
        ----------
        name : str
            The parameter's alias or path.
        phase : bool, optional
            The phase's sensitivity [rad] rather than the amplitude's [-].

        Returns
        -------
        numpy.ndarray
            The sensitivity at each frequency.
        """
        j = list(self.paths).index(resolve(name))
        return (self.phase if phase else self.amplitude)[:, j]

    def report(self) -> str:
        """Text table of S_A (Eq. S9): one row per parameter, one column per frequency."""
        names = self.names
        width = max(len(n) for n in names)
        rows = [f"{'S_A at f [Hz]':{width}s} " + " ".join(f"{f:>7.3g}" for f in self.frequency)]
        for j, n in enumerate(names):
            rows.append(f"{n:{width}s} " + " ".join(f"{v:7.3f}" for v in self.amplitude[:, j]))
        return "\n".join(rows)

    def table(self) -> list[dict]:
        """One row per frequency: ``frequency_Hz``, then ``S_amplitude[NAME]`` and
        ``S_phase_rad[NAME]`` of each parameter."""
        return [{"frequency_Hz": float(f),
                 **{f"S_amplitude[{n}]": float(a)
                    for n, a in zip(self.names, self.amplitude[i], strict=True)},
                 **{f"S_phase_rad[{n}]": float(p)
                    for n, p in zip(self.names, self.phase[i], strict=True)}}
                for i, f in enumerate(self.frequency)]

    def to_dataframe(self):
        """:meth:`table` as a pandas DataFrame indexed by frequency [Hz] (needs pandas)."""
        from granheat.mpr.fit import dataframe

        return dataframe(self.table()).set_index("frequency_Hz")


def sensitivities(case: Case, paths=None, frequencies=None, *, step: float = 0.01,
                  scheme: str = "central", rtol: float = 1e-5) -> Sensitivity:
    """Normalised sensitivities (Eq. S9) of the amplitude and phase to each parameter.

    Parameters
    ----------
    case : Case
        The forward problem at its nominal values.
    paths : sequence of str, optional
        Aliases or dotted paths of the parameters; None takes all of
        :func:`~granheat.mpr.sensitivity.case_parameters`.
    frequencies : array_like, optional
        Modulation frequencies [Hz]; None takes the case's sweep.
    step : float, optional
        Relative step [-] in (0, 0.5); 0.01 as in the paper.
    scheme : str, optional
        "central" or "forward" (the paper's) differences.
    rtol : float, optional
        The forward model's relative tolerance [-], kept well below ``step``.

    Returns
    -------
    Sensitivity
        The sensitivities and the nominal phasors.

    Raises
    ------
    ConfigError
        If ``scheme`` or ``step`` is invalid, or a parameter is zero.
    """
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
    """Sensitivity vs frequency in the form of Fig. S9.

    Parameters
    ----------
    sens : Sensitivity
        The sensitivities.
    ax : matplotlib.axes.Axes, optional
        Where to draw; None draws on a new figure.
    names : sequence of str, optional
        The parameters highlighted.
    phase : bool, optional
        Plot the phase's sensitivity [rad] rather than the amplitude's (Eq. S9).
    others : bool, optional
        Draw the other parameters thin and grey.

    Returns
    -------
    matplotlib.axes.Axes
        The axes drawn on.
    """
    from matplotlib.figure import Figure

    if ax is None:
        ax = Figure(figsize=(5.5, 4)).subplots()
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


def measurement_time(frequencies, periods: float = 10.0) -> float:
    """The time [s] a sweep takes at ``frequencies`` [Hz] measuring ``periods`` modulation
    periods at each: sum(periods/f) (settling and the lock-in's start are not counted)."""
    return float(np.sum(periods / np.asarray(frequencies, float)))


def d_optimal_frequencies(case: Case, n: int, fmin: float = 0.03, fmax: float = 20.0,
                          params=("k_eff", "d_air"), *, noise: float = 0.01,
                          phase_noise: float | None = None, candidates: int = 61,
                          min_ratio: float = 1.25, periods: float = 10.0,
                          max_time: float | None = None, restarts: int = 8,
                          rtol: float = 1e-5) -> dict:
    """The ``n`` frequencies [Hz] from ``candidates`` log-spaced points in [``fmin``,
    ``fmax``] that maximise det F (D-optimal), each at least ``min_ratio`` times the one
    below (a minimum log spacing: 1.25 keeps 0.03 and 0.0334 Hz apart), and, given
    ``max_time`` [s], taking at most that long at ``periods`` periods per frequency (see
    :func:`measurement_time`: a 0.03 Hz point costs 333 s at 10 periods, a 10 Hz one 1 s).
    Found by Fedorov exchange of one or two points at a time among the sets that meet the
    constraints, from the log-spaced set or, when that breaks them, from the cheapest set
    (the highest frequencies at the minimum spacing), and from up to ``restarts`` random
    sets that meet them (seeded); the best end is kept. Returns the chosen set with its
    predicted relative standard errors and measurement time ``time_s``, and those of the
    log-spaced set of the same size."""
    if not (0 < fmin < fmax):
        raise ConfigError(f"need 0 < fmin < fmax, got {fmin}, {fmax}")
    if n < len(params) or n > candidates:
        raise ConfigError(f"n must be between {len(params)} and {candidates}, got {n}")
    if not (math.isfinite(min_ratio) and min_ratio >= 1):
        raise ConfigError(f"min_ratio must be >= 1, got {min_ratio!r}")
    if not (math.isfinite(periods) and periods > 0):
        raise ConfigError(f"periods must be > 0, got {periods!r}")
    if max_time is not None and not max_time > 0:
        raise ConfigError(f"max_time must be > 0 s, got {max_time!r}")
    grid = np.geomspace(fmin, fmax, candidates)
    cost = periods / grid

    def feasible(idx) -> bool:
        f = np.sort(grid[list(idx)])
        if np.any(f[1:] < f[:-1] * min_ratio * (1 - 1e-12)) or len(set(idx)) < len(idx):
            return False
        return max_time is None or float(np.sum(cost[list(idx)])) <= max_time

    start = sorted({int(round(x)) for x in np.linspace(0, candidates - 1, n)})
    chosen = list(start) if feasible(start) else _cheapest(grid, n, min_ratio)
    if chosen is None or not feasible(chosen):
        limit = "" if max_time is None else f" and {max_time:g} s"
        raise ConfigError(f"no {n} frequencies in [{fmin:g}, {fmax:g}] Hz spaced by a ratio "
                          f"of {min_ratio:g}{limit} (at {periods:g} periods each)")
    sens = sensitivities(case, params, grid, rtol=rtol)
    rows = _fisher_rows(sens, noise, phase_noise)
    per = rows.reshape(-1, candidates, rows.shape[1])  # (amplitude[, phase], frequency, p)
    info = np.einsum("kip,kiq->ipq", per, per)  # each frequency's Fisher matrix
    # the exchange is a local search: also start from random sets that meet the constraints
    # and keep the best end (seeded, so a design is reproducible)
    rng = np.random.default_rng(0)
    starts = [chosen] + [sorted(t) for t in (rng.choice(candidates, n, replace=False).tolist()
                                            for _ in range(200)) if feasible(t)][:restarts]
    ends = [_exchange(list(c), info, np.log(grid), math.log(min_ratio), cost,
                      math.inf if max_time is None else max_time) for c in starts]
    chosen = max(ends, key=lambda c: float(_logdet(info[c].sum(axis=0))))
    chosen = sorted(chosen)
    out = {"optimal": _errors_from(sens, np.array(chosen), noise, phase_noise),
           "log_spaced": _errors_from(sens, np.array(start), noise, phase_noise),
           "noise": noise, "phase_noise": phase_noise, "candidates": candidates,
           "range_Hz": [fmin, fmax], "min_ratio": min_ratio, "periods": periods,
           "max_time_s": max_time}
    for key in ("optimal", "log_spaced"):
        out[key]["time_s"] = measurement_time(out[key]["frequencies"], periods)
    return out


def _exchange(chosen: list[int], info: np.ndarray, log_f: np.ndarray, log_ratio: float,
              cost: np.ndarray, max_time: float) -> list[int]:
    """Fedorov exchange of one or two design points at a time: repeatedly make the swap of
    k = 1, else k = 2, chosen frequencies for others that raises ln det F most, among the
    sets whose frequencies differ by at least ``log_ratio`` in ln f and cost at most
    ``max_time`` [s]; ``info`` holds each candidate's Fisher matrix. Two-point moves let
    a point pass a neighbour that the spacing would block one move at a time."""
    m = len(log_f)
    tol = 1e-9 * max(log_ratio, 1e-300)
    apart = np.abs(log_f[:, None] - log_f[None, :]) >= log_ratio - tol
    np.fill_diagonal(apart, False)
    best = _logdet(info[chosen].sum(axis=0))
    while True:
        move = None
        for k in (1, 2):
            for out in itertools.combinations(range(len(chosen)), k):
                others = [c for i, c in enumerate(chosen) if i not in out]
                base = info[others].sum(axis=0)
                ok = apart[:, others].all(axis=1) if others else np.ones(m, bool)
                budget = max_time - cost[others].sum()
                if k == 1:
                    mask = ok & (cost <= budget)
                    vals = _logdet(base + info)
                    vals = np.where(mask, vals, -np.inf)
                    c = int(np.argmax(vals))
                    add = (c,)
                else:
                    mask = (ok[:, None] & ok[None, :] & apart &
                            (cost[:, None] + cost[None, :] <= budget))
                    vals = _logdet(base + info[:, None] + info[None, :])
                    vals = np.where(np.triu(mask, 1), vals, -np.inf)
                    c, d = np.unravel_index(int(np.argmax(vals)), vals.shape)
                    add = (int(c), int(d))
                value = float(vals[add if k == 1 else (add[0], add[1])])
                if value > best + 1e-10 and (move is None or value > move[0]):
                    move = (value, others + list(add))
            if move is not None:
                break
        if move is None:
            return sorted(chosen)
        best, chosen = move


def _logdet(matrices: np.ndarray) -> np.ndarray:
    """ln det of (a stack of) symmetric matrices, -inf where singular."""
    sign, value = np.linalg.slogdet(matrices)
    return np.where(sign > 0, value, -np.inf)


def _cheapest(grid: np.ndarray, n: int, min_ratio: float) -> list[int] | None:
    """Indices of the ``n`` highest frequencies of ``grid`` with each at least ``min_ratio``
    times the one below (the fastest set to measure), or None if there are not ``n``."""
    chosen = [len(grid) - 1]
    for i in range(len(grid) - 2, -1, -1):
        if len(chosen) == n:
            break
        if grid[chosen[-1]] >= grid[i] * min_ratio * (1 - 1e-12):
            chosen.append(i)
    return sorted(chosen) if len(chosen) == n else None


def design_from_result(result, n: int, fmin: float = 0.03, fmax: float = 20.0, *,
                       noise: float | None = None, phase_noise: float | None = None,
                       **options) -> dict:
    """A D-optimal design (:func:`d_optimal_frequencies`) for the parameters a previous fit
    determined, at its fitted case (the design is local: at the best values, not the
    nominal ones), with the noise of its data unless given: the median relative amplitude
    standard deviation [-] and, for a phase fit, the median phase standard deviation
    [rad]. ``result`` is a :class:`~granheat.mpr.fit.FitResult` (``FitResult.read_json``
    reads one)."""
    d = result.data[0]
    if noise is None:
        if d.amplitude_std is None:
            raise ConfigError(f"{d.source}: the fit's data have no amplitude standard "
                              "deviations; give the noise")
        noise = float(np.median(d.amplitude_std / d.amplitude))
    if phase_noise is None and result.use_phase and d.phase_std is not None:
        phase_noise = float(np.median(d.phase_std))
    params = tuple(p.path for p in result.params)
    out = d_optimal_frequencies(result.case, n, fmin, fmax, params, noise=noise,
                                phase_noise=phase_noise, **options)
    out["from_result"] = {p.name: p.value for p in result.params}
    return out
