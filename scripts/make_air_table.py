"""Write src/granheat/materials/data/air-1atm.csv: CoolProp's air at 101 325 Pa, 200-2000 K
every 1 K (conductivity, density, specific heats, viscosity), which
:mod:`granheat.materials.air` interpolates at one atmosphere instead of importing CoolProp
(its import costs about 1.3 s of CPU). Run it again after a CoolProp upgrade;
tests/test_materials.py checks the table against CoolProp.

    python scripts/make_air_table.py
"""

from pathlib import Path

import numpy as np
from CoolProp.CoolProp import PropsSI, get_global_param_string

ATMOSPHERE = 101325.0
TABLE = Path(__file__).resolve().parents[1] / "src/granheat/materials/data/air-1atm.csv"
COLUMNS = (("conductivity_W_m_K", "L"), ("density_kg_m3", "D"),
           ("specific_heat_J_kg_K", "C"), ("cv_J_kg_K", "O"), ("viscosity_Pa_s", "V"))


def main() -> None:
    t = np.arange(200.0, 2001.0, 1.0)
    rows = [[f"{x:.1f}"] + [f"{PropsSI(key, 'T', x, 'P', ATMOSPHERE, 'Air'):.16e}"
                            for _, key in COLUMNS] for x in t]
    header = ",".join(["temperature_K"] + [name for name, _ in COLUMNS])
    TABLE.write_text("\n".join([header] + [",".join(r) for r in rows]) + "\n")
    print(f"wrote {TABLE} ({len(rows)} rows, CoolProp {get_global_param_string('version')})")


if __name__ == "__main__":
    main()
