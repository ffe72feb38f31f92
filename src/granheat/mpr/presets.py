"""The paper's MPR cases as presets (Table S1 and the values reported in the text).

``paper_case("hsp-40-70", 573.15, 0.010)`` builds the stack coating / sheet / air gap / bed at
a temperature [K] and bed velocity [m/s], with the paper's reported k_eff and D_air unless
given. The reported values and their provenance are in ``presets/paper_results.toml``.
"""

import math
import tomllib
from importlib import resources

import numpy as np

from granheat.errors import ConfigError
from granheat.materials import air, material
from granheat.mpr.case import (
    Bed,
    Case,
    Detector,
    Layer,
    PropertySource,
    Source,
    Surface,
    validate,
)

PARTICLES = ("hsp-40-70", "cp-40-100")


def paper_results() -> dict:
    """The reported values of the paper (see the file's comments for their provenance)."""
    text = (resources.files("granheat") / "presets" / "paper_results.toml").read_text()
    return tomllib.loads(text)


def reported_k_eff(particles: str, temperature: float, velocity: float,
                   values: dict | None = None) -> float:
    """The paper's k_eff trend [W/m/K] at ``temperature`` [K] and ``velocity`` [m/s]; or
    the trend of ``values`` (a study's expected values, in the layout of the paper's)."""
    r = values or paper_results()[_check(particles)]
    k0 = float(np.interp(temperature, r["k_eff_stationary_K"], r["k_eff_stationary"]))
    return k0 * (1.0 - r["k_eff_reduction_at_15mm_s"] * min(abs(velocity), 0.015) / 0.015)


def reported_d_air(particles: str, velocity: float, values: dict | None = None) -> float:
    """The paper's D_air [m]: stationary value at U = 0, the flowing value otherwise (or
    those of ``values``, as for :func:`reported_k_eff`)."""
    r = values or paper_results()[_check(particles)]
    return r["d_air_stationary"] if velocity == 0 else r["d_air_flowing"]


def _check(particles: str) -> str:
    if particles not in PARTICLES:
        raise ConfigError(f"unknown preset {particles!r} (presets: {', '.join(PARTICLES)})")
    return particles


#: Where k_eff [W/m/K] and D_air [m] start for particles the paper did not measure (no
#: reported values): a fit's initial guess, about the paper's stationary values.
START_K_EFF = 0.3
START_D_AIR = 20e-6


def paper_case(particles: str = "hsp-40-70", temperature: float = 573.15,
               velocity: float = 0.0, *, k_eff: float | None = None,
               d_air: float | None = None, extrapolate: bool = False) -> Case:
    """The paper's MPR case (Table S1) for ``particles`` at a temperature and velocity.

    Parameters
    ----------
    particles : str, optional
        One of the paper's particles, or any other material with ``bed_density`` and
        ``specific_heat`` (a file of the user's, docs/materials.md) in the same stack.
    temperature : float, optional
        Bed temperature [K].
    velocity : float, optional
        Bed velocity [m/s].
    k_eff : float, optional
        Effective conductivity [W/m/K]; None takes the paper's reported value, or
        ``START_K_EFF`` (a fit's starting point) for other particles.
    d_air : float, optional
        Air gap D_air [m]; None takes the reported value, or ``START_D_AIR``.
    extrapolate : bool, optional
        Extend the material tables linearly beyond their range.

    Returns
    -------
    Case
        The case.

    Raises
    ------
    ConfigError
        If the temperature is not positive or the material lacks a property.
    """
    r = paper_results()
    if particles not in PARTICLES:
        k_eff = START_K_EFF if k_eff is None else k_eff
        d_air = START_D_AIR if d_air is None else d_air
    if not (math.isfinite(temperature) and temperature > 0):
        raise ConfigError(f"temperature must be positive in K, got {temperature!r}")
    bed_mat = material(particles)

    def prop(mat, name):
        return mat.value(name, temperature, extrapolate=extrapolate)

    def layer(name, thickness, source):
        return Layer(name, thickness, source.value("conductivity"), source.value("density"),
                     source.value("specific_heat"), properties_from=source)

    layers = (
        layer("coating", r["coating_thickness"],
              PropertySource("material", "pyromark-2500", temperature, extrapolate=extrapolate)),
        layer("sheet", r["sheet_thickness"],
              PropertySource("material", "stainless-316", temperature, extrapolate=extrapolate)),
        layer("air_gap", d_air if d_air is not None else reported_d_air(particles, velocity),
              PropertySource("gas", "air", temperature, pressure=air.ATMOSPHERE)),
    )
    bed = Bed(
        conductivity=k_eff if k_eff is not None else reported_k_eff(particles, temperature,
                                                                     velocity),
        density=prop(bed_mat, "bed_density"),
        specific_heat=prop(bed_mat, "specific_heat"),
        depth=r["channel_depth"],
        velocity=velocity,
        back="adiabatic",
        properties_from=PropertySource("material", particles, temperature,
                                       extrapolate=extrapolate),
    )
    case = Case(
        source=Source(heat_flux=r["laser_heat_flux"], beam_width=r["laser_beam_width"]),
        surface=Surface(emissivity=r["coating_emissivity"], temperature=temperature),
        layers=layers,
        bed=bed,
        detector=Detector(),
    )
    return validate(case, f"preset {particles}")
