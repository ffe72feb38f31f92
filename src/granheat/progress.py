"""Progress of long jobs: the one factory behind every progress display granheat shows.

:func:`progress` returns a display with the part of rich's ``Progress`` interface that
granheat uses (``add_task``, ``update``, ``advance``, ``remove_task``, ``console.print``, a
context manager):

- on a terminal (stderr is a TTY): a rich bar on stderr with done/total, the elapsed time
  and the time left, which rich estimates from the task's own measured rate;
- elsewhere (nohup, a log file, CI): plain lines on stderr, each complete and never cut,
  such as ``fitting: 12/40 (30 %), elapsed 0:00:41, ETA 0:01:35``: none in a task's first
  :data:`FIRST_LINE_SECONDS` (a quick job, or one refused at once, leaves no line), then
  one at the first count after that, at each further tenth of the total, after
  :data:`LINE_SECONDS` without one, and when the task completes (or, ending short of its
  total, when the next task starts or the display closes). The ETA is the steps left at
  the task's own mean rate (since it started, or since its first count where that is set
  outright: a run resumed at a checkpoint), so it follows the machine's load;
- silent when the caller asks for none (``enabled=False``) or the command line says
  ``--quiet`` (:func:`set_quiet`).

rich is imported only for a terminal bar.
"""

import math
import sys
import time
from string import Formatter

#: how long a task runs before a plain display writes its first line [s]
FIRST_LINE_SECONDS = 2.0
#: the longest a plain display goes without a line while a task advances [s]
LINE_SECONDS = 60.0

_quiet = False


def set_quiet(quiet: bool) -> None:
    """Silence (or not) every display made after this; the ``granheat`` command sets it from
    ``--quiet``.

    Parameters
    ----------
    quiet : bool
        Silence the displays.
    """
    global _quiet
    _quiet = bool(quiet)


def shown(enabled: bool = True) -> bool:
    """Whether a display asked for with ``enabled`` shows anything (a child process that draws
    its own, such as an MPI rank, is told to be quiet when not).

    Parameters
    ----------
    enabled : bool, optional
        Whether the caller asks for a display.

    Returns
    -------
    bool
        True if it shows.
    """
    return enabled and not _quiet


def clock(seconds: float) -> str:
    """Seconds as H:MM:SS, or -:--:-- when not known.

    Parameters
    ----------
    seconds : float
        The time [s]; inf or NaN when not known.

    Returns
    -------
    str
        The clock text.
    """
    if not math.isfinite(seconds) or seconds < 0:
        return "-:--:--"
    s = round(seconds)
    return f"{s // 3600}:{s % 3600 // 60:02d}:{s % 60:02d}"


def progress(*fields: str, enabled: bool = True, transient: bool = False):
    """A progress display (module docstring) for one job.

    Parameters
    ----------
    *fields : str
        Templates of further columns, shown between the count and the times, written as
        rich's ``TextColumn`` reads them ("t = {task.fields[simtime]} s"); a task's fields
        are given to ``add_task`` and ``update``.
    enabled : bool, optional
        Whether to show anything (see :func:`shown`).
    transient : bool, optional
        Remove a terminal bar when the job ends (plain lines stay).

    Returns
    -------
    rich.progress.Progress or PlainProgress
        The display, a context manager.
    """
    if not shown(enabled):
        return PlainProgress(fields, stream=None)
    if not sys.stderr.isatty():
        return PlainProgress(fields)
    from rich.console import Console
    from rich.progress import (
        BarColumn,
        MofNCompleteColumn,
        Progress,
        TextColumn,
        TimeElapsedColumn,
        TimeRemainingColumn,
    )

    return Progress(TextColumn("{task.description}"), BarColumn(), MofNCompleteColumn(),
                    *(TextColumn(f) for f in fields), TimeElapsedColumn(), TextColumn("ETA"),
                    TimeRemainingColumn(), console=Console(stderr=True), transient=transient)


def _count(value: float) -> str:
    """A count in full (1052932, not 1.05293e+06); a fraction to 4 digits."""
    return f"{value:.0f}" if float(value).is_integer() else f"{value:.4g}"


class _Task:
    def __init__(self, description: str, total, completed: float, fields: dict):
        self.description, self.total, self.completed = description, total, completed
        self.fields = fields
        self.start = time.monotonic()
        self.first = None           # (time, completed) the rate is measured from
        self.line_at = -math.inf    # time of the last line
        self.tenth = -1             # tenths of the total done at the last line
        self.unsaid = False         # updated since its last line


