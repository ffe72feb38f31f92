"""The MPR forward model: surface-temperature phasor of a coated wall over a flowing bed.

The surface temperature at the detector is the inverse Fourier transform along the wall of
(source spectrum) x (detector window) x (surface response H of :mod:`~granheat.mpr.impedance`):

    theta_s = 1/(2 pi) Int q^(xi) D^(xi) H(xi) e^{i xi x0} d xi                (2D strip)
    theta_s = 1/(4 pi^2) Int Int q^(xi, eta) D^(xi, eta) H(xi, eta) e^{i xi x0} d xi d eta  (3D)

This replaces the paper's time-dependent 2D COMSOL model (S5-S6) by the same physics in the
frequency domain. Because the flow makes H(xi) differ from H(-xi), the integral runs over
both signs (folded onto xi >= 0). Quadrature, per frequency:

- near xi = 0, Gauss-Legendre panels no wider than half the shortest oscillation period of
  the source x detector spectrum;
- beyond, log-spaced panels up to 300 / (thinnest layer) with Filon-Legendre weights: the
  oscillating factors e^{i c xi} of the top-hat beam, the detector window and the detector
  offset are integrated exactly against the Legendre interpolant of the smooth rest;
- geometric grading around xi = omega/|U| of every moving layer, where a Fourier mode
  travels with the layer and its response peaks sharply (width ~ xi_c^2 alpha / U).

The error estimate is the difference between the 8- and 6-point rules on the same panels;
panels are halved until it is below ``rtol`` of the result. Panels and rules depend only on
the geometry (and power-of-2 roundings of the resonance width and of the upper wavenumber),
so they are cached: a fit, which changes k_eff and D_air, reuses them.
"""

import math
from dataclasses import dataclass
from functools import lru_cache

import numpy as np
from scipy.special import spherical_jn

from granheat.errors import ConfigError
from granheat.mpr.case import Case, validate
from granheat.mpr.impedance import apply_layer, bed_impedance, layer_factors, surface_response
from granheat.results import Result, rows_of

_GL = {n: np.polynomial.legendre.leggauss(n) for n in (6, 8)}
_MAX_LEVELS = 5


@dataclass(frozen=True)
class Sweep(Result):
    """Result of a forward sweep; the result face of :mod:`granheat.results` (figure:
    :func:`granheat.mpr.plot_sweeps`).

    Parameters
    ----------
    frequencies : numpy.ndarray
        Modulation frequencies [Hz].
    phasor : numpy.ndarray
        Complex surface-temperature phasor theta_s at each frequency [K].
    error : numpy.ndarray
        Estimated absolute quadrature error of ``phasor`` at each frequency [K].
    """

    frequencies: np.ndarray
    phasor: np.ndarray
    error: np.ndarray

    @property
    def amplitude(self) -> np.ndarray:
        """|theta_s| [K]."""
        return np.abs(self.phasor)

    @property
    def phase_deg(self) -> np.ndarray:
        """Phase of theta_s relative to the heat flux [deg] (negative = lag)."""
        return np.angle(self.phasor, deg=True)

    def table(self) -> list[dict]:
        """One row per frequency: ``frequency_Hz``, ``amplitude_K``, ``phase_deg``,
        ``error_K``."""
        return rows_of({"frequency_Hz": self.frequencies, "amplitude_K": self.amplitude,
                        "phase_deg": self.phase_deg, "error_K": self.error})

    def report(self) -> str:
        """:meth:`table` as aligned text."""
        lines = [f"{'f [Hz]':>10s} {'|theta_s| [K]':>14s} {'phase [deg]':>12s} "
                 f"{'error [K]':>10s}"]
        lines += [f"{r['frequency_Hz']:10.4g} {r['amplitude_K']:14.6g} {r['phase_deg']:12.3f} "
                  f"{r['error_K']:10.2g}" for r in self.table()]
        return "\n".join(lines)


# --------------------------------------------------------------------------- quadrature

