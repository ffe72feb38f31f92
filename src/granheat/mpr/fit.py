"""Fitting MPR sweeps: Model -> Parameters -> Result, with honest uncertainties (S6, Fig. S7).

The paper fits k_eff and D_air to |theta_s| against omega with its own Levenberg-Marquardt loop
(Eqs. S7, S8) and reports no uncertainties. Here:

* **Parameters** are dotted paths into the :class:`~granheat.mpr.case.Case`
  (``bed.conductivity``, ``layers.air_gap.thickness``, ``source.heat_flux``,
  ``surface.emissivity``...), with the aliases ``k_eff`` and ``d_air``. A fitted case is
  built with :func:`dataclasses.replace`; the caller's case is never mutated.
* **Residuals** are real and explicit: amplitude residuals (A_model - A_data)/sigma_A of A = |theta|
  and, on request, phase residuals wrap(phi_model - phi_data)/sigma_phi stacked after them.
  Without standard deviations in the data, amplitude residuals are in kelvin, unweighted
  (exactly S7), and the covariance is scaled by the reduced chi-square.
* **Solver** (default, ``method="least_squares"``): :func:`scipy.optimize.least_squares`,
  trust-region reflective with bounds, in log-scaled internal coordinates
  x = ln(P/P_start) (linear ones x = (P - P_start)/scale for parameters that may change
  sign), ``x_scale`` = 1 explicitly, finite-difference Jacobian with relative step
  ``diff_step``; every option is recorded in the result.
* ``method="paper"``: Eq. S8, P_{i+1} = P_i + [J^T J + mu_i diag(J^T J)]^-1 J^T r in the
  natural parameters, J by forward differences with Delta P = 1 % of P, mu_i decreasing
  geometrically from ``mu0``; it stops when the next error S (Eq. S7) would be larger than
  the current one (the paper's rule), when S < delta, or after ``max_iter`` steps.
* **Uncertainty**: covariance from the Jacobian at the solution (least_squares' own
  forward-difference Jacobian there; central differences for the paper method),
  C = (J^T J)^-1 for known sigmas or s^2 (J^T J)^-1 with s^2 = chi2/(n - p) otherwise;
  95 % intervals from it (normal quantile for known sigmas, Student t with n - p degrees of
  freedom when scaled), in log space for log-scaled
  parameters; profile-likelihood or parametric-bootstrap intervals on request; an
  uncertainty budget over fixed inputs by perturb-and-refit.
* **Warnings**: non-convergence, parameters at bounds, |correlation| > 0.95, an
  ill-conditioned Jacobian, a parameter without effect, a reduced chi-square implausible
  under known sigmas, and the paper method stopping short of the minimum.
"""

import math
from dataclasses import dataclass, field, fields, replace

import numpy as np

from granheat.errors import ConfigError, DataError, FitError
from granheat.mpr.case import Case, validate
from granheat.mpr.sweep_data import SweepData
from granheat.results import Result

ALIASES = {"k_eff": "bed.conductivity", "d_air": "layers.air_gap.thickness"}
DEFAULT_PARAMETERS = ("k_eff", "d_air")
METHODS = ("least_squares", "paper")
COVARIANCE = ("auto", "known", "scaled")
INTERVALS = (None, "profile", "bootstrap")
UNITS = {"conductivity": "W/m/K", "thickness": "m", "density": "kg/m3",
         "specific_heat": "J/kg/K", "velocity": "m/s", "depth": "m", "heat_flux": "W/m2",
         "beam_width": "m", "beam_length": "m", "emissivity": "1", "temperature": "K",
         "convection": "W/m2/K", "position": "m", "width": "m"}
SIGNED = {"velocity", "position"}  # fields that may be zero or negative: fitted linearly
CORRELATION_LIMIT = 0.95
CONDITION_LIMIT = 1e5
#: a relative standard error above this leaves a parameter not identifiable
IDENTIFIABLE_RELATIVE_ERROR = 1.0
#: Assumed standard uncertainties of the fixed inputs for the default budget (relative unless
#: marked "abs"); they are the user's to override (see docs/mpr-inverse.md).
DEFAULT_BUDGET = {"source.heat_flux": "2%", "layers.coating.thickness": "20%",
                  "layers.coating.conductivity": "10%", "layers.sheet.thickness": "5%",
                  "layers.sheet.conductivity": "5%", "surface.emissivity": "0.05"}


# --------------------------------------------------------------------------- paths

def resolve(name: str) -> str:
    """The dotted case path for a parameter name or alias (``k_eff`` -> ``bed.conductivity``)."""
    return ALIASES.get(name, name)


def _split(path: str) -> tuple[str, str | None, str]:
    parts = path.split(".")
    if len(parts) == 2 and parts[0] in ("bed", "source", "surface", "detector"):
        return parts[0], None, parts[1]
    if len(parts) == 3 and parts[0] == "layers":
        return "layers", parts[1], parts[2]
    raise ConfigError(f"parameter {path!r}: expected 'bed.FIELD', 'source.FIELD', "
                      "'surface.FIELD', 'detector.FIELD', 'layers.NAME.FIELD' or an alias "
                      f"({', '.join(ALIASES)})")


def get_value(case: Case, path: str) -> float:
    """The value of the numeric case field at ``path`` (dotted; aliases allowed) [SI]."""
    group, layer, attr = _split(resolve(path))
    obj = case.layer(layer) if group == "layers" else getattr(case, group)
    names = {f.name for f in fields(obj)}
    value = getattr(obj, attr, None) if attr in names else None
    if not isinstance(value, (int, float)) or isinstance(value, bool):
        raise ConfigError(f"parameter {path!r}: {type(obj).__name__} has no numeric field "
                          f"{attr!r}")
    return float(value)


def set_values(case: Case, values: dict[str, float]) -> Case:
    """A copy of ``case`` with the fields at the dotted paths replaced (SI values)."""
    for path, value in values.items():
        group, layer, attr = _split(resolve(path))
        if group == "layers":
            case = case.with_layer(layer, **{attr: float(value)})
        else:
            case = replace(case, **{group: replace(getattr(case, group), **{attr: float(value)})})
    return case


def unit_of(path: str) -> str:
    """The SI unit of the field at ``path``, as the reports write it ("W/m2", "1")."""
    return UNITS.get(_split(resolve(path))[2], "")


def si_unit(path: str) -> str:
    """The SI unit of the field at ``path`` in :func:`granheat.units.to_si`'s spelling."""
    unit = unit_of(path)
    return {"1": "dimensionless", "": "dimensionless"}.get(unit, unit)


