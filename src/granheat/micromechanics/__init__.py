"""Micromechanics of the wall region (Eq. 3-7, Figs. 3d-e, 4, 5, S5, S11 of the paper).

Readers (granheat HDF5 via :mod:`granheat.trajectory`, LAMMPS/LIGGGHTS dumps via
:mod:`.lammps_dump`) -> wall frame (:mod:`.wall_frame`) -> analyses over frames
(:class:`WallProfiles`, :class:`TransverseMSD`) -> kinetic theory (:mod:`.kinetic_theory`)
-> the pipeline (:func:`analyze_run`) and figures (:mod:`.plots`); cutting samples for the
conduction solvers in :mod:`.samples`.
"""

from granheat.micromechanics.contacts import ContactCriterion, contact_pairs, coordination_numbers
from granheat.micromechanics.diffusion import MSDResult, TransverseMSD
from granheat.micromechanics.kinetic_theory import (
                                              carnahan_starling_g0,
                                              diffusion_length,
                                              flowing_air_gap,
                                              granular_temperature,
                                              savage_dai_self_diffusivity,
)
from granheat.micromechanics.lammps_dump import DumpUnits, read_dump, write_dump
from granheat.micromechanics.pipeline import (
                                              TABLE_COLUMNS,
                                              AnalysisOptions,
                                              RunAnalysis,
                                              analyze_run,
    cut_samples,
                                              open_trajectory,
                                              profiles_columns,
                                              write_profiles_csv,
                                              write_summary_csv,
)
from granheat.micromechanics.profiles import COLUMNS, ProfileResult, WallProfiles
from granheat.micromechanics.samples import (
                                              bulk_cube,
                                              frame_to_packing,
                                              near_wall_slab,
                                              packing_to_frame,
                                              sample_plan,
)
from granheat.micromechanics.slab_volume import binned_solid_volume, sphere_slab_volume
from granheat.micromechanics.wall_frame import WallGeometry, geometry_from_metadata

__all__ = [
    "COLUMNS", "TABLE_COLUMNS", "AnalysisOptions", "ContactCriterion", "DumpUnits",
    "MSDResult", "ProfileResult", "RunAnalysis", "TransverseMSD", "WallGeometry",
    "WallProfiles", "analyze_run", "binned_solid_volume", "bulk_cube",
    "carnahan_starling_g0", "contact_pairs", "coordination_numbers", "cut_samples",
    "diffusion_length",
    "flowing_air_gap", "frame_to_packing", "geometry_from_metadata", "granular_temperature",
    "near_wall_slab", "open_trajectory", "packing_to_frame", "profiles_columns", "read_dump",
    "sample_plan", "savage_dai_self_diffusivity", "sphere_slab_volume", "write_dump",
    "write_profiles_csv", "write_summary_csv",
]
