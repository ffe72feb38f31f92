"""Contact mechanics of Hertzian spheres and its mapping to LAMMPS ``pair_style granular``.

The paper (Table I) used LIGGGHTS with the Hertz model, a restitution-based dashpot and the
"alternative elastic-plastic spring-dashpot" rolling friction (EPSD2, Iwashita & Oda 1998;
Ai et al., Powder Technol. 206, 269 (2011)). LAMMPS (GRANULAR package) has the same Hertz
normal model (``hertz/material``), the same restitution dashpot (``damping
coeff_restitution``), Mindlin tangential stiffness, and a spring-dashpot-slider rolling model
(``rolling sds``) that becomes EPSD2 when its stiffness is matched and its dashpot is off:

* EPSD2: rolling torque ``M_r = -k_r theta_r`` with ``k_r = k_t R*^2``, no rolling dashpot,
  capped at ``mu_r R* |F_n|``.
* LAMMPS ``rolling sds``: rolling force ``F_r = -k_roll xi_r`` on the rolling displacement
  ``xi_r = R* theta_r``, torque ``R* F_r``, capped at ``mu_roll |F_n|`` (torque cap
  ``mu_roll R* |F_n|``). So ``k_roll = k_t`` and ``mu_roll = mu_r`` give EPSD2 exactly,
  except that EPSD2's ``k_t = 8 G* sqrt(R* delta)`` follows the overlap while ``k_roll`` is a
  constant: :func:`rolling_stiffness` takes it at the typical overlap of the bed
  (:func:`typical_overlap`). The torque cap, which controls the packing, is exact.
* LIGGGHTS damps tangentially with ``gamma_t / gamma_n = sqrt(S_t / S_n)`` (``S_n = 2 E*
  sqrt(R* delta)``, ``S_t = 8 G* sqrt(R* delta)``); LAMMPS ``tangential mindlin`` takes this
  ratio as its ``x_gamma_t`` (:func:`tangential_damping_ratio`).

* Twisting: LIGGGHTS's Hertz/EPSD2 model of the paper has no twisting resistance, so
  :data:`TWISTING` defaults to ``"none"``; ``"marshall"`` adds LAMMPS's twisting model
  (stiffness and friction from the tangential model) for users who want it.

All functions are vectorised and SI.
"""

import math
from dataclasses import dataclass

import numpy as np

from granheat.errors import ConfigError

GRAVITY = 9.81  # [m/s2]

#: Twisting models of a contact: ``"none"`` (the paper's LIGGGHTS Hertz + EPSD2 model has no
#: twisting resistance, the default) or LAMMPS's ``"marshall"``.
TWISTING = ("none", "marshall")


def effective_radius(r1, r2=np.inf):
    """R* = R1 R2 / (R1 + R2) [m]; a wall is ``r2 = inf`` (R* = R1). Radii in [m]."""
    r1 = np.asarray(r1, dtype=float)
    r2 = np.asarray(r2, dtype=float)
    return np.where(np.isinf(r2), r1, r1 * r2 / (r1 + r2))


def effective_mass(m1, m2=np.inf):
    """m* = m1 m2 / (m1 + m2) [kg]; a wall is ``m2 = inf``. Masses in [kg]."""
    m1 = np.asarray(m1, dtype=float)
    m2 = np.asarray(m2, dtype=float)
    return np.where(np.isinf(m2), m1, m1 * m2 / (m1 + m2))


def effective_modulus(e1, nu1, e2=None, nu2=None):
    """Contact modulus E*, 1/E* = (1 - nu1^2)/E1 + (1 - nu2^2)/E2 [Pa] (Johnson 1985, 4.22).

    ``e1``, ``e2`` Young's moduli [Pa]; ``nu1``, ``nu2`` Poisson ratios [-]; body 2 defaults to
    body 1.
    """
    e2 = e1 if e2 is None else e2
    nu2 = nu1 if nu2 is None else nu2
    return 1.0 / ((1 - np.square(nu1)) / e1 + (1 - np.square(nu2)) / e2)


