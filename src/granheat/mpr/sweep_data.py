"""Measured MPR frequency sweeps: the file formats, their metadata, and replicate combination.

A sweep file holds one row per measurement::

    # material = "hsp-40-70"
    # temperature = "300 degC"
    # velocity = "10 mm/s"
    # replicate = 1
    frequency_Hz,amplitude_K,amplitude_std_K,phase_deg,phase_std_deg
    0.03,1.234,0.012,-52.1,0.4

``frequency_Hz`` and ``amplitude_K`` (|theta_s|, the amplitude of the surface-temperature
oscillation, as in Fig. 1d of the paper) are required (or their equivalents below);
``amplitude_std_K``, ``phase_deg`` and ``phase_std_deg`` are optional. The phase is that of
the phasor theta_s in the e^{i omega t} convention (a lag is negative). A sweep written by
hand gives its metadata in the ``#`` header block (TOML, one key per line) or in a TOML file
of the same stem (``DATA.toml`` beside ``DATA.csv``); :func:`~granheat.mpr.write_sweep` writes
plain CSV and the metadata in the JSON sidecar ``DATA.csv.json``
(:func:`granheat.outputs.write_csv`). A sweep has at most one of the three. Rows at one
frequency are replicates (Fig. 1d's error bars are their standard deviations);
:func:`~granheat.mpr.read_sweep` combines them into their mean and the standard error of the
mean, or keeps them, by option. Inside, phases are in radians and everything is SI.

The same reader takes instrument files (docs/mpr-inverse.md, "Instrument files"): headers
with units (``Amplitude (mK)``, ``R [uV]``), comma, semicolon or tab delimiters with decimal
commas, a column map (``columns``), SRS SR830/SR86x logs (X, Y, R, theta, F), Zurich
Instruments LabOne CSV and HDF5 and NI TDMS (:mod:`granheat.mpr.instruments`); amplitudes in
volts go through a detector calibration.
"""

import csv
import math
import re
import tomllib
from collections.abc import Callable
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np

from granheat.bounds import BY_UNIT, PHASE, TEMPERATURE_AMPLITUDE, TEMPERATURE_STD
from granheat.errors import ConfigError, DataError
from granheat.inputs import read_sidecar, read_text
from granheat.outputs import sidecar_path, write_csv
from granheat.tomlconfig import Table
from granheat.units import exact_factor, to_si

REQUIRED = ("frequency_Hz", "amplitude_K")
OPTIONAL = ("amplitude_std_K", "phase_deg", "phase_std_deg")
COMBINE = ("mean", "keep")
#: the ``format`` of the metadata sidecar :func:`~granheat.mpr.write_sweep` writes
SIDECAR_FORMAT = "granheat-sweep"


@dataclass(frozen=True)
class SweepMetadata:
    """What a sweep was measured on.

    Parameters
    ----------
    material : str, optional
        Name of the particles' material.
    temperature : float, optional
        Bed temperature [K].
    velocity : float, optional
        Bed velocity [m/s].
    replicate : int, optional
        Replicate number.
    date : str, optional
        Date, free text.
    notes : str, optional
        Notes, free text.
    """

    material: str | None = None
    temperature: float | None = None
    velocity: float | None = None
    replicate: int | None = None
    date: str | None = None
    notes: str | None = None

    def as_dict(self) -> dict:
        """The fields that are given, {name: value}."""
        return {k: v for k, v in self.__dict__.items() if v is not None}