@lru_cache(maxsize=8)
def _legendre_table(n: int):
    """Gauss nodes t, weights w, P_k(t_j) table and the factors (2k+1) i^k, for order n."""
    t, w = _GL[n]
    k = np.arange(n)
    return t, w, np.polynomial.legendre.legvander(t, n - 1).T, (2 * k + 1) * (1j ** k)


def _filon(lo: np.ndarray, hi: np.ndarray, n: int, terms):
    """Nodes and weights of order n on panels [lo, hi] for Int f(xi) sum_t s_t e^{i c_t xi}.

    ``terms`` is a list of (s_t, c_t). f is interpolated by Legendre polynomials at the Gauss
    nodes of each panel and its product with each exponential integrated exactly, using
    Int_{-1}^{1} P_k(t) e^{i kappa t} dt = 2 i^k j_k(kappa) (spherical Bessel functions;
    Abramowitz & Stegun 10.1.14). For the single term (1, 0) this is Gauss-Legendre; with
    oscillating terms the panels may be wide compared with the period. Returns arrays of
    shape (panels, n).
    """
    t, w, legendre, factor = _legendre_table(n)
    half, mid = (hi - lo) / 2.0, (hi + lo) / 2.0
    nodes = mid[:, None] + half[:, None] * t[None, :]
    if len(terms) == 1 and terms[0][1] == 0.0:
        return nodes, terms[0][0] * half[:, None] * w[None, :]
    sig = np.array([term[0] for term in terms], dtype=complex)
    c = np.array([term[1] for term in terms], dtype=float)
    k = np.arange(n)
    jk = spherical_jn(k[None, :, None], c[:, None, None] * half[None, None, :])  # (t, k, p)
    # sum over terms of s_t e^{i c_t mid} (2k+1) i^k j_k(c_t half): shape (k, p)
    coef = np.einsum("t,tp,k,tkp->kp", sig, np.exp(1j * np.outer(c, mid)), factor, jk)
    return nodes, half[:, None] * w[None, :] * (coef.T @ legendre)


@dataclass(frozen=True)
class _Axis:
    """A 1D quadrature along one wavenumber axis with the spectra folded into the weights:
    Int_0^inf S(k) g(k) dk ~ sum_j weights[j] g(nodes[j]) for smooth kernels g."""

    nodes: np.ndarray
    weights: np.ndarray


def _spectrum_terms(size: float, shape: str, offset: float, width: float, heat_flux: float):
    """The source x detector spectrum split as sum_t sigma_t e^{i c_t k} s(k) for Filon.

    Returns (terms, smooth): terms is a list of (sigma, c) and smooth(k) the non-oscillating
    factor, valid for k away from 0 (uniform beam: 2 q0 sin(a k)/k = q0 (e^{iak}-e^{-iak})/(ik);
    detector: sin(bk)/(bk) = (e^{ibk}-e^{-ibk})/(2ibk); offset: e^{i x0 k}).
    """
    a, b = size / 2.0, width / 2.0
    terms = [(1.0 + 0j, offset)]
    if shape == "uniform":
        terms = [(sg * s, c + sg * a) for s, c in terms for sg in (1.0, -1.0)]
    if b > 0.0:
        terms = [(sg * s, c + sg * b) for s, c in terms for sg in (1.0, -1.0)]

    def smooth(k):
        value = np.full(np.shape(k), heat_flux, dtype=complex)
        if shape == "uniform":
            value = value / (1j * k)
        else:
            value = value * a * math.sqrt(math.pi / 2.0) * np.exp(-(a * k) ** 2 / 8.0)
        if b > 0.0:
            value = value / (2j * b * k)
        return value
    return terms, smooth