def parse_uncertainty(text, value: float, where: str) -> float:
    """A standard uncertainty given as ``"2%"`` (relative to ``value``) or a number [SI]."""
    if isinstance(text, str) and text.strip().endswith("%"):
        try:
            percent = float(text.strip()[:-1])
        except ValueError as exc:
            raise ConfigError(f"{where}: cannot read {text!r} as a percentage") from exc
        if not (math.isfinite(percent) and percent >= 0):
            raise ConfigError(f"{where}: an uncertainty must be finite and >= 0, got {text!r}")
        return abs(value) * percent / 100.0
    try:
        u = float(text)
    except (TypeError, ValueError) as exc:
        raise ConfigError(f"{where}: expected a number or a percentage, got {text!r}") from exc
    if not (math.isfinite(u) and u >= 0):
        raise ConfigError(f"{where}: an uncertainty must be finite and >= 0, got {text!r}")
    return u


def display(value: float, unit: str) -> tuple[float, str]:
    """A value [SI] in the unit a reader expects: lengths in µm, others as they are."""
    return (value * 1e6, "µm") if unit == "m" else (value, unit)


def with_error(value: float, stderr: float, unit: str) -> str:
    """``value ± stderr unit`` in display units, to the error's second significant digit."""
    v, shown = display(value, unit)
    e = display(stderr, unit)[0]
    if math.isfinite(e) and e > 0:
        digits = max(0, 1 - math.floor(math.log10(e)))
        text = f"{v:.{digits}f} ± {e:.{digits}f}"
    else:
        text = f"{v:.4g} ± {e:g}"
    return f"{text} {shown}".rstrip() if shown not in ("", "1") else text


def dataframe(rows: list[dict], columns=None):
    """``rows`` as a pandas DataFrame (pandas is the optional ``dataframe`` extra)."""
    try:
        import pandas
    except ImportError as exc:
        raise ConfigError("to_dataframe() needs pandas: pip install 'granheat[dataframe]' "
                          "(or pandas)") from exc
    return pandas.DataFrame(rows, columns=columns)


# --------------------------------------------------------------------------- parameters

@dataclass(frozen=True)
class Parameter:
    """A fit parameter.

    Parameters
    ----------
    name : str
        Display name (an alias such as "k_eff", or the path).
    path : str
        Dotted path of the field in the case ("bed.conductivity").
    value : float
        Starting value before the fit, best value after it [SI, the unit of the field].
    min : float, optional
        Lower bound [SI].
    max : float, optional
        Upper bound [SI].
    log : bool, optional
        Fitted as ln P (a positive field) rather than P.
    unit : str, optional
        Display unit of the field.
    datasets : tuple of int, optional
        The datasets of a global fit it applies to; None is all.
    """

    name: str
    path: str
    value: float
    min: float = 0.0
    max: float = math.inf
    log: bool = True
    unit: str = ""
    datasets: tuple[int, ...] | None = None


def make_parameters(case: Case, names=DEFAULT_PARAMETERS, *, initial: dict | None = None,
                    bounds: dict | None = None) -> tuple[Parameter, ...]:
    """Parameters for the ``names`` (aliases or dotted paths), starting from the case's values
    or ``initial`` {name: value}, with ``bounds`` {name: (min, max)} [SI]. Positive fields
    are log-scaled with default bounds (0, inf) (emissivity: (0, 1]); velocity and detector
    position are fitted linearly and unbounded."""
    initial = dict(initial or {})
    bounds = dict(bounds or {})
    params = []
    seen = set()
    for name in names:
        path = resolve(name)
        if path in seen:
            raise ConfigError(f"parameter {name!r} is given twice")
        seen.add(path)
        value = float(initial.pop(name, get_value(case, path)))
        attr = _split(path)[2]
        signed = attr in SIGNED
        lo, hi = (-math.inf, math.inf) if signed else (0.0, 1.0 if attr == "emissivity"
                                                       else math.inf)
        lo, hi = bounds.pop(name, (lo, hi))
        if not lo < hi:
            raise ConfigError(f"parameter {name!r}: bounds must satisfy min < max")
        if not (lo <= value <= hi) or not math.isfinite(value):
            raise ConfigError(f"parameter {name!r}: start value {value:g} outside the bounds "
                              f"[{lo:g}, {hi:g}]")
        log = not signed and value > 0 and lo >= 0
        params.append(Parameter(name, path, value, float(lo), float(hi), log, unit_of(path)))
    for extra in list(initial) + list(bounds):
        raise ConfigError(f"initial value or bound for {extra!r}, which is not fitted")
    return tuple(params)


# --------------------------------------------------------------------------- the model

def model_phasor(case: Case, frequency, rtol: float) -> np.ndarray:
    """theta_s of ``case`` by the forward model, as the fit evaluates it.

    Parameters
    ----------
    case : Case
        The forward problem.
    frequency : array_like
        Modulation frequencies [Hz].
    rtol : float
        Target relative error of the quadrature [-].

    Returns
    -------
    numpy.ndarray
        Complex theta_s at each frequency [K].
    """
    from granheat.mpr.forward import surface_temperature_phasor

    return surface_temperature_phasor(case, np.asarray(frequency, float), rtol=rtol)


def _wrap(angle):
    return np.angle(np.exp(1j * np.asarray(angle)))


@dataclass
class _Problem:
    """The residual vector of one or more (case, sweep) pairs as a function of the internal
    coordinates x of the parameters."""

    cases: list
    data: list
    params: tuple
    use_phase: bool
    rtol: float
    weighted: bool = True
    evaluations: int = 0

    def __post_init__(self):
        self.scale = np.array([abs(p.value) if p.value != 0 else 1.0 for p in self.params])
        self.start = np.array([p.value for p in self.params])
        self.sigmas = []
        for d in self.data:
            if self.weighted:
                sa = d.amplitude_std
                sp = d.phase_std
            else:
                sa = sp = None
            sa = np.ones(d.n_points) if sa is None else sa
            self.sigmas.append((sa, sp))

    # internal coordinates <-> values
    def values(self, x) -> np.ndarray:
        x = np.asarray(x, float)
        logs = np.array([p.log for p in self.params])
        return np.where(logs, self.start * np.exp(np.where(logs, x, 0.0)),
                        self.start + self.scale * x)

    def coords(self, values) -> np.ndarray:
        v = np.asarray(values, float)
        out = np.empty(len(v))
        for i, p in enumerate(self.params):
            out[i] = math.log(v[i] / p.value) if p.log else (v[i] - p.value) / self.scale[i]
        return out

    def bounds(self):
        lo, hi = [], []
        for p, s in zip(self.params, self.scale, strict=True):
            if p.log:
                lo.append(math.log(p.min / p.value) if p.min > 0 else -np.inf)
                hi.append(math.log(p.max / p.value) if math.isfinite(p.max) else np.inf)
            else:
                lo.append((p.min - p.value) / s)
                hi.append((p.max - p.value) / s)
        return np.array(lo), np.array(hi)

    def case_for(self, k: int, values) -> Case:
        changes = {p.path: v for p, v in zip(self.params, values, strict=True)
                   if p.datasets is None or k in p.datasets}
        return set_values(self.cases[k], changes)

    def phasors(self, values) -> list:
        self.evaluations += 1
        return [model_phasor(self.case_for(k, values), d.frequency, self.rtol)
                for k, d in enumerate(self.data)]

    def residuals_from(self, phasors) -> np.ndarray:
        parts = []
        for d, th, (sa, _) in zip(self.data, phasors, self.sigmas, strict=True):
            parts.append((np.abs(th) - d.amplitude) / sa)
        if self.use_phase:
            for d, th, (_, sp) in zip(self.data, phasors, self.sigmas, strict=True):
                parts.append(_wrap(np.angle(th) - d.phase) / sp)
        return np.concatenate(parts)

    def residuals(self, x) -> np.ndarray:
        values = self.values(x)
        for p, v in zip(self.params, values, strict=True):
            if not (p.min <= v <= p.max) or (p.log and not v > 0):
                raise FitError(f"parameter {p.name} left its bounds: {v:g}")
        try:
            return self.residuals_from(self.phasors(values))
        except ConfigError as exc:
            at = dict(zip(self.names, values, strict=True))
            raise FitError(f"model cannot be evaluated at {at}: {exc}") from exc

    @property
    def names(self):
        return [p.name for p in self.params]

    def jacobian(self, x, step: float = 1e-3) -> np.ndarray:
        """Central-difference Jacobian of the residuals in internal coordinates."""
        lo, hi = self.bounds()
        cols = []
        for j in range(len(x)):
            h = step
            xp, xm = np.array(x, float), np.array(x, float)
            xp[j] = min(x[j] + h, hi[j])
            xm[j] = max(x[j] - h, lo[j])
            cols.append((self.residuals(xp) - self.residuals(xm)) / (xp[j] - xm[j]))
        return np.column_stack(cols)


