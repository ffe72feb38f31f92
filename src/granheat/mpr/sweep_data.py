"""Measured MPR frequency sweeps: the CSV format, its metadata, and replicate combination.

A sweep file holds one row per measurement::

    # material = "hsp-40-70"
    # temperature = "300 degC"
    # velocity = "10 mm/s"
    # replicate = 1
    frequency_Hz,amplitude_K,amplitude_std_K,phase_deg,phase_std_deg
    0.03,1.234,0.012,-52.1,0.4

``frequency_Hz`` and ``amplitude_K`` (|theta_s|, the amplitude of the surface-temperature
oscillation, as in Fig. 1d of the paper) are required; ``amplitude_std_K``, ``phase_deg`` and
``phase_std_deg`` are optional. The phase is that of the phasor theta_s in the e^{i omega t}
convention (a lag is negative). Metadata come from the ``#`` header block (TOML, one key per
line) or from a sidecar TOML file of the same stem (``DATA.toml`` beside ``DATA.csv``), not
both. Rows at one frequency are replicates (Fig. 1d's error bars are their standard
deviations); :func:`read_sweep` combines them into their mean and the standard error of the
mean, or keeps them, by option. Inside, phases are in radians and everything is SI.
"""

import csv
import io
import math
import tomllib
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np

from granheat.bounds import BY_UNIT, PHASE, TEMPERATURE_AMPLITUDE
from granheat.errors import ConfigError, DataError
from granheat.inputs import read_text
from granheat.outputs import write_text
from granheat.tomlconfig import Table

REQUIRED = ("frequency_Hz", "amplitude_K")
OPTIONAL = ("amplitude_std_K", "phase_deg", "phase_std_deg")
#: the physical bound of each column (docs/bounds.md)
COLUMN_BOUNDS = {"frequency_Hz": BY_UNIT["Hz"], "amplitude_K": TEMPERATURE_AMPLITUDE,
                 "amplitude_std_K": TEMPERATURE_AMPLITUDE, "phase_deg": PHASE,
                 "phase_std_deg": PHASE}
COMBINE = ("mean", "keep")


@dataclass(frozen=True)
class SweepMetadata:
    """What a sweep was measured on: particles/material name, bed temperature [K], bed
    velocity [m/s], replicate number, date (free text) and notes."""

    material: str | None = None
    temperature: float | None = None
    velocity: float | None = None
    replicate: int | None = None
    date: str | None = None
    notes: str | None = None

    def as_dict(self) -> dict:
        return {k: v for k, v in self.__dict__.items() if v is not None}


@dataclass(frozen=True, eq=False)
class SweepData:
    """A frequency sweep: frequencies [Hz], amplitudes |theta_s| [K] with optional standard
    deviations [K], optional phases [rad] with standard deviations [rad]; ``replicates``
    counts the rows combined into each point; ``source`` names the file."""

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
        """The sweep restricted to the rows where ``mask`` is true."""
        mask = np.asarray(mask)

        def take(a):
            return None if a is None else np.asarray(a)[mask]

        return replace(self, frequency=self.frequency[mask], amplitude=self.amplitude[mask],
                       amplitude_std=take(self.amplitude_std), phase=take(self.phase),
                       phase_std=take(self.phase_std), replicates=take(self.replicates))


def sweep_from_phasor(frequency, phasor, *, amplitude_std=None, phase_std=None,
                      metadata: SweepMetadata | None = None, source="<synthetic>") -> SweepData:
    """A sweep from model phasors theta_s [K] at ``frequency`` [Hz] (for synthetic data);
    ``amplitude_std`` [K] and ``phase_std`` [rad] are attached as given."""
    phasor = np.asarray(phasor, dtype=complex)

    def arr(x):
        return None if x is None else np.broadcast_to(np.asarray(x, float), phasor.shape).copy()

    return SweepData(np.asarray(frequency, float), np.abs(phasor), arr(amplitude_std),
                     np.angle(phasor), arr(phase_std), None, metadata or SweepMetadata(),
                     source)


# --------------------------------------------------------------------------- reading