def _direct_spectrum(k, size, shape, offset, width, heat_flux):
    """The same spectrum evaluated directly (for small k, where the split cancels)."""
    if shape == "uniform":
        beam = size * np.sinc(k * size / (2.0 * math.pi))
    else:
        a = size / 2.0
        beam = a * math.sqrt(math.pi / 2.0) * np.exp(-(a * k) ** 2 / 8.0)
    window = np.sinc(k * width / (2.0 * math.pi)) if width > 0.0 else 1.0
    return heat_flux * beam * window * np.exp(1j * k * offset)


@lru_cache(maxsize=512)
def _axis_breaks(size, shape, offset, width, features: tuple, level, k_max):
    """Panel breakpoints along one axis: half-period panels near k = 0 (plain Gauss there)
    and log-spaced panels beyond (Filon), graded geometrically around feature points.
    Returns (near, far) breakpoint arrays."""
    extent = (size / 2.0 if shape == "uniform" else 0.0) + abs(offset) + width / 2.0
    if shape == "gaussian":
        envelope = math.sqrt(8.0 * 30.0) / (size / 2.0)  # spectrum < 1e-13 of its peak
        k_max = min(k_max, envelope)
        step = min(math.pi / extent if extent > 0 else math.inf, envelope / 16.0)
        k_near = k_max
    else:
        step = math.pi / extent
        k_near = min(4.0 * math.pi / (size / 2.0), k_max)
        if width > 0.0:
            k_near = max(k_near, min(2.0 / (width / 2.0), k_max))
    step /= 2**level
    near = [np.arange(0.0, k_near, step), [k_near]]
    ratio = 3.0 ** (0.5**level)
    far = [k_near * ratio ** np.arange(0, math.ceil(math.log(k_max / k_near) / math.log(ratio))
                                       + 1)] if k_max > k_near else []
    refine = []
    for xc, inner in features:
        if xc >= k_max:
            continue
        # the response falls off like 1/|xi - xc| away from the resonance: grade
        # geometrically from the panel size down to a quarter of its inner width
        reach = max(step, xc / 2.0)
        grade = 4.0 ** (0.5**level)
        m = int(math.ceil(math.log(max(4.0 * reach / inner, 2.0)) / math.log(grade)))
        delta = reach * grade ** -np.arange(0, m + 1)
        refine.append(np.concatenate([xc + delta, xc - delta, [xc]]))
    breaks = np.unique(np.concatenate(near + far + refine))
    breaks = breaks[(breaks >= 0.0) & (breaks <= max(k_max, k_near))]
    split = np.searchsorted(breaks, k_near)
    return breaks[:split + 1], breaks[split:]


_RULES: dict = {}
_RULES_MAX = 64


def _breaks_key(breaks) -> bytes:
    """The (near, far) breakpoint pairs of :func:`_axis_breaks` as one hashable key."""
    return b"".join(b[0].tobytes() + b"|" + b[1].tobytes() + b"/" for b in breaks)


def _axes(size, shape, offset, width, heat_flux, breaks, n):
    """One quadrature rule per (near, far) breakpoint pair along an axis, with the source and
    detector spectra folded into the weights; the panels of all pairs are built in a batch.
    The rules depend only on the geometry and the panels, so they are cached: a fit that
    changes k_eff or D_air reuses them."""
    key = (size, shape, offset, width, heat_flux, n, _breaks_key(breaks))
    if key not in _RULES:
        if len(_RULES) >= _RULES_MAX:
            _RULES.pop(next(iter(_RULES)))
        _RULES[key] = _build_axes(size, shape, offset, width, heat_flux, breaks, n)
    return _RULES[key]


