"""Digital lock-in: amplitude and phase of a modulated signal by least-squares sine fitting.

The MPR detector voltage at modulation frequency f is fitted, over a whole number of
periods, by

    V(t) = a cos(w t) + b sin(w t) + c0 + c1 (t - t_mid),     w = 2 pi f

(a sine-fit lock-in with a linear drift term; the standard "four-parameter sine fit" of
IEEE Std 1057 with the drift column added). Writing V = A cos(w t + phi) gives A = sqrt(a^2 +
b^2) and phi = atan2(-b, a). Because the fit is linear in (a, b, c0, c1), it is exact, needs
no settling time (a filter-based lock-in at 0.03 Hz needs several time constants of many
periods each) and gives standard errors from the residual scatter: cov = s^2 (X^T X)^-1,
s^2 = RSS/(n - 4), propagated to A and phi to first order. With a laser reference record,
the phase is reported relative to the reference (signal minus reference), which is the
phase of theta_s up to the instrument's own delay.

The standard errors assume white noise; coloured noise (1/f drift beyond linear) makes them
optimistic, which is why the drift term is there.
"""

import math
from dataclasses import dataclass

import numpy as np

from granheat.bounds import BY_UNIT, RECORD_TIME, VOLTAGE
from granheat.errors import DataError
from granheat.inputs import read_text
from granheat.results import Result


@dataclass(frozen=True)
class SineFit:
    """Result of a sine fit.

    Parameters
    ----------
    frequency : float
        The known frequency [Hz].
    amplitude : float
        Peak amplitude A [V].
    amplitude_std : float
        Its standard error [V].
    phase : float
        Phase phi [rad].
    phase_std : float
        Its standard error [rad].
    offset : float
        Offset [V].
    drift : float
        Linear drift [V/s] (0 without the drift column).
    n_samples : int
        Number of samples used [-].
    n_periods : int
        Number of whole periods in the record [-].
    residual_std : float
        Standard deviation of the residuals [V].
    """

    frequency: float
    amplitude: float
    amplitude_std: float
    phase: float
    phase_std: float
    offset: float
    drift: float
    n_samples: int
    n_periods: int
    residual_std: float

    @property
    def rms(self) -> float:
        """V_rms = A/sqrt(2) [V], the quantity of Fig. S3."""
        return self.amplitude / math.sqrt(2.0)

    @property
    def rms_std(self) -> float:
        """Standard error of V_rms [V]."""
        return self.amplitude_std / math.sqrt(2.0)


def _whole_periods(t: np.ndarray, frequency: float, where: str) -> tuple[np.ndarray, int]:
    """Mask of the samples in the largest whole number of periods from the first sample."""
    span = t[-1] - t[0]
    periods = int(math.floor(span * frequency * (1 + 1e-9)))
    if periods < 1:
        raise DataError(f"{where}: record of {span:.4g} s is shorter than one period "
                        f"(1/f = {1 / frequency:.4g} s)")
    mask = t <= t[0] + periods / frequency * (1 + 1e-12)
    return mask, periods


def _record(time, signal, where: str) -> tuple[np.ndarray, np.ndarray]:
    """``time`` [s] and ``signal`` as arrays once they are one record: 1D, the same length,
    finite, the time strictly increasing."""
    t = np.asarray(time, dtype=float)
    v = np.asarray(signal, dtype=float)
    if t.ndim != 1 or t.shape != v.shape:
        raise DataError(f"{where}: time and signal must be 1D arrays of the same length")
    if not (np.all(np.isfinite(t)) and np.all(np.isfinite(v))):
        raise DataError(f"{where}: NaN or infinite samples")
    if np.any(np.diff(t) <= 0):
        raise DataError(f"{where}: time must increase strictly")
    return t, v