@dataclass(frozen=True, eq=False)
class SweepData:
    """A frequency sweep.

    Parameters
    ----------
    frequency : numpy.ndarray
        Modulation frequencies [Hz].
    amplitude : numpy.ndarray
        Amplitudes |theta_s| [K].
    amplitude_std : numpy.ndarray, optional
        Their standard deviations [K].
    phase : numpy.ndarray, optional
        Phases [rad].
    phase_std : numpy.ndarray, optional
        Their standard deviations [rad].
    replicates : numpy.ndarray, optional
        Number of rows combined into each point [-].
    metadata : SweepMetadata, optional
        What the sweep was measured on.
    source : str, optional
        The file it was read from.

    Raises
    ------
    DataError
        If an array's length differs from that of ``frequency``.
    """

    frequency: np.ndarray
    amplitude: np.ndarray
    amplitude_std: np.ndarray | None = None
    phase: np.ndarray | None = None
    phase_std: np.ndarray | None = None
    replicates: np.ndarray | None = None
    metadata: SweepMetadata = field(default_factory=SweepMetadata)
    source: str = "<sweep>"

    def __post_init__(self):
        n = len(self.frequency)
        for name in ("amplitude", "amplitude_std", "phase", "phase_std", "replicates"):
            value = getattr(self, name)
            if value is not None and len(value) != n:
                raise DataError(f"{self.source}: {name} has {len(value)} values for "
                                f"{n} frequencies")

    @property
    def n_points(self) -> int:
        return len(self.frequency)

    @property
    def has_phase(self) -> bool:
        return self.phase is not None

    def select(self, mask) -> "SweepData":
        """The sweep restricted to the rows where ``mask`` is true.

        Parameters
        ----------
        mask : array_like of bool
            One value per point.

        Returns
        -------
        SweepData
            The selected points with the same metadata.
        """
        mask = np.asarray(mask)

        def take(a):
            return None if a is None else np.asarray(a)[mask]

        return replace(self, frequency=self.frequency[mask], amplitude=self.amplitude[mask],
                       amplitude_std=take(self.amplitude_std), phase=take(self.phase),
                       phase_std=take(self.phase_std), replicates=take(self.replicates))


def sweep_from_phasor(frequency, phasor, *, amplitude_std=None, phase_std=None,
                      metadata: SweepMetadata | None = None, source="<synthetic>") -> SweepData:
    """A sweep from model phasors (for synthetic data).

    Parameters
    ----------
    frequency : array_like
        Modulation frequencies [Hz].
    phasor : array_like
        Complex theta_s at each frequency [K].
    amplitude_std : float or array_like, optional
        Standard deviation of the amplitudes [K], attached as given.
    phase_std : float or array_like, optional
        Standard deviation of the phases [rad], attached as given.
    metadata : SweepMetadata, optional
        What the sweep stands for.
    source : str, optional
        The name an error message gives the sweep.

    Returns
    -------
    SweepData
        Amplitudes |theta_s| and phases of ``phasor``.
    """
    phasor = np.asarray(phasor, dtype=complex)

    def arr(x):
        return None if x is None else np.broadcast_to(np.asarray(x, float), phasor.shape).copy()

    return SweepData(np.asarray(frequency, float), np.abs(phasor), arr(amplitude_std),
                     np.angle(phasor), arr(phase_std), None, metadata or SweepMetadata(),
                     source)


# --------------------------------------------------------------------------- reading

#: the quantities a sweep column can hold; ``x``/``y`` are a lock-in's in-phase and
#: quadrature outputs (amplitude = hypot(x, y), phase = atan2(y, x) when no R/theta)
QUANTITIES = ("frequency", "amplitude", "amplitude_std", "phase", "phase_std", "x", "y")
#: column names (lower case, spaces and hyphens as ``_``) of each quantity: granheat's own,
#: SRS SR830/SR86x outputs (X, Y, R, theta, F) and Zurich Instruments LabOne fields
NAMES = {
    "frequency": ("frequency", "freq", "f", "ref_freq", "reference_frequency"),
    "amplitude": ("amplitude", "amp", "r", "magnitude", "mag", "theta_s"),
    "amplitude_std": ("amplitude_std", "amp_std", "r_std", "rstddev", "sigma_amplitude"),
    "phase": ("phase", "theta", "phi"),
    "phase_std": ("phase_std", "theta_std", "phasestddev", "sigma_phase"),
    "x": ("x",),
    "y": ("y",),
}
#: the unit a column has when its header names none: lock-in outputs are V rms, the SR830's
#: theta is in degrees (SR830 manual, OUTP?/SNAP?); LabOne's fields are SI (Hz, V, rad)
VENDOR_UNITS = {"r": "V", "x": "V", "y": "V", "rstddev": "V", "theta": "deg", "f": "Hz",
                "freq": "Hz", "ref_freq": "Hz"}
LABONE_UNITS = {"frequency": "Hz", "r": "V", "rstddev": "V", "x": "V", "y": "V",
                "phase": "rad", "phasestddev": "rad"}
#: the SI unit of each quantity (amplitudes: K, or V rms for a detector reading)
SI = {"frequency": "Hz", "amplitude": "K", "amplitude_std": "K", "phase": "rad",
      "phase_std": "rad", "x": "K", "y": "K"}
