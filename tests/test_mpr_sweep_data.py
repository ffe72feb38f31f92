"""Sweep CSV reading: format, metadata, replicate combination and clear errors."""

import math

import numpy as np
import pytest

from granheat.errors import DataError, GranheatError
from granheat.mpr.sweep_data import (
    SweepData,
    SweepMetadata,
    read_sweep,
    sweep_to_csv,
    write_sweep,
)

GOOD = """# material = "hsp-40-70"
# temperature = "300 degC"
# velocity = "10 mm/s"
# replicate = 2
# date = 2021-03-04
frequency_Hz,amplitude_K,amplitude_std_K,phase_deg,phase_std_deg
0.1,5.0,0.05,-30.0,0.5
0.03,8.0,0.08,-10.0,0.5
1.0,1.5,0.02,-70.0,0.5
"""


def write(tmp_path, text, name="s.csv"):
    path = tmp_path / name
    path.write_text(text)
    return path


def test_reads_columns_metadata_units_and_sorts(tmp_path):
    d = read_sweep(write(tmp_path, GOOD))
    np.testing.assert_array_equal(d.frequency, [0.03, 0.1, 1.0])
    np.testing.assert_array_equal(d.amplitude, [8.0, 5.0, 1.5])
    np.testing.assert_allclose(d.phase, np.deg2rad([-10.0, -30.0, -70.0]))
    assert d.metadata.material == "hsp-40-70"
    assert d.metadata.temperature == pytest.approx(573.15)  # "300 degC" in K, exact offset
    assert d.metadata.velocity == pytest.approx(0.010)
    assert d.metadata.replicate == 2 and d.metadata.date == "2021-03-04"


def test_round_trip(tmp_path):
    d = read_sweep(write(tmp_path, GOOD))
    back = read_sweep(write_sweep(tmp_path / "back.csv", d))
    for name in ("frequency", "amplitude", "amplitude_std", "phase", "phase_std"):
        # written with 10 significant digits
        np.testing.assert_allclose(getattr(back, name), getattr(d, name), rtol=1e-9)
    assert back.metadata == d.metadata


def test_sidecar_metadata(tmp_path):
    write(tmp_path, "frequency_Hz,amplitude_K\n0.1,2\n1,1\n")
    (tmp_path / "s.toml").write_text('material = "cp-40-100"\ntemperature = 623.15\n')
    d = read_sweep(tmp_path / "s.csv")
    assert d.metadata.material == "cp-40-100" and d.metadata.temperature == 623.15
    assert d.amplitude_std is None and d.phase is None


def test_replicates_mean_and_standard_error(tmp_path):
    rows = [(0.1, 5.0), (0.1, 5.2), (0.1, 4.9), (1.0, 1.0), (1.0, 1.1)]
    text = "frequency_Hz,amplitude_K,phase_deg\n" + "".join(
        f"{f},{a},{-20 + i}\n" for i, (f, a) in enumerate(rows))
    d = read_sweep(write(tmp_path, text))
    np.testing.assert_array_equal(d.replicates, [3, 2])
    a = np.array([5.0, 5.2, 4.9])
    assert d.amplitude[0] == pytest.approx(a.mean())
    # standard error of the mean, computed independently
    assert d.amplitude_std[0] == pytest.approx(math.sqrt(((a - a.mean()) ** 2).sum() / 2 / 3))
    assert math.degrees(d.phase[0]) == pytest.approx(-19.0)
    kept = read_sweep(tmp_path / "s.csv", combine="keep")
    assert kept.n_points == 5 and kept.amplitude_std is None


def test_phases_are_averaged_across_the_branch_cut(tmp_path):
    text = "frequency_Hz,amplitude_K,phase_deg\n1,1,179\n1,1,-179\n"
    d = read_sweep(write(tmp_path, text))
    assert abs(math.degrees(d.phase[0])) == pytest.approx(180.0)


@pytest.mark.parametrize("body, words", [
    ("0.1,5\n0.2\n", "line 3: expected 2 values"),
    ("0.1,5\n-1,2\n", "line 3: frequency_Hz must be positive"),
    ("0.1,0\n", "line 2: amplitude_K must be positive"),
    ("0.1,nan\n", "line 2: amplitude_K is nan"),
    ("0.1,abc\n", "line 2: amplitude_K = 'abc' is not a number"),
])
def test_bad_rows_name_file_and_line(tmp_path, body, words):
    path = write(tmp_path, "frequency_Hz,amplitude_K\n" + body)
    with pytest.raises(DataError) as err:
        read_sweep(path)
    assert str(path) in str(err.value) and words in str(err.value)