def _metadata(data: dict, where: str) -> SweepMetadata:
    data = dict(data)
    date = data.pop("date", None)  # a TOML date or a string: kept as text
    t = Table(data, where)
    meta = SweepMetadata(
        material=t.string("material", None),
        temperature=t.quantity("temperature", "K", None, positive=True),
        velocity=t.quantity("velocity", "m/s", None),
        replicate=(t.integer("replicate", None, minimum=0, maximum=10 ** 6) if t.has("replicate")
                   else None),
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


def read_sweep(path, *, combine: str = "mean") -> SweepData:
    """Read a sweep CSV file (see the module docstring for the format).

    ``combine="mean"`` replaces the rows at one frequency by their mean and the standard
    error of the mean (standard deviation of the replicates over sqrt(n); a single row keeps
    its own ``*_std`` column); ``combine="keep"`` keeps every row. Raises :class:`DataError`
    naming the file and the row for malformed rows, non-positive frequencies or amplitudes,
    NaN or infinite values, and unknown columns.
    """
    if combine not in COMBINE:
        raise ConfigError(f"combine must be one of {COMBINE}, got {combine!r}")
    path = Path(path)
    text = read_text(path)
    header_text, lines = _split_header(text)
    sidecar = path.with_suffix(".toml")
    meta_dict = {}
    if header_text:
        try:
            meta_dict = tomllib.loads(header_text)
        except tomllib.TOMLDecodeError as exc:
            raise DataError(f"{path}: header block is not valid TOML ({exc})") from exc
    if sidecar.exists():
        if meta_dict:
            raise DataError(f"{path}: metadata both in the header block and in {sidecar}; "
                            "keep one")
        try:
            meta_dict = tomllib.loads(read_text(sidecar))
        except tomllib.TOMLDecodeError as exc:
            raise DataError(f"{sidecar}: not valid TOML ({exc})") from exc
        metadata = _metadata(meta_dict, str(sidecar))
    else:
        metadata = _metadata(meta_dict, f"{path} (header)")
    if not lines:
        raise DataError(f"{path}: no header row and no data")
    head_no, head = lines[0]
    columns = [c.strip() for c in next(csv.reader(io.StringIO(head)))]
    for name in REQUIRED:
        if name not in columns:
            raise DataError(f"{path}: line {head_no}: missing column {name!r} "
                            f"(columns: {', '.join(columns)})")
    for name in columns:
        if name not in REQUIRED + OPTIONAL:
            raise DataError(f"{path}: line {head_no}: unknown column {name!r} (known: "
                            f"{', '.join(REQUIRED + OPTIONAL)})")
    if len(set(columns)) != len(columns):
        raise DataError(f"{path}: line {head_no}: repeated column name")
    if ("phase_std_deg" in columns) and ("phase_deg" not in columns):
        raise DataError(f"{path}: line {head_no}: phase_std_deg without phase_deg")
    rows = []
    for number, line in lines[1:]:
        cells = next(csv.reader(io.StringIO(line)))
        if len(cells) != len(columns):
            raise DataError(f"{path}: line {number}: expected {len(columns)} values, "
                            f"got {len(cells)}")
        row = {}
        for name, cell in zip(columns, cells, strict=True):
            try:
                value = float(cell)
            except ValueError as exc:
                raise DataError(f"{path}: line {number}: {name} = {cell.strip()!r} is not a "
                                "number") from exc
            if not math.isfinite(value):
                raise DataError(f"{path}: line {number}: {name} is {cell.strip()} "
                                "(NaN or infinite)")
            if name in ("frequency_Hz", "amplitude_K") and value <= 0:
                raise DataError(f"{path}: line {number}: {name} must be positive, got {value}")
            if name.endswith("_std_K") or name.endswith("_std_deg"):
                if value <= 0:
                    raise DataError(f"{path}: line {number}: {name} must be positive, "
                                    f"got {value}")
            COLUMN_BOUNDS[name].check(value, f"{path}: line {number}: {name}",
                                      error=DataError)
            row[name] = value
        rows.append(row)
    if not rows:
        raise DataError(f"{path}: no data rows")
    table = {name: np.array([r[name] for r in rows]) for name in columns}
    freq = table["frequency_Hz"]
    data = SweepData(
        frequency=freq,
        amplitude=table["amplitude_K"],
        amplitude_std=table.get("amplitude_std_K"),
        phase=np.deg2rad(table["phase_deg"]) if "phase_deg" in table else None,
        phase_std=np.deg2rad(table["phase_std_deg"]) if "phase_std_deg" in table else None,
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

def _toml_value(value) -> str:
    if isinstance(value, str):
        return '"' + value.replace("\\", "\\\\").replace('"', '\\"') + '"'
    return repr(value)


def sweep_to_csv(data: SweepData) -> str:
    """The sweep as CSV text with its metadata in a ``#`` header block (SI: K, m/s)."""
    lines = [f"# {k} = {_toml_value(v)}" for k, v in data.metadata.as_dict().items()]
    cols = ["frequency_Hz", "amplitude_K"]
    values = [data.frequency, data.amplitude]
    if data.amplitude_std is not None:
        cols.append("amplitude_std_K")
        values.append(data.amplitude_std)
    if data.phase is not None:
        cols.append("phase_deg")
        values.append(np.rad2deg(data.phase))
        if data.phase_std is not None:
            cols.append("phase_std_deg")
            values.append(np.rad2deg(data.phase_std))
    lines.append(",".join(cols))
    for row in zip(*values, strict=True):
        lines.append(",".join(f"{v:.10g}" for v in row))
    return "\n".join(lines) + "\n"


def write_sweep(path, data: SweepData) -> Path:
    """Write a sweep CSV atomically."""
    return write_text(path, sweep_to_csv(data))