_LEGACY = re.compile(r"^(frequency|amplitude|amplitude_std|phase|phase_std)_(Hz|K|deg)$")
_WITH_UNIT = re.compile(r"^(.*?)\s*[\(\[]\s*([^\)\]]*?)\s*[\)\]]\s*$")
_DECIMAL_COMMA = re.compile(r"^\s*[+-]?\d*,\d+(?:[eE][+-]?\d+)?\s*$")


def split_header(text: str) -> tuple[str, str | None]:
    """A column header as (normalised name, unit or None): ``Amplitude (mK)`` ->
    ("amplitude", "mK"), ``R [uV]`` -> ("r", "uV"), ``frequency_Hz`` -> ("frequency", "Hz"),
    ``θ`` -> ("theta", None)."""
    text = text.strip()
    legacy = _LEGACY.match(text)
    if legacy:
        return legacy.group(1), legacy.group(2)
    match = _WITH_UNIT.match(text)
    name, unit = (match.group(1), match.group(2)) if match else (text, None)
    name = re.sub(r"[\s\-.]+", "_", name.strip().lower()).replace("θ", "theta")
    name = name.replace("φ", "phi")
    unit = None if unit is None or not unit.strip() else unit.replace("μ", "u").replace("µ", "u")
    return name, unit


def parse_columns(text, where: str) -> dict[str, str]:
    """A column map ``frequency=Freq (Hz),amplitude=R [uV],phase=Theta`` (or a dict) as
    {quantity: column}; each column is matched against the file's headers by its whole text
    or its name, and may carry the unit the header lacks."""
    if text is None:
        return {}
    if isinstance(text, dict):
        items = list(text.items())
    else:
        items = []
        for item in str(text).split(","):
            if not item.strip():
                continue
            if "=" not in item:
                raise ConfigError(f"{where}: expected quantity=column, got {item.strip()!r}")
            items.append(tuple(s.strip() for s in item.split("=", 1)))
    out = {}
    for key, value in items:
        if key not in QUANTITIES:
            raise ConfigError(f"{where}: unknown quantity {key!r} (known: "
                              f"{', '.join(QUANTITIES)})")
        if not isinstance(value, str) or not value.strip():
            raise ConfigError(f"{where}: {key} must name a column")
        out[key] = value.strip()
    return out


def _unit_scale(unit: str, si: str, where: str) -> float:
    """The factor from ``unit`` to ``si`` for a difference (an amplitude in mK or degC is a
    difference: its offset does not apply). A factor known without pint
    (:func:`granheat.units.exact_factor`) loads none."""
    factor = exact_factor(unit, si)
    if factor is not None:
        return factor
    return to_si(f"1 {unit}", si, where) - to_si(f"0 {unit}", si, where)


@dataclass
class Column:
    """A column of a sweep table: its header text, the unit from the header or the file
    (``None`` when neither gives one), its values and how to name row ``i`` in a message."""

    header: str
    unit: str | None
    values: np.ndarray | list
    row: Callable[[int], str]  # index -> "line 12", "channel 'R' value 3"


