"""The LAMMPS engine: loading the library, checking its styles, one session per run.

LAMMPS is wrapped, never leaked: recipes become lists of command strings in pure code
(:mod:`granheat.dem.deck`), and a :class:`Session` runs them, turns every LAMMPS error into
:class:`~granheat.errors.EngineError` and hands out per-atom arrays gathered across MPI
ranks and sorted by atom id (LAMMPS keeps per-atom data per rank and reorders it).

The ``lammps`` wheel with MPI (``pip install "lammps[mpi]"``) links ``liblammps.so`` against
``libmpi.so.12`` from the ``mpich`` wheel, which sits in ``sys.prefix/lib`` where the dynamic
linker does not look. :func:`lammps_class` preloads it (``RTLD_GLOBAL``) so that no user has
to set ``LD_LIBRARY_PATH``.
"""

import ctypes
import glob
import os
import site
import sys
from functools import lru_cache
from pathlib import Path

import numpy as np

from granheat.errors import EngineError

#: (category, style) pairs every granheat DEM run needs.
REQUIRED_STYLES = (("atom", "sphere"), ("pair", "granular"), ("fix", "wall/gran"),
                   ("fix", "deposit"), ("fix", "evaporate"), ("fix", "addforce"),
                   ("fix", "gravity"), ("fix", "nve/sphere"), ("compute", "erotate/sphere"))

_MPI_LIBRARY = "libmpi.so.12"


def _library_dirs() -> list[Path]:
    """Folders where the MPI library of the ``mpich`` wheel may live."""
    roots = [Path(sys.prefix) / "lib", Path(sys.base_prefix) / "lib"]
    packages = list(site.getsitepackages()) + [site.getusersitepackages()]
    for base in packages:
        roots += [Path(base) / "lammps", Path(base) / "mpich" / "lib", Path(base) / "lib"]
        roots += [Path(p) for p in glob.glob(os.path.join(base, "mpich*.libs"))]
    roots += [Path(p) for p in os.environ.get("LD_LIBRARY_PATH", "").split(":") if p]
    return list(dict.fromkeys(roots))


def library_path() -> str:
    """``LD_LIBRARY_PATH`` value that lets a separate process (``lmp``, ``mpirun``) run."""
    found = [str(d) for d in _library_dirs() if (d / _MPI_LIBRARY).exists()]
    current = [p for p in os.environ.get("LD_LIBRARY_PATH", "").split(":") if p]
    return ":".join(dict.fromkeys(found + current))


@lru_cache(maxsize=1)
def lammps_class():
    """The ``lammps.lammps`` class, with the MPI library preloaded; EngineError if missing."""
    tried = []
    for folder in _library_dirs():
        candidate = folder / _MPI_LIBRARY
        tried.append(str(folder))
        if candidate.exists():
            try:
                ctypes.CDLL(str(candidate), mode=ctypes.RTLD_GLOBAL)
            except OSError as exc:
                raise EngineError(f"cannot load the MPI library {candidate}: {exc}") from exc
            break
    try:
        from lammps import lammps
    except ImportError as exc:
        raise EngineError('the LAMMPS Python module is missing: pip install "lammps[mpi]"'
                          ) from exc
    except OSError as exc:
        raise EngineError(f"the LAMMPS library cannot be loaded ({exc}); searched "
                          f"{_MPI_LIBRARY} in: {', '.join(tried)}; install the MPI wheel "
                          'with pip install "lammps[mpi]"') from exc
    return lammps


def lmp_executable() -> Path:
    """Path of the ``lmp`` executable shipped in the lammps wheel."""
    import lammps

    path = Path(lammps.__file__).parent / "lmp"
    if not path.exists():
        raise EngineError(f"no lmp executable in {path.parent}")
    return path


def missing_styles(lmp) -> list[str]:
    """The entries of :data:`REQUIRED_STYLES` this LAMMPS build lacks."""
    return [f"{category} {name}" for category, name in REQUIRED_STYLES
            if not lmp.has_style(category, name)]