def test_bad_columns_and_metadata(tmp_path):
    with pytest.raises(DataError, match="missing column 'amplitude_K'"):
        read_sweep(write(tmp_path, "frequency_Hz,phase_deg\n1,2\n"))
    with pytest.raises(DataError, match="column 'amp' .amplitude. has no unit"):
        read_sweep(write(tmp_path, "frequency_Hz,amp\n1,2\n"))
    with pytest.raises(DataError, match="unknown column 'foo'"):
        read_sweep(write(tmp_path, "frequency_Hz,amplitude_K,foo\n1,2,3\n"))
    with pytest.raises(Exception, match="unknown key"):
        read_sweep(write(tmp_path, "# colour = 'red'\nfrequency_Hz,amplitude_K\n1,2\n"))
    write(tmp_path, "# material = 'x'\nfrequency_Hz,amplitude_K\n1,2\n", "b.csv")
    (tmp_path / "b.toml").write_text("material = 'y'\n")
    with pytest.raises(DataError, match="both in the header block and in"):
        read_sweep(tmp_path / "b.csv")


def test_sweep_to_csv_omits_absent_columns():
    d = SweepData(np.array([1.0]), np.array([2.0]), metadata=SweepMetadata(material="m"))
    assert sweep_to_csv(d).splitlines() == ["frequency_Hz,amplitude_K", "1,2"]


def test_a_written_sweep_is_plain_csv_with_its_metadata_in_the_sidecar(tmp_path):
    """What write_sweep writes, a user reads with csv.DictReader or pandas.read_csv without
    options; its metadata are in s.csv.json and come back through read_sweep."""
    import csv
    import json

    d = read_sweep(write(tmp_path, GOOD))
    path = write_sweep(tmp_path / "out.csv", d)
    with path.open(newline="") as handle:
        rows = list(csv.DictReader(handle))
    assert list(rows[0]) == ["frequency_Hz", "amplitude_K", "amplitude_std_K", "phase_deg",
                             "phase_std_deg"]
    assert [float(r["frequency_Hz"]) for r in rows] == [0.03, 0.1, 1.0]
    assert float(rows[0]["phase_deg"]) == pytest.approx(-10.0, rel=1e-9)
    meta = json.loads((tmp_path / "out.csv.json").read_text())
    assert meta == {"format": "granheat-sweep", "material": "hsp-40-70",
                    "temperature": 573.15, "velocity": 0.01, "replicate": 2,
                    "date": "2021-03-04"}
    assert read_sweep(path).metadata == d.metadata
    pandas = pytest.importorskip("pandas")
    frame = pandas.read_csv(path)
    assert list(frame.columns) == list(rows[0]) and frame["amplitude_K"].tolist() == \
        [8.0, 5.0, 1.5]


def test_a_sweep_has_one_place_for_its_metadata(tmp_path):
    """Header block, DATA.toml (both written by hand) and the sidecar granheat writes: two
    of them are refused; a corrupt sidecar is one line naming it; a sweep whose sidecar is
    gone reads without metadata, and a campaign that needs its temperature says so."""
    from granheat.errors import ConfigError
    from granheat.mpr.campaign import dataset_case, read_manifest

    d = read_sweep(write(tmp_path, GOOD))
    path = write_sweep(tmp_path / "out.csv", d)
    (tmp_path / "out.toml").write_text("replicate = 3\n")
    with pytest.raises(DataError, match=r"out.csv: metadata both in .*out.toml and in "
                                        r".*out.csv.json; keep one"):
        read_sweep(path)
    (tmp_path / "out.toml").unlink()
    path.write_text("# replicate = 3\n" + path.read_text())
    with pytest.raises(DataError, match="both in the header block and in .*out.csv.json"):
        read_sweep(path)
    write_sweep(path, d)
    sidecar = tmp_path / "out.csv.json"
    for broken, message in [('{"format": "granheat-sweep", "temperature": -1}',
                             "out.csv.json: temperature"),
                            ('{"format": "granheat-sweep", "colour": 1}', "unknown key"),
                            ('{"material": "x"}', "out.csv.json: format None, expected "
                                                  "'granheat-sweep'"),
                            ("{", "out.csv.json: not valid JSON")]:
        sidecar.write_text(broken)
        with pytest.raises(GranheatError, match=message) as err:
            read_sweep(path)
        assert "\n" not in str(err.value)
    sidecar.unlink()
    assert read_sweep(path).metadata == SweepMetadata()
    manifest = tmp_path / "campaign.toml"
    manifest.write_text('[[dataset]]\nfile = "out.csv"\n')
    entry = read_manifest(manifest).datasets[0]
    with pytest.raises(ConfigError, match=r"out.csv: no case given and material, temperature, "
                                          r"velocity unknown .* \(out.csv.json, written"):
        dataset_case(entry, None)
