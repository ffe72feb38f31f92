"""Generated bad inputs against every reader and command (issue 23): Hypothesis.

Each reader (case, recipe, hx design, study, material and campaign TOML; sweep, detector
pair, lock-in and packing CSVs; LAMMPS dumps; a DEM run's state.json) and the command that
reads it get generated bad
inputs: garbage bytes, non-UTF-8 text, truncated files, unknown keys, values of the wrong
type, NaN, absurd magnitudes, negative values, unit strings that name no unit, strings over
the parser's limit. A reader must raise a :class:`~granheat.errors.GranheatError` whose
message is one line naming the file (a truncated file may also still be valid); a command
must exit 2 with one line on stderr, no traceback, and leave no new file.

The examples are derived from the test's name, not drawn at random (the ``ci`` profile of
tests/conftest.py: ``derandomize``, a bounded number of examples), so a run in CI is
repeatable; ``--hypothesis-profile=thorough`` draws many more at random.
"""

import contextlib
import dataclasses
import datetime
import io
import json
import math
import shutil
import tempfile
import tomllib
import warnings
from pathlib import Path

import numpy as np
import pytest
import tomli_w
from hypothesis import given
from hypothesis import strategies as st

from granheat.errors import GranheatError

ROOT = Path(__file__).resolve().parents[1]
F = (0.03, 0.1, 0.3, 1.0, 3.0, 10.0)


# ---------------------------------------------------------------- valid inputs to spoil

def _case_text() -> str:
    from granheat.mpr.case import case_to_toml
    from granheat.mpr.presets import paper_case

    c = paper_case("hsp-40-70", 573.15, 0.010)
    return case_to_toml(dataclasses.replace(
        c, source=dataclasses.replace(c.source, beam_width=math.inf)))


def _sweep_text(folder: Path) -> str:
    from granheat.mpr.case import read_case
    from granheat.mpr.fit import model_phasor
    from granheat.mpr.sweep_data import sweep_from_phasor, write_sweep

    theta = np.abs(model_phasor(read_case(folder / "case.toml"), F, 1e-6))
    write_sweep(folder / "sweep.csv", sweep_from_phasor(F, theta, amplitude_std=0.01 * theta))
    return (folder / "sweep.csv").read_text()


def _record_text() -> str:
    t = np.linspace(0.0, 4.0, 81)
    rows = [f"{x:.4f},{0.2 * np.sin(2 * np.pi * x - 0.3):.6f},{np.sin(2 * np.pi * x):.6f}"
            for x in t]
    return "# frequency_Hz = 1.0\ntime_s,detector_V,reference_V\n" + "\n".join(rows) + "\n"


def _dump_text(folder: Path) -> str:
    from granheat.micromechanics.lammps_dump import write_dump
    from granheat.testing import simple_cubic
    from granheat.trajectory import Frame

    p = simple_cubic(4, 1e-3, 1e-5, wall_axis=1)
    n = len(p.radii)
    frame = Frame(time=0.0, step=0, ids=np.arange(1, n + 1), types=np.ones(n, int),
                  positions=p.centres, velocities=np.zeros((n, 3)), radii=p.radii,
                  box=np.array([p.lo, p.hi]), periodic=np.array(p.periodic))
    write_dump(folder / "run.dump", [frame], walls_axis=1)
    return (folder / "run.dump").read_text()


def _packing_text(folder: Path) -> str:
    from granheat.packing import write_packing
    from granheat.testing import simple_cubic

    write_packing(folder / "packing.csv", simple_cubic(3, 1e-3, 1e-5, wall_axis=1))
    return (folder / "packing.csv").read_text()


