"""The study's tables: one schema per CSV file, and one key per condition to match rows.

Each CSV file the study writes has one schema here, a :class:`Table` (its path in the
study folder, its columns and their types; :data:`TABLES`): the steps write their rows with
:func:`write_table` and the steps and the claims read them back typed with
:func:`read_table`.

A condition of the study is a particle type at a temperature [K] and a bed velocity [m/s]
(a DEM case has a velocity only). The steps and the claims match rows of different tables
(the campaign's summary, fig4d.csv, readings.csv, mpr_view.csv, the study's own sweeps)
by condition; the numbers come from a float or from the text of a CSV cell read back, so
they are matched rounded: temperatures to :data:`TEMPERATURE_DECIMALS` decimals (1 mK),
velocities to :data:`VELOCITY_DECIMALS` (1 µm/s). That is finer than any step between two
conditions of a study and far coarser than a number's rounding error in a CSV written with
its shortest repr and read back.
"""

import csv
import io
import math
from dataclasses import dataclass
from pathlib import Path

from granheat.errors import DataError
from granheat.inputs import read_text
from granheat.micromechanics.pipeline import FIRST_LAYER_QUANTITIES
from granheat.outputs import csv_text, write_text

#: decimals of a temperature [K] in a condition key (1 mK)
TEMPERATURE_DECIMALS = 3
#: decimals of a velocity [m/s] in a condition key (1 µm/s)
VELOCITY_DECIMALS = 6


def temperature_key(temperature: float) -> float:
    """The temperature [K] of a condition as it is matched: rounded to
    :data:`TEMPERATURE_DECIMALS` decimals (NaN stays NaN)."""
    return round(float(temperature), TEMPERATURE_DECIMALS)


def velocity_key(velocity: float) -> float:
    """The velocity [m/s] of a condition as it is matched: rounded to
    :data:`VELOCITY_DECIMALS` decimals (NaN stays NaN)."""
    return round(float(velocity), VELOCITY_DECIMALS)


def condition_key(temperature: float, velocity: float) -> tuple[float, float]:
    """The (temperature [K], velocity [m/s]) of a condition as it is matched: rounded to
    :data:`TEMPERATURE_DECIMALS` and :data:`VELOCITY_DECIMALS` decimals (a key of a table's
    rows is ``(particles, *condition_key(T, U))``)."""
    return temperature_key(temperature), velocity_key(velocity)


# --------------------------------------------------------------------------- the tables


@dataclass(frozen=True)
class Table:
    """The schema of one of the study's CSV files.

    Parameters
    ----------
    path : str
        The file, relative to the study's output folder (``"conduction/keff.csv"``).
    columns : tuple of (str, type)
        Its columns in order, each with the type of its values: ``str``, ``float``, ``int``
        or ``bool``, as the file holds them (floats with their shortest repr, NaN as
        ``nan``; bools as ``True``/``False``).
    """

    path: str
    columns: tuple[tuple[str, type], ...]

    @property
    def names(self) -> tuple[str, ...]:
        """The column names, in order."""
        return tuple(name for name, _ in self.columns)


def _table(path: str, columns, text=(), integer=(), boolean=()) -> Table:
    """A :class:`Table` of ``columns`` (names; a string of names split at spaces), floats
    unless named in ``text``, ``integer`` or ``boolean`` (strings split likewise)."""
    def split(names):
        return tuple(names.split()) if isinstance(names, str) else tuple(names)

    columns, text, integer, boolean = map(split, (columns, text, integer, boolean))
    kinds = {**dict.fromkeys(text, str), **dict.fromkeys(integer, int),
             **dict.fromkeys(boolean, bool)}
    return Table(path, tuple((name, kinds.get(name, float)) for name in columns))


def _with_errors(names) -> tuple[str, ...]:
    """Each of ``names`` followed by its ``_err`` column."""
    return tuple(c for name in names for c in (name, f"{name}_err"))


#: The layer columns of micromechanics/layers.csv (each with ``_err``).
LAYER_COLUMNS = ("solid_fraction", "v_fluct_x", "v_fluct_y", "v_fluct_z", "D_yy",
                 "D_yy_isotropic", "P_center", "E_trans", "E_rot", "E_trans_fluct_xy",
                 "E_rot_fluct", "coordination", "particles_per_frame")
#: The first-layer quantities of micromechanics/summary.csv (``first_layer_NAME`` and its
#: ``_err``), as :meth:`granheat.micromechanics.RunAnalysis.summary` writes them.
FIRST_LAYER_COLUMNS = (*FIRST_LAYER_QUANTITIES, "D_yy_msd")

#: The head of a conduction sample's row: its run, the sample and where it was cut.
_SAMPLE = "run particles U_target_m_s sample frame position"
_SAMPLE_TEXT, _SAMPLE_INTEGER = "run particles sample size_Dp", "frame position wall"

