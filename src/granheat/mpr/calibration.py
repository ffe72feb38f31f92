"""Calibration of the MPR measurement (S3 of the paper): detector gain and laser heat flux.

1. Detector (Fig. S3b): the MCT detector's V_rms is referenced to the temperature amplitude
   |theta_s| read simultaneously by a factory-calibrated pyrometer (0.5-3 Hz) through a
   linear map |theta_s| = g V_rms + b, fitted by (weighted) linear least squares with the
   covariance of (g, b).
2. Laser flux on a coated reference glass of known effusivity e = sqrt(k rho c):

   - the slope rule of S3: for a bare semi-infinite solid |theta_s| = q0/(e sqrt(omega)),
     so the slope of |theta_s| vs 1/sqrt(omega) is q0/e and q0 = e * slope;
   - the full fit (beyond the paper): the forward model of the coated reference
     (Pyromark layer on a semi-infinite glass, radiation loss, finite beam) is linear in q0,
     so q0 = sum(w^2 theta m)/sum(w^2 m^2) with m the model amplitude at q0 = 1 W/m2.

   Both report q0 with its standard uncertainty, combining the fit's statistical error with
   the uncertainty of the reference's effusivity (perturb e by its standard uncertainty,
   keeping the diffusivity, and refit).

A common detector-gain error cancels between the reference and the sample (q0 fitted from
gain-scaled data makes the sample model gain-scaled too), so the gain's uncertainty does not
enter k_eff; the reference effusivity's uncertainty does, through q0.
"""

import math
from dataclasses import dataclass, replace

import numpy as np

from granheat.bounds import TEMPERATURE_AMPLITUDE, VOLTAGE
from granheat.errors import ConfigError, DataError, FitError
from granheat.inputs import read_text
from granheat.mpr.case import Bed, Case, Detector, Layer, Source, Surface, validate
from granheat.mpr.sweep_data import SweepData
from granheat.results import Result

# --------------------------------------------------------------------------- detector

