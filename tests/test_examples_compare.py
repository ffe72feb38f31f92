"""docs/examples/experiments/compare.py: the differences in combined standard errors."""

import math
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parents[1] / "docs" / "examples" / "experiments"))
import compare  # noqa: E402


def _row(run, scale):
    row = {"run": run}
    for _, column, _, _ in compare.QUANTITIES:
        if column is not None:
            row[column], row[column + "_err"] = str(2.0 * scale), "0.3"
    row["first_layer_E_rot"], row["first_layer_E_rot_err"] = str(3.0 * scale), "0.3"
    row["first_layer_E_trans_fluct_xy"], row["first_layer_E_trans_fluct_xy_err"] = "4", "0.4"
    return row


def test_difference_is_in_combined_standard_errors(tmp_path):
    # every column 2 -> 2.6 with errors 0.3 each: (2.6 - 2) / (0.3 sqrt 2) = +1.4 s.e.;
    # E_rot/E_trans 0.75 -> 0.975 with errors 0.75 hypot(0.1, 0.1) and 0.975 hypot(0.3/3.9,
    # 0.1), computed here by hand
    path = tmp_path / "s.csv"
    rows = [_row("ref", 1.0), _row("other", 1.3)]
    cols = list(rows[0])
    path.write_text(",".join(cols) + "\n"  # plain CSV, as granheat analyze writes it
                    + "\n".join(",".join(r[c] for c in cols) for r in rows) + "\n")
    lines = {s.split(" | ")[0][2:]: s for s in
             compare.table(compare.rows_of(path)).splitlines()[2:]}
    assert len(lines) == len(compare.QUANTITIES)
    energies = ("E_rot [1e-13 J]", "E_trans_fluct_xy [1e-13 J]", "E_rot/E_trans_fluct")
    assert all("(+1.4 s.e.)" in s for k, s in lines.items() if k not in energies)
    # E_rot 3 -> 3.9 with 0.3 each: +2.1; E_trans 4 -> 4: +0.0
    assert "(+2.1 s.e.)" in lines[energies[0]] and "(+0.0 s.e.)" in lines[energies[1]]
    e0 = 0.75 * math.hypot(0.1, 0.1)
    e1 = 0.975 * math.hypot(0.3 / 3.9, 0.1)
    z = (0.975 - 0.75) / math.hypot(e0, e1)
    assert f"({z:+.1f} s.e.)" in lines[energies[2]] and "0.75 ± 0.11" in lines[energies[2]]
