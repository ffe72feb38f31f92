"""Physical bounds on every value read, counts checked first (issue 23, class 5).

A value outside its bound is one ConfigError naming the file and key, at reading; the table
in docs/bounds.md is the code's; counts and ranks are usage errors before anything exists.
"""

import re
from pathlib import Path

import pytest

from granheat import bounds
from granheat.dem.recipe import load_recipe, recipe_from_dict
from granheat.errors import ConfigError
from granheat.materials import read_material

DOCS = Path(__file__).resolve().parents[1] / "docs" / "bounds.md"


def _number(text):
    try:
        return float(text)
    except ValueError:
        return None


def _rows(text, low):
    """The rows of the markdown tables in ``text`` whose cell ``low`` is a number."""
    rows = []
    for line in text.splitlines():
        cells = [c.strip().strip("`") for c in line.strip().strip("|").split("|")]
        if line.startswith("|") and len(cells) > low + 1 and _number(cells[low]) is not None:
            rows.append(cells)
    return rows


def test_the_docs_table_is_the_code():
    text = DOCS.read_text()
    by_unit = {cells[1]: (float(cells[2]), float(cells[3]), cells[0])
               for cells in _rows(text.split("## Narrower")[0], 2)}
    assert by_unit == {u: (b.low, b.high, b.what) for u, b in bounds.BY_UNIT.items()}
    named = {cells[0]: (cells[2], float(cells[3]), float(cells[4]), cells[1])
             for cells in _rows(text.split("## Narrower")[1].split("## Counts")[0], 3)}
    assert named == {n: (b.unit, b.low, b.high, b.what) for n, b in bounds.NAMED.items()}


def _recipe(**particles):
    return {"kind": "bed", "particles": particles}


@pytest.mark.parametrize("data, key", [
    (_recipe(youngs_modulus=1e300), "particles.youngs_modulus"),
    (_recipe(youngs_modulus="1e300 Pa"), "particles.youngs_modulus"),
    (_recipe(youngs_modulus=10.0), "particles.youngs_modulus"),
    (_recipe(diameter=1e300), "particles.diameter"),
    (_recipe(diameter="1 m"), "particles.diameter"),
    (_recipe(density=1e300), "particles.density"),
    (_recipe(size_class=[{"diameter": 1e300, "fraction": 1}]), "size_class[0].diameter"),
    ({"kind": "bed", "wall": {"youngs_modulus": 1e300}}, "wall.youngs_modulus"),
    ({"kind": "bed", "sampling": {"block_time": 1e300}}, "sampling.block_time"),
    ({"kind": "bed", "sampling": {"interval": 1e300}}, "sampling.interval"),
    ({"kind": "bed", "sampling": {"max_transient_time": "1e9 s"}}, "sampling.max_transient_time"),
    ({"kind": "bed", "sampling": {"checkpoint_frames": 10 ** 9}}, "sampling.checkpoint_frames"),
    (_recipe(size_class=[]), "particles.size_class"),
])
def test_absurd_recipe_values_are_refused_at_reading_naming_the_key(data, key):
    with pytest.raises(ConfigError) as exc:
        recipe_from_dict(data, "r")
    message = str(exc.value)
    assert key in message and len(message.splitlines()) == 1
    assert "size class" in message or "bounds" in message or "integer" in message


def test_a_density_with_a_unit_string_is_read(tmp_path):
    path = tmp_path / "r.toml"
    path.write_text('kind = "bed"\n[particles]\ndensity = "3480 kg/m^3"\n'
                    'youngs_modulus = "70 GPa"\n')
    recipe = load_recipe(path)
    assert recipe.particles.density == pytest.approx(3480.0)
    assert recipe.particles.youngs_modulus == pytest.approx(7e10)


MATERIAL = """[material]
name = "m"
kind = "particles"
source = "test"

[properties.density]
unit = "{unit}"
value = {value}
"""


@pytest.mark.parametrize("unit, value, hint", [
    ("parsec", 3480, "a unit of kg/m3"), ("kg/m3", 1e300, "bounds"),
    ("kg/m3", -5, "must be > 0"), ("no such unit", 1, "a unit of kg/m3"),
])
def test_a_material_property_in_a_wrong_unit_or_absurd_is_refused(tmp_path, unit, value, hint):
    path = tmp_path / "m.toml"
    path.write_text(MATERIAL.format(unit=unit, value=value))
    with pytest.raises(ConfigError) as exc:
        read_material(path)
    assert "properties.density" in str(exc.value) and hint in str(exc.value)


def test_a_material_property_in_another_unit_is_stored_in_si(tmp_path):
    path = tmp_path / "m.toml"
    path.write_text(MATERIAL.format(unit="g/cm^3", value=3.48))
    prop = read_material(path).properties["density"]
    assert prop.unit == "kg/m3" and prop.at() == pytest.approx(3480.0)


def test_case_and_design_values_are_bounded(tmp_path):
    from granheat.mpr.case import case_to_toml, read_case
    from granheat.mpr.presets import paper_case

    text = case_to_toml(paper_case("hsp-40-70", 573.15, 0.010))
    assert re.search(r"^heat_flux = ", text, re.M)
    path = tmp_path / "case.toml"
    path.write_text(re.sub(r"^heat_flux = .*$", "heat_flux = 1e300", text, count=1, flags=re.M))
    with pytest.raises(ConfigError, match=r"source\.heat_flux: .*bounds"):
        read_case(path)


