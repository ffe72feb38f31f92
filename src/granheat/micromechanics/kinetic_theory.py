"""Dense-gas kinetic theory of the wall region: Eq. (4)-(6) of the paper.

**Eq. (4) as printed is dimensionally inconsistent.** It reads
D_yy = D_p (pi v'_y / 3)^(1/2) / (8 (1 + e_p) nu g0(nu)), i.e. the square root of a
*velocity* [m/s], which gives m^1.5 s^-0.5, not a diffusivity [m2/s]. It comes from the
self-diffusivity of Savage & Dai (1993, Mech. Mater. 16, 225; ref. [52] of the paper),

    D = D_p sqrt(pi T) / (8 (1 + e_p) nu g0(nu)),

where T is the granular temperature, a velocity *variance* [m2/s2]. We implement that form.
Two readings of T are offered (:func:`granular_temperature`):

- ``"transverse"`` (the default): T = v'_y^2, the variance of the wall-normal velocity. The
  paper states that only y-direction properties were analysed and Eq. (4) contains only
  v'_y, so this is what its numbers can have used; it is also the natural temperature for
  the yy component of an anisotropic diffusion tensor.
- ``"isotropic"``: T = (v'_x^2 + v'_y^2 + v'_z^2) / 3, Savage & Dai's isotropic granular
  temperature, which is what the printed "/3" suggests.

They differ by sqrt(3 v'_y^2 / sum v'_i^2); in the near-wall region of a chute flow the
velocity fluctuations are anisotropic, so the two can differ by tens of per cent.
"""

import numpy as np

from granheat.errors import ConfigError

TEMPERATURE_MODES = ("transverse", "isotropic")


def carnahan_starling_g0(nu):
    """Radial distribution function at contact, Eq. (5): g0 = (2 - nu) / (2 (1 - nu)^3) [-].

    ``nu`` is the solid fraction [-] (0 <= nu < 1); Carnahan & Starling (1969), ref. [53].
    g0(0) = 1 (dilute gas). Values outside [0, 1) give NaN.
    """
    nu = np.asarray(nu, float)
    with np.errstate(divide="ignore", invalid="ignore"):
        g0 = (2.0 - nu) / (2.0 * (1.0 - nu) ** 3)
    return np.where((nu >= 0.0) & (nu < 1.0), g0, np.nan)


def granular_temperature(v_fluct, mode: str = "transverse"):
    """Granular temperature T [m2/s2] from the fluctuations ``v_fluct`` (..., 3) [m/s]
    ordered (x, y, z) with y wall-normal: ``"transverse"`` T = v'_y^2, ``"isotropic"``
    T = (v'_x^2 + v'_y^2 + v'_z^2) / 3 (see the module docstring for why the default is
    transverse)."""
    v = np.asarray(v_fluct, float)
    if mode == "transverse":
        return v[..., 1] ** 2
    if mode == "isotropic":
        return np.sum(v**2, axis=-1) / 3.0
    raise ConfigError(f"temperature mode {mode!r}: expected one of {', '.join(TEMPERATURE_MODES)}")


def savage_dai_self_diffusivity(diameter, temperature, restitution, solid_fraction):
    """Self-diffusivity of a dense granular gas, the Savage & Dai (1993) form of Eq. (4):
    D = D_p sqrt(pi T) / (8 (1 + e_p) nu g0(nu)) [m2/s].

    ``diameter`` D_p [m], ``temperature`` T, a velocity variance [m2/s2], ``restitution``
    e_p [-] (0..1), ``solid_fraction`` nu [-] (0 < nu < 1; NaN elsewhere). Departs from the
    printed Eq. (4), which takes the square root of a velocity (module docstring).
    """
    e = np.asarray(restitution, float)
    if np.any((e < 0.0) | (e > 1.0)):
        raise ConfigError(f"coefficient of restitution {restitution!r} must lie in [0, 1]")
    nu = np.asarray(solid_fraction, float)
    nu = np.where(nu > 0.0, nu, np.nan)
    return (np.asarray(diameter, float) * np.sqrt(np.pi * np.asarray(temperature, float))
            / (8.0 * (1.0 + e) * nu * carnahan_starling_g0(nu)))


def diffusion_length(diffusivity, diameter, velocity):
    """Transverse diffusion length during D_p/U, Eq. (6): L_D = sqrt(D_yy D_p / U) [m].

    ``diffusivity`` D_yy at y = 0.5 D_p [m2/s], ``diameter`` D_p [m], ``velocity`` U, the bed
    velocity [m/s] (> 0; zero gives infinity, a stationary bed has no time scale D_p/U).
    """
    u = np.abs(np.asarray(velocity, float))
    with np.errstate(divide="ignore"):
        return np.sqrt(np.asarray(diffusivity, float) * np.asarray(diameter, float) / u)


def diffusion_length_error(diffusivity, diffusivity_err, diameter, velocity, velocity_err=0.0):
    """Standard error of L_D [m] by first-order propagation through Eq. (6):
    (dL/L)^2 = (dD / 2D)^2 + (dU / 2U)^2, from D_yy [m2/s] and its error [m2/s], D_p [m],
    U [m/s] and its error [m/s]."""
    L = diffusion_length(diffusivity, diameter, velocity)
    with np.errstate(invalid="ignore", divide="ignore"):  # D = 0: no relative error (NaN)
        rel = np.hypot(0.5 * np.asarray(diffusivity_err, float) / np.asarray(diffusivity, float),
                       0.5 * np.asarray(velocity_err, float) / np.abs(np.asarray(velocity, float)))
    return L * rel


def flowing_air_gap(stationary_gap, diffusion_len, stationary_gap_err=0.0, diffusion_len_err=0.0):
    """Predicted air gap of a flowing bed (Fig. 4d): D_air(U) = D_air(0) + L_D(U) [m], and its
    standard error [m] (independent errors added in quadrature). ``stationary_gap`` D_air(0)
    [m] (from an MPR fit of the stationary bed), ``diffusion_len`` L_D [m]."""
    gap = np.asarray(stationary_gap, float) + np.asarray(diffusion_len, float)
    return gap, np.hypot(stationary_gap_err, diffusion_len_err)
