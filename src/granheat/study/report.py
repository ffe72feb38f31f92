"""The study's self-contained HTML report: figures embedded, tables, inputs, versions, times.

Each figure is embedded as a base64 PNG next to a link to the CSV with the data behind it,
so the report is one file that opens anywhere and the numbers can be checked.
"""

import base64
import html
import math
import platform
import re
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


#: The units the report's tables show: (pattern of a CSV column name without its ``_err`` or
#: ``_std`` ending, unit, factor from SI, offset); the first match wins, and a column that
#: matches none is shown as written (SI or dimensionless).
DISPLAY_UNITS = (
    (r".*_per_s", "1/s", 1.0, 0.0),
    (r".*_m_s", "mm/s", 1e3, 0.0),
    (r".*v_fluct_[xyz]", "mm/s", 1e3, 0.0),
    (r".*temperature_K", "°C", 1.0, -273.15),
    (r"R_NW(_m2K_W)?", "m²K/W", 1.0, 0.0),
    (r"d?D_air(_m)?|.*_m", "µm", 1e6, 0.0),
    (r".*D_yy.*", "10⁻⁹ m²/s", 1e9, 0.0),
    (r"k_(eff|interior|network|voxel|first_.*)", "W/m/K", 1.0, 0.0),
    (r".*E_(trans|rot).*", "J", 1.0, 0.0),
    (r".*_s", "s", 1.0, 0.0),
)

#: The units of the MPR summary's values, given per row by its ``parameter``.
PARAMETER_UNITS = {"d_air": ("µm", 1e6), "k_eff": ("W/m/K", 1.0)}
PARAMETER_VALUES = ("mean", "std", "stderr_fit", "stderr_scatter", "stderr")

_ERROR = re.compile(r"_(err|std)$")
_UNIT_SUFFIX = re.compile(r"_(m_s|m2K_W|m|K)(?=(_err|_std)?$)")
_INTEGER = re.compile(r"[+-]?\d+")
_SUPERSCRIPT = str.maketrans("-0123456789", "⁻⁰¹²³⁴⁵⁶⁷⁸⁹")


def display_unit(column: str) -> tuple[str, float, float]:
    """(unit, factor, offset) that show the CSV ``column`` [SI] as the report does
    (:data:`DISPLAY_UNITS`); ("", 1, 0) for a column shown as written."""
    base = _ERROR.sub("", column)
    for pattern, unit, factor, offset in DISPLAY_UNITS:
        if re.fullmatch(pattern, base):
            # an error has the unit's scale, not its zero
            return unit, factor, offset if base == column else 0.0
    return "", 1.0, 0.0


def format_number(value: float, digits: int = 4) -> str:
    """``value`` to ``digits`` significant figures, positional from 10⁻³ to 10⁶ and as
    m×10ⁿ beyond; NaN as "—"."""
    if math.isnan(value):
        return "—"
    if math.isinf(value) or value == 0:
        return f"{value:g}".replace("inf", "∞")
    exponent = math.floor(math.log10(abs(value)))
    if -3 <= exponent < 6:
        return f"{value:.{max(digits - 1 - exponent, 0)}f}"
    mantissa = value / 10.0**exponent
    if round(abs(mantissa), digits - 1) >= 10:  # 9.9996 rounds up to the next exponent
        mantissa, exponent = mantissa / 10, exponent + 1
    return f"{mantissa:.{digits - 1}f}×10{str(exponent).translate(_SUPERSCRIPT)}"


def _cell(text: str, factor: float, offset: float, digits: int) -> str:
    if _INTEGER.fullmatch(text.strip()) and (factor, offset) == (1.0, 0.0):  # counts
        return f"<td class='num'>{text.strip()}</td>"
    try:
        value = float(text)
    except ValueError:
        return f"<td class='text'>{html.escape(text)}</td>"
    return f"<td class='num'>{format_number(value * factor + offset, digits)}</td>"


def _csv_table(path: Path, max_rows: int = 60) -> str:
    """The CSV file as an HTML table in display units (the unit under each header, the CSV's
    name on hover): values to 4 significant figures, errors (``_err``, ``_std``, ``std``,
    ``stderr*``) to 2; the MPR summary's values in the unit of each row's parameter."""
    import csv

    with path.open(newline="") as handle:
        rows = list(csv.reader(handle))
    if not rows:
        return "<p>(empty)</p>"
    names = rows[0]
    by_parameter = "parameter" in names
    units = [display_unit(c) if not (by_parameter and c in PARAMETER_VALUES)
             else ("", 1.0, 0.0) for c in names]
    digits = [2 if _ERROR.search(c) or c.startswith(("std", "stderr")) else 4 for c in names]
    head = []
    for c, (unit, _, _) in zip(names, units, strict=True):
        shown = _UNIT_SUFFIX.sub("", c) if unit else c
        head.append(f"<th title='{html.escape(c)}'>{html.escape(shown)}"
                    + (f"<br>({html.escape(unit)})" if unit else "") + "</th>")
        if by_parameter and c == "parameter":
            head.append("<th>unit</th>")
    body = []
    for row in rows[1:max_rows + 1]:
        parameter = row[names.index("parameter")] if by_parameter else None
        row_unit, row_factor = PARAMETER_UNITS.get(parameter, ("SI", 1.0))
        cells = []
        for c, text, (_, factor, offset), n in zip(names, row, units, digits, strict=True):
            if by_parameter and c in PARAMETER_VALUES:
                factor = row_factor
            cells.append(_cell(text, factor, offset, n))
            if by_parameter and c == "parameter":
                cells.append(f"<td class='text'>{html.escape(row_unit)}</td>")
        body.append("<tr>" + "".join(cells) + "</tr>")
    more = (f"<p>… {len(rows) - 1 - max_rows} more rows in the CSV.</p>"
            if len(rows) - 1 > max_rows else "")
    return f"<table class='data'><tr>{''.join(head)}</tr>{''.join(body)}</table>{more}"


STYLE = """body{font-family:sans-serif;max-width:1100px;margin:2em auto;color:#222}
table{border-collapse:collapse;font-size:12px;margin:0.5em 0}
td,th{border:1px solid #ccc;padding:2px 6px;text-align:right}
th{background:#f0f0f0}td.num{white-space:nowrap}td.text{text-align:left}
table.data th{font-weight:normal;vertical-align:bottom}.holds{color:#060;font-weight:bold}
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