# --------------------------------------------------------------------------- result

@dataclass(frozen=True, eq=False)
class FitResult(Result):
    """What a fit found.

    The result face of :mod:`granheat.results`: :meth:`report`, :meth:`table`,
    :meth:`to_dict` and :meth:`from_dict`, ``write_json`` and ``read_json``; the figure is
    :func:`granheat.mpr.plot_fit`. :func:`fit_sweep` makes it.

    Parameters
    ----------
    params : tuple of Parameter
        The fitted parameters, their starting values replaced by the best values.
    stderr : numpy.ndarray
        Standard error of each parameter [SI].
    ci95 : numpy.ndarray
        Linearised 95 % interval (low, high) of each parameter [SI].
    covariance : numpy.ndarray
        Covariance of the parameters [SI].
    correlation : numpy.ndarray
        Correlation matrix of the parameters [-].
    chi2 : float
        Chi-square at the best values [-].
    n_points : int
        Number of residuals [-].
    noise_model : str
        The covariance policy in words (known sigma, or scaled by the reduced chi2).
    converged : bool
        Whether the solver converged and the data identify the parameters.
    message : str
        The solver's outcome in words.
    nfev : int
        Number of forward-model evaluations [-].
    solver : dict
        Method, options, covariance policy and outcome, as the report records them.
    warnings : tuple of str
        What the fit found doubtful (bounds, correlations, conditioning, chi2).
    cases : tuple of Case
        The fitted cases, one per sweep.
    data : tuple of SweepData
        The sweeps fitted.
    use_phase : bool
        Whether phase residuals were stacked after the amplitude ones.
    residuals : numpy.ndarray
        The residual vector at the best values, model minus data (amplitudes, then phases
        with ``use_phase``), divided by the data's sigmas in a weighted fit of data that
        carry them ([-]; else in K and rad).
    condition_number : float
        Condition number of the Jacobian at the best values [-].
    rtol : float
        Relative tolerance of the forward model [-].
    intervals : dict, optional
        Profile or bootstrap 95 % intervals ({"method": ..., "intervals": {name: (low,
        high)}}), when asked for.
    budget : dict, optional
        The uncertainty budget, when asked for.
    identifiable : bool, optional
        Whether the data identify the parameters (:func:`~granheat.mpr.fit.identifiability`).
    inputs : dict, optional
        {file: SHA-256} of the files that were read.
    """

    params: tuple
    stderr: np.ndarray
    ci95: np.ndarray
    covariance: np.ndarray
    correlation: np.ndarray
    chi2: float
    n_points: int
    noise_model: str
    converged: bool
    message: str
    nfev: int
    solver: dict
    warnings: tuple
    cases: tuple
    data: tuple
    use_phase: bool
    residuals: np.ndarray
    condition_number: float
    rtol: float
    intervals: dict = field(default_factory=dict)
    budget: dict = field(default_factory=dict)
    identifiable: bool = True
    inputs: dict = field(default_factory=dict)  # {file: SHA-256} of what was read

    @property
    def n_params(self) -> int:
        return len(self.params)

    @property
    def dof(self) -> int:
        return self.n_points - self.n_params

    @property
    def reduced_chi2(self) -> float:
        return self.chi2 / self.dof if self.dof > 0 else math.nan

    @property
    def values(self) -> dict:
        """{name: best value [SI]}."""
        return {p.name: p.value for p in self.params}

    @property
    def case(self) -> Case:
        """The fitted case (of the first dataset)."""
        return self.cases[0]

    @property
    def parameters(self) -> dict:
        """{name: fitted :class:`Parameter`}."""
        return {p.name: p for p in self.params}

    def __repr__(self) -> str:
        values = ", ".join(f"{p.name}={with_error(p.value, self.stderr[i], p.unit)}"
                           for i, p in enumerate(self.params))
        state = "converged" if self.converged else "NOT converged"
        return (f"<FitResult {values}; chi2_red={self.reduced_chi2:.3g}, "
                f"n={self.n_points}, {state}>")

    def _repr_html_(self) -> str:
        """The parameters and the fit's figures of merit as an HTML table (Jupyter)."""
        from html import escape

        rows = []
        for i, p in enumerate(self.params):
            (lo, unit), (hi, _) = (display(v, p.unit) for v in self.ci95[i])
            cells = (p.name, with_error(p.value, self.stderr[i], p.unit),
                     f"{lo:.4g} – {hi:.4g} {unit}", p.path)
            rows.append("<tr>" + "".join(f"<td>{escape(c)}</td>" for c in cells) + "</tr>")
        rows = "".join(rows)
        state = "converged" if self.converged else "<b>not converged</b>"
        warn = "".join(f"<li>{escape(w)}</li>" for w in self.warnings)
        return ("<table><thead><tr><th>parameter</th><th>value ± standard error</th>"
                "<th>95 %</th><th>case path</th></tr></thead><tbody>" + rows +
                f"</tbody></table><p>χ²<sub>red</sub> = {self.reduced_chi2:.3g}, "
                f"n = {self.n_points}, condition = {self.condition_number:.3g}, {state}</p>"
                + (f"<ul>{warn}</ul>" if warn else ""))

    def table(self) -> list[dict]:
        """One row per parameter (SI values): parameter, value, stderr, ci95_lo, ci95_hi,
        unit, path, and stderr_total with a budget."""
        rows = []
        for i, p in enumerate(self.params):
            row = {"parameter": p.name, "value": p.value, "stderr": float(self.stderr[i]),
                   "ci95_lo": float(self.ci95[i, 0]), "ci95_hi": float(self.ci95[i, 1]),
                   "unit": p.unit, "path": p.path}
            if p.name in self.budget.get("total", {}):
                row["stderr_total"] = self.budget["total"][p.name]
            rows.append(row)
        return rows

    def to_dataframe(self):
        """:meth:`table` as a pandas DataFrame indexed by parameter (needs pandas)."""
        return dataframe(self.table()).set_index("parameter")

    def __getitem__(self, name: str) -> float:
        for p in self.params:
            if p.name == name or p.path == resolve(name):
                return p.value
        raise KeyError(name)

    def stderr_of(self, name: str) -> float:
        """The standard error of one fitted parameter.

        Parameters
        ----------
        name : str
            The parameter's name, alias or path.

        Returns
        -------
        float
            Its standard error [SI].

        Raises
        ------
        KeyError
            If no fitted parameter has that name.
        """
        for i, p in enumerate(self.params):
            if p.name == name or p.path == resolve(name):
                return float(self.stderr[i])
        raise KeyError(name)

    def to_dict(self) -> dict:
        """The result as JSON-ready data (SI values; see docs/mpr-inverse.md): everything
        :meth:`from_dict` needs to rebuild it, the fitted cases and the sweeps included,
        with granheat's version and the SHA-256 hashes of the input files."""
        from granheat import __version__
        from granheat.mpr.case import case_to_dict

        params = {}
        for i, p in enumerate(self.params):
            entry = {"value": p.value, "stderr": float(self.stderr[i]),
                     "ci95": [float(self.ci95[i, 0]), float(self.ci95[i, 1])],
                     "unit": p.unit, "path": p.path, "start": self.solver["start"][p.name],
                     "bounds": [p.min, p.max], "log_scaled": p.log}
            if p.name in self.intervals.get("intervals", {}):
                entry[f"ci95_{self.intervals['method']}"] = self.intervals["intervals"][p.name]
            if p.name in self.budget.get("total", {}):
                entry["stderr_total"] = self.budget["total"][p.name]
            params[p.name] = entry
        out = {
            "parameters": params,
            "chi2": self.chi2, "reduced_chi2": self.reduced_chi2, "n_points": self.n_points,
            "n_parameters": self.n_params, "converged": self.converged,
            "identifiable": self.identifiable,
            "message": self.message, "nfev": self.nfev,
            "noise_model": self.noise_model,
            "residuals": "amplitude and phase" if self.use_phase else "amplitude",
            "correlation": self.correlation.tolist(),
            "covariance": self.covariance.tolist(),
            "condition_number": self.condition_number,
            "solver": self.solver, "warnings": list(self.warnings),
            "data": [d.source for d in self.data],
            "metadata": [d.metadata.as_dict() for d in self.data],
            "granheat_version": __version__,
            "inputs": dict(self.inputs),
            "cases": [case_to_dict(c) for c in self.cases],
            "sweeps": [_sweep_dict(d) for d in self.data],
            "residual_vector": self.residuals.tolist(),
        }
        if self.intervals:
            out["intervals"] = self.intervals
        if self.budget:
            out["budget"] = self.budget
        return out

    @classmethod
    def from_dict(cls, d: dict, where: str = "result") -> "FitResult":
        """The result that :meth:`to_dict` wrote (``where`` names it in errors)."""
        from granheat.mpr.case import case_from_table
        from granheat.mpr.sweep_data import SweepMetadata
        from granheat.tomlconfig import Table

        try:
            entries = d["parameters"]
            params = tuple(Parameter(name, e["path"], float(e["value"]), float(e["bounds"][0]),
                                     float(e["bounds"][1]), bool(e["log_scaled"]), e["unit"])
                           for name, e in entries.items())
            data = tuple(SweepData(
                np.array(s["frequency"], float), np.array(s["amplitude"], float),
                *(None if s.get(k) is None else np.array(s[k], float)
                  for k in ("amplitude_std", "phase", "phase_std")),
                None if s.get("replicates") is None else np.array(s["replicates"], int),
                SweepMetadata(**m), s["source"])
                for s, m in zip(d["sweeps"], d["metadata"], strict=True))
            cases = tuple(case_from_table(Table(c, f"{where}: cases[{i}]"))
                          for i, c in enumerate(d["cases"]))
            return cls(
                params=params,
                stderr=np.array([e["stderr"] for e in entries.values()], float),
                ci95=np.array([e["ci95"] for e in entries.values()], float).reshape(-1, 2),
                covariance=np.array(d["covariance"], float),
                correlation=np.array(d["correlation"], float), chi2=float(d["chi2"]),
                n_points=int(d["n_points"]), noise_model=d["noise_model"],
                converged=bool(d["converged"]), message=d["message"], nfev=int(d["nfev"]),
                solver=d["solver"], warnings=tuple(d["warnings"]), cases=cases, data=data,
                use_phase=d["residuals"] == "amplitude and phase",
                residuals=np.array(d["residual_vector"], float),
                condition_number=float(d["condition_number"]),
                rtol=float(d["solver"]["rtol_forward"]), intervals=d.get("intervals", {}),
                budget=d.get("budget", {}), identifiable=bool(d["identifiable"]),
                inputs=d.get("inputs", {}))
        except (KeyError, TypeError, ValueError, IndexError) as exc:
            raise DataError(f"{where}: not a granheat fit result ({type(exc).__name__}: "
                            f"{exc})") from exc

    def report(self) -> str:
        """A text report in the manner of lmfit's fit_report()."""
        lines = ["[[Fit]]",
                 f"    method          = {self.solver['method']}",
                 f"    residuals       = {'amplitude + phase' if self.use_phase else 'amplitude'}",
                 f"    data points     = {self.n_points}",
                 f"    parameters      = {self.n_params}",
                 f"    function evals  = {self.nfev}",
                 f"    chi-square      = {self.chi2:.6g}",
                 f"    reduced chi-sq  = {self.reduced_chi2:.6g}",
                 f"    noise model     = {self.noise_model}",
                 f"    converged       = {self.converged} ({self.message})",
                 f"    identifiable    = "
                 f"{'yes' if self.identifiable else 'no: ' + '; '.join(identifiability(self))}",
                 "[[Parameters]]"]
        for i, p in enumerate(self.params):
            rel = 100 * self.stderr[i] / abs(p.value) if p.value else math.nan
            lines.append(f"    {p.name:10s} = {p.value:.6g} +/- {self.stderr[i]:.3g} "
                         f"({rel:.2f} %) {p.unit}   95 % [{self.ci95[i, 0]:.5g}, "
                         f"{self.ci95[i, 1]:.5g}]   ({p.path}, "
                         f"start {self.solver['start'][p.name]:.4g})")
        if self.intervals:
            lines.append(f"[[Intervals: {self.intervals['method']}]]")
            for name, (lo, hi) in self.intervals["intervals"].items():
                lines.append(f"    {name:10s} 95 % [{lo:.5g}, {hi:.5g}]")
        if self.n_params > 1:
            lines.append("[[Correlations]]")
            for i in range(self.n_params):
                for j in range(i + 1, self.n_params):
                    lines.append(f"    C({self.params[i].name}, {self.params[j].name}) = "
                                 f"{self.correlation[i, j]:+.4f}")
        if self.budget:
            lines.append(budget_table(self.budget))
        if self.warnings:
            lines.append("[[Warnings]]")
            lines.extend(f"    - {w}" for w in self.warnings)
        return "\n".join(lines)