@pytest.fixture(scope="module")
def valid(tmp_path_factory):
    """A folder of valid inputs, one per reader, and their texts by name."""
    from granheat.dem.presets import preset
    from granheat.dem.recipe import recipe_to_data
    from granheat.dem.run import prepare_run

    folder = tmp_path_factory.mktemp("valid")
    texts = {"case.toml": _case_text()}
    (folder / "case.toml").write_text(texts["case.toml"])
    texts["sweep.csv"] = _sweep_text(folder)
    texts["recipe.toml"] = tomli_w.dumps(recipe_to_data(preset("demo")))
    texts["design.toml"] = (ROOT / "docs/examples/hx/plates_wall_temperature.toml").read_text()
    texts["study.toml"] = (ROOT / "docs/examples/study/hsp-quick.toml").read_text()
    texts["material.toml"] = (ROOT / "src/granheat/materials/data/hsp-40-70.toml").read_text()
    texts["campaign.toml"] = ('[campaign]\ncase = "case.toml"\nworkers = 1\noutput = "out"\n'
                              '[[dataset]]\nfile = "sweep.csv"\ntemperature = "300 degC"\n'
                              'velocity = "10 mm/s"\n')
    texts["pairs.csv"] = ("detector_V_rms,pyrometer_K,pyrometer_std_K\n0.10,10.2,0.1\n"
                          "0.20,19.9,0.1\n0.30,30.4,0.1\n0.40,39.8,0.1\n")
    texts["record.csv"] = _record_text()
    texts["run.dump"] = _dump_text(folder)
    texts["packing.csv"] = _packing_text(folder)
    for name, text in texts.items():
        (folder / name).write_text(text)
    # a flowing channel that samples, to stop (dem stop): its recipe, state and checkpoint
    flow = prepare_run(preset("demo"), folder / "flow")
    (flow / "checkpoint-0000000010.restart").write_bytes(b"restart")
    (flow / "state.json").write_text(json.dumps({
        "phase": "sample", "step": 10, "frames": 0, "restart": "checkpoint-0000000010.restart",
        "interval": 100, "solid_fraction": 0.6, "surface": 0.005, "blocks": [],
        "frame_velocity": []}))
    texts["flow/state.json"] = (flow / "state.json").read_text()
    return _Valid((folder, texts))


class _Valid(tuple):
    """(folder, texts by name), shown short in a failing example."""

    def __repr__(self):
        return f"valid inputs in {self[0]}"


def _readers():
    from granheat.dem.folder import RunState
    from granheat.dem.recipe import load_recipe
    from granheat.hx.design import read_design
    from granheat.materials import read_material
    from granheat.micromechanics.lammps_dump import read_dump
    from granheat.mpr.calibration import read_detector_pairs
    from granheat.mpr.campaign import read_manifest
    from granheat.mpr.case import read_case
    from granheat.mpr.lockin import read_time_series
    from granheat.mpr.sweep_data import read_sweep
    from granheat.packing import read_packing
    from granheat.study.config import read_study

    return {"case.toml": read_case, "recipe.toml": load_recipe, "design.toml": read_design,
            "study.toml": read_study, "material.toml": read_material,
            "campaign.toml": read_manifest, "sweep.csv": read_sweep,
            "pairs.csv": read_detector_pairs, "record.csv": read_time_series,
            "run.dump": lambda p: list(read_dump(p)), "packing.csv": read_packing,
            "flow/state.json": RunState.read}


#: the command that reads each input ({f}: the input, {d}: the folder it is in)
COMMANDS = {
    "case.toml": ["mpr", "simulate", "{f}"],
    "recipe.toml": ["--quiet", "dem", "run", "{f}", "--out", "{d}/run"],
    "design.toml": ["hx", "rate", "{f}", "--out", "{d}/hx"],
    "study.toml": ["reproduce", "{f}", "--out", "{d}/study", "--status"],
    "material.toml": ["materials", "{f}"],
    "campaign.toml": ["--quiet", "mpr", "fit-campaign", "{f}"],
    "sweep.csv": ["mpr", "fit", "{f}", "--case", "{d}/case.toml"],
    "pairs.csv": ["mpr", "calibrate-detector", "{f}"],
    "record.csv": ["mpr", "lockin", "{f}", "--out", "{d}/lockin.csv"],
    "run.dump": ["analyze", "{f}", "--out", "{d}/profiles.csv"],
    "packing.csv": ["keff", "{f}", "-T", "300 degC", "--model", "zbs"],
    "flow/state.json": ["dem", "resume", "{d}/flow"],
}
TOML = [name for name in COMMANDS if name.endswith(".toml")]
CSV = ["sweep.csv", "pairs.csv", "record.csv", "packing.csv"]


# ---------------------------------------------------------------- running and checking

def _listing(folder: Path) -> dict:
    return {p.relative_to(folder).as_posix(): p.stat().st_size for p in folder.rglob("*")}


@contextlib.contextmanager
def _inputs(valid, name: str, content: bytes):
    """A fresh folder holding every valid input, ``name`` replaced by ``content``."""
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        shutil.copytree(valid[0], folder, dirs_exist_ok=True)
        if name is not None:
            (folder / name).write_bytes(content)
        yield folder


