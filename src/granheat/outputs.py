"""Writing output files safely: a file appears whole or not at all, and so does a set of them.

Every file granheat writes goes through :func:`atomic_path` (write to a temporary file in the
same folder, then rename over the target), so an error or an interrupt never leaves a
half-written result. A command with several outputs writes them inside :func:`transaction`:
each :func:`atomic_path` then keeps its temporary until the transaction ends, and the
temporaries are renamed only when every output succeeded; on any failure none is left,
temporaries and folders the transaction created included. :func:`transaction` checks the
output paths (a file that is not a folder, a figure format matplotlib writes, a parent that is
a writable folder) before the command does its work. Files take the permissions of the
process's umask (``0o666 & ~umask``), like any file a shell command creates.

A CSV file granheat writes is plain CSV, its header row first; what describes it (a box, the
options of an analysis, a sweep's conditions) goes into a JSON sidecar beside it,
``NAME.csv.json`` (:func:`sidecar_path`), written with it by :func:`write_csv` and read by
:func:`granheat.inputs.read_sidecar`.
"""

import contextlib
import contextvars
import errno
import json
import os
import tempfile
from pathlib import Path

from granheat.errors import OutputError

# errors that say the output (not an input read while writing it) cannot be written
_WRITE_ERRNOS = {errno.ENOSPC, errno.EDQUOT, errno.EFBIG, errno.EROFS, errno.EACCES,
                 errno.EPERM, errno.EISDIR, errno.ENOTDIR}


class _Transaction:
    """The temporaries of one :func:`transaction` and the folders it created."""

    def __init__(self):
        self.staged: dict[Path, Path] = {}  # target -> temporary
        self.folders: list[Path] = []

    def stage(self, tmp: Path, target: Path) -> None:
        old = self.staged.pop(target, None)
        if old is not None:
            old.unlink(missing_ok=True)
        self.staged[target] = tmp

    def commit(self) -> None:
        mode = file_mode()
        for target, tmp in list(self.staged.items()):
            try:
                os.chmod(tmp, mode)
                os.replace(tmp, target)
            except OSError as exc:
                self.rollback()
                raise OutputError(f"{target}: cannot write ({exc.strerror or exc})") from exc
            del self.staged[target]

    def rollback(self) -> None:
        for tmp in self.staged.values():
            tmp.unlink(missing_ok=True)
        self.staged.clear()
        _remove_folders(self.folders)


_ACTIVE: contextvars.ContextVar = contextvars.ContextVar("granheat_outputs", default=None)


def file_mode() -> int:
    """Permission bits of a new file under the process's umask (``0o666 & ~umask``)."""
    mask = os.umask(0o022)
    os.umask(mask)
    return 0o666 & ~mask


def _remove_folders(folders: list[Path]) -> None:
    """Remove the folders in ``folders`` (created by us, deepest last) that are empty."""
    for folder in reversed(folders):
        with contextlib.suppress(OSError):
            folder.rmdir()
    folders.clear()


def _make_parents(target: Path) -> list[Path]:
    """Create the missing parents of ``target``; return those created, outermost first."""
    missing = []
    parent = target.parent
    while not parent.exists():
        missing.insert(0, parent)
        parent = parent.parent
    created = []
    try:
        for folder in missing:
            folder.mkdir()
            created.append(folder)
    except OSError as exc:
        _remove_folders(created)
        raise OutputError(f"{target}: cannot create the folder {folder} "
                          f"({exc.strerror or exc})") from exc
    return created


def _writable_ancestor(path: Path, what: str) -> None:
    """Raise :class:`~granheat.errors.OutputError` unless the nearest existing ancestor of
    ``path`` is a folder this process may write in."""
    parent = path.parent
    while not parent.exists() and parent != parent.parent:
        parent = parent.parent
    if not parent.is_dir():
        raise OutputError(f"{what}: {parent} is a file, not a folder")
    if not os.access(parent, os.W_OK | os.X_OK):
        raise OutputError(f"{what}: cannot write in {parent} (permission denied)")


def figure_formats() -> set[str]:
    """The file suffixes (without the dot) matplotlib can save a figure as."""
    from matplotlib.backend_bases import FigureCanvasBase

    return set(FigureCanvasBase.get_supported_filetypes())


def check_file(target, *, figure: bool = False) -> None:
    """Raise :class:`~granheat.errors.OutputError` if ``target`` cannot become an output file:
    it is a folder, a parent is a file or not writable, or (``figure``) its suffix is not a
    format matplotlib writes (no suffix means .png)."""
    path = Path(target)
    if path.is_dir():
        raise OutputError(f"{path}: is a folder, expected a file name")
    if figure:
        fmt = path.suffix.lstrip(".").lower()
        if fmt and fmt not in figure_formats():
            raise OutputError(f"{path}: unknown figure format {path.suffix!r} (known: "
                              f"{', '.join(sorted(figure_formats()))})")
    _writable_ancestor(path, str(path))


