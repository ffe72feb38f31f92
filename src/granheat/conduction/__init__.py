"""Effective thermal conductivity of particle packings (Eq. 2, Fig. 3b-c of the paper).

Three models behind one call, :func:`effective_conductivity`:

* ``network``: the particle-scale thermal network (:mod:`~granheat.conduction.network`)
  with the pair conductances of :mod:`~granheat.conduction.conductance`;
* ``voxel``: a resolved finite-volume reference (:mod:`~granheat.conduction.voxel`);
* ``zbs``: the Zehner-Bauer-Schluender continuum model of the VDI Heat Atlas
  (:mod:`~granheat.conduction.zbs`), from the packing's solid fraction only.
"""

import math

from granheat.axes import axis_index
from granheat.conduction.network import ThermalNetwork
from granheat.conduction.properties import BedProperties, bed_properties
from granheat.conduction.result import KeffResult
from granheat.conduction.voxel import VoxelConduction
from granheat.conduction.zbs import DEFAULT_FLATTENING, zbs_for_bed
from granheat.errors import ConfigError
from granheat.packing import Packing

#: the models of :func:`effective_conductivity`
MODELS = ("network", "voxel", "zbs")


def effective_conductivity(packing: Packing, temperature: float, direction="y",
                           model: str = "network", *, particles: str = "hsp-40-70",
                           properties: BedProperties | None = None, **options) -> KeffResult:
    """k_eff of ``packing`` at ``temperature`` along ``direction`` (Eq. 2).

    Parameters
    ----------
    packing : Packing
        The particles, their box and walls.
    temperature : float
        Bed temperature [K].
    direction : str, optional
        Axis of the heat flow, "x", "y" or "z".
    model : str, optional
        "network" (options of :class:`ThermalNetwork`), "voxel" (options of
        :class:`VoxelConduction`; continuum gas, no radiation) or "zbs" (option
        ``flattening``; uses only the packing's solid fraction).
    particles : str, optional
        Material name (or file) of the particles.
    properties : BedProperties, optional
        Overrides the :class:`BedProperties` built from ``particles`` and air at
        ``temperature``.
    **options
        Options of the model.

    Returns
    -------
    KeffResult
        k_eff [W/m/K], the heat balance error and the model's details.

    Raises
    ------
    ConfigError
        If the model or one of its options is unknown.
    """
    if model not in MODELS:
        raise ConfigError(f"model {model!r}: expected one of {', '.join(MODELS)}")
    props = properties if properties is not None else bed_properties(temperature, particles)
    axis = axis_index(direction, "direction")
    if model == "network":
        return ThermalNetwork(props, **options).compute(packing, axis).result
    if model == "voxel":
        return VoxelConduction(props.solid_conductivity, props.gas_conductivity,
                               temperature=props.temperature, **options
                               ).compute(packing, axis).result
    flattening = options.pop("flattening", DEFAULT_FLATTENING)
    if options:
        raise ConfigError(f"zbs: unknown options {', '.join(sorted(options))}")
    phi = packing.solid_fraction()
    value = zbs_for_bed(props, phi, flattening)
    return KeffResult("zbs", value, props.temperature, axis, math.nan, phi, packing.n, "none",
                      math.nan, math.nan, {"flattening": flattening,
                                           "jump_length": props.jump_length,
                                           "accommodation": props.accommodation})


__all__ = ["MODELS", "BedProperties", "KeffResult", "ThermalNetwork", "VoxelConduction",
           "bed_properties", "effective_conductivity"]