def _choose(columns: list[Column], mapping: dict, where: str, vendor: dict) -> dict:
    """{quantity: (column, unit)} for the columns of a table: by the map first, then by the
    known names; ``vendor`` gives units for headers without one (a LabOne file's). Other
    columns are refused, unless a map is given or the file is a LabOne file (which holds
    many more fields)."""
    found = {}
    used = set()
    for quantity, spec in mapping.items():
        spec_name, spec_unit = split_header(spec)
        hits = [c for c in columns if c.header.strip() == spec.strip()] or \
               [c for c in columns if split_header(c.header)[0] == spec_name]
        if not hits:
            raise DataError(f"{where}: no column {spec!r} for {quantity} (columns: "
                            f"{', '.join(c.header for c in columns)})")
        if len(hits) > 1:
            raise DataError(f"{where}: {len(hits)} columns match {spec!r}; name one exactly")
        col = hits[0]
        unit = col.unit or split_header(col.header)[1]
        if spec_unit and unit and spec_unit != unit:
            raise DataError(f"{where}: column {col.header!r} is in {unit}, the map says "
                            f"{spec_unit}")
        found[quantity] = (col, unit or spec_unit)
        used.add(id(col))
    for col in columns:
        if id(col) in used:
            continue
        name, unit = split_header(col.header)
        quantity = next((q for q, names in NAMES.items() if name in names), None)
        if quantity is None or quantity in found:
            if mapping or vendor:
                continue  # a map, or a LabOne file: other columns are ignored
            if quantity is None:
                raise DataError(f"{where}: unknown column {col.header!r} (known: "
                                f"{', '.join(REQUIRED + OPTIONAL)}, a name such as "
                                "'Amplitude (mK)', or give a column map)")
            raise DataError(f"{where}: two columns for {quantity} ({found[quantity][0].header!r}"
                            f" and {col.header!r}); give a column map")
        found[quantity] = (col, col.unit or unit or vendor.get(name) or VENDOR_UNITS.get(name))
    for quantity, (col, unit) in found.items():
        if unit is None:
            raise DataError(f"{where}: column {col.header!r} ({quantity}) has no unit: write "
                            f"it in the header, e.g. '{col.header} ({_example(quantity)})', or "
                            f"give it in the column map ({quantity}={col.header} "
                            f"[{_example(quantity)}])")
    if "frequency" not in found:
        raise DataError(f"{where}: missing column 'frequency_Hz' (or 'Frequency (Hz)', "
                        f"'F'...; columns: {', '.join(c.header for c in columns)})")
    if "amplitude" not in found and not {"x", "y"} <= set(found):
        raise DataError(f"{where}: missing column 'amplitude_K' (or 'Amplitude (mK)', "
                        f"'R [uV]', or X and Y; columns: "
                        f"{', '.join(c.header for c in columns)})")
    if "phase_std" in found and "phase" not in found:
        raise DataError(f"{where}: {found['phase_std'][0].header} without a phase column")
    return found


def _example(quantity: str) -> str:
    return {"frequency": "Hz", "phase": "deg", "phase_std": "deg"}.get(quantity, "K")


def _convert(found: dict, where: str, detector_calibration) -> dict:
    """{quantity: SI array} from the chosen columns, checking every value (finite; frequency,
    amplitude and standard deviations positive) and converting volts through the detector
    calibration."""
    out = {}
    volts = []
    for quantity, (col, unit) in found.items():
        si = SI[quantity]
        here = f"{where}: column {col.header!r}"
        try:
            scale = _unit_scale(unit, si, here)
        except ConfigError:
            if si != "K":
                raise DataError(f"{here}: unit {unit!r} is not a {si} unit") from None
            try:
                scale = _unit_scale(unit, "V", here)
            except ConfigError:
                raise DataError(f"{here}: unit {unit!r} is neither a temperature nor a "
                                "voltage") from None
            volts.append(quantity)
        values = np.empty(len(col.values))
        for i, cell in enumerate(col.values):
            try:
                value = float(cell)
            except (TypeError, ValueError):
                raise DataError(f"{where}: {col.row(i)}: {col.header} = {str(cell).strip()!r} "
                                "is not a number") from None
            if not math.isfinite(value):
                raise DataError(f"{where}: {col.row(i)}: {col.header} is {str(cell).strip()} "
                                "(NaN or infinite)")
            positive = quantity in ("frequency", "amplitude") or quantity.endswith("_std")
            if positive and value <= 0:
                raise DataError(f"{where}: {col.row(i)}: {col.header} must be positive, got "
                                f"{value:g}")
            values[i] = value * scale
        out[quantity] = values
    if "amplitude" not in out:  # X and Y only
        x, y = out.pop("x"), out.pop("y")
        out["amplitude"] = np.hypot(x, y)
        out.setdefault("phase", np.arctan2(y, x))
        bad = np.flatnonzero(out["amplitude"] <= 0)
        if bad.size:
            raise DataError(f"{where}: {found['x'][0].row(bad[0])}: X = Y = 0 (no signal)")
        if "x" in volts or "y" in volts:
            volts.append("amplitude")
    out.pop("x", None)
    out.pop("y", None)
    volts = sorted({q for q in volts if q in out})
    for quantity, values in out.items():
        if quantity in volts:  # checked as a temperature after the calibration, below
            continue
        _check_bounds(quantity, values, found, where)
    if volts and detector_calibration is None:
        raise DataError(f"{where}: {', '.join(volts)} in volts (a detector reading): give the "
                        "detector calibration (--detector-calibration, the JSON of granheat "
                        "mpr calibrate-detector)")
    if detector_calibration is not None:
        if "amplitude" not in volts:
            raise DataError(f"{where}: the amplitude is already a temperature; a detector "
                            "calibration applies to readings in volts")
        if "amplitude_std" in out and "amplitude_std" not in volts:
            raise DataError(f"{where}: amplitude in volts but its standard deviation in "
                            "kelvin; give both in one kind of unit")
        v = out["amplitude"]
        out["amplitude"] = detector_calibration.amplitude(v)
        if "amplitude_std" in out:
            out["amplitude_std"] = detector_calibration.amplitude_std(v, out["amplitude_std"])
        bad = np.flatnonzero(out["amplitude"] <= 0)
        if bad.size:
            row = found.get("amplitude", found.get("x"))[0].row(bad[0])
            raise DataError(f"{where}: {row}: the detector calibration gives |theta_s| = "
                            f"{out['amplitude'][bad[0]]:.4g} K <= 0")
        for quantity in volts:
            _check_bounds(quantity, out[quantity], found, where)
    return out