class PlainProgress:
    """The display of :func:`progress` when stderr is no terminal: complete lines, each with
    done/total, the elapsed time and the ETA at the task's own rate.

    Parameters
    ----------
    fields : tuple of str, optional
        Templates of further columns, as for :func:`progress`.
    stream : file or str or None, optional
        Where the lines go: "stderr" is ``sys.stderr`` at each write; None writes nothing.
    """

    def __init__(self, fields=(), stream="stderr"):
        self.fields = tuple(fields)
        self.stream = stream
        self.tasks: dict[int, _Task] = {}
        self._next_id = 0
        self.console = self  # rich's bar.console.print(...)

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self._flush()
        return False

    def _flush(self) -> None:
        """A line for each task updated since its last one (a phase that ended before its
        total, such as a DEM bed that settled early): written when the next task starts
        and when the display closes."""
        now = time.monotonic()
        for task in self.tasks.values():
            if task.unsaid:
                self._line(task, now)

    def print(self, *objects) -> None:
        """One line of text (what rich's console would print above the bar).

        Parameters
        ----------
        *objects
            What the line shows, joined by spaces.
        """
        self._write(" ".join(str(o) for o in objects))

    def add_task(self, description: str, total=None, completed: float = 0, **fields) -> int:
        """Add a task, as rich's ``Progress.add_task`` does.

        Parameters
        ----------
        description : str
            The task's description.
        total : float, optional
            Its total; None when not known.
        completed : float, optional
            What is done already.
        **fields
            Values of the field templates.

        Returns
        -------
        int
            The task's id.
        """
        self._flush()
        task_id = self._next_id
        self._next_id += 1
        self.tasks[task_id] = task = _Task(description, total, completed, fields)
        self._line(task, time.monotonic())
        return task_id

    def update(self, task_id, *, total=None, completed=None, advance=None, description=None,
               **fields) -> None:
        """Change a task, as rich's ``Progress.update`` does; a line is written when it is due.

        Parameters
        ----------
        task_id : int
            The task.
        total : float, optional
            A new total.
        completed : float, optional
            What is done now.
        advance : float, optional
            What was done since the last update.
        description : str, optional
            A new description.
        **fields
            New values of the field templates.
        """
        task = self.tasks.get(task_id)
        if task is None:
            return
        now = time.monotonic()
        if task.first is None:  # the rate's origin: the task's start, or where a count
            # set outright first stands (a run resumed at its checkpoint's step)
            task.first = (now, completed) if completed is not None else (task.start,
                                                                          task.completed)
        if total is not None:
            task.total = total
        if completed is not None:
            task.completed = completed
        if advance:
            task.completed += advance
        if description is not None:
            task.description = description
        task.fields.update(fields)
        task.unsaid = True
        tenth = self._tenth(task)
        if (tenth > task.tenth or now - task.line_at >= LINE_SECONDS
                or (task.total is not None and task.completed >= task.total)):
            self._line(task, now)

    def advance(self, task_id, advance: float = 1) -> None:
        """Advance a task by ``advance``.

        Parameters
        ----------
        task_id : int
            The task.
        advance : float, optional
            What was done.
        """
        self.update(task_id, advance=advance)

    def remove_task(self, task_id) -> None:
        """Remove a task.

        Parameters
        ----------
        task_id : int
            The task.
        """
        self.tasks.pop(task_id, None)  # (silently: the caller says why, if it matters)

    @staticmethod
    def _tenth(task) -> int:
        if not task.total:
            return -1
        return int(10 * min(task.completed, task.total) / task.total)

    def eta(self, task, now: float) -> float:
        """Seconds left to ``task`` at its own mean rate (inf when not known yet).

        Parameters
        ----------
        task : object
            The task.
        now : float
            The time now, of :func:`time.monotonic` [s].

        Returns
        -------
        float
            Seconds left [s].
        """
        if task.total is None or task.first is None:
            return math.inf
        t0, c0 = task.first
        if task.completed >= task.total:
            return 0.0
        if now <= t0 or task.completed <= c0:
            return math.inf
        return (task.total - task.completed) * (now - t0) / (task.completed - c0)

    def _line(self, task, now: float) -> None:
        if now - task.start < FIRST_LINE_SECONDS:
            return
        if task.total is not None and task.completed >= task.total and task.tenth == 10:
            task.unsaid = False
            return  # (its completion has been written)
        task.line_at, task.tenth, task.unsaid = now, self._tenth(task), False
        done = _count(task.completed)
        if task.total is not None:
            done += f"/{_count(task.total)} ({100 * task.completed / task.total:.0f} %)" \
                if task.total else "/0"
        parts = [done] + [text for text in (self._field(f, task) for f in self.fields) if text]
        parts += [f"elapsed {clock(now - task.start)}", f"ETA {clock(self.eta(task, now))}"]
        self._write(f"{task.description.strip()}: " + ", ".join(parts))

    @staticmethod
    def _field(template: str, task) -> str:
        class View:  # what {task.fields[...]} and {task.description} read
            fields, description = task.fields, task.description
            completed, total = task.completed, task.total

        try:
            return Formatter().format(template, task=View).strip(" ,")
        except (KeyError, AttributeError, IndexError):  # a field not given yet
            return ""

    def _write(self, text: str) -> None:
        if self.stream is None:
            return
        stream = sys.stderr if self.stream == "stderr" else self.stream
        stream.write(text + "\n")
        stream.flush()