def _sweep_dict(d: SweepData) -> dict:
    def listed(a):
        return None if a is None else np.asarray(a).tolist()

    return {"source": d.source, "frequency": listed(d.frequency),
            "amplitude": listed(d.amplitude), "amplitude_std": listed(d.amplitude_std),
            "phase": listed(d.phase), "phase_std": listed(d.phase_std),
            "replicates": listed(d.replicates)}


def budget_table(budget: dict) -> str:
    """The uncertainty budget as a text table (contributions in % of each value), largest
    contribution first, with where each input's uncertainty came from and the dominant term
    of each parameter."""
    names = list(budget["total"])
    head = (f"    {'input':30s} {'u(input)':>12s} {'from':>8s} " +
            " ".join(f"{n:>12s}" for n in names))
    lines = ["[[Uncertainty budget]] (standard uncertainties, % of the fitted value)", head]
    rows = sorted(budget["inputs"], key=lambda r: -max(r["relative_contribution"].values()))
    for row in rows:
        cells = " ".join(f"{row['relative_contribution'][n] * 100:11.3f}%" for n in names)
        lines.append(f"    {row['path']:30s} {row['uncertainty']:12.4g} "
                     f"{row.get('origin', 'given'):>8s} {cells}")
    stat = " ".join(f"{budget['statistical_relative'][n] * 100:11.3f}%" for n in names)
    tot = " ".join(f"{budget['total_relative'][n] * 100:11.3f}%" for n in names)
    lines.append(f"    {'statistical (fit)':30s} {'':12s} {'':8s} {stat}")
    lines.append(f"    {'total (quadrature)':30s} {'':12s} {'':8s} {tot}")
    if "dominant" in budget:
        lines.append("    dominant: " + "; ".join(f"{n}: {budget['dominant'][n]}"
                                                 for n in names))
    return "\n".join(lines)