@dataclass(frozen=True)
class DetectorCalibration(Result):
    """The detector's calibration |theta_s| = gain * V_rms + offset (Fig. S3b).

    The result face of :mod:`granheat.results`; its JSON (``granheat mpr
    calibrate-detector --out``) is read back by :meth:`~granheat.results.Result.read_json`.

    Parameters
    ----------
    gain : float
        Gain [K/V].
    offset : float
        Offset [K].
    covariance : numpy.ndarray
        Covariance of (gain, offset), [[K^2/V^2, K^2/V], [K^2/V, K^2]].
    residual_std : float
        Standard deviation of the residuals [K].
    n_points : int
        Number of (V_rms, theta) pairs [-].
    scaled : bool
        Whether the covariance was scaled by the reduced chi-square.
    """

    gain: float
    offset: float
    covariance: np.ndarray
    residual_std: float
    n_points: int
    scaled: bool

    def amplitude(self, v_rms) -> np.ndarray:
        """|theta_s| for detector readings.

        Parameters
        ----------
        v_rms : array_like
            Detector readings [V].

        Returns
        -------
        numpy.ndarray
            |theta_s| [K].
        """
        return self.gain * np.asarray(v_rms, float) + self.offset

    def amplitude_std(self, v_rms, v_rms_std) -> np.ndarray:
        """Random standard deviation of |theta_s| from the reading's own; the calibration's
        uncertainty is common to all points (see :meth:`systematic_std`).

        Parameters
        ----------
        v_rms : array_like
            Detector readings [V].
        v_rms_std : array_like
            Their standard deviations [V].

        Returns
        -------
        numpy.ndarray
            Standard deviation of |theta_s| [K].
        """
        return abs(self.gain) * np.asarray(v_rms_std, float)

    def systematic_std(self, v_rms) -> np.ndarray:
        """Standard uncertainty of the map itself (correlated between all points of a sweep).

        Parameters
        ----------
        v_rms : array_like
            Detector readings [V].

        Returns
        -------
        numpy.ndarray
            Standard uncertainty of |theta_s| [K].
        """
        v = np.atleast_1d(np.asarray(v_rms, float))
        x = np.column_stack([v, np.ones_like(v)])
        return np.sqrt(np.einsum("ij,jk,ik->i", x, self.covariance, x))

    def to_dict(self) -> dict:
        """The calibration as JSON-ready data: ``gain_K_per_V``, ``offset_K``,
        ``covariance``, ``residual_std_K``, ``n_points``, ``noise_model``."""
        return {"gain_K_per_V": self.gain, "offset_K": self.offset,
                "covariance": self.covariance.tolist(), "residual_std_K": self.residual_std,
                "n_points": self.n_points,
                "noise_model": "scaled by reduced chi2" if self.scaled else "known sigma"}

    @classmethod
    def from_dict(cls, data: dict, where: str = "detector calibration") -> "DetectorCalibration":
        """The calibration that :meth:`to_dict` gave; :class:`~granheat.errors.DataError` naming
        ``where`` if it is not one, or its gain is not positive or its offset not finite."""
        try:
            cal = cls(float(data["gain_K_per_V"]), float(data["offset_K"]),
                      np.array(data["covariance"], float).reshape(2, 2),
                      float(data["residual_std_K"]), int(data["n_points"]),
                      "scaled" in data["noise_model"])
        except (KeyError, TypeError, ValueError) as exc:
            raise DataError(f"{where}: not a detector calibration JSON ({exc})") from exc
        if not (math.isfinite(cal.gain) and cal.gain > 0 and math.isfinite(cal.offset)):
            raise DataError(f"{where}: gain_K_per_V must be positive and offset_K finite")
        return cal

    def table(self) -> list[dict]:
        """One row: gain [K/V] and offset [K] with their standard errors."""
        return [{"gain_K_per_V": self.gain, "gain_std_K_per_V": math.sqrt(self.covariance[0, 0]),
                 "offset_K": self.offset, "offset_std_K": math.sqrt(self.covariance[1, 1]),
                 "residual_std_K": self.residual_std, "n_points": self.n_points}]

    def report(self) -> str:
        """Gain, offset and residual, one line each."""
        row = self.table()[0]
        return (f"gain   = {self.gain:.6g} +/- {row['gain_std_K_per_V']:.3g} K/V\n"
                f"offset = {self.offset:.6g} +/- {row['offset_std_K']:.3g} K\n"
                f"residual std = {self.residual_std:.3g} K over {self.n_points} pairs")


def calibrate_detector(v_rms, theta, theta_std=None, *, through_origin: bool = False,
                       where: str = "calibration") -> DetectorCalibration:
    """Fit |theta_s| = g V_rms + b to pyrometer readings at detector readings (Fig. S3b).

    Parameters
    ----------
    v_rms : array_like
        Detector readings [V].
    theta : array_like
        Pyrometer readings of |theta_s| [K], one per detector reading.
    theta_std : array_like, optional
        Standard deviations of ``theta`` [K]; without them the covariance is scaled by the
        reduced chi-square.
    through_origin : bool, optional
        Fit the gain only (b = 0).
    where : str, optional
        What an error message names.

    Returns
    -------
    DetectorCalibration
        The gain, offset, their covariance and the residual scatter.

    Raises
    ------
    DataError
        If the readings are not two finite 1D arrays of one length, too few or degenerate.
    """
    v = np.asarray(v_rms, float)
    y = np.asarray(theta, float)
    if v.shape != y.shape or v.ndim != 1:
        raise DataError(f"{where}: V_rms and |theta| must be 1D arrays of the same length")
    npar = 1 if through_origin else 2
    if len(v) < npar + 1:
        raise DataError(f"{where}: {len(v)} pairs are too few for a linear calibration")
    if not (np.all(np.isfinite(v)) and np.all(np.isfinite(y))):
        raise DataError(f"{where}: NaN or infinite values")
    if theta_std is not None:
        s = np.asarray(theta_std, float)
        if s.shape != y.shape or not np.all(np.isfinite(s) & (s > 0)):
            raise DataError(f"{where}: the pyrometer standard deviations must be finite and "
                            "> 0, one per pair")
    w = np.ones_like(y) if theta_std is None else 1.0 / s
    x = v[:, None] if through_origin else np.column_stack([v, np.ones_like(v)])
    xw = x * w[:, None]
    if np.linalg.matrix_rank(xw) < npar:
        what = "are all zero" if through_origin else f"are all equal ({v[0]:g} V)"
        raise DataError(f"{where}: the detector readings V_rms {what}: the gain cannot be "
                        "fitted; calibrate over a range of readings")
    coef, *_ = np.linalg.lstsq(xw, y * w, rcond=None)
    resid = (y - x @ coef) * w
    dof = len(y) - npar
    chi2r = float(resid @ resid) / dof
    cov = np.linalg.inv(xw.T @ xw)
    scaled = theta_std is None
    if scaled:
        cov = cov * chi2r
    if through_origin:
        coef = np.array([coef[0], 0.0])
        cov = np.array([[cov[0, 0], 0.0], [0.0, 0.0]])
    raw = y - (coef[0] * v + coef[1])
    return DetectorCalibration(float(coef[0]), float(coef[1]), cov,
                               float(np.sqrt(raw @ raw / dof)), len(v), scaled)


