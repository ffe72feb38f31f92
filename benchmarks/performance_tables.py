"""Benchmark results as tables, each row stamped with when and where it was measured.

A benchmark returns its results as :class:`Table` objects: its ``main()`` prints them, and
``write_performance_tables.py`` writes them into docs/performance.md between the markers
``<!-- table: KEY -->`` and ``<!-- /table -->``. Every row carries its date, the load
average while it was measured and the machine, so no number in the docs lacks its
conditions.
"""

import datetime
import os
import platform
from dataclasses import dataclass
from pathlib import Path


def machine() -> str:
    """CPU model (from /proc/cpuinfo), core count and Python version, e.g.
    ``AMD EPYC, 2 cores, Python 3.11.7``."""
    model = platform.processor() or platform.machine()
    cpuinfo = Path("/proc/cpuinfo")
    if cpuinfo.exists():
        for line in cpuinfo.read_text().splitlines():
            if line.startswith("model name"):
                model = line.split(":", 1)[1].strip()
                break
    return f"{model}, {os.cpu_count()} cores, Python {platform.python_version()}"


@dataclass(frozen=True)
class Row:
    """One measured row: its cells, and the date [UTC], 1-minute load average and machine
    at the time it was measured."""

    cells: tuple[str, ...]
    date: str
    load: float
    machine: str

    @classmethod
    def now(cls, *cells) -> "Row":
        """A row of ``cells`` (formatted with ``str``) stamped with the present conditions."""
        date = datetime.datetime.now(datetime.UTC).strftime("%Y-%m-%d %H:%M")
        return cls(tuple(str(c) for c in cells), date, os.getloadavg()[0], machine())


@dataclass(frozen=True)
class Table:
    """A benchmark's table: ``key`` names its place in docs/performance.md."""

    key: str
    columns: tuple[str, ...]
    rows: tuple[Row, ...]

    def __post_init__(self):
        for row in self.rows:
            if len(row.cells) != len(self.columns):
                raise ValueError(f"table {self.key}: row {row.cells} for columns {self.columns}")

    def markdown(self) -> str:
        """The table in Markdown, with the columns "measured (UTC)", "load" and "machine"."""
        head = (*self.columns, "measured (UTC)", "load", "machine")
        lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
        lines += ["| " + " | ".join((*r.cells, r.date, f"{r.load:.1f}", r.machine)) + " |"
                  for r in self.rows]
        return "\n".join(lines)

    def text(self) -> str:
        """The table as aligned plain text, with each row's load (for a terminal)."""
        head = (*self.columns, "load")
        body = [(*r.cells, f"{r.load:.1f}") for r in self.rows]
        widths = [max(len(line[i]) for line in (head, *body)) for i in range(len(head))]
        return "\n".join("  ".join(cell.ljust(w) for cell, w in zip(line, widths, strict=True))
                         .rstrip() for line in (head, *body))
