"""A bed with a layered near-wall zone in the MPR model, and what the gap model fits to it.

The MPR model (S5-S6) is a stagnant air gap D_air in front of a uniform bed. A packing's
near-wall zone is layered instead (:class:`granheat.conduction.wall_resistance.WallLayers`:
planes at the wall and at the mean depths of the particle centres, each layer with its own
conductivity and solid fraction). :func:`~granheat.mpr.layered_case` puts those layers between
the steel sheet and the interior bed, without a gap, moving with the bed (plug flow, Eq. S5), with
the density phi rho_s of the particles they hold (the gas's heat capacity is neglected);
:func:`~granheat.mpr.apparent_parameters` fits the gap model's k_eff and D_air to that bed's
noise-free sweep: what MPR would report for the packing (beyond the paper; docs/conduction.md).
"""

from dataclasses import replace

import numpy as np

from granheat.errors import ConfigError
from granheat.mpr.case import Case, Layer

#: Air-gap thickness [m] that stands for "no gap" (the stack needs positive thicknesses):
#: its resistance, 1e-9/0.044 m2 K/W, is 1e-5 of a 35 um gap's.
NO_GAP = 1e-9


def layered_case(case: Case, planes, conductivity, solid_fraction, interior: float,
                 particle_density: float, particle_specific_heat: float) -> Case:
    """``case`` with its air gap closed and near-wall layers in front of the bed.

    The layers weigh solid_fraction x ``particle_density`` with the particles' specific
    heat and move at the bed's velocity.

    Parameters
    ----------
    case : Case
        The gap model's case (a layer named "air_gap" in front of the bed).
    planes : array_like
        Planes between consecutive layers, from the wall, shape (m+1,) [m].
    conductivity : array_like
        Conductivity of each layer, shape (m,) [W/m/K].
    solid_fraction : array_like
        Solid fraction of each layer, shape (m,) [-].
    interior : float
        Conductivity of the bed behind the layers [W/m/K].
    particle_density : float
        Density of the particles [kg/m3].
    particle_specific_heat : float
        Specific heat of the particles [J/kg/K].

    Returns
    -------
    Case
        The layered case.

    Raises
    ------
    ConfigError
        If the layers are empty, of non-positive thickness or conductivity, or their
        solid fractions are outside (0, 1).
    """
    planes = np.asarray(planes, float)
    k = np.asarray(conductivity, float)
    phi = np.asarray(solid_fraction, float)
    thickness = np.diff(planes)
    if not (len(thickness) == len(k) == len(phi) >= 1 and np.all(thickness > 0)
            and np.all(k > 0) and np.all((phi > 0) & (phi < 1)) and interior > 0):
        raise ConfigError("layered bed: need m >= 1 layers of positive thickness and "
                          "conductivity, solid fractions in (0, 1) and a positive interior k")
    near = tuple(Layer(f"bed_layer_{j}", float(t), float(kj), float(p * particle_density),
                       float(particle_specific_heat), velocity=case.bed.velocity)
                 for j, (t, kj, p) in enumerate(zip(thickness, k, phi, strict=True)))
    gapless = case.with_layer("air_gap", thickness=NO_GAP)
    return replace(gapless, layers=gapless.layers + near,
                   bed=replace(case.bed, conductivity=float(interior)))


def apparent_parameters(layered: Case, model: Case):
    """Fit the gap model's k_eff and D_air to the noise-free sweep of a layered case.

    Parameters
    ----------
    layered : Case
        The layered case (:func:`~granheat.mpr.layered_case`) whose sweep is the data.
    model : Case
        The gap model; its values are the starting point and its frequencies the sweep's.

    Returns
    -------
    fit : FitResult
        The apparent k_eff and D_air.
    misfit : float
        The rms misfit as a fraction of |theta_s| [-].
    """
    from granheat.mpr.fit import fit_sweep
    from granheat.mpr.forward import sweep
    from granheat.mpr.sweep_data import SweepData

    data = sweep(replace(layered, frequencies=model.frequencies))
    fit = fit_sweep(SweepData(np.asarray(data.frequencies), data.amplitude), model)
    misfit = float(np.sqrt(np.mean((fit.residuals / data.amplitude) ** 2)))  # K / K
    return fit, misfit


def seen_by_mpr(zone, interior: float, particles: str, temperature: float, velocity: float,
                frequencies=None):
    """What MPR's gap model reports for a packing.

    The paper's case (Table S1) with the near-wall layers of ``zone`` in front of the bed
    gives the data; the gap model starts from the paper's reported values.

    Parameters
    ----------
    zone : WallLayers
        The near-wall layers (:class:`~granheat.conduction.wall_resistance.WallLayers`).
    interior : float
        Conductivity of the bed behind the layers [W/m/K].
    particles : str
        Material name of the particles.
    temperature : float
        Bed temperature [K].
    velocity : float
        Bed velocity [m/s].
    frequencies : array_like, optional
        Modulation frequencies [Hz]; None takes Table S1's.

    Returns
    -------
    fit : FitResult
        The apparent k_eff and D_air.
    misfit : float
        The rms misfit as a fraction of |theta_s| [-].
    """
    from granheat.materials import material
    from granheat.mpr.presets import paper_case

    model = paper_case(particles, temperature, velocity)
    if frequencies is not None:
        model = replace(model, frequencies=tuple(frequencies))
    grain = material(particles)
    bed = layered_case(model, zone.planes, zone.conductivity, zone.solid_fraction, interior,
                       grain.value("particle_density", temperature),
                       grain.value("specific_heat", temperature))
    return apparent_parameters(bed, model)