# --------------------------------------------------------------------------- solvers

def _least_squares(problem: _Problem, options: dict):
    from scipy.optimize import least_squares

    lo, hi = problem.bounds()
    x0 = np.zeros(len(problem.params))
    res = least_squares(problem.residuals, x0, jac=options["jac"], bounds=(lo, hi),
                        method=options["algorithm"], x_scale=options["x_scale"],
                        diff_step=options["diff_step"], ftol=options["ftol"],
                        xtol=options["xtol"], gtol=options["gtol"],
                        max_nfev=options["max_nfev"], loss="linear")
    converged = bool(res.success and res.status > 0)
    return res.x, converged, str(res.message), res.active_mask, res.jac, res.fun


def _paper_lm(problem: _Problem, options: dict):
    """Eq. S8 with the paper's stopping rule, in natural parameters (see module docstring)."""
    values = problem.start.copy()
    r = problem.residuals(problem.coords(values))
    s = float(r @ r)
    mu = options["mu0"]
    message = "maximum number of iterations reached"
    converged = False
    for _ in range(options["max_iter"]):
        if s < options["delta"]:
            message, converged = "S below the allowable error delta", True
            break
        cols = []
        for j in range(len(values)):
            vp = values.copy()
            vp[j] *= 1.0 + options["fd_step"]
            if vp[j] == values[j]:
                vp[j] = values[j] + options["fd_step"]
            cols.append((problem.residuals(problem.coords(vp)) - r) / (vp[j] - values[j]))
        jac = np.column_stack(cols)  # d(model - data)/dP
        jtj = jac.T @ jac
        step = np.linalg.solve(jtj + mu * np.diag(np.diag(jtj)), -jac.T @ r)
        trial = values + step
        ok = all(p.min <= v <= p.max and (v > 0 or not p.log)
                 for p, v in zip(problem.params, trial, strict=True))
        if not ok:
            message, converged = "next step leaves the bounds; stopped (paper rule)", True
            break
        r_new = problem.residuals(problem.coords(trial))
        s_new = float(r_new @ r_new)
        if s_new > s:
            message, converged = "error of the next step is larger; stopped (paper rule)", True
            break
        rel = float(np.max(np.abs(step) / np.maximum(np.abs(values), 1e-300)))
        values, r, s = trial, r_new, s_new
        mu *= options["mu_factor"]
        if rel < options["xtol"]:
            message, converged = "relative step below xtol", True
            break
    return problem.coords(values), converged, message, None, None, r


def _gauss_newton_drop(jac, r, unit: float) -> float:
    """The chi2 decrease [in units of ``unit``] that one Gauss-Newton step from the current
    point predicts, ||r||^2 - ||r + J dx||^2 (zero at a minimum, where J^T r = 0): the check
    of the paper's stopping rule."""
    step = np.linalg.lstsq(jac, -r, rcond=None)[0]
    after = r + jac @ step
    return max(0.0, float(r @ r - after @ after) / unit)


def _covariance(problem: _Problem, x, jac, scaled: bool, chi2: float, dof: int):
    u, sv, vt = np.linalg.svd(jac, full_matrices=False)
    if sv[-1] <= 0 or not np.all(np.isfinite(sv)):
        cov_x = np.full((len(x), len(x)), np.inf)
    else:
        cov_x = (vt.T / sv**2) @ vt
    if scaled:
        cov_x = cov_x * (chi2 / dof if dof > 0 else np.inf)
    cond = float(sv[0] / sv[-1]) if sv[-1] > 0 else math.inf
    values = problem.values(x)
    d = np.array([v if p.log else s for p, v, s in
                  zip(problem.params, values, problem.scale, strict=True)])
    cov = cov_x * np.outer(d, d)
    sx = np.sqrt(np.clip(np.diag(cov_x), 0, None))
    with np.errstate(invalid="ignore", divide="ignore"):
        corr = cov_x / np.outer(sx, sx)
    return cov_x, cov, corr, cond


def _quantile(scaled: bool, dof: int) -> float:
    """The two-sided 95 % quantile: Student's t with ``dof`` degrees of freedom when the
    covariance is scaled, else the normal one. ``scipy.special`` holds the same functions
    that ``scipy.stats.t.ppf`` and ``norm.ppf`` call, without the 0.3 s import of
    ``scipy.stats``."""
    from scipy.special import ndtri, stdtrit

    return float(stdtrit(dof, 0.975) if scaled and dof > 0 else ndtri(0.975))


def _interval(p: Parameter, value: float, sx: float, s_value: float, q: float):
    if p.log:
        return [value * math.exp(-q * sx), value * math.exp(q * sx)]
    return [value - q * s_value, value + q * s_value]