#: the physical bound of each quantity of a sweep (docs/bounds.md)
QUANTITY_BOUNDS = {"frequency": BY_UNIT["Hz"], "amplitude": TEMPERATURE_AMPLITUDE,
                   "amplitude_std": TEMPERATURE_STD, "phase": PHASE,
                   "phase_std": PHASE}


def _check_bounds(quantity: str, values, found: dict, where: str) -> None:
    """Every SI value of ``quantity`` inside its :data:`QUANTITY_BOUNDS` (DataError naming
    the row and column otherwise)."""
    bound = QUANTITY_BOUNDS.get(quantity)
    if bound is None:
        return
    col = found.get(quantity, found.get("x", (None,)))[0]
    for i, value in enumerate(values):
        row = col.row(i) if col is not None else "a row"
        name = col.header if quantity in found else quantity
        bound.check(float(value), f"{where}: {row}: {name}", unit=SI[quantity],
                    error=DataError)


def _metadata(data: dict, where: str) -> SweepMetadata:
    data = dict(data)
    date = data.pop("date", None)  # a TOML date or a string: kept as text
    t = Table(data, where)
    meta = SweepMetadata(
        material=t.string("material", None),
        temperature=t.quantity("temperature", "K", None, positive=True),
        velocity=t.quantity("velocity", "m/s", None),
        replicate=t.integer("replicate", None, minimum=0) if t.has("replicate") else None,
        date=None if date is None else str(date),
        notes=t.string("notes", None),
    )
    t.finish()
    return meta


def _split_header(text: str) -> tuple[str, list[tuple[int, str]]]:
    """The ``#`` header block as TOML text, and the remaining (line number, line) pairs."""
    header, rest = [], []
    for number, line in enumerate(text.splitlines(), start=1):
        stripped = line.strip()
        if stripped.startswith("#"):
            if rest:
                continue  # a comment among the rows
            header.append(stripped[1:].strip())
        elif stripped:
            rest.append((number, line))
    return "\n".join(header), rest


def _csv_columns(path: Path, lines: list[tuple[int, str]]) -> tuple[list[Column], dict]:
    """The columns of a delimited text table (delimiter ``,``, ``;`` or tab, read from the
    header row; decimal commas when the delimiter is not a comma), and the units of the
    vendor format it is in (LabOne's, when the first column is ``chunk``)."""
    if not lines:
        raise DataError(f"{path}: no header row and no data")
    head_no, head = lines[0]
    delimiter = "\t" if "\t" in head else ";" if ";" in head else ","
    headers = [c.strip() for c in next(csv.reader([head], delimiter=delimiter))]
    while headers and not headers[-1]:
        headers.pop()  # a trailing delimiter
    if len(set(headers)) != len(headers):
        raise DataError(f"{path}: line {head_no}: repeated column name")
    rows, numbers = [], []
    for number, line in lines[1:]:
        cells = next(csv.reader([line], delimiter=delimiter))
        while len(cells) > len(headers) and not cells[-1].strip():
            cells.pop()
        if len(cells) != len(headers):
            raise DataError(f"{path}: line {number}: expected {len(headers)} values, "
                            f"got {len(cells)}")
        rows.append(cells)
        numbers.append(number)
    if not rows:
        raise DataError(f"{path}: no data rows")
    if delimiter != "," and any(_DECIMAL_COMMA.match(c) for r in rows for c in r):
        rows = [[c.replace(",", ".") for c in r] for r in rows]
    columns = [Column(h, None, [r[j] for r in rows], lambda i: f"line {numbers[i]}")
               for j, h in enumerate(headers)]
    vendor = LABONE_UNITS if headers and headers[0].lower() == "chunk" else {}
    return columns, vendor


