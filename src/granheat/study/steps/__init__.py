"""The steps of a study, one module each, in the order :class:`~granheat.study.runner.StudyRun`
runs them: :data:`STEPS` maps each step's name (its record ``steps/<name>.json`` in the
study folder) to its ``run(ctx: StepContext) -> None``.

- :mod:`~granheat.study.steps.mpr`: sweeps, campaign fits, Figs. 1d, 2, S9
- :mod:`~granheat.study.steps.dem`: one DEM run per case
- :mod:`~granheat.study.steps.micromechanics`: profiles, L_D, predicted D_air
- :mod:`~granheat.study.steps.conduction`: k_eff and wall resistance of the packings' samples
- :mod:`~granheat.study.steps.comparison`: Figs. 3c, 4d and the figures beyond the paper
- :mod:`~granheat.study.steps.report`: claims.csv and report.html
"""

from collections.abc import Callable

from granheat.study.steps import comparison, conduction, dem, micromechanics, mpr, report
from granheat.study.steps.context import StepContext

#: name -> the step's ``run``, in the order a study runs them
STEPS: dict[str, Callable[[StepContext], None]] = {
    "mpr": mpr.run,
    "dem": dem.run,
    "micromechanics": micromechanics.run,
    "conduction": conduction.run,
    "comparison": comparison.run,
    "report": report.run,
}

__all__ = ["STEPS", "StepContext"]
