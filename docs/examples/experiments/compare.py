"""Compare the first layers of DEM runs, each against the first: experiments E2 and E3.

    python docs/examples/experiments/compare.py SUMMARY.csv [SUMMARY.csv ...]

Reads the summaries `granheat analyze` writes (one row per run; the reference run is the
first row of the first file) and prints a Markdown table: for each quantity of the first
layer (0.25-0.75 D_p from the wall) its value ± standard error in every run, and for every
other run its difference from the reference in combined standard errors,
(x - x_ref) / sqrt(s^2 + s_ref^2). E_rot/E_trans_fluct is the ratio of the first layer's
mean rotational energy to its fluctuating translational energy in the x-y plane (Fig. S11),
its error propagated from the two (taken as independent).
"""

import csv
import math
import sys

#: (label, column, scale, unit) of the rows of the table
QUANTITIES = (("U", "U_m_s", 1e3, "mm/s"),
              ("φ", "first_layer_solid_fraction", 1.0, ""),
              ("coordination", "first_layer_coordination", 1.0, ""),
              ("P_center", "first_layer_P_center", 1.0, ""),
              ("v′_y", "first_layer_v_fluct_y", 1e3, "mm/s"),
              ("v′_x", "first_layer_v_fluct_x", 1e3, "mm/s"),
              ("E_rot", "first_layer_E_rot", 1e13, "1e-13 J"),
              ("E_trans_fluct_xy", "first_layer_E_trans_fluct_xy", 1e13, "1e-13 J"),
              ("E_rot/E_trans_fluct", None, 1.0, ""),
              ("D_yy (Eq. 4)", "first_layer_D_yy", 1e9, "1e-9 m²/s"),
              ("D_yy (MSD at D_p/U)", "first_layer_D_yy_msd", 1e9, "1e-9 m²/s"),
              ("L_D (Eq. 4)", "L_D_m", 1e6, "µm"),
              ("L_D (MSD)", "L_D_msd_m", 1e6, "µm"))


def rows_of(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def value(row, column):
    if column is None:
        rot, trans = value(row, "first_layer_E_rot"), value(row, "first_layer_E_trans_fluct_xy")
        ratio = rot[0] / trans[0]
        return ratio, ratio * math.hypot(rot[1] / rot[0], trans[1] / trans[0])
    err = row.get(column + "_err", "nan")
    return float(row[column]), float(err) if err else math.nan


def table(rows) -> str:
    head = "| quantity | " + " | ".join(r["run"] for r in rows) + " |"
    lines = [head, "|" + "---|" * (len(rows) + 1)]
    for label, column, scale, unit in QUANTITIES:
        ref = value(rows[0], column)
        cells = [f"{ref[0] * scale:.4g} ± {ref[1] * scale:.2g}"]
        for r in rows[1:]:
            x, e = value(r, column)
            z = (x - ref[0]) / math.hypot(e, ref[1])
            cells.append(f"{x * scale:.4g} ± {e * scale:.2g} ({z:+.1f} s.e.)")
        name = f"{label} [{unit}]" if unit else label
        lines.append(f"| {name} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


if __name__ == "__main__":
    print(table([row for path in sys.argv[1:] for row in rows_of(path)]))
