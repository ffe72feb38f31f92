"""Thermal properties of a particle bed at one temperature: solid, gas, rarefaction, radiation.

The gas conductivity is reduced near surfaces by the Smoluchowski temperature jump: a gas
layer of thickness g between two surfaces conducts like a continuum layer of thickness
g + l, with the "modified mean free path" of the VDI Heat Atlas (section D6.3, Eq. 12),

    l = 2 (2 - gamma)/gamma * 2 kappa/(kappa + 1) * lambda / Pr,

where gamma is the thermal accommodation coefficient, kappa = cp/cv, Pr the Prandtl number
and lambda the molecular mean free path (:func:`granheat.materials.air.mean_free_path`). This
is the VDI form sqrt(2 pi R T/M) k/(p (2 cp - R/M)) rewritten with the hard-sphere mean
free path lambda = (mu/p) sqrt(pi R T/(2 M)); l/2 is the temperature-jump distance at each
surface. The accommodation coefficient defaults to the VDI D6.3 correlation
lg(1/gamma - 1) = 0.6 - (1000 K/T + 1)/C with C = 2.8 (air).
"""

import math
from dataclasses import dataclass

from granheat.errors import ConfigError
from granheat.materials import air, material

STEFAN_BOLTZMANN = 5.670374419e-8  # W/m2/K4 (CODATA 2018)


def vdi_accommodation_coefficient(temperature: float, c: float = 2.8) -> float:
    """Thermal accommodation coefficient of a gas on a surface [-] (VDI Heat Atlas D6.3):
    lg(1/gamma - 1) = 0.6 - (1000 K/T + 1)/C, ``temperature`` [K], C [-] = 2.8 for air."""
    if not (temperature > 0.0):
        raise ConfigError(f"temperature {temperature!r} K must be positive")
    return 1.0 / (1.0 + 10.0 ** (0.6 - (1000.0 / temperature + 1.0) / c))


def modified_mean_free_path(temperature: float, pressure: float = air.ATMOSPHERE,
                            accommodation: float | None = None) -> float:
    """VDI modified mean free path of air l [m] at ``temperature`` [K], ``pressure`` [Pa]
    with the ``accommodation`` coefficient [-] (default: VDI correlation): the extra gas
    thickness that two surfaces add to a gap through the temperature jump."""
    gamma = vdi_accommodation_coefficient(temperature) if accommodation is None else accommodation
    if not (0.0 < gamma <= 1.0):
        raise ConfigError(f"accommodation coefficient {gamma!r} must be in (0, 1]")
    kappa = air.heat_capacity_ratio(temperature, pressure)
    return (2.0 * (2.0 - gamma) / gamma * 2.0 * kappa / (kappa + 1.0)
            * air.mean_free_path(temperature, pressure) / air.prandtl(temperature, pressure))


def radiative_exchange_coefficient(temperature: float, emissivity_1: float,
                                   emissivity_2: float | None = None) -> float:
    """Linearised radiative exchange between two close parallel grey surfaces [W/m2/K]:
    h_r = 4 sigma T^3 / (1/e1 + 1/e2 - 1), ``temperature`` [K], emissivities [-]."""
    e2 = emissivity_1 if emissivity_2 is None else emissivity_2
    for e in (emissivity_1, e2):
        if not (0.0 <= e <= 1.0):
            raise ConfigError(f"emissivity {e!r} must be in [0, 1]")
    if emissivity_1 == 0.0 or e2 == 0.0:
        return 0.0
    return 4.0 * STEFAN_BOLTZMANN * temperature**3 / (1.0 / emissivity_1 + 1.0 / e2 - 1.0)