def read_detector_pairs(path):
    """Read a detector-calibration CSV: ``detector_V_rms, pyrometer_K`` and optionally
    ``pyrometer_std_K`` (Fig. S3b). Returns (V_rms [V], |theta| [K], std [K] or None)."""
    import csv
    from pathlib import Path

    path = Path(path)
    lines = [(i + 1, ln) for i, ln in enumerate(read_text(path).splitlines())
             if ln.strip() and not ln.strip().startswith("#")]
    if len(lines) < 2:
        raise DataError(f"{path}: no data")
    cols = [c.strip() for c in next(csv.reader([lines[0][1]]))]
    known = ("detector_V_rms", "pyrometer_K", "pyrometer_std_K")
    for c in cols:
        if c not in known:
            raise DataError(f"{path}: line {lines[0][0]}: unknown column {c!r} "
                            f"(known: {', '.join(known)})")
    for c in known[:2]:
        if c not in cols:
            raise DataError(f"{path}: line {lines[0][0]}: missing column {c!r}")
    rows = []
    for number, line in lines[1:]:
        cells = line.split(",")
        if len(cells) != len(cols):
            raise DataError(f"{path}: line {number}: expected {len(cols)} values")
        try:
            vals = [float(c) for c in cells]
        except ValueError as exc:
            raise DataError(f"{path}: line {number}: not a number") from exc
        if not all(math.isfinite(x) and x > 0 for x in vals):
            raise DataError(f"{path}: line {number}: values must be positive and finite")
        for name, value in zip(cols, vals, strict=True):
            (VOLTAGE if name == "detector_V_rms" else TEMPERATURE_AMPLITUDE).check(
                value, f"{path}: line {number}: {name}", error=DataError)
        rows.append(vals)
    arr = np.array(rows)
    get = {c: arr[:, i] for i, c in enumerate(cols)}
    return get["detector_V_rms"], get["pyrometer_K"], get.get("pyrometer_std_K")


# --------------------------------------------------------------------------- laser flux

@dataclass(frozen=True)
class FluxCalibration(Result):
    """A laser-flux calibration; the result face of :mod:`granheat.results`
    (:func:`~granheat.mpr.calibration.calibration_report` sets several side by side).

    Parameters
    ----------
    heat_flux : float
        The absorbed heat-flux amplitude q0 [W/m2].
    heat_flux_std : float
        Its total standard uncertainty [W/m2].
    statistical_std : float
        The statistical part of it [W/m2].
    effusivity_std_part : float
        The part from the reference's effusivity [W/m2].
    method : str
        "slope" or "full".
    effusivity : float
        The reference's effusivity used [W s^0.5/m2/K].
    effusivity_std : float
        Its standard uncertainty [W s^0.5/m2/K].
    slope : float or None
        Fitted slope of the slope rule [K s^-0.5]; None for the full fit.
    intercept : float or None
        Fitted intercept of the slope rule [K]; None for the full fit.
    reduced_chi2 : float
        Reduced chi-square of the calibration fit [-].
    n_points : int
        Number of points [-].
    """

    heat_flux: float
    heat_flux_std: float
    statistical_std: float
    effusivity_std_part: float
    method: str
    effusivity: float
    effusivity_std: float
    slope: float | None
    intercept: float | None
    reduced_chi2: float
    n_points: int

    def table(self) -> list[dict]:
        """One row: :meth:`~granheat.results.Result.to_dict`."""
        return [self.to_dict()]

    def report(self) -> str:
        """:func:`~granheat.mpr.calibration.calibration_report` of this calibration alone."""
        return calibration_report([self])


