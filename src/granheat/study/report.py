"""The study's self-contained HTML report: figures embedded, tables, inputs, versions, times.

Each figure is embedded as a base64 PNG next to a link to the CSV with the data behind it,
so the report is one file that opens anywhere and the numbers can be checked.
"""

import base64
import html
import platform
from dataclasses import dataclass, field
from pathlib import Path

from granheat import __version__
from granheat.outputs import write_text


@dataclass
class Figure:
    """A figure of the report: ``png`` and ``csv`` paths relative to the output folder."""

    key: str
    title: str
    png: str
    csv: str
    caption: str = ""


@dataclass
class ReportContent:
    title: str
    inputs: str
    figures: list[Figure] = field(default_factory=list)
    claims: list = field(default_factory=list)
    conclusions: list[str] = field(default_factory=list)
    tables: list[tuple[str, str]] = field(default_factory=list)  # (title, csv path)
    timings: dict = field(default_factory=dict)
    notes: list[str] = field(default_factory=list)


def versions() -> dict:
    """Versions of granheat, Python and the libraries that computed the results."""
    out = {"granheat": __version__, "python": platform.python_version(),
           "platform": platform.platform()}
    from importlib.metadata import PackageNotFoundError, version

    for pkg in ("numpy", "scipy", "matplotlib", "CoolProp", "h5py", "lammps", "pyamg"):
        try:
            out[pkg] = version(pkg)
        except PackageNotFoundError:
            out[pkg] = "not installed"
    return out


def _csv_table(path: Path, max_rows: int = 60) -> str:
    import csv

    with path.open(newline="") as handle:
        rows = list(csv.reader(handle))
    if not rows:
        return "<p>(empty)</p>"
    head = "".join(f"<th>{html.escape(c)}</th>" for c in rows[0])
    body = []
    for row in rows[1:max_rows + 1]:
        cells = []
        for c in row:
            try:
                c = f"{float(c):.4g}"
            except ValueError:
                pass
            cells.append(f"<td>{html.escape(c)}</td>")
        body.append("<tr>" + "".join(cells) + "</tr>")
    more = (f"<p>… {len(rows) - 1 - max_rows} more rows in the CSV.</p>"
            if len(rows) - 1 > max_rows else "")
    return f"<table><tr>{head}</tr>{''.join(body)}</table>{more}"


STYLE = """body{font-family:sans-serif;max-width:1100px;margin:2em auto;color:#222}
table{border-collapse:collapse;font-size:12px;margin:0.5em 0}
td,th{border:1px solid #ccc;padding:2px 6px;text-align:right}
th{background:#f0f0f0}.holds{color:#060;font-weight:bold}
.does-not-hold{color:#a00;font-weight:bold}.inconclusive{color:#a60;font-weight:bold}
.not-testable-here{color:#777}
figure{display:inline-block;margin:0.5em;vertical-align:top;max-width:520px}
figure img{max-width:520px}figcaption{font-size:12px}pre{background:#f7f7f7;padding:1em;
overflow-x:auto;font-size:12px}"""


def render(content: ReportContent, folder: Path) -> str:
    """The report as HTML text; figures are read from ``folder`` and embedded."""
    parts = [f"<!DOCTYPE html><html><head><meta charset='utf-8'><title>"
             f"{html.escape(content.title)}</title><style>{STYLE}</style></head><body>",
             f"<h1>{html.escape(content.title)}</h1>"]
    for note in content.notes:
        parts.append(f"<p><em>{html.escape(note)}</em></p>")
    if content.conclusions:
        parts.append("<h2 id='shows'>What this study shows</h2><ul>"
                     + "".join(f"<li>{html.escape(c)}</li>" for c in content.conclusions)
                     + "</ul><p>Written from the verdicts below, not by hand.</p>")
    parts.append("<h2 id='claims'>The paper's claims</h2><p>holds / does not hold: beyond "
                 "2 standard errors of the rule's threshold; inconclusive: within them, or "
                 "changed by an equally defensible definition (the other layer layout, "
                 "another reading of Eq. 4: see 'alternatives'); not testable here: the "
                 "study lacks the data, with the reason.</p><table id='claims-table'>"
                 "<tr><th>claim</th><th>granheat found</th><th>verdict</th><th>data</th>"
                 "<th>rule</th><th>alternatives</th></tr>")
    left = "<td style='text-align:left'>"
    for c in content.claims:
        cls = c.verdict.replace(" ", "-")
        parts.append(f"<tr data-key='{c.key}'>{left}{html.escape(c.claim)}</td>{left}"
                     f"{html.escape(c.found)}</td><td class='{cls}'>{c.verdict}</td>"
                     f"<td><a href='{c.source}'>{c.source}</a></td>{left}"
                     f"{html.escape(c.rule)}</td>{left}{html.escape(c.alternatives)}</td>"
                     "</tr>")
    parts.append("</table>")
    parts.append("<h2>Figures</h2>")
    for fig in content.figures:
        data = base64.b64encode((folder / fig.png).read_bytes()).decode()
        parts.append(f"<figure id='fig-{fig.key}'><img alt='{html.escape(fig.title)}' "
                     f"src='data:image/png;base64,{data}'><figcaption><b>"
                     f"{html.escape(fig.title)}</b>. {html.escape(fig.caption)} Data: "
                     f"<a href='{fig.csv}'>{fig.csv}</a></figcaption></figure>")
    for title, csv_path in content.tables:
        parts.append(f"<h2>{html.escape(title)}</h2><p>Data: <a href='{csv_path}'>{csv_path}"
                     f"</a></p>{_csv_table(folder / csv_path)}")
    parts.append("<h2>Run times</h2><table><tr><th>step</th><th>seconds</th></tr>")
    for step, seconds in content.timings.items():
        parts.append(f"<tr><td style='text-align:left'>{html.escape(step)}</td>"
                     f"<td>{seconds:.1f}</td></tr>")
    parts.append("</table><h2>Versions</h2><table>")
    for k, v in versions().items():
        parts.append(f"<tr><td style='text-align:left'>{k}</td>"
                     f"<td style='text-align:left'>{html.escape(str(v))}</td></tr>")
    parts.append(f"</table><h2>Inputs</h2><pre>{html.escape(content.inputs)}</pre>")
    parts.append("</body></html>")
    return "\n".join(parts)


def write_report(content: ReportContent, folder: Path) -> Path:
    """Write ``report.html`` into ``folder`` atomically."""
    return write_text(Path(folder) / "report.html", render(content, Path(folder)))