def _run(argv, monkeypatch, cwd, engine=None) -> tuple[int, str]:
    """``granheat ARGV`` in this process, in folder ``cwd``: (exit code, stderr). A DEM run
    that gets as far as the engine (:meth:`DemRun.run`) stops there (``engine``, by default
    an AssertionError, stands in for it); numpy's warnings count as output."""
    from granheat.cli import main
    from granheat.dem import run as dem_run

    def no_engine(self, *args, **kwargs):
        raise AssertionError("a bad input reached the DEM engine")

    err, out = io.StringIO(), io.StringIO()
    with (warnings.catch_warnings(record=True) as caught,
          contextlib.redirect_stderr(err), contextlib.redirect_stdout(out),
          monkeypatch.context() as patch):
        warnings.simplefilter("always", RuntimeWarning)
        patch.setattr(dem_run.DemRun, "run", engine or no_engine)
        patch.chdir(cwd)  # (an output a command writes by default lands there, and is seen)
        try:
            main([str(a) for a in argv])
            code = 0
        except SystemExit as exc:
            code = exc.code if isinstance(exc.code, int) else 1
    text = err.getvalue()
    text += "".join(f"{w.category.__name__}: {w.message}\n" for w in caught
                    if issubclass(w.category, RuntimeWarning))
    return code, text


def _refused(valid, name: str, content: bytes, monkeypatch) -> str:
    """Run ``name``'s command on ``content``: exit 2, one line, no new file."""
    with _inputs(valid, name, content) as folder:
        before = _listing(folder)
        argv = [a.format(f=folder / name, d=folder) for a in COMMANDS[name]]
        code, err = _run(argv, monkeypatch, folder)
        after = _listing(folder)
    lines = err.strip().splitlines()
    assert code == 2, (argv, content[:300], err)
    assert len(lines) == 1 and "Traceback" not in err, (content[:300], err)
    assert set(after) == set(before), (content[:300], sorted(set(after) - set(before)))
    return lines[0]


def _read(valid, name: str, content: bytes) -> bool:
    """The reader of ``name`` on ``content``, beside the other valid inputs (a campaign's
    case and sweep): True if it returns; False if it raises one line naming the file."""
    with _inputs(valid, name, content) as folder:
        try:
            _readers()[name](folder / name)
        except GranheatError as exc:
            message = str(exc)
            assert "\n" not in message, message
            assert name in message, message
            return False
    return True


# ---------------------------------------------------------------- generated bad inputs

#: bytes that no text reader may take: a NUL somewhere, or a byte that is not UTF-8
garbage = st.one_of(
    st.tuples(st.binary(max_size=120), st.binary(max_size=120)).map(
        lambda ab: ab[0] + b"\0" + ab[1]),
    st.binary(min_size=1, max_size=200).filter(lambda b: _not_utf8(b)),
)


def _not_utf8(raw: bytes) -> bool:
    try:
        raw.decode("utf-8")
    except UnicodeDecodeError:
        return True
    return False


@st.composite
def spoiled_text(draw, text: str) -> bytes:
    """``text`` with a byte that is not UTF-8 (a lone continuation or lead byte) inserted."""
    raw = text.encode()
    at = draw(st.integers(0, len(raw)))
    return raw[:at] + draw(st.sampled_from([b"\xff", b"\xfe", b"\x80", b"\xc3", b"\xe9"])) \
        + raw[at:]


#: unit strings that name no unit (granheat's units are never spelled with 'zq') or are
#: over the parser's 100 characters
bad_units = st.one_of(
    st.builds(lambda n, u: f"{n} zq{u}", st.integers(-5, 500),
              st.text(alphabet="abcxyz^*/ -0123456789()", max_size=20)),
    st.builds(lambda n: f"{n} " + "m" * 120, st.integers(1, 9)),
    st.sampled_from(["nan K", "inf m", "-inf s", "1e999 m", "3 m/", "2 **", "1 m^999",
                     "1 m^^2", "()", "", " ", "1 kg/m^3^2", "1 parsec^3/zq"]),
)

#: values no numeric key takes: NaN, absurd magnitudes of either sign, tables, dates
bad_numbers = st.one_of(
    st.sampled_from([math.nan, 1e300, -1e300, 1e200]),
    st.just({"zq": 1}),
    st.just(datetime.date(2024, 1, 1)),
    bad_units,
)