def sine_fit(time, signal, frequency: float, *, drift: bool = True, whole_periods: bool = True,
             where: str = "signal") -> SineFit:
    """Least-squares sine fit of a sampled signal at a known frequency (module docstring).

    Parameters
    ----------
    time : array_like
        Sample times [s].
    signal : array_like
        Samples [V], one per time.
    frequency : float
        The modulation frequency [Hz].
    drift : bool, optional
        Add the linear drift column.
    whole_periods : bool, optional
        Trim the record to a whole number of periods.
    where : str, optional
        What an error message names.

    Returns
    -------
    SineFit
        Amplitude, phase, offset and drift with their standard errors.

    Raises
    ------
    DataError
        If the record is invalid or too short, or the frequency not positive.
    """
    t, v = _record(time, signal, where)
    if not (math.isfinite(frequency) and frequency > 0):
        raise DataError(f"{where}: frequency must be positive, got {frequency!r}")
    periods = int(math.floor((t[-1] - t[0]) * frequency))
    if whole_periods:
        mask, periods = _whole_periods(t, frequency, where)
        t, v = t[mask], v[mask]
    ncol = 4 if drift else 3
    if len(t) < ncol + 4:
        raise DataError(f"{where}: {len(t)} samples are too few for a sine fit")
    w = 2.0 * math.pi * frequency
    columns = [np.cos(w * t), np.sin(w * t), np.ones_like(t)]
    if drift:
        columns.append(t - 0.5 * (t[0] + t[-1]))
    x = np.column_stack(columns)
    coef, *_ = np.linalg.lstsq(x, v, rcond=None)
    resid = v - x @ coef
    dof = len(t) - ncol
    s2 = float(resid @ resid) / dof
    cov = s2 * np.linalg.inv(x.T @ x)
    a, b = coef[0], coef[1]
    amp = math.hypot(a, b)
    if not amp > 0:
        raise DataError(f"{where}: the signal does not vary at {frequency:.4g} Hz (amplitude "
                        "0): no modulation to fit")
    phase = math.atan2(-b, a)
    # delta method: dA = (a da + b db)/A, dphi = (b da - a db)/A^2
    ga = np.array([a, b]) / amp
    gp = np.array([b, -a]) / amp**2
    c2 = cov[:2, :2]
    return SineFit(frequency=float(frequency), amplitude=amp,
                   amplitude_std=float(math.sqrt(ga @ c2 @ ga)), phase=phase,
                   phase_std=float(math.sqrt(gp @ c2 @ gp)), offset=float(coef[2]),
                   drift=float(coef[3]) if drift else 0.0, n_samples=len(t),
                   n_periods=periods, residual_std=math.sqrt(s2))


def estimate_frequency(time, signal, where: str = "reference") -> float:
    """The dominant frequency [Hz] of a record: the FFT peak, refined by a parabola through
    the peak bin and its neighbours, then by minimising the residual of the sine fit over
    the frequency (the nonlinear five-parameter sine fit, searched within one bin)."""
    from scipy.optimize import minimize_scalar

    t, v = _record(time, signal, where)
    n = len(t)
    if n < 8:
        raise DataError(f"{where}: {n} samples are too few to find the modulation frequency")
    v = v - np.mean(v)
    if not np.any(v):
        raise DataError(f"{where}: the reference does not vary: no modulation frequency to find")
    dt = np.median(np.diff(t))
    spec = np.abs(np.fft.rfft(v * np.hanning(n)))
    freqs = np.fft.rfftfreq(n, dt)
    k = int(np.argmax(spec[1:])) + 1
    if k + 1 >= len(spec):
        raise DataError(f"{where}: no modulation frequency below the Nyquist frequency")
    y0, y1, y2 = np.log(spec[k - 1:k + 2] + 1e-300)
    curvature = y0 - 2 * y1 + y2
    shift = 0.5 * (y0 - y2) / curvature if curvature != 0 else 0.0
    guess = freqs[k] + shift * (freqs[1] - freqs[0])
    df = freqs[1] - freqs[0]

    def residual(f):
        return sine_fit(t, v, f, whole_periods=False, where=where).residual_std

    best = minimize_scalar(residual, bounds=(guess - df, guess + df), method="bounded",
                           options={"xatol": 1e-7 * guess})
    return float(best.x)


@dataclass(frozen=True)
class LockinResult(Result):
    """Lock-in output at one frequency; the result face of :mod:`granheat.results`.

    Parameters
    ----------
    frequency : float
        The modulation frequency [Hz].
    detector : SineFit
        The detector's sine fit.
    reference : SineFit or None
        The laser reference's sine fit, when a reference was given.
    """

    frequency: float
    detector: SineFit
    reference: SineFit | None

    @property
    def phase(self) -> float:
        """Detector phase relative to the reference, or absolute without one [rad]."""
        if self.reference is None:
            return self.detector.phase
        return float(np.angle(np.exp(1j * (self.detector.phase - self.reference.phase))))

    @property
    def phase_std(self) -> float:
        """Standard error of :attr:`phase` [rad]."""
        if self.reference is None:
            return self.detector.phase_std
        return math.hypot(self.detector.phase_std, self.reference.phase_std)

    def table(self) -> list[dict]:
        """One row: frequency [Hz], detector amplitude [V] and phase [rad] with their
        standard errors."""
        return [{"frequency_Hz": self.frequency, "amplitude_V": self.detector.amplitude,
                 "amplitude_std_V": self.detector.amplitude_std, "phase_rad": self.phase,
                 "phase_std_rad": self.phase_std}]

    def report(self) -> str:
        """One line: amplitude and phase with their standard errors."""
        relative = "relative to the reference" if self.reference is not None else "absolute"
        return (f"lock-in at {self.frequency:.6g} Hz: amplitude {self.detector.amplitude:.6g}"
                f" +/- {self.detector.amplitude_std:.2g} V, phase {self.phase:.6g} +/- "
                f"{self.phase_std:.2g} rad ({relative})")