def _noise_model(problem: _Problem, covariance: str) -> tuple[bool, str]:
    has_sigma = all(d.amplitude_std is not None for d in problem.data) and problem.weighted
    if covariance == "known" and not has_sigma:
        raise FitError("covariance='known' needs amplitude_std_K in every dataset")
    scaled = covariance == "scaled" or (covariance == "auto" and not has_sigma)
    if has_sigma:
        text = ("residuals weighted by the data's standard deviations; covariance "
                + ("scaled by reduced chi2" if scaled else "from known sigma (not scaled)"))
    else:
        text = ("unweighted amplitude residuals in K (Eq. S7); covariance scaled by reduced "
                "chi2 (common unknown sigma)")
    return scaled, text


def _check_data(data: SweepData, n_params: int, use_phase: bool, weighted: bool):
    if data.n_points <= n_params:
        raise DataError(f"{data.source}: {data.n_points} frequencies for {n_params} fitted "
                        "parameters; need more points than parameters")
    if use_phase:
        if not weighted:
            raise ConfigError("fitting the phase needs weighted residuals (amplitude in K and "
                              "phase in rad cannot be stacked unweighted)")
        if data.phase is None:
            raise DataError(f"{data.source}: use_phase needs a phase_deg column")
        if data.phase_std is None:
            raise DataError(f"{data.source}: fitting the phase needs phase_std_deg (phase and "
                            "amplitude residuals must be weighted to be stacked)")
        if data.amplitude_std is None:
            raise DataError(f"{data.source}: fitting the phase needs amplitude_std_K too")


def solve(problem: _Problem, *, method="least_squares", covariance="auto", options=None,
          starts: dict | None = None) -> FitResult:
    """Run the solver on a prepared problem and assemble the :class:`FitResult`."""
    if method not in METHODS:
        raise ConfigError(f"method must be one of {METHODS}, got {method!r}")
    if covariance not in COVARIANCE:
        raise ConfigError(f"covariance must be one of {COVARIANCE}, got {covariance!r}")
    scaled, noise_text = _noise_model(problem, covariance)
    if method == "least_squares":
        opts = {"algorithm": "trf", "jac": "2-point", "x_scale": 1.0, "diff_step": 1e-3,
                "ftol": 1e-8, "xtol": 1e-6, "gtol": 1e-8, "max_nfev": 200}
    else:
        opts = {"mu0": 1.0, "mu_factor": 0.3, "fd_step": 0.01, "delta": 0.0, "max_iter": 100,
                "xtol": 1e-10}
    unknown = set(options or {}) - set(opts)
    if unknown:
        raise ConfigError(f"unknown solver option {sorted(unknown)[0]!r} for method "
                          f"{method!r} (known: {', '.join(sorted(opts))})")
    opts.update(options or {})
    runner = _least_squares if method == "least_squares" else _paper_lm
    x, converged, message, active, jac, r = runner(problem, opts)
    values = problem.values(x)
    chi2 = float(r @ r)
    n = len(r)
    dof = n - len(x)
    if jac is None:  # the paper's LM: its last Jacobian is at the previous point
        jac = problem.jacobian(x, 1e-3)
        jac_text = "central differences, step 1e-3 in internal coordinates"
    else:
        jac_text = "least_squares' forward-difference Jacobian at the solution"
    cov_x, cov, corr, cond = _covariance(problem, x, jac, scaled, chi2, dof)
    q = _quantile(scaled, dof)
    stderr = np.sqrt(np.clip(np.diag(cov), 0, None))
    sx = np.sqrt(np.clip(np.diag(cov_x), 0, None))
    params = tuple(replace(p, value=float(v)) for p, v in zip(problem.params, values,
                                                               strict=True))
    ci = np.array([_interval(p, p.value, sx[i], stderr[i], q) for i, p in enumerate(params)])
    warnings = []
    if not converged:
        warnings.append(f"fit did not converge: {message}")
    for p in params:
        span = abs(p.value) * 1e-6 + 1e-300
        if (math.isfinite(p.min) and p.min != 0 and p.value - p.min < span) or \
                (math.isfinite(p.max) and p.max - p.value < span):
            warnings.append(f"parameter {p.name} is at a bound ({p.value:g} in "
                            f"[{p.min:g}, {p.max:g}]); its uncertainty is not meaningful")
    if active is not None:
        for p, a in zip(params, active, strict=True):
            if a != 0 and not any(p.name in w and "bound" in w for w in warnings):
                warnings.append(f"parameter {p.name} is at a bound ({p.value:g})")
    for j, p in enumerate(params):
        if not np.any(jac[:, j]):
            warnings.append(f"parameter {p.name} has no effect on the residuals")
    for i in range(len(params)):
        for j in range(i + 1, len(params)):
            if abs(corr[i, j]) > CORRELATION_LIMIT:
                warnings.append(f"|correlation({params[i].name}, {params[j].name})| = "
                                f"{abs(corr[i, j]):.3f} > {CORRELATION_LIMIT}: the two are "
                                "poorly separated by these data")
    if cond > CONDITION_LIMIT:
        warnings.append(f"ill-conditioned Jacobian (condition number {cond:.3g} > "
                        f"{CONDITION_LIMIT:g} in log-scaled coordinates)")
    if not scaled and dof > 0:
        from scipy.special import chdtrc  # = scipy.stats.chi2.sf, without importing stats

        p_value = float(chdtrc(dof, chi2))
        if p_value < 1e-3 or p_value > 1 - 1e-3:
            warnings.append(f"reduced chi2 = {chi2 / dof:.3g} is implausible for the stated "
                            f"sigmas (p = {p_value:.2g}): check the noise model or the model")
    if method == "paper":
        drop = _gauss_newton_drop(jac, r, chi2 / dof if scaled and dof > 0 else 1.0)
        if drop > 0.01:
            warnings.append(f"the paper's stopping rule ended before the minimum: a "
                            f"Gauss-Newton step predicts chi2 lower by {drop:.3g} (in units of "
                            "sigma^2); use the default method")
        if drop > 1.0 and converged:
            converged = False
            message += "; not at a minimum (chi2 can drop by more than 1 sigma^2)"
            warnings.insert(0, f"fit did not converge: {message}")
    solver = {"method": method, "options": opts, "covariance": covariance,
              "noise_model": noise_text, "covariance_scaled": scaled,
              "rtol_forward": problem.rtol,
              "coordinates": {p.name: ("log" if p.log else "linear") for p in params},
              "start": {p.name: float(v) for p, v in zip(params, problem.start, strict=True)},
              "ci95_quantile": q, "jacobian_for_covariance": jac_text}
    solver["outcome"] = {"converged": converged, "message": message}
    cases = tuple(problem.case_for(k, values) for k in range(len(problem.cases)))
    return judged(FitResult(params=params, stderr=stderr, ci95=ci, covariance=cov,
                            correlation=corr, chi2=chi2, n_points=n, noise_model=noise_text,
                            converged=converged, message=message,
                            nfev=int(problem.evaluations), solver=solver,
                            warnings=tuple(warnings), cases=cases, data=tuple(problem.data),
                            use_phase=problem.use_phase, residuals=r, condition_number=cond,
                            rtol=problem.rtol))


