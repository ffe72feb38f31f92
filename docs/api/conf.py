"""Sphinx configuration of granheat's API reference (docs/api).

Build it with ``python -m sphinx -b html docs/api docs/api/_build``; tests/test_api_reference.py
builds it with warnings as errors.

The docstrings follow the numpydoc standard, and numpydoc (rather than Sphinx's napoleon)
renders them: it is the standard's own parser, it renders the ``Parameters`` and ``Returns``
sections the way NumPy and SciPy users read them, and it warns when a section it does not
know appears, which the test turns into a failure.
"""

import sys
from pathlib import Path

# the source tree, so that the reference documents this checkout whatever is installed
sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "src"))

project = "granheat"
author = "granheat authors"
extensions = ["sphinx.ext.autodoc", "numpydoc"]

# the pages document each package's face: the names in its ``__all__``, in source order
autodoc_default_options = {"members": True, "member-order": "bysource"}
autodoc_typehints = "none"  # the numpydoc sections give the types and units
# LAMMPS is needed only to run a simulation, not to import granheat.dem's face
autodoc_mock_imports = ["lammps"]

numpydoc_show_class_members = False  # autodoc lists the members
numpydoc_class_members_toctree = False
numpydoc_xref_param_type = False

html_theme = "alabaster"
html_static_path = []
exclude_patterns = ["_build"]

# the docstrings write the amplitude of the surface-temperature phasor as |theta_s|, which
# reads well in help() and is a substitution to reStructuredText
rst_epilog = "\n.. |theta_s| replace:: \\|θ_s\\|\n"
