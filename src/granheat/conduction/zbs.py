"""The Zehner-Bauer-Schluender model of packed-bed conductivity (VDI Heat Atlas, D6.3).

Conductivities relative to the gas, k_p = k_s/k_g; porosity psi = 1 - solid fraction::

    k_bed = (1 - sqrt(1 - psi)) psi [1/(psi - 1 + 1/k_G) + k_rad]
            + sqrt(1 - psi) [phi k_p + (1 - phi) k_c],
    k_c = 2/N { B (k_p + k_rad - 1)/(N^2 k_G k_p)
                  ln[(k_p + k_rad)/(B (k_G + (1 - k_G)(k_p + k_rad)))]
                + (B + 1)/(2 B) [k_rad/k_G - B (1 + (1 - k_G) k_rad/k_G)]
                - (B - 1)/(N k_G) },
    N = (1/k_G)(1 + (k_rad - B k_G)/k_p) - B (1/k_G - 1)(1 + k_rad/k_p),
    B = C_f ((1 - psi)/psi)^(10/9)  (C_f = 1.25 for spheres),
    k_rad = 4 sigma T^3 d/((2/eps - 1) k_g),   k_G = 1/(1 + l/d),

with l the Smoluchowski modified mean free path (:mod:`granheat.conduction.properties`),
d the particle diameter, eps the particle emissivity and phi the flattening coefficient
(the relative area of flattened contacts). Valid for beds of spheres without flow,
psi of about 0.26-0.48 (where the deformation factor B was fitted) and any k_p.
"""

import math

from granheat.conduction.properties import STEFAN_BOLTZMANN, BedProperties
from granheat.errors import ConfigError

DEFAULT_FLATTENING = 0.0077


def zbs_conductivity(solid_conductivity: float, gas_conductivity: float, porosity: float,
                     diameter: float, temperature: float = 0.0, emissivity: float = 0.0,
                     jump_length: float = 0.0, flattening: float = DEFAULT_FLATTENING,
                     shape_factor: float = 1.25) -> float:
    """k_eff [W/m/K] of a packed bed by Zehner-Bauer-Schluender (module docstring).

    ``solid_conductivity``, ``gas_conductivity`` [W/m/K], ``porosity`` [-], particle
    ``diameter`` [m], ``temperature`` [K] and ``emissivity`` [-] for radiation (either 0:
    none), Smoluchowski ``jump_length`` [m] (0: continuum gas), ``flattening`` phi [-] and
    ``shape_factor`` C_f [-] (1.25 spheres).
    """
    if not (0.0 < porosity < 1.0):
        raise ConfigError(f"ZBS: porosity {porosity!r} must be in (0, 1)")
    if not (solid_conductivity > 0.0 and gas_conductivity > 0.0 and diameter > 0.0):
        raise ConfigError("ZBS: conductivities and diameter must be positive")
    if not (0.0 <= flattening < 1.0):
        raise ConfigError(f"ZBS: flattening {flattening!r} must be in [0, 1)")
    psi = porosity
    kp = solid_conductivity / gas_conductivity
    kg = 1.0 / (1.0 + jump_length / diameter)
    if emissivity > 0.0 and temperature > 0.0:
        krad = (4.0 * STEFAN_BOLTZMANN * temperature**3 * diameter
                / ((2.0 / emissivity - 1.0) * gas_conductivity))
    else:
        krad = 0.0
    B = shape_factor * ((1.0 - psi) / psi) ** (10.0 / 9.0)
    N = (1.0 / kg) * (1.0 + (krad - B * kg) / kp) - B * (1.0 / kg - 1.0) * (1.0 + krad / kp)
    log_term = math.log((kp + krad) / (B * (kg + (1.0 - kg) * (kp + krad))))
    kc = 2.0 / N * (B * (kp + krad - 1.0) / (N**2 * kg * kp) * log_term
                    + (B + 1.0) / (2.0 * B) * (krad / kg - B * (1.0 + (1.0 - kg) / kg * krad))
                    - (B - 1.0) / (N * kg))
    root = math.sqrt(1.0 - psi)
    k_bed = ((1.0 - root) * psi * (1.0 / (psi - 1.0 + 1.0 / kg) + krad)
             + root * (flattening * kp + (1.0 - flattening) * kc))
    return k_bed * gas_conductivity


def zbs_for_bed(props: BedProperties, solid_fraction: float,
                flattening: float = DEFAULT_FLATTENING) -> float:
    """ZBS k_eff [W/m/K] for :class:`~granheat.conduction.BedProperties` at ``solid_fraction``
    [-]."""
    return zbs_conductivity(props.solid_conductivity, props.gas_conductivity,
                            1.0 - solid_fraction, props.particle_diameter, props.temperature,
                            props.emissivity, props.jump_length, flattening)


__all__ = ["DEFAULT_FLATTENING", "zbs_conductivity", "zbs_for_bed"]