@dataclass(frozen=True)
class BedProperties:
    """Everything the conduction models need at one bed temperature, SI units.

    Parameters
    ----------
    temperature : float
        Bed temperature [K].
    pressure : float
        Gas pressure [Pa].
    solid_conductivity : float
        Conductivity of the particles' solid, k_s [W/m/K].
    gas_conductivity : float
        Conductivity of the interstitial gas, k_g [W/m/K].
    jump_length : float
        Smoluchowski length l, the modified mean free path [m]; 0 switches the
        temperature jump off.
    emissivity : float
        Emissivity of the particles [-]; 0 switches radiation off.
    wall_emissivity : float
        Emissivity of the wall [-].
    particle_diameter : float
        Mean particle diameter [m] (for ZBS).
    accommodation : float, optional
        Thermal accommodation coefficient [-], the value used for ``jump_length``.
    modulus_ratio : float, optional
        E_sim/E_real [-] of the DEM that produced the overlaps.
    contact_exponent : float, optional
        Exponent [-] of the contact-radius correction
        a_real = a_sim (E_sim/E_real)^exponent.

    Raises
    ------
    ConfigError
        If a value is not finite or out of its range.
    """

    temperature: float
    pressure: float
    solid_conductivity: float
    gas_conductivity: float
    jump_length: float
    emissivity: float
    wall_emissivity: float
    particle_diameter: float
    accommodation: float = 1.0
    modulus_ratio: float = 1.0
    contact_exponent: float = 1.0 / 3.0

    def __post_init__(self):
        for name in ("temperature", "pressure", "solid_conductivity", "gas_conductivity",
                     "particle_diameter", "modulus_ratio"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0.0):
                raise ConfigError(f"bed properties: {name} = {value!r} must be positive")
        if not (math.isfinite(self.jump_length) and self.jump_length >= 0.0):
            raise ConfigError(f"bed properties: jump_length {self.jump_length!r} m must be >= 0")
        for name in ("emissivity", "wall_emissivity"):
            if not (0.0 <= getattr(self, name) <= 1.0):
                raise ConfigError(f"bed properties: {name} must be in [0, 1]")

    @property
    def conductivity_ratio(self) -> float:
        """k_s / k_g [-]."""
        return self.solid_conductivity / self.gas_conductivity

    @property
    def radiative_coefficient(self) -> float:
        """Particle-particle parallel-plate exchange coefficient [W/m2/K]."""
        return radiative_exchange_coefficient(self.temperature, self.emissivity)

    @property
    def wall_radiative_coefficient(self) -> float:
        """Particle-wall parallel-plate exchange coefficient [W/m2/K]."""
        return radiative_exchange_coefficient(self.temperature, self.emissivity,
                                              self.wall_emissivity)


def bed_properties(temperature: float, particles: str = "hsp-40-70", *,
                   pressure: float = air.ATMOSPHERE, accommodation: float | None = None,
                   wall_emissivity: float | None = None, modulus_ratio: float = 1.0,
                   contact_exponent: float = 1.0 / 3.0, rarefaction: bool = True,
                   radiation: bool = True) -> BedProperties:
    """:class:`BedProperties` of ``particles`` in air at ``temperature`` and ``pressure``.

    k_s(T), emissivity and diameter come from the materials library, k_g and the
    Smoluchowski length from CoolProp air (the accommodation coefficient of the VDI Heat
    Atlas unless given).

    Parameters
    ----------
    temperature : float
        Bed temperature [K].
    particles : str, optional
        A material name or the path of a material file.
    pressure : float, optional
        Gas pressure [Pa].
    accommodation : float, optional
        Thermal accommodation coefficient [-]; None takes the VDI correlation at
        ``temperature``.
    wall_emissivity : float, optional
        Emissivity of the wall [-]; None takes the particles' emissivity.
    modulus_ratio : float, optional
        E_sim/E_real [-] of the DEM that produced the overlaps.
    contact_exponent : float, optional
        Exponent [-] of the contact-radius correction.
    rarefaction : bool, optional
        False sets the Smoluchowski length to 0 (continuum gas).
    radiation : bool, optional
        False sets both emissivities to 0.

    Returns
    -------
    BedProperties
        The properties at ``temperature``.
    """
    mat = material(particles)
    emissivity = mat.value("emissivity", temperature) if radiation else 0.0
    if wall_emissivity is None:
        wall_emissivity = emissivity
    gamma = vdi_accommodation_coefficient(temperature) if accommodation is None else accommodation
    jump = modified_mean_free_path(temperature, pressure, gamma) if rarefaction else 0.0
    return BedProperties(temperature, pressure, mat.value("solid_conductivity", temperature),
                         air.conductivity(temperature, pressure), jump, emissivity,
                         wall_emissivity if radiation else 0.0,
                         mat.value("particle_diameter", temperature), gamma, modulus_ratio,
                         contact_exponent)


def continuum_properties(k_solid: float, k_gas: float, diameter: float) -> BedProperties:
    """The physics the voxel solver sees: solid of ``k_solid`` and gas of ``k_gas`` [W/m/K]
    in the continuum limit (no temperature jump), without radiation, for particles of mean
    ``diameter`` [m] (at a nominal 300 degC and 1 atm, which nothing then depends on). The
    network run with these and geometric contacts is compared with the voxel solution."""
    return BedProperties(573.15, 101325.0, k_solid, k_gas, 0.0, 0.0, 0.0, diameter)