def _build_axes(size, shape, offset, width, heat_flux, breaks, n):
    def panels(which):
        lo = np.concatenate([b[which][:-1] for b in breaks])
        hi = np.concatenate([b[which][1:] for b in breaks])
        counts = [len(b[which]) - 1 for b in breaks]
        return lo, hi, np.cumsum(counts)[:-1]

    lo, hi, cut_n = panels(0)
    nodes_n, w_n = _filon(lo, hi, n, [(1.0, 0.0)])
    w_n = w_n * _direct_spectrum(nodes_n, size, shape, offset, width, heat_flux)
    lo, hi, cut_f = panels(1)
    terms, smooth = _spectrum_terms(size, shape, offset, width, heat_flux)
    nodes_f, w_f = _filon(lo, hi, n, terms)
    w_f = w_f * smooth(nodes_f)
    return [_Axis(np.concatenate([a.ravel(), c.ravel()]), np.concatenate([b.ravel(), d.ravel()]))
            for a, b, c, d in zip(np.split(nodes_n, cut_n), np.split(w_n, cut_n),
                                  np.split(nodes_f, cut_f), np.split(w_f, cut_f), strict=True)]


def _k_max(case: Case) -> float:
    """Upper wavenumber [1/m]: far beyond every layer's inverse thickness (300/L_min),
    rounded up to a power of 2 so that the panels do not change with small changes of
    the thicknesses (their rules are cached, see :func:`_axes`)."""
    thinnest = min([lay.thickness for lay in case.layers] + [case.bed.depth])
    return 2.0 ** math.ceil(math.log2(300.0 / thinnest))


def _flow_features(case: Case, omega: float):
    """(xi_c, width) [1/m] of the advective resonances xi = -omega/U of the moving layers,
    where a mode travels with the layer and its response peaks sharply."""
    out = []
    for body in (*case.layers, case.bed):
        if body.velocity != 0.0:
            u = abs(body.velocity)
            xc = omega / u
            inner = max(xc * xc * body.diffusivity / u, 1e-9 * xc)
            # rounded down to a power of 2: the panels, and so their cached rules, stay the
            # same while a fit changes the conductivity a little
            out.append((xc, 2.0 ** math.floor(math.log2(inner))))
    return out


def _branches(case: Case, breaks, n: int):
    """x-axis rules for the two signs of xi (the detector offset enters as e^{+-i xi x0}),
    for each set of breakpoints: a list of (axis for +xi, axis for -xi). The two axes of a
    pair have the same nodes (xi >= 0); only their weights differ."""
    s, d = case.source, case.detector
    per_sign = [_axes(s.beam_width, s.shape, sign * d.position, d.width, s.heat_flux,
                      breaks, n) for sign in (1.0, -1.0)]
    return list(zip(*per_sign, strict=True))


def _x_breaks(case: Case, omegas, level: int):
    """Breakpoints along x for each omega (shared by both signs of xi and both rules)."""
    s, d = case.source, case.detector
    return [_axis_breaks(s.beam_width, s.shape, d.position, d.width,
                         tuple(_flow_features(case, w)), level, _k_max(case)) for w in omegas]


_FACTORS: dict = {}
_FACTORS_MAX = 32


def _responses(case: Case, om, xi, eta=0.0, key=None):
    """H(+xi, eta) and H(-xi, eta) [K m2/W] (:func:`~granheat.mpr.impedance.surface_response`)
    at nodes xi >= 0, omega ``om`` [rad/s].

    In a stationary layer beta^2 = xi^2 + eta^2 + i omega rho c / k is even in xi, so its
    quadrupole factors serve both signs; only the moving bodies are evaluated twice. With a
    ``key`` naming the nodes, a stationary layer's factors are cached under (layer, key):
    a fit, which changes k_eff and D_air, recomputes only the air gap and the bed."""
    bed = case.bed
    z_plus = bed_impedance(bed, om, xi, eta)
    z_minus = bed_impedance(bed, om, -xi, eta) if bed.velocity != 0.0 else z_plus
    for layer in reversed(case.layers):
        if layer.velocity != 0.0:
            z_plus, z_minus = (apply_layer(layer_factors(layer, om, xi, eta), z_plus),
                               apply_layer(layer_factors(layer, om, -xi, eta), z_minus))
            continue
        # least recently used first out: the air gap of every trial D_air is a new entry
        factors = _FACTORS.pop((layer, key), None) if key is not None else None
        if factors is None:
            factors = layer_factors(layer, om, xi, eta)
            if key is not None and len(_FACTORS) >= _FACTORS_MAX:
                _FACTORS.pop(next(iter(_FACTORS)))
        if key is not None:
            _FACTORS[(layer, key)] = factors
        even = z_minus is z_plus
        z_plus = apply_layer(factors, z_plus)
        z_minus = z_plus if even else apply_layer(factors, z_minus)
    h = case.surface.loss_coefficient
    h_plus = z_plus / (1.0 + h * z_plus)
    return h_plus, (h_plus if z_minus is z_plus else z_minus / (1.0 + h * z_minus))