class Session:
    """One LAMMPS instance: run command strings, gather per-atom arrays by id.

    Use as a context manager; the instance is closed on exit. Under ``mpirun`` every rank
    builds its own Session and issues the same commands (SPMD); :meth:`gather` returns the
    same full arrays on every rank.
    """

    def __init__(self, log=None, screen: bool = False, *, deck=None, cite=None):
        """``log``: LAMMPS's own log file, appended to (``log FILE append``; None: no
        log); ``deck``: a file every command is appended to as it is issued (rank 0), the
        input deck of the run; ``cite``: the file LAMMPS writes the citations of the styles
        used to (``-cite FILE``, rewritten by each instance; None: no citation output).
        Paths must pass :func:`granheat.dem.deck.safe_path`."""
        from granheat.dem.deck import safe_path

        lammps = lammps_class()
        args = ["-log", "none"] + (["-cite", safe_path(cite)] if cite else ["-nocite"])
        if not screen:
            args += ["-screen", "none"]
        try:
            self.lmp = lammps(cmdargs=args)
        except Exception as exc:  # the lammps module raises bare Exception
            raise EngineError(f"LAMMPS failed to start: {exc}") from exc
        missing = missing_styles(self.lmp)
        if missing:
            self.lmp.close()
            raise EngineError("this LAMMPS build lacks " + ", ".join(missing) +
                              " (granheat needs the GRANULAR package; "
                              'pip install "lammps[mpi]")')
        self.last_command = ""
        self._deck = None
        if deck is not None and self.rank == 0:
            try:
                self._deck = open(deck, "a", buffering=1)  # closed in close()
            except OSError as exc:
                self.lmp.close()
                raise EngineError(f"{deck}: cannot write the input deck "
                                  f"({exc.strerror or exc})") from exc
        if log is not None:
            self.command(f"log {safe_path(log)} append")

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
        return False

    def close(self, finalize_mpi: bool = False) -> None:
        """Close the instance; with ``finalize_mpi``, also end MPI for this process (no
        LAMMPS instance can be made after that). Each rank of an ``mpirun`` job must do so
        last: MPI_Finalize waits for every rank, whereas a rank that just exits makes
        MPICH's launcher kill the others silently, with exit code 0, even mid-write."""
        if self._deck is not None:
            self._deck.close()
            self._deck = None
        if self.lmp is not None:
            if finalize_mpi:
                self.lmp.finalize()
            else:
                self.lmp.close()
            self.lmp = None

    @property
    def version(self) -> int:
        return int(self.lmp.version())

    @property
    def rank(self) -> int:
        return int(self.lmp.extract_setting("world_rank"))

    @property
    def size(self) -> int:
        return int(self.lmp.extract_setting("world_size"))

    def command(self, line: str) -> "Session":
        """Run one command; a LAMMPS error becomes :class:`~granheat.errors.EngineError` naming
        it."""
        self.last_command = line
        if self._deck is not None:
            self._deck.write(line + "\n")
        try:
            self.lmp.command(line)
        except Exception as exc:
            message = str(exc).strip().replace("\n", " ")
            raise EngineError(f"LAMMPS: {message} (in command: {line.split()[0:3]})") from exc
        return self

    def note(self, text: str) -> None:
        """Write ``text`` into the input deck (rank 0) as LAMMPS comment lines: what granheat
        did between commands (a new instance, a renamed restart file)."""
        if self._deck is not None:
            self._deck.write("".join(f"# {line}\n" for line in text.splitlines()))

    def run(self, commands) -> "Session":
        """Run a list of command strings in order."""
        for line in commands:
            self.command(line)
        return self

    def thermo(self, keyword: str) -> float:
        """A thermo keyword (``step``, ``atoms``, ``ke``, ...) of the current state."""
        try:
            return float(self.lmp.get_thermo(keyword))
        except Exception as exc:
            raise EngineError(f"LAMMPS: cannot read thermo keyword {keyword!r}: {exc}") from exc

    def variable(self, name: str) -> float:
        """The value of an equal-style variable."""
        try:
            return float(self.lmp.extract_variable(name, None, 0))
        except Exception as exc:
            raise EngineError(f"LAMMPS: cannot evaluate variable {name!r}: {exc}") from exc

    @property
    def natoms(self) -> int:
        return int(self.lmp.get_natoms())

    @property
    def step(self) -> int:
        return int(self.thermo("step"))

    def gather(self, names=("id", "type", "x", "v", "omega", "radius")) -> dict:
        """Per-atom arrays of the whole system, sorted by atom id (every rank gets them).

        ``lammps_gather_concat`` returns atoms in the same (rank, local index) order for
        every property at one step, so one argsort of the ids orders them all.
        """
        widths = {"id": (0, 1), "type": (0, 1), "x": (1, 3), "v": (1, 3), "omega": (1, 3),
                  "radius": (1, 1), "rmass": (1, 1), "f": (1, 3),
                  "torque": (1, 3)}
        out = {}
        n = self.natoms
        for name in dict.fromkeys(("id",) + tuple(names)):
            dtype, count = widths[name]
            try:
                data = self.lmp.gather_concat(name, dtype, count)
            except Exception as exc:
                raise EngineError(f"LAMMPS: cannot gather {name!r}: {exc}") from exc
            array = np.ctypeslib.as_array(data).copy()
            out[name] = array.reshape(n, count) if count > 1 else array.reshape(n)
        order = np.argsort(out["id"], kind="stable")
        return {key: value[order] for key, value in out.items()}