def _places(data, path=()):
    """(path, value) of every table and leaf in parsed TOML ``data`` (lists walked)."""
    yield path, data
    if isinstance(data, dict):
        for key, value in data.items():
            yield from _places(value, path + (key,))
    elif isinstance(data, list):
        for k, value in enumerate(data):
            yield from _places(value, path + (k,))


def _is_number(value) -> bool:
    return isinstance(value, int | float) and not isinstance(value, bool)


def _is_quantity(value) -> bool:
    """A number, or a string with a number first (a quantity with its unit)."""
    return _is_number(value) or (isinstance(value, str) and value[:1].isdigit())


def _set(data, path, value):
    data = _copy(data)
    node = data
    for key in path[:-1]:
        node = node[key]
    node[path[-1]] = value
    return data


def _copy(data):
    if isinstance(data, dict):
        return {k: _copy(v) for k, v in data.items()}
    if isinstance(data, list):
        return [_copy(v) for v in data]
    return data


def _negated(value):
    """``value`` (a positive number or quantity string) with its sign flipped; None for zero
    and for what has no sign to flip."""
    if _is_number(value):
        return -value if value > 0 else None
    if isinstance(value, str) and value[:1].isdigit() and float(value.split()[0]) > 0:
        return "-" + value
    return None


@st.composite
def spoiled_toml(draw, text: str) -> tuple[str, bytes]:
    """``text`` (TOML) with one mistake: an unknown key in one of its tables, a numeric
    value (or quantity string) replaced by a bad number or a unit that names none, or a
    positive value made negative (but a bed's velocity, which may have either sign).
    Returns (what was done, the new TOML)."""
    data = tomllib.loads(text)
    tables = [p for p, v in _places(data) if isinstance(v, dict)]
    numbers = [(p, v) for p, v in _places(data) if p and _is_quantity(v)]
    signed = [(p, v) for p, v in numbers if p[-1] != "velocity" and _negated(v) is not None]
    kind = draw(st.sampled_from(["unknown key", "bad value", "negative"]))
    if kind == "unknown key" or not numbers:
        path = draw(st.sampled_from(tables))
        key = draw(st.sampled_from(["zq_unknown", "colour", "Density", "extra key"]))
        value = draw(st.sampled_from([1, 1.5, "x", True, [1, 2]]))
        spoiled = _set(data, path + (key,), value) if path else {**data, key: value}
        return f"unknown key {path + (key,)}", tomli_w.dumps(spoiled).encode()
    if kind == "negative" and signed:
        path, old = draw(st.sampled_from(signed))
        value = _negated(old)
    else:
        path, old = draw(st.sampled_from(numbers))
        value = draw(bad_numbers)
    return f"{path} = {value!r} (was {old!r})", tomli_w.dumps(_set(data, path, value)).encode()


# ---------------------------------------------------------------- the properties

@pytest.mark.parametrize("name", list(COMMANDS))
@given(data=st.data())
def test_a_reader_refuses_garbage_and_takes_or_refuses_a_truncated_file(valid, name, data):
    _, texts = valid
    raw = data.draw(st.one_of(garbage, spoiled_text(texts[name])), label="content")
    assert _read(valid, name, raw) is False, raw[:300]
    text = texts[name].encode()
    cut = data.draw(st.integers(1, len(text) - 1), label="truncated at")
    _read(valid, name, text[:cut])


@pytest.mark.parametrize("name", list(COMMANDS))
@given(data=st.data())
def test_a_command_refuses_garbage_in_one_line_and_writes_nothing(valid, name, data,
                                                                  monkeypatch):
    _, texts = valid
    raw = data.draw(st.one_of(garbage, spoiled_text(texts[name])), label="content")
    _refused(valid, name, raw, monkeypatch)


@pytest.mark.parametrize("name", TOML)
@given(data=st.data())
def test_a_toml_mistake_is_one_line_naming_the_file_and_key(valid, name, data, monkeypatch):
    _, texts = valid
    what, raw = data.draw(spoiled_toml(texts[name]), label="mistake")
    assert _read(valid, name, raw) is False, what
    _refused(valid, name, raw, monkeypatch)


def _csv_rows(text: str):
    lines = text.splitlines()
    comments = [ln for ln in lines if ln.startswith("#")]
    rows = [ln.split(",") for ln in lines if ln.strip() and not ln.startswith("#")]
    return comments, rows


#: cells no data column takes
bad_cells = st.one_of(st.sampled_from(["nan", "NaN", "inf", "-inf", "1e300", "-1e300",
                                       "", "x", "1,2", "0x10", "1e999", "--1"]),
                      st.text(alphabet="abcxyz!?;", min_size=1, max_size=8))