def _spot_values(case: Case, omegas: np.ndarray, n: int, level: int) -> np.ndarray:
    """theta_s at each omega for the 3D spot, the kernel evaluated on the (xi, eta) grid of
    several frequencies at once (in chunks of at most _SPOT_CHUNK grid points)."""
    s, d = case.source, case.detector
    across_breaks = [_axis_breaks(s.beam_length, s.shape, 0.0, d.width, (), level, _k_max(case))]
    across = _axes(s.beam_length, s.shape, 0.0, d.width, 1.0, across_breaks, n)[0]
    pairs = _branches(case, _x_breaks(case, omegas, level), n)
    out = np.empty(len(omegas), complex)
    i = 0
    while i < len(omegas):
        j, size = i, 0
        while j < len(omegas) and (j == i or size + len(pairs[j][0].nodes) * len(across.nodes)
                                   <= _SPOT_CHUNK):
            size += len(pairs[j][0].nodes) * len(across.nodes)
            j += 1
        xi = np.concatenate([plus.nodes for plus, _ in pairs[i:j]])
        om = np.concatenate([np.full(len(plus.nodes), omegas[m])
                             for m, (plus, _) in enumerate(pairs[i:j], i)])
        h_plus, h_minus = _responses(case, om[:, None], xi[:, None], across.nodes[None, :])
        # the sums over eta with einsum's own loops: a threaded BLAS's matrix-vector
        # product waiting for a busy core cost up to 300 times its work (2 cores, load 5)
        h_plus = np.einsum("ij,j->i", h_plus, across.weights)
        h_minus = np.einsum("ij,j->i", h_minus, across.weights)
        pos = 0
        for m, (plus, minus) in enumerate(pairs[i:j], i):
            seg = slice(pos, pos + len(plus.nodes))
            out[m] = np.dot(plus.weights, h_plus[seg]) + np.dot(minus.weights, h_minus[seg])
            pos = seg.stop
        i = j
    return 2.0 * out / (4.0 * math.pi**2)  # eta folded onto eta >= 0


_SPOT_CHUNK = 100_000


def _strip_values(case: Case, omegas: np.ndarray, n: int, breaks) -> np.ndarray:
    """theta_s at each omega for the 2D strip, one vectorised kernel evaluation for all."""
    pairs = _branches(case, breaks, n)
    xi = np.concatenate([plus.nodes for plus, _ in pairs])
    om = np.concatenate([np.full(len(plus.nodes), w) for w, (plus, _) in zip(omegas, pairs,
                                                                             strict=True)])
    key = (n, omegas.tobytes(), _breaks_key(breaks))
    h_plus, h_minus = _responses(case, om, xi, key=key)
    out = np.empty(len(omegas), complex)
    pos = 0
    for i, (plus, minus) in enumerate(pairs):
        seg = slice(pos, pos + len(plus.nodes))
        out[i] = np.dot(plus.weights, h_plus[seg]) + np.dot(minus.weights, h_minus[seg])
        pos = seg.stop
    return out / (2.0 * math.pi)


