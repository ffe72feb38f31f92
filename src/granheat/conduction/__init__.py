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
    """k_eff of ``packing`` at ``temperature`` [K] along ``direction`` ("x", "y", "z").

    ``model``: "network" (options of :class:`ThermalNetwork`), "voxel" (options of
    :class:`VoxelConduction`; continuum gas, no radiation) or "zbs" (option
    ``flattening``; uses only the packing's solid fraction). ``properties`` overrides the
    :class:`BedProperties` built from ``particles`` (a material name) and air at
    ``temperature``. Returns a :class:`KeffResult` (value [W/m/K], heat balance error,
    details).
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