def effective_shear_modulus(e1, nu1, e2=None, nu2=None):
    """Tangential contact modulus G*, 1/G* = (2 - nu1)/G1 + (2 - nu2)/G2 [Pa] (Mindlin 1949).

    ``G = E / (2 (1 + nu))``; ``e1``, ``e2`` [Pa]; ``nu1``, ``nu2`` [-].
    """
    e2 = e1 if e2 is None else e2
    nu2 = nu1 if nu2 is None else nu2
    g1 = e1 / (2 * (1 + np.asarray(nu1)))
    g2 = e2 / (2 * (1 + np.asarray(nu2)))
    return 1.0 / ((2 - np.asarray(nu1)) / g1 + (2 - np.asarray(nu2)) / g2)


def hertz_force(overlap, r_eff, e_eff):
    """Elastic Hertz normal force F = 4/3 E* sqrt(R*) delta^(3/2) [N].

    ``overlap`` delta [m], ``r_eff`` R* [m], ``e_eff`` E* [Pa].
    """
    return 4.0 / 3.0 * e_eff * np.sqrt(r_eff) * np.power(np.maximum(overlap, 0.0), 1.5)


def hertz_overlap(force, r_eff, e_eff):
    """Overlap under a normal force, the inverse of :func:`hertz_force` [m].

    ``force`` [N], ``r_eff`` R* [m], ``e_eff`` E* [Pa].
    """
    return np.power(3.0 * np.asarray(force) / (4.0 * e_eff * np.sqrt(r_eff)), 2.0 / 3.0)


def hertz_contact_time(m_eff, r_eff, e_eff, speed):
    """Duration of an elastic Hertz impact, t_c = 2.868 (m*^2 / (R* E*^2 v))^(1/5) [s].

    Johnson, Contact Mechanics (1985), Eq. (11.24); ``m_eff`` m* [kg], ``r_eff`` R* [m],
    ``e_eff`` E* [Pa], ``speed`` the normal approach speed v [m/s]. The restitution dashpot
    shortens the contact slightly (a few per cent at e = 0.5).
    """
    return 2.868 * np.power(np.square(m_eff) / (r_eff * np.square(e_eff) * speed), 0.2)


def rayleigh_time(radius, density, youngs_modulus, poisson_ratio):
    """Rayleigh-wave crossing time of a sphere, t_R = pi R sqrt(rho/G) / (0.1631 nu + 0.8766).

    Li, Xu & Thornton, Powder Technol. 160, 219 (2005), Eq. (6); ``radius`` [m], ``density``
    [kg/m3], ``youngs_modulus`` [Pa], ``poisson_ratio`` [-]. Returns [s].
    """
    shear = youngs_modulus / (2 * (1 + poisson_ratio))
    return (math.pi * radius * np.sqrt(density / shear)
            / (0.1631 * poisson_ratio + 0.8766))


def tangential_stiffness(overlap, r_eff, g_eff):
    """Mindlin tangential stiffness k_t = 8 G* sqrt(R* delta) [N/m].

    ``overlap`` delta [m], ``r_eff`` R* [m], ``g_eff`` G* [Pa].
    """
    return 8.0 * g_eff * np.sqrt(r_eff * np.maximum(overlap, 0.0))


def tangential_damping_ratio(e_eff, g_eff):
    """gamma_t / gamma_n = sqrt(S_t / S_n) = sqrt(4 G* / E*) [-] (LIGGGHTS Hertz model).

    ``e_eff`` E* [Pa], ``g_eff`` G* [Pa]; the value for LAMMPS ``tangential mindlin``'s
    ``x_gamma_t``.
    """
    return np.sqrt(4.0 * g_eff / e_eff)


def janssen_pressure(bed_density, hydraulic_diameter, wall_friction, janssen_k=0.4):
    """Saturated Janssen pressure P = rho_bed g D_h / (4 mu_w K) [Pa].

    Janssen (1895); ``bed_density`` [kg/m3], ``hydraulic_diameter`` of the channel [m],
    ``wall_friction`` mu_w [-], ``janssen_k`` the lateral stress ratio K [-] (0.4 is typical of
    frictional spheres). The deepest part of a tall channel bed reaches this pressure.
    """
    return bed_density * GRAVITY * hydraulic_diameter / (4.0 * wall_friction * janssen_k)