def _integrate(case: Case, omegas: np.ndarray, rtol: float):
    """Both rules on the same panels; halve the panels where they disagree beyond rtol."""
    results = np.empty(len(omegas), complex)
    errors = np.full(len(omegas), np.inf)
    pending = np.arange(len(omegas))
    for level in range(_MAX_LEVELS):
        if case.source.beam_length is None:
            breaks = _x_breaks(case, omegas[pending], level)
            fine = _strip_values(case, omegas[pending], 8, breaks)
            coarse = _strip_values(case, omegas[pending], 6, breaks)
        else:
            fine = _spot_values(case, omegas[pending], 8, level)
            coarse = _spot_values(case, omegas[pending], 6, level)
        results[pending], errors[pending] = fine, np.abs(fine - coarse)
        pending = pending[errors[pending] > rtol * np.abs(results[pending])]
        if not len(pending):
            break
    return results, errors


# --------------------------------------------------------------------------- public API

def sweep(case: Case, frequencies=None, *, rtol: float = 1e-4) -> Sweep:
    """Surface-temperature phasors of ``case`` with their quadrature error estimates.

    A beam of infinite width is the 1D model (one evaluation of
    :func:`~granheat.mpr.impedance.surface_response`); otherwise the phasor is the Fourier
    synthesis along the wall, refined until two quadrature rules agree within ``rtol``.

    Parameters
    ----------
    case : Case
        The forward problem.
    frequencies : array_like, optional
        Modulation frequencies [Hz]; None takes the case's sweep.
    rtol : float, optional
        Target relative error of the quadrature [-], in (0, 0.1).

    Returns
    -------
    Sweep
        The frequencies, phasors [K] and error estimates [K].

    Raises
    ------
    ConfigError
        If the case is invalid, a frequency is not positive and finite, or ``rtol`` is
        out of range.
    """
    validate(case)
    freqs = np.atleast_1d(np.asarray(case.frequencies if frequencies is None else frequencies,
                                     dtype=float))
    if freqs.size == 0 or not np.all(np.isfinite(freqs)) or np.any(freqs <= 0):
        raise ConfigError("frequencies must be positive finite numbers in Hz")
    if not (0.0 < rtol < 0.1):
        raise ConfigError(f"rtol must be in (0, 0.1), got {rtol!r}")
    omegas = 2.0 * math.pi * freqs
    if math.isinf(case.source.beam_width):
        phasor = case.source.heat_flux * surface_response(case, omegas, 0.0)
        error = np.zeros(len(freqs))
    else:
        phasor, error = _integrate(case, omegas, rtol)
    return Sweep(freqs, np.asarray(phasor, complex), np.asarray(error, float))


def surface_temperature_phasor(case: Case, frequencies=None, *, rtol: float = 1e-4):
    """Complex surface-temperature phasor theta_s at each frequency.

    Amplitude |theta_s| is what the MPR detector reads (Fig. 1d); the phase is relative to
    the modulated heat flux (e^{i omega t} convention).

    Parameters
    ----------
    case : Case
        The forward problem.
    frequencies : array_like, optional
        Modulation frequencies [Hz]; None takes the case's sweep.
    rtol : float, optional
        Target relative error of the quadrature [-] (see :func:`sweep`).

    Returns
    -------
    numpy.ndarray
        Complex theta_s at each frequency [K].
    """
    return sweep(case, frequencies, rtol=rtol).phasor


def surface_profile(case: Case, frequency: float, positions, *, rtol: float = 1e-4):
    """Surface-temperature phasor theta_s(x) along the flow at one frequency.

    The detector width of the case is kept; its position moves to each of ``positions``.

    Parameters
    ----------
    case : Case
        The forward problem.
    frequency : float
        Modulation frequency [Hz].
    positions : array_like
        Distances from the beam centre along the flow [m].
    rtol : float, optional
        Target relative error of the quadrature [-] (see :func:`sweep`).

    Returns
    -------
    numpy.ndarray
        Complex theta_s at each position [K].
    """
    from dataclasses import replace

    positions = np.atleast_1d(np.asarray(positions, dtype=float))
    return np.array([sweep(replace(case, detector=replace(case.detector, position=float(x))),
                           [frequency], rtol=rtol).phasor[0] for x in positions])
