"""The study's tables (:mod:`granheat.study.tables`): their schemas, read and written
typed, and the condition key their rows are matched by."""

import math

import pytest

from granheat.errors import DataError
from granheat.study.tables import (
    DEM_SUMMARY,
    KEFF,
    MPR_ENTRIES,
    MPR_SUMMARY,
    TABLES,
    condition_key,
    read_table,
    temperature_key,
    typed_rows,
    velocity_key,
    write_table,
)


def test_a_condition_and_its_csv_text_read_back_have_one_key():
    """A temperature and velocity match their own CSV text read back and a value
    computed a float's rounding away (0.1 * 3 / 20 is 0.015000000000000003), and two
    conditions a millikelvin or a micrometre per second apart do not."""
    t, u = 273.15 + 300.0, 0.1 * 3 / 20
    assert condition_key(float(repr(t)), float(repr(u))) == condition_key(573.15, 0.015)
    assert condition_key(t, u) == (573.15, 0.015)
    assert condition_key(t + 1e-3, u) != condition_key(t, u)
    assert condition_key(t, u + 1e-6) != condition_key(t, u)
    assert velocity_key(u) == condition_key(t, u)[1]
    assert temperature_key(t) == condition_key(t, u)[0]
    assert temperature_key(t + 2e-4) == temperature_key(t)  # within the key's 1 mK
    assert math.isnan(velocity_key(math.nan))


def _keff_row(**changes):
    row = {"run": "hsp-40-70_0mm_s", "particles": "hsp-40-70", "U_target_m_s": 0.0,
           "sample": "near_wall", "frame": 2, "position": 0, "wall": 1,
           "size_Dp": "10x5.99x1.3", "temperature_K": 573.15, "k_eff": 0.3042193529028021,
           "n_particles": 69, "heat_balance_error": math.nan}
    return {**row, **changes}


def test_a_table_reads_back_the_typed_rows_it_wrote(tmp_path):
    """write_table then read_table gives the rows back with their types: floats (NaN
    included, written as ``nan``) with their shortest repr, ints, text, bools; a None is an
    empty cell and reads back as NaN in a float column. The file holds the schema's
    columns in order, whatever the order of a row's keys."""
    rows = [_keff_row(), _keff_row(wall=-1, size_Dp="4.8", k_eff=0.1 * 3, sample="bulk")]
    path = write_table(tmp_path, KEFF, [dict(reversed(list(r.items()))) for r in rows])
    assert path == tmp_path / "conduction" / "keff.csv"
    text = path.read_text()
    assert text.splitlines()[0] == ",".join(KEFF.names)
    assert "0.30000000000000004" in text and text.splitlines()[1].endswith(",69,nan")
    back = read_table(tmp_path, KEFF)
    assert [set(r) for r in back] == [set(KEFF.names)] * 2
    for got, want in zip(back, rows, strict=True):
        assert math.isnan(got.pop("heat_balance_error"))
        want = dict(want)
        del want["heat_balance_error"]
        assert got == want and type(got["frame"]) is int and type(got["k_eff"]) is float
    entries = [{"file": "a.csv", "material": "m", "temperature": 573.15, "velocity": 0.01,
                "replicate": 1, "synthetic": True}]
    write_table(tmp_path, MPR_ENTRIES, entries)
    assert read_table(tmp_path, MPR_ENTRIES) == entries
    write_table(tmp_path, DEM_SUMMARY, [{"particles": "p", "run": "r", "tau_s": None}])
    (row,) = read_table(tmp_path, DEM_SUMMARY)
    assert math.isnan(row["tau_s"]) and math.isnan(row["L_D_m"]) and row["notes"] == ""


def test_a_missing_table_is_empty_and_typed_rows_keep_what_is_typed(tmp_path):
    """A table a step did not write reads as no rows. Rows as their CSV text reads (the
    claims' rows made by hand) are typed by the schema, typed values are kept and a column
    the schema does not know stays as it is."""
    assert read_table(tmp_path, MPR_SUMMARY) == []
    (row,) = typed_rows(MPR_SUMMARY, [{"n": "3", "mean": "", "std": "nan", "stderr": 0.5,
                                       "fit": "individual", "extra": "1.5"}])
    assert row["n"] == 3 and math.isnan(row["mean"]) and math.isnan(row["std"])
    assert row["stderr"] == 0.5 and row["fit"] == "individual" and row["extra"] == "1.5"


def test_a_row_with_an_unknown_column_is_refused(tmp_path):
    """The writer and its schema must agree: a column the schema lacks is an error, and
    nothing is written."""
    with pytest.raises(ValueError, match=r"keff\.csv: row 2: column\(s\) k_bulk not in"):
        write_table(tmp_path, KEFF, [_keff_row(), _keff_row(k_bulk=0.4)])
    assert not (tmp_path / "conduction" / "keff.csv").exists()


@pytest.mark.parametrize("cell, column, words", [("0.3x", "k_eff", "a number"),
                                                 ("2.0", "frame", "an integer"),
                                                 ("", "wall", "an integer")])
def test_a_malformed_cell_is_reported_with_its_file_and_row(tmp_path, cell, column, words):
    """A cell that is not of its column's type is a DataError in one line naming the file,
    the row (the first data row is row 1) and the column; so is a row with another number
    of cells than the header."""
    path = write_table(tmp_path, KEFF, [_keff_row(), _keff_row()])
    lines = path.read_text().splitlines()
    cells = lines[2].split(",")
    cells[KEFF.names.index(column)] = cell
    path.write_text("\n".join(lines[:2] + [",".join(cells)]) + "\n")
    with pytest.raises(DataError) as err:
        read_table(tmp_path, KEFF)
    assert str(err.value) == f"{path}: row 2: column {column!r}: {cell!r} is not {words}"
    path.write_text("\n".join(lines[:2] + [lines[2] + ",1"]) + "\n")
    with pytest.raises(DataError, match=r"keff\.csv: row 2: 13 cells, its header has 12"):
        read_table(tmp_path, KEFF)


def test_every_table_has_its_own_path_and_the_campaign_summary_its_fields():
    """One schema per file; mpr/summary.csv, which the campaign writes, has the campaign's
    columns."""
    from granheat.mpr.campaign import SUMMARY_FIELDS

    assert all(path == t.path for path, t in TABLES.items())
    assert MPR_SUMMARY.names == SUMMARY_FIELDS
    assert all(len(set(t.names)) == len(t.names) for t in TABLES.values())