def lockin(time, detector, reference=None, frequency: float | None = None, *,
           drift: bool = True, where: str = "record") -> LockinResult:
    """Digital lock-in of a detector record [V] at ``time`` [s]: the modulation ``frequency``
    [Hz] is given or estimated from the laser ``reference`` record [V]; returns amplitude and
    phase (relative to the reference) with their standard errors."""
    if frequency is None:
        if reference is None:
            raise DataError(f"{where}: give the modulation frequency or a reference record")
        frequency = estimate_frequency(time, reference, where)
    det = sine_fit(time, detector, frequency, drift=drift, where=where)
    ref = (None if reference is None
           else sine_fit(time, reference, frequency, drift=drift, where=f"{where} reference"))
    return LockinResult(float(frequency), det, ref)


def read_time_series(path) -> tuple[np.ndarray, np.ndarray, np.ndarray | None, float | None]:
    """Read a raw record CSV: columns ``time_s``, ``detector_V`` and optionally
    ``reference_V``; a header line ``# frequency_Hz = 0.03`` gives the modulation frequency.
    Returns (time [s], detector [V], reference [V] or None, frequency [Hz] or None)."""
    import csv
    import tomllib
    from pathlib import Path

    path = Path(path)
    lines = read_text(path).splitlines()
    header = [ln.strip()[1:] for ln in lines if ln.strip().startswith("#")]
    frequency = None
    if header:
        try:
            meta = tomllib.loads("\n".join(header))
        except tomllib.TOMLDecodeError as exc:
            raise DataError(f"{path}: header block is not valid TOML ({exc})") from exc
        unknown = set(meta) - {"frequency_Hz"}
        if unknown:
            raise DataError(f"{path}: unknown header key {sorted(unknown)[0]!r} "
                            "(known: frequency_Hz)")
        frequency = meta.get("frequency_Hz")
        if frequency is not None:
            if (isinstance(frequency, bool) or not isinstance(frequency, (int, float))
                    or not frequency > 0 or not math.isfinite(frequency)):
                raise DataError(f"{path}: frequency_Hz must be a positive number")
            BY_UNIT["Hz"].check(frequency, f"{path}: frequency_Hz", error=DataError)
    body = [(i + 1, ln) for i, ln in enumerate(lines) if ln.strip() and
            not ln.strip().startswith("#")]
    if len(body) < 2:
        raise DataError(f"{path}: no data")
    cols = [c.strip() for c in next(csv.reader([body[0][1]]))]
    for name in cols:
        if name not in ("time_s", "detector_V", "reference_V"):
            raise DataError(f"{path}: line {body[0][0]}: unknown column {name!r} "
                            "(known: time_s, detector_V, reference_V)")
    for name in ("time_s", "detector_V"):
        if name not in cols:
            raise DataError(f"{path}: line {body[0][0]}: missing column {name!r}")
    values = np.empty((len(body) - 1, len(cols)))
    for j, (number, line) in enumerate(body[1:]):
        cells = line.split(",")
        if len(cells) != len(cols):
            raise DataError(f"{path}: line {number}: expected {len(cols)} values, "
                            f"got {len(cells)}")
        try:
            values[j] = [float(c) for c in cells]
        except ValueError as exc:
            raise DataError(f"{path}: line {number}: not a number") from exc
        if not np.all(np.isfinite(values[j])):
            raise DataError(f"{path}: line {number}: NaN or infinite value")
        for name, value in zip(cols, values[j], strict=True):
            (RECORD_TIME if name == "time_s" else VOLTAGE).check(
                value, f"{path}: line {number}: {name}", error=DataError)
    get = {name: values[:, i] for i, name in enumerate(cols)}
    return (get["time_s"], get["detector_V"], get.get("reference_V"),
            None if frequency is None else float(frequency))