def reference_properties(reference: str = "borosilicate", effusivity: float | None = None,
                         effusivity_std: float | None = None) -> tuple[Layer, float]:
    """The reference glass as a layer (conductivity [W/m/K], density [kg/m3], specific heat
    [J/kg/K]) and the standard uncertainty of its effusivity [W s^0.5/m2/K]. A given
    ``effusivity`` overrides the material file by scaling k and rho c by the same factor
    (the diffusivity is kept)."""
    from granheat.materials import material

    mat = material(reference)
    k = mat.value("conductivity")
    rho = mat.value("density")
    c = mat.value("specific_heat")
    e0 = math.sqrt(k * rho * c)
    std = effusivity_std
    if std is None:
        std = mat.value("effusivity_uncertainty") if mat.has("effusivity_uncertainty") else 0.0
    if effusivity is not None:
        if not effusivity > 0:
            raise ConfigError(f"effusivity must be positive, got {effusivity!r}")
        f = effusivity / e0
        k, rho = k * f, rho * f
    return Layer(reference, math.inf, k, rho, c), float(std)


def reference_case(reference: str = "borosilicate", *, effusivity: float | None = None,
                   coating_thickness: float = 10e-6, coating_conductivity: float = 0.5,
                   coating_density: float = 1100.0, coating_specific_heat: float = 1100.0,
                   emissivity: float = 0.9, temperature: float = 298.15,
                   beam_width: float = math.inf, heat_flux: float = 1.0) -> Case:
    """The coated reference of S3 as a case: a Pyromark coating (thickness [m],
    conductivity [W/m/K], density [kg/m3], specific heat [J/kg/K]) on a semi-infinite glass,
    radiation loss at ``temperature`` [K] with ``emissivity`` [-], a beam of ``beam_width``
    [m] (inf = 1D) and ``heat_flux`` [W/m2]. Coating defaults: Table S1 at 300 degC."""
    if not (math.isfinite(coating_thickness) and coating_thickness >= 0):
        raise ConfigError(f"reference case ({reference}): the coating thickness must be >= 0 "
                          f"(0: bare), got {coating_thickness!r} m")
    glass, _ = reference_properties(reference, effusivity)
    bed = Bed(glass.conductivity, glass.density, glass.specific_heat, math.inf, 0.0,
              "semi-infinite")
    layers = ()
    if coating_thickness > 0:
        layers = (Layer("coating", coating_thickness, coating_conductivity, coating_density,
                        coating_specific_heat),)
    case = Case(Source(heat_flux, beam_width), Surface(emissivity, temperature), layers, bed,
                Detector())
    return validate(case, f"reference case ({reference})")


def _weights(data: SweepData):
    if data.amplitude_std is None:
        return np.ones(data.n_points), True
    return 1.0 / data.amplitude_std, False


def calibrate_slope(data: SweepData, effusivity: float, effusivity_std: float = 0.0, *,
                    intercept: bool = True) -> FluxCalibration:
    """The slope rule of S3: fit |theta_s| = s / sqrt(omega) (+ c) and return q0 = e s
    [W/m2] for a reference of effusivity ``effusivity`` [W s^0.5/m2/K] with standard
    uncertainty ``effusivity_std``; u(q0)^2 = (e u_s)^2 + (s u_e)^2."""
    npar = 2 if intercept else 1
    if data.n_points < npar + 1:
        raise DataError(f"{data.source}: {data.n_points} points are too few for the slope "
                        "rule (need at least 3)")
    x = 1.0 / np.sqrt(2.0 * math.pi * data.frequency)
    w, scaled = _weights(data)
    a = np.column_stack([x, np.ones_like(x)]) if intercept else x[:, None]
    aw = a * w[:, None]
    coef, *_ = np.linalg.lstsq(aw, data.amplitude * w, rcond=None)
    resid = (data.amplitude - a @ coef) * w
    chi2r = float(resid @ resid) / (data.n_points - npar)
    cov = np.linalg.inv(aw.T @ aw) * (chi2r if scaled else 1.0)
    s, us = float(coef[0]), math.sqrt(cov[0, 0])
    stat = effusivity * us
    epart = s * effusivity_std
    return FluxCalibration(effusivity * s, math.hypot(stat, epart), stat, epart, "slope",
                           effusivity, effusivity_std, s, float(coef[1]) if intercept else None,
                           chi2r, data.n_points)


