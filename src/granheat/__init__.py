"""granheat: heat transfer to dense granular flows.

The package follows the pipeline of the paper "Micromechanical origin of heat transfer to
granular flow" (Zhang, Adapa et al.): measurement model and inverse analysis (``granheat.mpr``),
DEM engine and trajectories (``granheat.dem``), micromechanics (``granheat.micromechanics``),
conduction in packings (``granheat.conduction``) and equipment design (``granheat.hx``).
All quantities inside are SI floats; units are parsed only at the boundaries.
"""

# Kept equal to pyproject.toml's version by tests/test_startup.py: a string here costs
# nothing, where importlib.metadata's scan of the installed distributions cost 0.2 s of a
# start-up of the command line.
__version__ = "0.1.0"

__all__ = ["__version__"]
