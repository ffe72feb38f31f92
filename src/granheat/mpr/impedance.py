"""Thermal quadrupoles across the layer stack: the surface impedance in Fourier space.

In each layer the phasor temperature theta(z) of one Fourier mode exp(i xi x + i eta y) obeys
(Eq. S5/S6 in the frequency domain, e^{i omega t} convention)

    k theta'' = [k (xi^2 + eta^2) + i rho c (omega + U xi)] theta,  i.e.  theta'' = beta^2 theta,

with U the layer's velocity along x (the plug flow of Eq. S5; U = 0 for the stagnant layers of
Eq. S6). The impedance Z = theta/phi (temperature over inward heat flux, [K m2/W]) is carried
from the back of the bed to the surface by the thermal-quadrupole recursion in its stable
tanh form (Maillet et al., "Thermal Quadrupoles", Wiley 2000, ch. 2):

    Z_top = (Z_bottom + tanh(beta L)/(k beta)) / (1 + k beta Z_bottom tanh(beta L)),

which never forms cosh or sinh and so never overflows. The surface response with a loss
coefficient h is H = Z / (1 + h Z) (radiation linearised about the mean temperature plus
convection). Perfect thermal contact between layers is assumed; a contact resistance is a
thin layer. All functions are pure and vectorised over xi, eta and omega.
"""

import numpy as np

from granheat.mpr.case import Bed, Case, Layer


def beta(conductivity: float, heat_capacity: float, velocity: float, omega, xi, eta=0.0):
    """Complex decay rate beta [1/m] of a Fourier mode in a layer.

    conductivity [W/m/K], heat_capacity = rho c [J/m3/K], velocity along x [m/s],
    omega [rad/s], xi and eta [1/m] the wavenumbers along and across the flow.
    The principal square root (Re beta >= 0) is the branch that decays into the layer.
    """
    beta2 = xi * xi + eta * eta + 1j * (omega + velocity * xi) * (heat_capacity / conductivity)
    return np.sqrt(beta2)


def bed_impedance(bed: Bed, omega, xi, eta=0.0):
    """Impedance [K m2/W] at the face of the bed for its back condition.

    adiabatic: coth(beta d)/(k beta); isothermal: tanh(beta d)/(k beta);
    semi-infinite: 1/(k beta).
    """
    b = beta(bed.conductivity, bed.volumetric_heat_capacity, bed.velocity, omega, xi, eta)
    kb = bed.conductivity * b
    if bed.back == "semi-infinite":
        return 1.0 / kb
    t = np.tanh(b * bed.depth)
    if bed.back == "adiabatic":
        return 1.0 / (kb * t)
    return t / kb


def layer_factors(layer: Layer, omega, xi, eta=0.0):
    """The layer's quadrupole in its tanh form: (tanh(beta L)/(k beta) [K m2/W],
    k beta tanh(beta L) [W/m2/K]), so that Z_top = (Z_bottom + a)/(1 + c Z_bottom)."""
    b = beta(layer.conductivity, layer.volumetric_heat_capacity, layer.velocity, omega, xi, eta)
    kb = layer.conductivity * b
    t = np.tanh(b * layer.thickness)
    return t / kb, kb * t


def apply_layer(factors, z_below):
    """Impedance [K m2/W] on top of a layer of quadrupole ``factors`` (:func:`layer_factors`)
    given ``z_below`` at its bottom face: (Z_bottom + a)/(1 + c Z_bottom)."""
    a, c = factors
    return (z_below + a) / (1.0 + c * z_below)


def layer_transfer(layer: Layer, z_below, omega, xi, eta=0.0):
    """Impedance [K m2/W] on top of ``layer`` given ``z_below`` at its bottom face."""
    return apply_layer(layer_factors(layer, omega, xi, eta), z_below)


def stack_impedance(case: Case, omega, xi, eta=0.0):
    """Impedance [K m2/W] of the whole stack (layers over bed) at the heated surface."""
    z = bed_impedance(case.bed, omega, xi, eta)
    for layer in reversed(case.layers):
        z = layer_transfer(layer, z, omega, xi, eta)
    return z


def surface_response(case: Case, omega, xi, eta=0.0):
    """Surface temperature per unit absorbed flux of a mode, H = Z/(1 + h Z) [K m2/W]."""
    z = stack_impedance(case, omega, xi, eta)
    return z / (1.0 + case.surface.loss_coefficient * z)


def depth_profile(case: Case, omega: float, z, xi: float = 0.0, eta: float = 0.0):
    """Temperature phasor per unit absorbed flux [K m2/W] of one mode at depths z [m].

    In each layer theta(s) = A e^{-beta s} + B e^{-beta (L - s)} with B = A e^{-beta L} r,
    r = (k beta Z_b - 1)/(k beta Z_b + 1) from the impedance Z_b below the layer; only
    decaying exponentials appear, so deep or high-frequency layers cannot overflow. For xi =
    eta = 0 this is the 1D thermal wave of Fig. 1c (penetration depth, Eq. 1).
    """
    z = np.atleast_1d(np.asarray(z, dtype=float))
    bodies = list(case.layers) + [case.bed]
    below = [bed_impedance(case.bed, omega, xi, eta)]
    for layer in reversed(case.layers):
        below.insert(0, layer_transfer(layer, below[0], omega, xi, eta))
    # below[j] is the impedance at the top of body j; the bottom of layer j is below[j + 1]
    theta_top = below[0] / (1.0 + case.surface.loss_coefficient * below[0])
    out = np.full(z.shape, np.nan, dtype=complex)
    top = 0.0
    for j, body in enumerate(bodies):
        thickness = body.thickness if j < len(case.layers) else body.depth
        b = beta(body.conductivity, body.volumetric_heat_capacity, body.velocity, omega, xi, eta)
        kb = body.conductivity * b
        if j < len(case.layers):
            zb = below[j + 1]
            r = (kb * zb - 1.0) / (kb * zb + 1.0)
        else:
            r = {"adiabatic": 1.0, "isothermal": -1.0, "semi-infinite": 0.0}[case.bed.back]
        decay = np.exp(-b * thickness) if np.isfinite(thickness) else 0.0
        a = theta_top / (1.0 + r * decay * decay)
        inside = (z >= top) & (z <= top + thickness)
        s = z[inside] - top
        tail = np.exp(-b * (thickness - s)) if np.isfinite(thickness) else 0.0
        out[inside] = a * (np.exp(-b * s) + r * decay * tail)
        theta_top = a * (decay + r * decay)  # temperature at the bottom face = top of next
        top += thickness
    return out
