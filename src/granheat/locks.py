"""An exclusive lock on a folder that a process writes: a DEM run folder, a study's --out.

:func:`folder_lock` holds ``FOLDER/.granheat.lock`` locked with :func:`fcntl.flock` for as
long as its ``with`` block runs. A second process that asks for the same folder gets a
:class:`~granheat.errors.BusyError` naming the holder (PID, host, since when, its command)
and writes nothing. The kernel drops the lock when the holding process ends in any way
(SIGKILL included), so a lock left by a killed process is stale by construction: the next
process takes it over and rewrites the holder record. The lock file is removed when the
lock is released, while it is still held, and a taker checks that the file it locked is
still the one at the path, so two processes never both hold a folder.

Within one process the lock is re-entrant (``dem stop`` forks a run and resumes it under
one lock; a study runs its DEM cases inside its own folder's lock, each case under its
own). Locks are advisory: read-only commands (``dem status``, ``reproduce --status``,
``analyze``) do not take them.
"""

import contextlib
import errno
import fcntl
import json
import os
import socket
import sys
import time
from pathlib import Path

from granheat.errors import BusyError, OutputError

LOCK = ".granheat.lock"

# resolved folder -> [open lock file descriptor, nesting depth] held by this process
_HELD: dict[Path, list] = {}


def _holder() -> str:
    """The record a lock file holds: who holds the folder, for the message of a refusal."""
    program = Path(sys.argv[0]).name if sys.argv and sys.argv[0] else "python"
    if program in ("granheat", "__main__.py"):
        program = "granheat"
    command = " ".join([program, *sys.argv[1:]])
    return json.dumps({"pid": os.getpid(), "host": socket.gethostname(),
                       "since": time.strftime("%Y-%m-%d %H:%M:%S %Z"),
                       "command": " ".join(command.split())[:120]})


def _describe(fd: int) -> str:
    """Who holds the lock, from the record in the lock file ``fd`` (read, not changed)."""
    try:
        record = json.loads(os.pread(fd, 4096, 0).decode("utf-8"))
        return (f"PID {int(record['pid'])} on {record['host']} since {record['since']} "
                f"({record['command']})")
    except (OSError, ValueError, KeyError, TypeError):
        return "another process (its PID is not recorded yet)"


def _open_locked(folder: Path) -> int:
    """A descriptor of ``folder``'s lock file, locked exclusively by this process."""
    path = folder / LOCK
    while True:
        try:
            fd = os.open(path, os.O_RDWR | os.O_CREAT | os.O_CLOEXEC, 0o666)
        except OSError as exc:
            raise OutputError(f"{folder}: cannot lock it ({exc.strerror or exc})") from exc
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError as exc:
            holder = _describe(fd)
            os.close(fd)
            if exc.errno not in (errno.EWOULDBLOCK, errno.EAGAIN):
                raise OutputError(f"{folder}: cannot lock it ({exc.strerror or exc})") from exc
            raise BusyError(f"{folder}: in use by {holder}; wait for it to end or stop it"
                            ) from None
        try:
            same = os.stat(path).st_ino == os.fstat(fd).st_ino
        except FileNotFoundError:
            same = False
        if same:  # not a file its last holder removed after we opened it
            os.ftruncate(fd, 0)
            os.pwrite(fd, _holder().encode("utf-8"), 0)
            return fd
        os.close(fd)


@contextlib.contextmanager
def folder_lock(folder):
    """Hold ``folder`` (created if missing) exclusively for the ``with`` block; raises
    :class:`~granheat.errors.BusyError` naming the holder if another process holds it. Folders
    it had to create are removed again if they are empty when the block ends."""
    folder = Path(folder)
    key = folder.resolve()
    if key in _HELD:
        _HELD[key][1] += 1
        try:
            yield folder
        finally:
            _HELD[key][1] -= 1
        return
    created = []
    parent = folder
    while not parent.exists():
        created.insert(0, parent)
        parent = parent.parent
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise OutputError(f"{folder}: cannot create it ({exc.strerror or exc})") from exc
    try:
        fd = _open_locked(folder)
    except BaseException:
        _remove_empty(created)
        raise
    _HELD[key] = [fd, 1]
    owner = os.getpid()
    try:
        yield folder
    finally:
        del _HELD[key]
        if os.getpid() == owner:  # (a forked child leaves its parent's lock alone)
            with contextlib.suppress(OSError):
                (folder / LOCK).unlink()
            os.close(fd)
            _remove_empty(created)


def _remove_empty(folders: list[Path]) -> None:
    for path in reversed(folders):
        with contextlib.suppress(OSError):
            path.rmdir()
