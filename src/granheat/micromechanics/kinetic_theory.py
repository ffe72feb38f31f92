"""Dense-gas kinetic theory of the wall region: Eq. (4)-(6) of the paper.

**Eq. (4) as printed is dimensionally inconsistent.** It reads
D_yy = D_p (pi v'_y / 3)^(1/2) / (8 (1 + e_p) nu g0(nu)), i.e. the square root of a
*velocity* [m/s], which gives m^1.5 s^-0.5, not a diffusivity [m2/s]. It comes from the
self-diffusivity of Savage & Dai (1993, Mech. Mater. 16, 225; ref. [52] of the paper),

    D = D_p sqrt(pi T) / (8 (1 + e_p) nu g0(nu)),

where T is the granular temperature, a velocity *variance* [m2/s2]. We implement that form.
Two readings of T are offered (:func:`~granheat.micromechanics.granular_temperature`):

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

#: The readings of the granular temperature (:func:`~granheat.micromechanics.granular_temperature`)
TEMPERATURE_MODES = ("transverse", "isotropic")


def carnahan_starling_g0(nu):
    """Radial distribution function at contact, Eq. (5): g0 = (2 - nu) / (2 (1 - nu)^3).

    Carnahan & Starling (1969), ref. [53]. g0(0) = 1 (dilute gas).

    Parameters
    ----------
    nu : float or array_like
        Solid fraction [-], 0 <= nu < 1.

    Returns
    -------
    float or numpy.ndarray
        g0 [-]; NaN for values outside [0, 1).
    """
    nu = np.asarray(nu, float)
    with np.errstate(divide="ignore", invalid="ignore"):
        g0 = (2.0 - nu) / (2.0 * (1.0 - nu) ** 3)
    return np.where((nu >= 0.0) & (nu < 1.0), g0, np.nan)


def granular_temperature(v_fluct, mode: str = "transverse"):
    """Granular temperature T from the velocity fluctuations.

    See the module docstring for why the default is transverse.

    Parameters
    ----------
    v_fluct : array_like
        Fluctuations, shape (..., 3), ordered (x, y, z) with y wall-normal [m/s].
    mode : str, optional
        "transverse": T = v'_y^2; "isotropic": T = (v'_x^2 + v'_y^2 + v'_z^2) / 3.

    Returns
    -------
    numpy.ndarray
        T, shape (...) [m2/s2].
    """
    v = np.asarray(v_fluct, float)
    if mode == "transverse":
        return v[..., 1] ** 2
    if mode == "isotropic":
        return np.sum(v**2, axis=-1) / 3.0
    raise ConfigError(f"temperature mode {mode!r}: expected one of {', '.join(TEMPERATURE_MODES)}")


def savage_dai_self_diffusivity(diameter, temperature, restitution, solid_fraction):
    """Self-diffusivity of a dense granular gas, the Savage & Dai (1993) form of Eq. (4):
    D = D_p sqrt(pi T) / (8 (1 + e_p) nu g0(nu)).

    Departs from the printed Eq. (4), which takes the square root of a velocity (module
    docstring). All arguments broadcast.

    Parameters
    ----------
    diameter : float or array_like
        Particle diameter D_p [m].
    temperature : float or array_like
        Granular temperature T, a velocity variance [m2/s2].
    restitution : float or array_like
        Coefficient of restitution e_p [-], 0..1.
    solid_fraction : float or array_like
        Solid fraction nu [-], 0 < nu < 1.

    Returns
    -------
    float or numpy.ndarray
        D [m2/s]; NaN where nu is outside (0, 1).
    """
    e = np.asarray(restitution, float)
    if np.any((e < 0.0) | (e > 1.0)):
        raise ConfigError(f"coefficient of restitution {restitution!r} must lie in [0, 1]")
    nu = np.asarray(solid_fraction, float)
    nu = np.where(nu > 0.0, nu, np.nan)
    return (np.asarray(diameter, float) * np.sqrt(np.pi * np.asarray(temperature, float))
            / (8.0 * (1.0 + e) * nu * carnahan_starling_g0(nu)))


def diffusion_length(diffusivity, diameter, velocity):
    """Transverse diffusion length during D_p/U, Eq. (6): L_D = sqrt(D_yy D_p / U).

    Parameters
    ----------
    diffusivity : float or array_like
        D_yy at y = 0.5 D_p [m2/s].
    diameter : float or array_like
        Particle diameter D_p [m].
    velocity : float or array_like
        Bed velocity U [m/s], > 0; zero gives infinity (a stationary bed has no time scale
        D_p/U).

    Returns
    -------
    float or numpy.ndarray
        L_D [m].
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
    """Predicted air gap of a flowing bed (Fig. 4d): D_air(U) = D_air(0) + L_D(U).

    Independent errors add in quadrature.

    Parameters
    ----------
    stationary_gap : float or array_like
        D_air(0) [m], from an MPR fit of the stationary bed.
    diffusion_len : float or array_like
        L_D [m] (Eq. 6).
    stationary_gap_err : float or array_like, optional
        Standard error of D_air(0) [m].
    diffusion_len_err : float or array_like, optional
        Standard error of L_D [m].

    Returns
    -------
    gap : float or numpy.ndarray
        D_air(U) [m].
    gap_err : float or numpy.ndarray
        Its standard error [m].
    """
    gap = np.asarray(stationary_gap, float) + np.asarray(diffusion_len, float)
    return gap, np.hypot(stationary_gap_err, diffusion_len_err)