def identifiability(result: FitResult) -> tuple[str, ...]:
    """Why the data cannot identify the fitted parameters (empty when they can): fewer
    points than parameters + 2, a standard error or 95 % interval (linearised, profile or
    bootstrap) that is unbounded, or a relative standard error above
    :data:`IDENTIFIABLE_RELATIVE_ERROR`."""
    reasons = []
    if result.n_points < result.n_params + 2:
        reasons.append(f"{result.n_points} points for {result.n_params} parameters (need at "
                       f"least {result.n_params + 2})")
    extra = result.intervals.get("intervals", {})
    for i, p in enumerate(result.params):
        s, (lo, hi) = float(result.stderr[i]), result.ci95[i]
        if not (math.isfinite(s) and math.isfinite(lo) and math.isfinite(hi)):
            reasons.append(f"{p.name}: its standard error or 95 % interval is unbounded")
        elif p.value and s / abs(p.value) > IDENTIFIABLE_RELATIVE_ERROR:
            reasons.append(f"{p.name}: relative standard error {100 * s / abs(p.value):.0f} % "
                           f"> {100 * IDENTIFIABLE_RELATIVE_ERROR:.0f} %")
        if p.name in extra and not all(math.isfinite(v) for v in extra[p.name]):
            reasons.append(f"{p.name}: its {result.intervals['method']} interval is unbounded")
    return tuple(reasons)


def judged(result: FitResult) -> FitResult:
    """``result`` with ``FitResult.identifiable`` set from
    :func:`~granheat.mpr.fit.identifiability`; a fit that cannot identify its parameters is not
    converged, whatever the solver said."""
    reasons = identifiability(result)
    outcome = result.solver.get("outcome", {"converged": result.converged,
                                            "message": result.message})
    warnings = tuple(w for w in result.warnings if not w.startswith("not identifiable"))
    if not reasons:
        return replace(result, identifiable=True, converged=outcome["converged"],
                       message=outcome["message"], warnings=warnings)
    text = "not identifiable: " + "; ".join(reasons)
    return replace(result, identifiable=False, converged=False,
                   message=f"{text} (solver: {outcome['message']})",
                   warnings=(text,) + warnings)


def fit_sweep(data: SweepData, case: Case, params=DEFAULT_PARAMETERS, *,
              initial: dict | None = None, bounds: dict | None = None,
              use_phase: bool = False, method: str = "least_squares",
              covariance: str = "auto", weighted: bool = True, options: dict | None = None,
              intervals: str | None = None, n_bootstrap: int = 200, seed: int = 0,
              budget: dict | None = None, rtol: float = 1e-4) -> FitResult:
    """Fit the case parameters ``params`` to a sweep; the caller's case is not changed.

    Parameters
    ----------
    data : SweepData
        The measured sweep.
    case : Case
        The model with every fixed input; its values of ``params`` are the starting point
        unless ``initial`` gives them.
    params : sequence of str, optional
        The fitted parameters, aliases ("k_eff", "d_air") or dotted paths of the case.
    initial : dict, optional
        {name: starting value [SI]}.
    bounds : dict, optional
        {name: (min, max) [SI]}.
    use_phase : bool, optional
        Stack phase residuals after the amplitude ones.
    method : str, optional
        "least_squares" or "paper" (the Levenberg-Marquardt rule of Eq. S8).
    covariance : str, optional
        "auto" (known sigma if the data carry amplitude_std_K, else scaled by the reduced
        chi2), "known" or "scaled".
    weighted : bool, optional
        False ignores the data's sigmas (S7).
    options : dict, optional
        Solver options that override the defaults (recorded in the result).
    intervals : str, optional
        "profile" or "bootstrap" adds those 95 % intervals.
    n_bootstrap : int, optional
        Number of bootstrap draws [-].
    seed : int, optional
        Seed of the bootstrap draws.
    budget : dict or str, optional
        {path: uncertainty ("2%" or an SI number)} adds an uncertainty budget;
        ``"default"`` uses :data:`~granheat.mpr.fit.DEFAULT_BUDGET`.
    rtol : float, optional
        Relative tolerance of the forward model [-].

    Returns
    -------
    FitResult
        The best values, their uncertainties, the solver's outcome and warnings.

    Raises
    ------
    ConfigError
        If the case, the parameters, the data or an option is invalid.
    """
    validate(case)
    parameters = make_parameters(case, params, initial=initial, bounds=bounds)
    _check_data(data, len(parameters), use_phase, weighted)
    if intervals not in INTERVALS:
        raise ConfigError(f"intervals must be one of {INTERVALS[1:]}, got {intervals!r}")
    problem = _Problem([case], [data], parameters, use_phase, rtol, weighted)
    result = solve(problem, method=method, covariance=covariance, options=options)
    if intervals == "profile":
        result = replace(result, intervals=profile_intervals(result, problem))
    elif intervals == "bootstrap":
        result = replace(result, intervals=bootstrap_intervals(result, problem, n_bootstrap,
                                                               seed))
    if budget and not result.converged:
        result = replace(result, warnings=result.warnings + (
            "no uncertainty budget: the fit did not converge",))
    elif budget:
        inputs, origin = (case_budget(case, parameters) if budget == "default"
                          else (budget, dict.fromkeys(budget, "given")))
        result = replace(result, budget=uncertainty_budget(
            result, inputs, weighted=weighted, use_phase=use_phase, origin=origin))
    return judged(result) if intervals else result


def case_budget(case: Case, params) -> tuple[dict, dict]:
    """The default budget of a fit of ``params`` (:class:`Parameter` or names) on ``case``:
    :data:`~granheat.mpr.fit.DEFAULT_BUDGET`, with the case's own ``[uncertainty]`` entries (a
    calibrated q0's, say) in place of the assumed ones, less the fitted parameters and the
    fields the case does not have. Returns
    ({path: u}, {path: "case" or "assumed"})."""
    fitted = {resolve(p.path if isinstance(p, Parameter) else p) for p in params}
    own = case.uncertainties
    inputs = {k: v for k, v in {**DEFAULT_BUDGET, **own}.items()
              if resolve(k) not in fitted and (k in own or _has(case, k))}
    return inputs, {k: "case" if k in own else "assumed" for k in inputs}


def _has(case: Case, path: str) -> bool:
    """Whether ``case`` has the numeric field ``path`` (a stack without a coating has no
    ``layers.coating.thickness`` to budget)."""
    try:
        get_value(case, path)
    except ConfigError:
        return False
    return True


# --------------------------------------------------------------------------- intervals

