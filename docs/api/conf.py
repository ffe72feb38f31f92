"""Sphinx configuration of granheat's API reference (docs/api).

Build it with ``python -m sphinx -b html docs/api docs/api/_build``; tests/test_api_reference.py
builds it with warnings as errors. It is nitpicky (``nitpicky`` below; the test passes ``-n``
too): every cross-reference must resolve.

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

# (the hook below keeps a face's name off its module's page: it is documented on the face's)


def _skip_face_names(app, what, name, obj, skip, options):
    """Skip, on the page of a package's module (``granheat.mpr.fit``), a member that the
    package's face (``granheat.mpr``) exports: the face's page documents it, under the
    face's name, and a second description would split the links between two places."""
    module = app.env.temp_data.get("autodoc:module", "")
    parts = module.split(".")
    if what != "module" or len(parts) < 3:
        return None  # a face, a shared module (granheat.packing) or a class's member
    face = sys.modules.get(".".join(parts[:2]))
    if name in getattr(face, "__all__", ()) and getattr(face, name, None) is obj:
        return True
    return None


def setup(app):
    app.connect("autodoc-skip-member", _skip_face_names)


html_theme = "alabaster"
html_static_path = []
exclude_patterns = ["_build"]

# the docstrings write an absolute value as |x| (the amplitude of the surface-temperature
# phasor as |theta_s|), which reads well in help() and is a substitution to
# reStructuredText: each that a docstring of the reference writes is served as itself
_ABSOLUTE = {"theta_s": "θ_s", "theta": "θ", "U": "U", "b": "b", "correlation": "correlation",
             "Q_in - Q_out": "Q_in - Q_out"}
rst_epilog = "".join(f"\n.. |{name}| replace:: \\|{text}\\|" for name, text in _ABSOLUTE.items())

# every cross-reference must resolve (the test builds with -n); the reference is built
# without network, so names outside granheat, which intersphinx would link, are listed here
nitpick_ignore = [
    # the standard library, named in the text (dataclasses.replace, time.monotonic, ...)
    ("py:func", "dataclasses.replace"),
    ("py:func", "time.monotonic"),
    ("py:func", "fcntl.flock"),
    ("py:func", "shlex.quote"),
    ("py:mod", "json"),
    ("py:class", "pathlib.Path"),
    # NumPy, SciPy and matplotlib, named in the text
    ("py:func", "numpy.interp"),
    ("py:func", "scipy.optimize.least_squares"),
    ("py:class", "matplotlib.figure.Figure"),
]
nitpicky = True
