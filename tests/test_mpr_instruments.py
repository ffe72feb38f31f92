"""Sweeps as instruments write them: headers with units, delimiters, decimal commas, column
maps, SR830/SR86x logs, LabOne CSV and HDF5, NI TDMS, and the detector calibration."""

import math

import numpy as np
import pytest

from granheat.errors import ConfigError, DataError
from granheat.mpr.calibration import DetectorCalibration
from granheat.mpr.sweep_data import read_sweep, split_header

F = np.array([0.03, 0.1, 0.5, 2.0])
A = np.array([2.5, 1.4, 0.61, 0.3])          # K
P = np.array([-0.4, -0.6, -0.75, -0.8])      # rad
CAL = DetectorCalibration(gain=250.0, offset=0.01, covariance=np.eye(2) * 1e-6,
                          residual_std=0.01, n_points=5, scaled=True)


def write(tmp_path, text, name="s.csv"):
    path = tmp_path / name
    path.write_text(text)
    return path


@pytest.mark.parametrize("header, name, unit", [
    ("Amplitude (mK)", "amplitude", "mK"), ("R [uV]", "r", "uV"), ("R [µV]", "r", "uV"),
    ("Phase (deg)", "phase", "deg"), ("theta (mrad)", "theta", "mrad"),
    ("Frequency (Hz)", "frequency", "Hz"), ("frequency_Hz", "frequency", "Hz"),
    ("θ", "theta", None), ("Ref Freq", "ref_freq", None),
])
def test_headers_split_into_name_and_unit(header, name, unit):
    assert split_header(header) == (name, unit)


def test_units_in_headers_are_converted_to_si(tmp_path):
    rows = "\n".join(f"{f * 1e-3},{a * 1e3},{math.degrees(p)},{1e3 * 0.01 * a}"
                     for f, a, p in zip(F, A, P, strict=True))
    d = read_sweep(write(tmp_path, "Frequency (kHz),Amplitude (mK),Phase (deg),"
                                   "amplitude std [mK]\n" + rows + "\n"))
    np.testing.assert_allclose(d.frequency, F)
    np.testing.assert_allclose(d.amplitude, A)
    np.testing.assert_allclose(d.phase, P)
    np.testing.assert_allclose(d.amplitude_std, 0.01 * A)


@pytest.mark.parametrize("delimiter", [";", "\t"])
def test_semicolon_and_tab_with_decimal_commas(tmp_path, delimiter):
    rows = "\n".join(delimiter.join(f"{v:.6f}".replace(".", ",") for v in (f, a, 1e3 * p))
                     for f, a, p in zip(F, A, P, strict=True))
    head = delimiter.join(["Frequency (Hz)", "Amplitude (K)", "theta (mrad)"])
    d = read_sweep(write(tmp_path, head + "\n" + rows + "\n"))
    np.testing.assert_allclose(d.frequency, F)
    np.testing.assert_allclose(d.amplitude, A)
    np.testing.assert_allclose(d.phase, P, atol=1e-6)


def test_column_map_on_the_command_line_and_in_the_metadata(tmp_path):
    rows = "\n".join(f"{f},{a},{p},7" for f, a, p in zip(F, A, P, strict=True))
    path = write(tmp_path, "nu,Signal,ph,counter\n" + rows + "\n")
    with pytest.raises(DataError, match="unknown column 'nu'"):
        read_sweep(path)
    d = read_sweep(path, columns="frequency=nu [Hz],amplitude=Signal (K),phase=ph [rad]")
    np.testing.assert_allclose(d.amplitude, A)
    np.testing.assert_allclose(d.phase, P)
    (tmp_path / "s.toml").write_text('material = "m"\n[columns]\nfrequency = "nu (Hz)"\n'
                                     'amplitude = "Signal (K)"\n')
    d = read_sweep(path)
    assert d.metadata.material == "m" and d.phase is None
    np.testing.assert_allclose(d.frequency, F)
    with pytest.raises(ConfigError, match="unknown quantity 'amp'"):
        read_sweep(path, columns="amp=Signal")
    with pytest.raises(DataError, match="no column 'S' for amplitude"):
        read_sweep(path, columns="amplitude=S")
    d = read_sweep(path, columns="amplitude=Signal (mK)")  # the command line wins
    np.testing.assert_allclose(d.amplitude, 1e-3 * A)
    other = write(tmp_path, "nu (Hz),Signal (K)\n1,2\n2,1\n", "o.csv")
    with pytest.raises(DataError, match="column 'Signal .K.' is in K, the map says mK"):
        read_sweep(other, columns="frequency=nu,amplitude=Signal (mK)")


def sr830_log():
    """An SR830 log as recorded with SNAP?1,2,3,4,9 (X, Y, R [V rms], theta [deg], reference
    frequency [Hz]; SR830 manual, SNAP? and OUTP?): one row per frequency."""
    v = (A - CAL.offset) / CAL.gain
    rows = [f"{x:.9g},{y:.9g},{r:.9g},{math.degrees(p):.9g},{f}" for x, y, r, p, f in
            zip(v * np.cos(P), v * np.sin(P), v, P, F, strict=True)]
    return "X,Y,R,θ,F\n" + "\n".join(rows) + "\n"


def test_sr830_log_needs_and_takes_the_detector_calibration(tmp_path):
    path = write(tmp_path, sr830_log())
    with pytest.raises(DataError, match="amplitude in volts.*--detector-calibration"):
        read_sweep(path)
    d = read_sweep(path, detector_calibration=CAL)
    np.testing.assert_allclose(d.amplitude, A)
    np.testing.assert_allclose(d.phase, P, atol=1e-8)
    np.testing.assert_allclose(d.frequency, F)