#: mpr/summary.csv, written by ``granheat.mpr.campaign.write_outputs`` (its
#: ``SUMMARY_FIELDS``): the campaign's means over replicates.
MPR_SUMMARY = _table("mpr/summary.csv", "fit material temperature_K velocity_m_s parameter "
                     "mean std n stderr_fit stderr_scatter stderr",
                     text="fit material parameter", integer="n")
#: mpr/entries.csv: the sweeps of the campaign, one per file.
MPR_ENTRIES = _table("mpr/entries.csv", "file material temperature velocity replicate "
                     "synthetic", text="file material", integer="replicate",
                     boolean="synthetic")
#: fig1d.csv: the fitted k_eff and D_air of every condition.
FIG1D = _table("fig1d.csv", "particles temperature_K velocity_m_s k_eff_fit d_air_fit_m",
               text="particles")
#: figS9.csv: the sensitivities of Fig. S9.
FIGS9 = _table("figS9.csv", "particles temperature_K velocity_m_s frequency_Hz S_k_eff "
               "S_d_air", text="particles")
#: micromechanics/summary.csv: one row per DEM run (its ``notes`` say what is missing).
DEM_SUMMARY = _table(
    "micromechanics/summary.csv",
    ("particles", "U_target_m_s", "run", "U_m_s", "U_m_s_err", "D_p_m", "tau_s",
     *_with_errors(f"first_layer_{c}" for c in FIRST_LAYER_COLUMNS),
     *_with_errors(("L_D_m", "L_D_msd_m", "D_air_m", "coordination")), "notes"),
    text="particles run notes")
#: micromechanics/layers.csv: the layers of every layout of every DEM run.
LAYERS = _table("micromechanics/layers.csv",
                ("run", "particles", "U_target_m_s", "layout", "layer_lo_Dp", "layer_hi_Dp",
                 "y_Dp", *_with_errors(LAYER_COLUMNS)), text="run particles layout")
#: micromechanics/readings.csv: D_yy and L_D under every reading of Eq. 4.
READINGS = _table("micromechanics/readings.csv", "run particles U_target_m_s U_m_s "
                  "temperature solid_fraction_source nu D_yy D_yy_err L_D_m L_D_m_err",
                  text="run particles temperature solid_fraction_source")
#: conduction/keff.csv: k_eff of every sample at every temperature.
KEFF = _table("conduction/keff.csv", f"{_SAMPLE} wall size_Dp temperature_K k_eff "
              "n_particles heat_balance_error", text=_SAMPLE_TEXT,
              integer=f"{_SAMPLE_INTEGER} n_particles")
#: conduction/wall_resistance.csv: R_NW, D_air and the interior k of each wall.
WALL_RESISTANCE = _table("conduction/wall_resistance.csv", f"{_SAMPLE} size_Dp wall "
                         "temperature_K R_NW_m2K_W R_NW_err D_air_m D_air_err k_interior "
                         "k_interior_err k_first_1.3Dp n_interior", text=_SAMPLE_TEXT,
                         integer=f"{_SAMPLE_INTEGER} n_interior")
#: conduction/mpr_view.csv: the packings seen through the MPR model.
MPR_VIEW = _table("conduction/mpr_view.csv", f"{_SAMPLE} size_Dp wall temperature_K "
                  "seen_at_m_s D_air_m k_eff rms_misfit layers", text=_SAMPLE_TEXT,
                  integer=f"{_SAMPLE_INTEGER} layers")
#: conduction/voxel_check.csv: the network against the voxel solution.
VOXEL_CHECK = _table("conduction/voxel_check.csv", f"{_SAMPLE} wall k_s_over_k_g resolution "
                     "k_network k_voxel ratio", text=_SAMPLE_TEXT,
                     integer=f"{_SAMPLE_INTEGER} resolution")
#: fig3c.csv: k_eff of the DEM samples and the MPR fits against U.
FIG3C = _table("fig3c.csv", "particles source U_m_s k_eff k_eff_std", text="particles source")
#: keff_T.csv: the bed at rest against T.
KEFF_T = _table("keff_T.csv", "particles source temperature_K k_eff k_eff_std",
                text="particles source")
#: fig4d.csv: L_D against the measured D_air increment.
FIG4D = _table("fig4d.csv", ("particles", "U_m_s", *_with_errors(
    ("L_D_m", "L_D_msd_m", "dD_air_m", "dD_air_packing_m")), "notes"), text="particles notes")
#: wall_gap.csv: the air gap of the packings' wall resistance beside the MPR fits.
WALL_GAP = _table("wall_gap.csv", "particles source U_m_s D_air_m D_air_std",
                  text="particles source")