BAD_COUNTS = [
    ["reproduce", "--preset", "quick", "--out", "{t}/o", "--np", "0"],
    ["reproduce", "--preset", "quick", "--out", "{t}/o", "--np", "100000"],
    ["reproduce", "--preset", "quick", "--out", "{t}/o", "--workers", "0"],
    ["dem", "run", "demo", "--out", "{t}/o", "--np", "-2"],
    ["keff", "{t}/bed.npz", "--model", "voxel", "--resolution", "1", "--table", "{t}/o.csv"],
    ["mpr", "sensitivity", "{t}/case.toml", "--design", "-1", "--out", "{t}/o.csv"],
    ["mpr", "fit", "{t}/case.toml", "{t}/sweep.csv", "--max-nfev", "0", "--out", "{t}/o.json"],
    ["hx", "rate", "{t}/design.toml", "--points", "2", "--out", "{t}/o.json"],
]


@pytest.fixture()
def files(tmp_path):
    import numpy as np

    from granheat.mpr.case import case_to_toml
    from granheat.mpr.fit import model_phasor
    from granheat.mpr.presets import paper_case
    from granheat.mpr.sweep_data import sweep_from_phasor, write_sweep
    from granheat.packing import write_packing
    from granheat.testing import simple_cubic

    case = paper_case("hsp-40-70", 573.15, 0.010)
    (tmp_path / "case.toml").write_text(case_to_toml(case))
    f = (0.1, 0.3, 1.0, 3.0)
    theta = model_phasor(case, f, 1e-6)
    write_sweep(tmp_path / "sweep.csv", sweep_from_phasor(f, np.abs(theta),
                                                          amplitude_std=0.01 * np.abs(theta)))
    write_packing(tmp_path / "bed.npz", simple_cubic(3, 1e-3, 1e-5, wall_axis=1))
    (tmp_path / "design.toml").write_text(
        (DOCS.parent / "examples" / "hx" / "tube_heat_flux.toml").read_text())
    return tmp_path


@pytest.mark.parametrize("argv", BAD_COUNTS, ids=lambda a: " ".join(a[:2] + a[-2:]))
def test_counts_and_ranks_are_usage_errors_before_anything_is_created(cli, files, argv):
    tmp_path = files
    before = sorted(tmp_path.iterdir())
    code, _, err = cli(*[a.format(t=tmp_path) for a in argv])
    assert code == 2 and len(err.strip().splitlines()) == 1 and "Traceback" not in err
    assert sorted(tmp_path.iterdir()) == before


SWEEP = "frequency_Hz,amplitude_K,amplitude_std_K,phase_deg\n0.1,{a},0.1,{p}\n1,2.0,0.02,-40\n"
PAIRS = "detector_V_rms,pyrometer_K\n{v},10\n0.2,{k}\n0.3,30.5\n"
RECORD = "# frequency_Hz = {f}\ntime_s,detector_V\n0,0\n0.5,{v}\n1,0\n1.5,-0.1\n2,0\n"


@pytest.mark.parametrize("name, text, where", [
    ("sweep.csv", SWEEP.format(a="1e300", p=-10), "amplitude_K"),
    ("sweep.csv", SWEEP.format(a=5, p=-1e300), "phase_deg"),
    ("sweep.csv", SWEEP.replace("0.1,{a}", "1e300,{a}").format(a=5, p=-10), "frequency_Hz"),
    ("pairs.csv", PAIRS.format(v="1e300", k=20), "detector_V_rms"),
    ("pairs.csv", PAIRS.format(v=0.1, k="1e300"), "pyrometer_K"),
    ("record.csv", RECORD.format(f=1, v="1e300"), "detector_V"),
    ("record.csv", RECORD.format(f="1e300", v=0.1), "frequency_Hz"),
    ("record.csv", RECORD.format(f="true", v=0.1), "frequency_Hz"),
])
def test_absurd_numbers_in_data_files_are_refused_naming_the_column(tmp_path, cli, name,
                                                                    text, where):
    """A sweep's, detector pairs' or lock-in record's numbers have bounds too: an amplitude
    of 1e300 K gave NaN fits and warnings, a voltage of 1e300 an OverflowError in lockin, a
    pyrometer reading of 1e300 K an infinite residual with exit 0."""
    from granheat.errors import DataError
    from granheat.mpr.calibration import read_detector_pairs
    from granheat.mpr.case import case_to_toml
    from granheat.mpr.lockin import read_time_series
    from granheat.mpr.presets import paper_case
    from granheat.mpr.sweep_data import read_sweep

    (tmp_path / "case.toml").write_text(case_to_toml(paper_case("hsp-40-70", 573.15, 0.0)))
    path = tmp_path / name
    path.write_text(text)
    before = sorted(tmp_path.iterdir())
    reader = {"sweep.csv": read_sweep, "pairs.csv": read_detector_pairs,
              "record.csv": read_time_series}[name]
    with pytest.raises(DataError) as exc:
        reader(path)
    assert str(path) in str(exc.value) and where in str(exc.value)
    argv = {"sweep.csv": ["mpr", "fit", path, "--case", tmp_path / "case.toml"],
            "pairs.csv": ["mpr", "calibrate-detector", path],
            "record.csv": ["mpr", "lockin", path, "--out", tmp_path / "o.csv"]}[name]
    code, _, err = cli(*argv)
    assert code == 2 and len(err.strip().splitlines()) == 1 and where in err
    assert sorted(tmp_path.iterdir()) == before


@pytest.mark.parametrize("seed", ["1e300", str(2 ** 40), "-1"])
def test_a_study_seed_is_an_integer_in_range(tmp_path, seed):
    """A study's mpr.seed of 1e300 was taken (as a 301-digit integer); found by
    tests/test_reliability_properties.py."""
    from granheat.study.config import read_study

    text = (DOCS.parent / "examples" / "study" / "hsp-quick.toml").read_text()
    path = tmp_path / "study.toml"
    path.write_text(text.replace("seed = 20240101", f"seed = {seed}"))
    with pytest.raises(ConfigError, match="mpr.seed: expected an integer"):
        read_study(path)