def check_folder(target) -> None:
    """Raise :class:`~granheat.errors.OutputError` if ``target`` cannot become (or be) an output
    folder."""
    path = Path(target)
    if path.exists():
        if not path.is_dir():
            raise OutputError(f"{path}: is a file, expected a folder")
        if not os.access(path, os.W_OK | os.X_OK):
            raise OutputError(f"{path}: cannot write in it (permission denied)")
        return
    _writable_ancestor(path, str(path))


@contextlib.contextmanager
def transaction(files=(), figures=(), folders=()):
    """All the outputs written inside are renamed into place together, or none is.

    ``files``, ``figures`` (files saved by matplotlib) and ``folders`` are checked first
    (None entries are skipped) with :func:`check_file` and :func:`check_folder`. Inside a
    transaction, :func:`atomic_path` keeps its temporary; when the block ends without an
    exception they are all renamed, otherwise they and the folders created for them are
    removed. A transaction inside another joins it.
    """
    for path in files:
        if path is not None:
            check_file(path)
    for path in figures:
        if path is not None:
            check_file(path, figure=True)
    for path in folders:
        if path is not None:
            check_folder(path)
    if _ACTIVE.get() is not None:
        yield
        return
    tx = _Transaction()
    token = _ACTIVE.set(tx)
    try:
        yield
    except BaseException:
        tx.rollback()
        raise
    finally:
        _ACTIVE.reset(token)
    tx.commit()


@contextlib.contextmanager
def atomic_path(target):
    """Yield a temporary path beside ``target``; on success rename it to ``target`` (inside a
    :func:`transaction`, when the transaction ends). An output that cannot be written raises
    :class:`~granheat.errors.OutputError` and leaves nothing behind."""
    target = Path(target)
    tx = _ACTIVE.get()
    if target.is_dir():
        raise OutputError(f"{target}: is a folder, expected a file name")
    created = _make_parents(target)
    if tx is not None:
        tx.folders.extend(created)
    try:
        fd, tmp = tempfile.mkstemp(prefix=f".{target.name}.", suffix=target.suffix,
                                   dir=target.parent)
    except OSError as exc:
        if tx is None:
            _remove_folders(created)
        raise OutputError(f"{target}: cannot write ({exc.strerror or exc})") from exc
    os.close(fd)
    tmp = Path(tmp)
    try:
        yield tmp
        if tx is None:
            os.chmod(tmp, file_mode())
            os.replace(tmp, target)
        else:
            tx.stage(tmp, target)
    except BaseException as exc:
        tmp.unlink(missing_ok=True)
        if tx is None:
            _remove_folders(created)
        if isinstance(exc, OSError) and (exc.errno in _WRITE_ERRNOS
                                         or exc.filename in (str(tmp), tmp)):
            raise OutputError(f"{target}: cannot write ({exc.strerror or exc})") from exc
        raise


def write_text(target, text: str) -> Path:
    """Write ``text`` to ``target`` atomically; return the path."""
    with atomic_path(target) as tmp:
        tmp.write_text(text)
    return Path(target)


def sidecar_path(target) -> Path:
    """The metadata sidecar of CSV file ``target``: ``NAME.csv.json`` beside ``NAME.csv``."""
    target = Path(target)
    return target.with_name(target.name + ".json")


def write_csv(target, text: str, kind: str, metadata: dict) -> Path:
    """Write the plain CSV ``text`` (header row first) to ``target`` and its ``metadata``
    (JSON data, SI values, no key ``format``) to :func:`sidecar_path` as ``{"format": kind,
    ...}``, both atomically and together (inside one :func:`transaction`); return the CSV's
    path."""
    sidecar = json.dumps({"format": kind, **metadata}, indent=2, allow_nan=False) + "\n"
    with transaction():
        write_text(target, text)
        write_text(sidecar_path(target), sidecar)
    return Path(target)


def write_json(target, data) -> Path:
    """Write ``data`` (JSON-ready, as a result's ``to_dict()`` gives) to ``target``
    atomically, indented; numpy numbers become floats, and NaN and infinities are written as
    ``NaN`` and ``Infinity``, which Python's :mod:`json` reads back. Returns the path."""
    import json

    return write_text(target, json.dumps(data, indent=2, default=float) + "\n")


def csv_text(rows: list[dict], fields=None) -> str:
    """CSV text of ``rows`` (dicts) with columns ``fields`` (default: the first row's keys);
    None becomes an empty cell and keys not in ``fields`` are left out."""
    import csv
    import io

    fields = list(fields) if fields is not None else (list(rows[0]) if rows else [])
    buf = io.StringIO()
    writer = csv.DictWriter(buf, fieldnames=fields, lineterminator="\n", extrasaction="ignore")
    writer.writeheader()
    for r in rows:
        writer.writerow({k: ("" if r.get(k) is None else r[k]) for k in fields})
    return buf.getvalue()


def save_figure(fig, target) -> Path:
    """Save a matplotlib figure atomically (format from the suffix, .png without one)."""
    target = Path(target)
    check_file(target, figure=True)
    fmt = target.suffix.lstrip(".").lower() or "png"
    with atomic_path(target) as tmp:
        fig.savefig(tmp, format=fmt, dpi=150, bbox_inches="tight")
    return target