#: dem_run_times.csv: the wall time of every DEM case over all its sessions.
DEM_TIMES = _table("dem_run_times.csv", "case phase steps counted_steps wall_s steps_per_s "
                   "forked_from", text="case phase forked_from", integer="steps counted_steps")
#: claims.csv: every claim and its verdict.
CLAIMS = _table("claims.csv", "key claim found verdict source rule alternatives",
                text="key claim found verdict source rule alternatives")

#: Every table of the study, by its path.
TABLES = {t.path: t for t in (MPR_SUMMARY, MPR_ENTRIES, FIG1D, FIGS9, DEM_SUMMARY, LAYERS,
                              READINGS, KEFF, WALL_RESISTANCE, MPR_VIEW, VOXEL_CHECK, FIG3C,
                              KEFF_T, FIG4D, WALL_GAP, DEM_TIMES, CLAIMS)}


def _parse(text: str, kind: type):
    """The value of a cell's ``text`` as ``kind`` (ValueError where it is not one)."""
    if kind is str:
        return text
    if kind is float:
        return math.nan if text.strip() in ("", "nan") else float(text)
    if kind is int:
        return int(text)
    if text not in ("True", "False"):
        raise ValueError(f"{text!r} is not True or False")
    return text == "True"


_KIND_WORDS = {float: "a number", int: "an integer", bool: "True or False"}


def typed_rows(table: Table, rows, source=None) -> list[dict]:
    """``rows`` with each cell of a column of ``table`` as the column's type: text parsed
    as the file holds it (an empty cell or ``nan`` is NaN in a float column), a value of
    that type kept; other columns as they are.

    Parameters
    ----------
    table : Table
        The schema.
    rows : iterable of dict
        The rows, as :func:`read_table` gives them or as their CSV text reads.
    source : str or path-like, optional
        The file they come from, for the message (default: the table's path).

    Returns
    -------
    list of dict
        The typed rows (new dicts).

    Raises
    ------
    DataError
        A cell that is not of its column's type, naming the file, the row (the first data
        row is row 1) and the column.
    """
    kinds = dict(table.columns)
    out = []
    for i, row in enumerate(rows, start=1):
        typed = {}
        for name, value in row.items():
            kind = kinds.get(name)
            if kind is None or not isinstance(value, str) or kind is str:
                typed[name] = value
                continue
            try:
                typed[name] = _parse(value, kind)
            except ValueError:
                raise DataError(f"{source or table.path}: row {i}: column {name!r}: "
                                f"{value!r} is not {_KIND_WORDS[kind]}") from None
        out.append(typed)
    return out


def read_table(folder, table: Table) -> list[dict]:
    """The rows of ``table`` in the study folder ``folder``, with typed values.

    Parameters
    ----------
    folder : str or path-like
        The study's output folder.
    table : Table
        The table (one of :data:`TABLES`).

    Returns
    -------
    list of dict
        One dict per row, {column: value}, each value of its column's type (an empty cell
        or ``nan`` is NaN in a float column); a column the schema does not know (a table
        written by another version) stays text, and a column the file lacks is absent.
        An empty list where the file does not exist (a step that had nothing to write) or
        is empty.

    Raises
    ------
    DataError
        A file that cannot be read, or a cell not of its column's type (the message names
        the file and the row).
    """
    path = Path(folder) / table.path
    if not path.exists():
        return []
    try:
        lines = [cells for cells in csv.reader(io.StringIO(read_text(path), newline=""))
                 if cells]
    except csv.Error as exc:
        raise DataError(f"{path}: not a CSV table ({exc})") from exc
    if not lines:
        return []
    header, *body = lines
    for i, cells in enumerate(body, start=1):
        if len(cells) != len(header):
            raise DataError(f"{path}: row {i}: {len(cells)} cells, its header has "
                            f"{len(header)} columns")
    rows = [dict(zip(header, cells, strict=True)) for cells in body]
    return typed_rows(table, rows, path)


def write_table(folder, table: Table, rows) -> Path:
    """Write ``rows`` as ``table`` into the study folder ``folder``, atomically, with the
    schema's columns in order (a missing or None value is an empty cell).

    Parameters
    ----------
    folder : str or path-like
        The study's output folder; the table's own folder in it is made where missing.
    table : Table
        The table's schema (one of :data:`TABLES`), which names the file.
    rows : list of dict
        The rows, {column: value}.

    Returns
    -------
    pathlib.Path
        The file written.

    Raises
    ------
    ValueError
        A row with a column the schema does not have (a programming error: the writer and
        its schema disagree).
    """
    names = set(table.names)
    for i, row in enumerate(rows, start=1):
        unknown = [k for k in row if k not in names]
        if unknown:
            raise ValueError(f"{table.path}: row {i}: column(s) {', '.join(unknown)} not in "
                             f"the table's schema ({', '.join(table.names)})")
    return write_text(Path(folder) / table.path, csv_text(rows, table.names))
