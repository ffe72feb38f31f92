"""DEM of stationary beds and dense channel flows on LAMMPS (GRANULAR package).

Pipeline: a recipe (:mod:`granheat.dem.recipe`, validated TOML) is planned and rendered to
LAMMPS commands (:mod:`granheat.dem.deck`, with the contact mapping of
:mod:`granheat.dem.contact`), run by :class:`granheat.dem.run.DemRun` through one
:class:`granheat.dem.engine.Session`, and written as a trajectory
(:mod:`granheat.trajectory`); the run folder and its checkpointed state are
:mod:`granheat.dem.folder`'s, the laws that hold the flow at its velocity
:mod:`granheat.dem.flow_control`'s. A batch of cases (:class:`DemJob`, forks after their
sources, one after another or side by side) runs with :func:`run_batch`.
"""

from granheat.dem.batch import DemJob, run_batch
from granheat.dem.presets import PRESETS, estimate_run_time, preset
from granheat.dem.recipe import Recipe, load_recipe, recipe_from_dict
from granheat.dem.run import DemRun, resume_run, run_recipe

__all__ = ["PRESETS", "DemJob", "DemRun", "Recipe", "estimate_run_time", "load_recipe",
           "preset", "recipe_from_dict", "resume_run", "run_batch", "run_recipe"]
