"""Benchmark results in docs/performance.md, each stamped with when and where it was measured.

    python benchmarks/performance_tables.py [NAME ...]

runs the named benchmarks (default: all of :data:`BENCHMARKS`) one after the other and
writes their results into docs/performance.md. A benchmark with a ``tables()`` function
returns :class:`Table` objects (its ``main()`` prints them); each is written between the
markers ``<!-- table: KEY -->`` and ``<!-- /table -->``, every row with its date, the load
average while it was measured and the machine. Any other benchmark is run as a script and
its printed output is written between ``<!-- output: NAME -->`` and ``<!-- /output -->``,
stamped the same way (date, load average before and after, machine). So no number in the
document lacks its conditions, and none is typed by hand.
"""

import argparse
import contextlib
import datetime
import importlib
import io
import os
import platform
import re
import sys
import time
from dataclasses import dataclass
from pathlib import Path

DOC = Path(__file__).resolve().parent.parent / "docs" / "performance.md"

#: benchmark name -> its command-line arguments when run for the document
BENCHMARKS = {
    "bench_startup": [],
    "bench_mpr_forward": [],
    "bench_mpr_fit": [],
    "bench_dem": ["--ranks", "1"],
    "bench_dem_vs_liggghts": [],
    "bench_dem_flow": [],
    "bench_micromechanics": [],
    "bench_conduction": [],
    "bench_hx": [],
}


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


def _now() -> str:
    return datetime.datetime.now(datetime.UTC).strftime("%Y-%m-%d %H:%M")


def _replace(text: str, kind: str, key: str, body: str) -> str:
    """``text`` with the block between ``<!-- kind: key -->`` and ``<!-- /kind -->``
    replaced by ``body``; ValueError if the markers are missing."""
    pattern = re.compile(rf"(<!-- {kind}: {re.escape(key)} -->\n).*?(<!-- /{kind} -->)",
                         re.DOTALL)
    if not pattern.search(text):
        raise ValueError(f"{DOC}: no <!-- {kind}: {key} --> ... <!-- /{kind} --> markers")
    return pattern.sub(lambda m: m.group(1) + body + "\n" + m.group(2), text, count=1)


def output_block(name: str, args: list[str], out: str, load: tuple[float, float],
                 seconds: float) -> str:
    """A benchmark's printed output as a fenced block under one line of its conditions."""
    command = " ".join(["python", f"benchmarks/{name}.py", *args])
    return (f"`{command}`, measured {_now()} UTC, load average {load[0]:.1f} before and "
            f"{load[1]:.1f} after, {seconds:.0f} s, {machine()}:\n\n```\n{out.rstrip()}\n```")


def run_benchmark(name: str, args: list[str]) -> list[tuple[str, str, str]]:
    """Run benchmark ``name`` with ``args``; returns (kind, key, body) blocks to write."""
    module = importlib.import_module(name)
    if hasattr(module, "tables"):
        return [("table", t.key, t.markdown()) for t in module.tables()]
    before, start = os.getloadavg()[0], time.perf_counter()
    buffer = io.StringIO()
    saved = sys.argv
    sys.argv = [f"{name}.py", *args]
    try:
        with contextlib.redirect_stdout(buffer):
            module.main()
    finally:
        sys.argv = saved
    block = output_block(name, args, buffer.getvalue(), (before, os.getloadavg()[0]),
                         time.perf_counter() - start)
    return [("output", name, block)]


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("names", nargs="*", default=list(BENCHMARKS),
                        help=f"benchmarks to run (default all: {', '.join(BENCHMARKS)})")
    names = parser.parse_args(argv).names
    sys.path.insert(0, str(Path(__file__).resolve().parent))
    for name in names:
        if name not in BENCHMARKS:
            raise SystemExit(f"unknown benchmark {name!r}; known: {', '.join(BENCHMARKS)}")
        print(f"running {name} ...", file=sys.stderr, flush=True)
        blocks = run_benchmark(name, BENCHMARKS[name])
        text = DOC.read_text()
        for kind, key, body in blocks:
            text = _replace(text, kind, key, body)
        DOC.write_text(text)  # after each benchmark: a later failure keeps what was measured


if __name__ == "__main__":
    main()