def test_sr86x_x_and_y_only_give_r_and_theta(tmp_path):
    v = (A - CAL.offset) / CAL.gain
    rows = "\n".join(f"{f};{x:.9g};{y:.9g}".replace(".", ",") for f, x, y in
                     zip(F, v * np.cos(P), v * np.sin(P), strict=True))
    d = read_sweep(write(tmp_path, "Freq (Hz);X (V);Y (V)\n" + rows + "\n"),
                   detector_calibration=CAL)
    np.testing.assert_allclose(d.amplitude, A)
    np.testing.assert_allclose(d.phase, P, atol=1e-7)


def labone_csv():
    """A LabOne Sweeper CSV export: semicolons, the header ``chunk;timestamp;size;...``, the
    fields in SI (frequency Hz, r and x, y V rms, phase rad) and two chunks (two sweeps)."""
    v = (A - CAL.offset) / CAL.gain
    head = "chunk;timestamp;size;grid;bandwidth;frequency;r;rstddev;phase;phasestddev;x;y"
    rows = []
    for chunk in (0, 1):
        for i, f in enumerate(F):
            rows.append(";".join(str(c) for c in (
                chunk, 123456789 + i, len(F), i, 0.1, f, v[i] * (1 + 0.002 * (-1) ** chunk),
                1e-4 * v[i], P[i], 1e-3, v[i] * math.cos(P[i]), v[i] * math.sin(P[i]))))
    return head + "\n" + "\n".join(rows) + "\n"


def test_labone_csv_chunks_are_replicates(tmp_path):
    path = write(tmp_path, labone_csv())
    d = read_sweep(path, detector_calibration=CAL)
    assert list(d.replicates) == [2] * len(F)
    np.testing.assert_allclose(d.amplitude, A, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(d.phase, P)
    keep = read_sweep(path, combine="keep", detector_calibration=CAL)
    assert keep.n_points == 2 * len(F)
    # the standard deviations in V go through the gain: 1e-4 of the reading
    np.testing.assert_allclose(keep.amplitude_std, np.repeat(1e-4 * (A - CAL.offset), 2),
                               rtol=3e-3)


def test_labone_hdf5(tmp_path):
    h5py = pytest.importorskip("h5py")
    v = (A - CAL.offset) / CAL.gain
    path = tmp_path / "sweep.h5"
    with h5py.File(path, "w") as h:
        g = h.create_group("000/dev1234/demods/0/sample")
        for name, values in {"frequency": F, "r": v, "phase": P, "grid": np.arange(4.0),
                             "timestamp": np.arange(4.0)}.items():
            g[name] = values
    d = read_sweep(path, detector_calibration=CAL)
    np.testing.assert_allclose(d.amplitude, A)
    np.testing.assert_allclose(d.phase, P)
    with h5py.File(path, "a") as h:
        h["000/dev1234/demods/1/sample/frequency"] = F
        h["000/dev1234/demods/1/sample/r"] = v
    with pytest.raises(DataError, match="2 sweeps"):
        read_sweep(path, detector_calibration=CAL)


def test_ni_tdms_groups_channels_and_unit_strings(tmp_path):
    nptdms = pytest.importorskip("nptdms")
    path = tmp_path / "sweep.tdms"
    channels = [nptdms.ChannelObject("Sweep", "Frequency", F, {"unit_string": "Hz"}),
                nptdms.ChannelObject("Sweep", "Amplitude", A * 1e3, {"unit_string": "mK"}),
                nptdms.ChannelObject("Sweep", "Phase (deg)", np.degrees(P))]
    with nptdms.TdmsWriter(path) as writer:
        writer.write_segment([nptdms.RootObject(), nptdms.GroupObject("Sweep"), *channels])
    d = read_sweep(path)
    np.testing.assert_allclose(d.frequency, F)
    np.testing.assert_allclose(d.amplitude, A)
    np.testing.assert_allclose(d.phase, P)
    bad = tmp_path / "bad.tdms"
    bad.write_bytes(b"not a tdms file at all")
    with pytest.raises(DataError, match="bad.tdms: not a TDMS file"):
        read_sweep(bad)


@pytest.mark.parametrize("text, words", [
    ("Frequency (Hz),Amplitude\n1,2\n", "column 'Amplitude' (amplitude) has no unit"),
    ("Frequency (Hz),Amplitude (Pa)\n1,2\n", "unit 'Pa' is neither a temperature nor"),
    ("Frequency (m),Amplitude (K)\n1,2\n", "unit 'm' is not a Hz unit"),
    ("Frequency (Hz);Amplitude (K)\n1;2\n2;x\n", "line 3: Amplitude (K) = 'x' is not a number"),
    ("Frequency (Hz);Amplitude (K)\n1;2\n-2;1\n", "line 3: Frequency (Hz) must be positive"),
    ("Freq (Hz),R (V)\n1,2\n", "in volts"),
    ("Frequency (Hz),Amplitude (K),Phase\n1,2,3\n", "column 'Phase' (phase) has no unit"),
])
def test_bad_instrument_files_name_file_row_and_column(tmp_path, text, words):
    path = write(tmp_path, text)
    with pytest.raises(DataError) as err:
        read_sweep(path)
    assert str(path) in str(err.value) and words in str(err.value)
    assert "\n" not in str(err.value)


def test_calibration_refused_for_kelvin_amplitudes(tmp_path):
    path = write(tmp_path, "Frequency (Hz),Amplitude (K)\n1,2\n2,1\n")
    with pytest.raises(DataError, match="already a temperature"):
        read_sweep(path, detector_calibration=CAL)
