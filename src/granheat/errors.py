"""The exception hierarchy of granheat.

Every error a user can cause derives from :class:`GranheatError`; the command line turns it
into one line on stderr and exit code 2. Messages name the file, key or row and say what is
expected.
"""


class GranheatError(Exception):
    """Base class of all errors granheat raises on purpose."""


class ConfigError(GranheatError):
    """A case, recipe or study file (TOML) or an argument is invalid."""


class DataError(GranheatError):
    """A data file (CSV, dump, HDF5) is malformed or holds invalid values."""


class FitError(GranheatError):
    """A fit cannot be set up or did not converge."""


class EngineError(GranheatError):
    """The simulation engine (LAMMPS) is missing, failed or produced invalid state."""


class OutputError(GranheatError):
    """An output file or folder cannot be written: a path that is a folder (or a file where a
    folder is needed), no permission, a full disk, a figure format matplotlib does not write."""


class BusyError(GranheatError):
    """A run folder or study folder is in use by another process (:mod:`granheat.locks`)."""


class NotRunError(GranheatError):
    """A compute object's result was asked for before it computed one
    (:class:`granheat.results.Computation`)."""