def typical_overlap(pressure, diameter, r_eff, e_eff):
    """Hertz overlap under the typical contact force F = P D^2 of a bed at pressure P [m].

    ``pressure`` [Pa], ``diameter`` D_p [m], ``r_eff`` R* [m], ``e_eff`` E* [Pa]. The force per
    contact of a random packing is about P D^2 (Z ~ 4-6 contacts share the load on a
    particle's cross-section; the factor is of order one).
    """
    return hertz_overlap(pressure * np.square(diameter), r_eff, e_eff)


def rolling_stiffness(overlap, r_eff, g_eff):
    """LAMMPS ``rolling sds`` stiffness k_roll [N/m] equal to EPSD2's k_r = k_t R*^2 [N m].

    LAMMPS's rolling torque is R* k_roll xi_r with xi_r = R* theta_r, so k_roll = k_t at
    ``overlap`` [m]; ``r_eff`` R* [m], ``g_eff`` G* [Pa].
    """
    return tangential_stiffness(overlap, r_eff, g_eff)


@dataclass(frozen=True)
class ContactLaw:
    """Parameters of one contact (particle-particle or particle-wall) in LAMMPS's terms.

    ``youngs_modulus`` [Pa] and ``poisson_ratio`` [-] are those LAMMPS mixes with themselves
    (``hertz/material`` forms E* = E / (2 (1 - nu^2)) from one pair of values), chosen so that
    E* equals the true contact modulus; ``tangential_stiffness`` is Mindlin's 8 G* [Pa];
    ``rolling_stiffness`` k_roll [N/m].
    """

    youngs_modulus: float
    poisson_ratio: float
    restitution: float
    friction: float
    rolling_friction: float
    tangential_stiffness: float
    tangential_damping: float
    rolling_stiffness: float
    twisting: str = "none"

    def lammps_args(self) -> str:
        """The model arguments of ``pair_coeff`` / ``fix wall/gran granular`` (numbers only)."""
        for name in ("youngs_modulus", "poisson_ratio", "restitution", "friction",
                     "rolling_friction", "tangential_stiffness", "tangential_damping",
                     "rolling_stiffness"):
            value = getattr(self, name)
            if not (isinstance(value, float) and math.isfinite(value)):
                raise ConfigError(f"contact law: {name} must be a finite number, got {value!r}")
        if self.twisting not in TWISTING:
            raise ConfigError(f"contact law: twisting must be one of {', '.join(TWISTING)}, "
                              f"got {self.twisting!r}")
        twist = " twisting marshall" if self.twisting == "marshall" else ""
        return (f"hertz/material {self.youngs_modulus:.10g} {self.restitution:.10g} "
                f"{self.poisson_ratio:.10g} damping coeff_restitution "
                f"tangential mindlin {self.tangential_stiffness:.10g} "
                f"{self.tangential_damping:.10g} {self.friction:.10g} "
                f"rolling sds {self.rolling_stiffness:.10g} 0 {self.rolling_friction:.10g}"
                f"{twist}")


def contact_law(e1, nu1, restitution, friction, rolling_friction, overlap, r_eff,
                e2=None, nu2=None, twisting: str = "none") -> ContactLaw:
    """The LAMMPS contact law between body 1 (a particle) and body 2 (a particle or a wall).

    ``e1``, ``e2`` Young's moduli [Pa]; ``nu1``, ``nu2`` Poisson ratios [-]; ``restitution``
    e [-]; ``friction`` mu [-]; ``rolling_friction`` mu_r [-]; ``overlap`` the typical overlap
    at which the EPSD2 rolling stiffness is matched [m]; ``r_eff`` R* [m]; ``twisting`` one
    of :data:`TWISTING`.
    """
    e_eff = float(effective_modulus(e1, nu1, e2, nu2))
    g_eff = float(effective_shear_modulus(e1, nu1, e2, nu2))
    return ContactLaw(
        youngs_modulus=float(2.0 * (1 - nu1 ** 2) * e_eff), poisson_ratio=float(nu1),
        restitution=float(restitution), friction=float(friction),
        rolling_friction=float(rolling_friction), tangential_stiffness=float(8.0 * g_eff),
        tangential_damping=float(tangential_damping_ratio(e_eff, g_eff)),
        rolling_stiffness=float(rolling_stiffness(overlap, r_eff, g_eff)), twisting=twisting)