def _refit(problem: _Problem, x0, fixed: dict[int, float]):
    """Minimise chi2 over the free coordinates with ``fixed`` {index: x} held; returns
    (x, chi2)."""
    from scipy.optimize import least_squares

    free = [i for i in range(len(x0)) if i not in fixed]

    def full(xf):
        x = np.array(x0, float)
        x[free] = xf
        for i, v in fixed.items():
            x[i] = v
        return x

    if not free:
        r = problem.residuals(full([]))
        return full([]), float(r @ r)
    lo, hi = problem.bounds()
    res = least_squares(lambda xf: problem.residuals(full(xf)), np.asarray(x0)[free],
                        bounds=(lo[free], hi[free]), x_scale=1.0, diff_step=1e-3,
                        ftol=1e-10, xtol=1e-10, gtol=1e-10, max_nfev=200)
    return full(res.x), float(res.fun @ res.fun)


def profile_intervals(result: FitResult, problem: _Problem) -> dict:
    """95 % profile-likelihood intervals: for each parameter, the values where the chi2
    minimised over the others exceeds its minimum by q^2 (q the result's 95 % quantile;
    chi2 measured in units of s^2 when the covariance is scaled)."""
    from scipy.optimize import brentq

    x_best = problem.coords([p.value for p in result.params])
    chi2_min = result.chi2
    unit = result.reduced_chi2 if result.solver["covariance_scaled"] else 1.0
    threshold = result.solver["ci95_quantile"] ** 2
    lo_b, hi_b = problem.bounds()
    sx = np.sqrt(np.clip(np.diag(result.covariance), 0, None))
    out = {}
    for j, p in enumerate(result.params):
        step = sx[j] / (p.value if p.log else problem.scale[j])
        step = step if np.isfinite(step) and step > 0 else 0.1
        warm = {"x": x_best}

        def excess(xj, j=j, warm=warm):
            x, c2 = _refit(problem, warm["x"], {j: xj})
            warm["x"] = x
            return (c2 - chi2_min) / unit - threshold

        ends = []
        for sign in (-1, 1):
            warm["x"] = x_best
            a, b = x_best[j], x_best[j] + sign * 2 * step
            found = None
            for _ in range(12):
                b = float(np.clip(b, lo_b[j], hi_b[j]))
                if excess(b) > 0:
                    found = brentq(excess, min(a, b), max(a, b), xtol=1e-4 * step)
                    break
                if b in (lo_b[j], hi_b[j]):
                    break
                a, b = b, x_best[j] + 2 * (b - x_best[j])
            ends.append(math.nan if found is None else float(problem.values(
                np.where(np.arange(len(x_best)) == j, found, x_best))[j]))
        out[p.name] = sorted(ends) if not any(map(math.isnan, ends)) else ends
    return {"method": "profile", "level": 0.95, "threshold_delta_chi2": threshold,
            "intervals": out}


def bootstrap_intervals(result: FitResult, problem: _Problem, n: int = 200,
                        seed: int = 0) -> dict:
    """95 % parametric-bootstrap intervals: ``n`` synthetic sweeps = fitted model + Gaussian
    noise of the data's sigmas (or of the residual scatter when scaled), refitted from the
    best values; the 2.5 and 97.5 percentiles of the refits."""
    rng = np.random.default_rng(seed)
    values = np.array([p.value for p in result.params])
    best = problem.phasors(values)
    s = math.sqrt(result.reduced_chi2) if result.solver["covariance_scaled"] else 1.0
    draws = []
    x_best = problem.coords(values)
    originals = problem.data
    try:
        for _ in range(n):
            synth = []
            for d, th, (sa, sp) in zip(originals, best, problem.sigmas, strict=True):
                amp = np.abs(th) + s * sa * rng.standard_normal(d.n_points)
                phase = (np.angle(th) + s * sp * rng.standard_normal(d.n_points)
                         if problem.use_phase else d.phase)
                synth.append(replace(d, amplitude=np.abs(amp), phase=phase))
            problem.data = synth
            x, _ = _refit(problem, x_best, {})
            draws.append(problem.values(x))
    finally:
        problem.data = originals
    draws = np.array(draws)
    lo, hi = np.percentile(draws, [2.5, 97.5], axis=0)
    return {"method": "bootstrap", "level": 0.95, "n": n, "seed": seed,
            "intervals": {p.name: [float(lo[i]), float(hi[i])]
                          for i, p in enumerate(result.params)},
            "std": {p.name: float(np.std(draws[:, i], ddof=1))
                    for i, p in enumerate(result.params)}}


def uncertainty_budget(result: FitResult, inputs: dict, *, weighted: bool = True,
                       use_phase: bool = False, origin: dict | None = None) -> dict:
    """Propagate the standard uncertainties of fixed inputs {path: u} (u "2%" or SI number)
    into the fitted parameters: refit with each input at value +- u (central difference),
    contribution = half the change; combine with the statistical standard error in
    quadrature (the inputs taken as independent). ``origin`` {path: text} says where each
    u came from ("case", "assumed", "given"); ``dominant`` names, for each parameter, the
    input of the largest contribution (or "statistical")."""
    names = [p.name for p in result.params]
    paths = {p.path for p in result.params}
    start = {p.name: p.value for p in result.params}
    rows = []
    for path, text in inputs.items():
        if resolve(path) in paths:
            raise ConfigError(f"budget input {path!r} is a fitted parameter")
        case0 = result.cases[0]
        value = get_value(case0, path)
        u = parse_uncertainty(text, value, f"budget {path}")
        shifted = []
        for sign in (1, -1):
            v = value + sign * u
            if _split(resolve(path))[2] == "emissivity":
                v = min(max(v, 0.0), 1.0)
            cases = [set_values(c, {path: v}) for c in result.cases]
            params = tuple(replace(p, value=start[p.name]) for p in result.params)
            problem = _Problem(cases, list(result.data), params, use_phase, result.rtol,
                               weighted)
            res = solve(problem, method="least_squares", covariance="auto")
            shifted.append((v, res.values))
        (vp, up), (vm, um) = shifted
        contrib = {n: abs(up[n] - um[n]) * (2 * u / (vp - vm)) / 2 if vp != vm else 0.0
                   for n in names}
        rows.append({"path": path, "value": value, "uncertainty": u,
                     "origin": (origin or {}).get(path, "given"), "contribution": contrib,
                     "relative_contribution": {n: contrib[n] / abs(start[n]) for n in names}})
    stat = {n: float(result.stderr[i]) for i, n in enumerate(names)}
    total = {n: math.sqrt(stat[n] ** 2 + sum(r["contribution"][n] ** 2 for r in rows))
             for n in names}
    dominant = {n: max([("statistical", stat[n])] +
                       [(r["path"], r["contribution"][n]) for r in rows],
                       key=lambda item: item[1])[0] for n in names}
    return {"inputs": rows, "statistical": stat, "total": total, "dominant": dominant,
            "statistical_relative": {n: stat[n] / abs(start[n]) for n in names},
            "total_relative": {n: total[n] / abs(start[n]) for n in names},
            "method": "perturb each input by +-u, refit, half the change; quadrature sum"}