def toml_sidecar_path(path) -> Path:
    """The TOML metadata file a user may write beside sweep ``path``: ``DATA.toml``."""
    return Path(path).with_suffix(".toml")


def _read_metadata(path: Path, header_text: str) -> tuple[dict, str]:
    """(metadata, where they come from) of sweep ``path``: granheat's JSON sidecar
    ``DATA.csv.json``, or what a user writes, the ``#`` header block ``header_text`` or
    ``DATA.toml`` (all TOML); at most one of the three ({} and the file without any)."""
    found = {}
    try:
        block = tomllib.loads(header_text)
    except tomllib.TOMLDecodeError as exc:
        raise DataError(f"{path}: header block is not valid TOML ({exc})") from exc
    if block:  # not only comments
        found[f"{path} (header)"] = block
    toml = toml_sidecar_path(path)
    if toml.exists():
        try:
            found[str(toml)] = tomllib.loads(read_text(toml))
        except tomllib.TOMLDecodeError as exc:
            raise DataError(f"{toml}: not valid TOML ({exc})") from exc
    sidecar = read_sidecar(path, SIDECAR_FORMAT)
    if sidecar is not None:
        found[str(sidecar_path(path))] = sidecar
    if len(found) > 1:
        places = [k.replace(f"{path} (header)", "the header block") for k in found]
        raise DataError(f"{path}: metadata both in {' and in '.join(places)}; keep one")
    if not found:
        return {}, str(path)
    ((where, metadata),) = found.items()
    return metadata, where


def read_sweep(path, *, combine: str = "mean", columns=None,
               detector_calibration=None) -> SweepData:
    """Read a sweep file (see the module docstring and docs/mpr-inverse.md for the formats).

    A delimited text table (granheat's CSV, an SR830/SR86x log, a LabOne CSV export), an NI
    TDMS file (``.tdms``) or a LabOne HDF5 file (``.h5``, ``.hdf5``).

    Parameters
    ----------
    path : str or path-like
        The sweep file.
    combine : str, optional
        "mean" replaces the rows at one frequency by their mean and the standard error of
        the mean (standard deviation of the replicates over sqrt(n); a single row keeps its
        own standard deviation); "keep" keeps every row.
    columns : dict or str, optional
        A column map {quantity: column} or its text ``"frequency=Freq (Hz), amplitude=R
        [uV]"``; it overrides the map of the file's metadata (key ``columns``).
    detector_calibration : DetectorCalibration, optional
        Converts amplitudes in volts (V rms) to |theta_s| [K]; required for them.

    Returns
    -------
    SweepData
        The sweep in SI, with the metadata of the file.

    Raises
    ------
    DataError
        Naming the file and the row or column, for malformed rows, non-positive
        frequencies or amplitudes, NaN or infinite values, unknown columns and columns
        without a unit.
    ConfigError
        If ``combine`` is unknown.
    """
    if combine not in COMBINE:
        raise ConfigError(f"combine must be one of {COMBINE}, got {combine!r}")
    path = Path(path)
    suffix = path.suffix.lower()
    binary = suffix in (".tdms", ".h5", ".hdf5")
    header_text, lines = ("", []) if binary else _split_header(read_text(path))
    meta_dict, where = _read_metadata(path, header_text)
    mapping = parse_columns(meta_dict.pop("columns", None), f"{where}: columns")
    mapping.update(parse_columns(columns, "--columns"))
    metadata = _metadata(meta_dict, where)
    if suffix == ".tdms":
        from granheat.mpr.instruments import tdms_columns

        table, vendor = tdms_columns(path), {}
    elif binary:
        from granheat.mpr.instruments import labone_h5_columns

        table, vendor = labone_h5_columns(path), LABONE_UNITS
    else:
        table, vendor = _csv_columns(path, lines)
    found = _choose(table, mapping, str(path), vendor)
    lengths = {len(col.values) for col, _ in found.values()}
    if len(lengths) != 1:
        raise DataError(f"{path}: the columns used have different lengths "
                        f"({', '.join(f'{c.header} {len(c.values)}' for c, _ in found.values())})")
    if not lengths.pop():
        raise DataError(f"{path}: no data rows")
    si = _convert(found, str(path), detector_calibration)
    freq = si["frequency"]
    data = SweepData(
        frequency=freq,
        amplitude=si["amplitude"],
        amplitude_std=si.get("amplitude_std"),
        phase=si.get("phase"),
        phase_std=si.get("phase_std"),
        replicates=np.ones(len(freq), int),
        metadata=metadata,
        source=str(path),
    )
    order = np.argsort(freq, kind="stable")
    data = data.select(order)
    return combine_replicates(data) if combine == "mean" else data