@st.composite
def spoiled_csv(draw, text: str) -> tuple[str, bytes]:
    """``text`` (CSV) with one mistake: a bad cell, an unknown column, a row of the wrong
    length, no data rows."""
    comments, rows = _csv_rows(text)
    kind = draw(st.sampled_from(["cell", "column", "row", "empty"]))
    if kind == "cell":
        r = draw(st.integers(1, len(rows) - 1))
        c = draw(st.integers(0, len(rows[r]) - 1))
        rows[r][c] = draw(bad_cells)
        what = f"row {r} column {rows[0][c]} = {rows[r][c]!r}"
    elif kind == "column":
        rows[0].append(draw(st.sampled_from(["zq", "colour", "frequency", " "])))
        for row in rows[1:]:
            row.append("1")
        what = f"unknown column {rows[0][-1]!r}"
    elif kind == "row":
        r = draw(st.integers(1, len(rows) - 1))
        rows[r] = rows[r][:-1] if draw(st.booleans()) else rows[r] + ["1"]
        what = f"row {r} of {len(rows[r])} cells"
    else:
        rows = rows[:1]
        what = "no data rows"
    lines = comments + [",".join(row) for row in rows]
    return what, ("\n".join(lines) + "\n").encode()


@pytest.mark.parametrize("name", CSV)
@given(data=st.data())
def test_a_csv_mistake_is_one_line(valid, name, data, monkeypatch):
    _, texts = valid
    what, raw = data.draw(spoiled_csv(texts[name]), label="mistake")
    assert _read(valid, name, raw) is False, what
    _refused(valid, name, raw, monkeypatch)


#: commands with a quantity option ({v}: the value) and a good value of it
OPTIONS = {
    "mpr case": (["mpr", "case", "--preset", "hsp-40-70", "--temperature", "{v}"],
                 "300 degC"),
    "mpr simulate": (["mpr", "simulate", "--preset", "hsp-40-70", "--velocity", "{v}"],
                     "10 mm/s"),
    "mpr calibrate": (["mpr", "calibrate", "{d}/sweep.csv", "--coating-thickness", "{v}"],
                      "10 um"),
    "mpr sensitivity": (["mpr", "sensitivity", "{d}/case.toml", "--noise", "{v}"], "1%"),
    "dem run": (["dem", "run", "demo", "--velocity", "{v}", "--out", "{d}/run"], "5 mm/s"),
    "dem stop": (["dem", "stop", "{d}/flow", "--interval", "{v}", "--out", "{d}/bed"],
                 "5 ms"),
    "materials": (["materials", "hsp-40-70", "-T", "{v}"], "300 degC"),
    "hx rate": (["hx", "rate", "{d}/design.toml", "--out", "{d}/hx", "--points", "{v}"],
                "101"),
    "analyze": (["analyze", "{d}/run.dump", "--out", "{d}/p.csv", "--radius", "{v}"],
                "1 mm"),
}


def _no_dem(run, *args, **kwargs):
    return run


@pytest.mark.parametrize("argv, name", [
    ([a.replace("{v}", value) for a in argv], None) for argv, value in OPTIONS.values()]
    + [(argv, name) for name, argv in COMMANDS.items()], ids=lambda a: str(a)[:40])
def test_the_commands_take_the_valid_inputs(valid, argv, name, monkeypatch):
    """What the properties spoil is valid: each command exits 0 on it (the DEM engine
    replaced), so a refusal below is the mistake's."""
    with _inputs(valid, None, b"") as folder:
        code, err = _run([a.format(f=folder / str(name), d=folder) for a in argv],
                         monkeypatch, folder, engine=_no_dem)
    assert code == 0, (argv, err)


@pytest.mark.parametrize("command", list(OPTIONS))
@given(value=bad_units)
def test_a_bad_quantity_option_is_one_line_and_writes_nothing(valid, command, value,
                                                              monkeypatch):
    argv = OPTIONS[command][0]
    with _inputs(valid, None, b"") as folder:
        before = _listing(folder)
        code, err = _run([a.format(v=value, d=folder) for a in argv], monkeypatch, folder)
        after = _listing(folder)
    assert code == 2, (value, err)
    assert len(err.strip().splitlines()) == 1 and "Traceback" not in err, (value, err)
    assert set(after) == set(before), (value, sorted(set(after) - set(before)))