def _linear_q0(data: SweepData, case: Case, rtol: float):
    from granheat.mpr.forward import surface_temperature_phasor

    unit = replace(case, source=replace(case.source, heat_flux=1.0))
    m = np.abs(surface_temperature_phasor(unit, data.frequency, rtol=rtol))
    w, scaled = _weights(data)
    mw, yw = m * w, data.amplitude * w
    q0 = float(mw @ yw / (mw @ mw))
    resid = yw - q0 * mw
    chi2r = float(resid @ resid) / max(data.n_points - 1, 1)
    var = (chi2r if scaled else 1.0) / float(mw @ mw)
    return q0, math.sqrt(var), chi2r


def calibrate_full(data: SweepData, case: Case, effusivity_std: float = 0.0, *,
                   rtol: float = 1e-5) -> FluxCalibration:
    """q0 [W/m2] by the full forward model of the coated reference ``case`` (see
    :func:`reference_case`); the effusivity part of the uncertainty is the half-difference
    of the refits with the glass effusivity moved by +-``effusivity_std``
    [W s^0.5/m2/K] (k and rho c scaled together, diffusivity kept)."""
    if data.n_points < 2:
        raise DataError(f"{data.source}: {data.n_points} point is too few for a fit")
    if case.bed.back != "semi-infinite":
        raise ConfigError("the reference case must have a semi-infinite bed (the glass)")
    q0, stat, chi2r = _linear_q0(data, case, rtol)
    e = case.bed.effusivity
    epart = 0.0
    if effusivity_std > 0:
        q = []
        for sign in (1, -1):
            f = 1 + sign * effusivity_std / e
            bed = replace(case.bed, conductivity=case.bed.conductivity * f,
                          density=case.bed.density * f)
            q.append(_linear_q0(data, replace(case, bed=bed), rtol)[0])
        epart = abs(q[0] - q[1]) / 2
    if not (math.isfinite(q0) and q0 > 0):
        raise FitError(f"{data.source}: the full calibration fit gave q0 = {q0}")
    return FluxCalibration(q0, math.hypot(stat, epart), stat, epart, "full", e,
                           effusivity_std, None, None, chi2r, data.n_points)


def calibration_report(results: list[FluxCalibration]) -> str:
    """A short text table of one or more flux calibrations and, for two, their difference."""
    lines = [f"{'method':8s} {'q0 [W/m2]':>12s} {'u(q0)':>10s} {'u_stat':>10s} {'u_e':>10s} "
             f"{'red.chi2':>9s}"]
    for r in results:
        lines.append(f"{r.method:8s} {r.heat_flux:12.2f} {r.heat_flux_std:10.2f} "
                     f"{r.statistical_std:10.2f} {r.effusivity_std_part:10.2f} "
                     f"{r.reduced_chi2:9.3g}")
    if len(results) == 2:
        a, b = results
        lines.append(f"slope rule vs full fit: {100 * (a.heat_flux / b.heat_flux - 1):+.2f} %")
    return "\n".join(lines)


def with_heat_flux(case: Case, heat_flux: float, heat_flux_std: float | None = None) -> Case:
    """A copy of ``case`` with the laser flux q0 [W/m2] replaced and, given its standard
    uncertainty [W/m2], that recorded in ``case.uncertainty`` (for the fit's budget)."""
    new = replace(case, source=replace(case.source, heat_flux=float(heat_flux)))
    if heat_flux_std is not None:
        kept = tuple((k, v) for k, v in case.uncertainty if k != "source.heat_flux")
        new = replace(new, uncertainty=kept + (("source.heat_flux", float(heat_flux_std)),))
    return validate(new)