def _mean_and_error(values, stds):
    n = len(values)
    mean = float(np.mean(values))
    if n == 1:
        return mean, (None if stds is None else float(stds[0]))
    return mean, float(np.std(values, ddof=1) / math.sqrt(n))


def combine_replicates(data: SweepData) -> SweepData:
    """Combine rows at the same frequency (relative difference < 1e-9) into their mean and the
    standard error of the mean (sample standard deviation / sqrt(n)). Phases are averaged as
    angles of unit phasors. A point whose replicates all agree exactly, or a single row
    without a ``*_std`` column, has no standard deviation; then the whole column is dropped
    and the fit falls back to unweighted residuals scaled by the reduced chi-square."""
    freq = data.frequency
    groups: list[list[int]] = []
    for i, f in enumerate(freq):
        if groups and abs(f - freq[groups[-1][0]]) <= 1e-9 * f:
            groups[-1].append(i)
        else:
            groups.append([i])
    out = {"f": [], "a": [], "sa": [], "p": [], "sp": [], "n": []}
    for g in groups:
        idx = np.array(g)
        out["f"].append(float(np.mean(freq[idx])))
        sa = None if data.amplitude_std is None else data.amplitude_std[idx]
        a, ea = _mean_and_error(data.amplitude[idx], sa)
        out["a"].append(a)
        out["sa"].append(ea)
        if data.phase is not None:
            ref = data.phase[idx[0]]
            unwrapped = ref + np.angle(np.exp(1j * (data.phase[idx] - ref)))
            sp = None if data.phase_std is None else data.phase_std[idx]
            p, ep = _mean_and_error(unwrapped, sp)
            out["p"].append(float(np.angle(np.exp(1j * p))))
            out["sp"].append(ep)
        out["n"].append(len(g))

    def column(values):
        if not values or any(v is None or not v > 0 for v in values):
            return None
        return np.array(values, float)

    return replace(data, frequency=np.array(out["f"]), amplitude=np.array(out["a"]),
                   amplitude_std=column(out["sa"]),
                   phase=np.array(out["p"]) if data.phase is not None else None,
                   phase_std=column(out["sp"]) if data.phase is not None else None,
                   replicates=np.array(out["n"], int))


# --------------------------------------------------------------------------- writing

def sweep_to_csv(data: SweepData, *, volts: bool = False) -> str:
    """The sweep as plain CSV text (its metadata go into the sidecar,
    :func:`~granheat.mpr.write_sweep`); ``volts=True`` labels the amplitudes as detector
    readings (``amplitude (V)``, V rms), which :func:`~granheat.mpr.read_sweep` converts with a
    detector calibration."""
    cols = ["frequency_Hz", "amplitude (V)" if volts else "amplitude_K"]
    values = [data.frequency, data.amplitude]
    if data.amplitude_std is not None:
        cols.append("amplitude std (V)" if volts else "amplitude_std_K")
        values.append(data.amplitude_std)
    if data.phase is not None:
        cols.append("phase_deg")
        values.append(np.rad2deg(data.phase))
        if data.phase_std is not None:
            cols.append("phase_std_deg")
            values.append(np.rad2deg(data.phase_std))
    lines = [",".join(cols)]
    for row in zip(*values, strict=True):
        lines.append(",".join(f"{v:.10g}" for v in row))
    return "\n".join(lines) + "\n"


def write_sweep(path, data: SweepData, *, volts: bool = False) -> Path:
    """Write a sweep CSV and its metadata (SI: K, m/s) in the sidecar ``NAME.csv.json``,
    atomically.

    Parameters
    ----------
    path : str or path-like
        The CSV file to write.
    data : SweepData
        The sweep.
    volts : bool, optional
        Label the amplitudes as detector readings (V rms; see
        :func:`~granheat.mpr.sweep_data.sweep_to_csv`).

    Returns
    -------
    pathlib.Path
        The path written.
    """
    return write_csv(path, sweep_to_csv(data, volts=volts), SIDECAR_FORMAT,
                     data.metadata.as_dict())
