"""The command line of the forward model: simulate, case files, errors, demo."""

import contextlib
import io
import subprocess
import sys

import numpy as np
import pytest

from granheat.cli import main
from granheat.mpr.case import case_to_toml, read_case
from granheat.mpr.forward import sweep
from granheat.mpr.presets import paper_case


def run(argv, capsys):
    with pytest.raises(SystemExit) as exc:
        main(argv)
        raise SystemExit(0)
    out = capsys.readouterr()
    return exc.value.code, out.out, out.err


def test_case_round_trip_through_toml(tmp_path):
    case = paper_case("cp-40-100", 723.15, 0.005)
    path = tmp_path / "case.toml"
    path.write_text(case_to_toml(case, "test"))
    assert read_case(path) == case


def test_case_file_accepts_units_and_materials(tmp_path):
    path = tmp_path / "case.toml"
    path.write_text("""
[source]
heat_flux = "5.11857 kW/m**2"
beam_width = "20 mm"
[surface]
temperature = "300 degC"
[[layers]]
name = "coating"
thickness = "10 um"
material = "pyromark-2500"
temperature = "300 degC"
[[layers]]
name = "sheet"
thickness = "100 um"
material = "stainless-316"
temperature = "300 degC"
[[layers]]
name = "air_gap"
thickness = "20.5 um"
gas = "air"
temperature = "300 degC"
[bed]
conductivity = 0.30
density = 2278
specific_heat = 1038
depth = "5 mm"
velocity = "0 mm/s"
""")
    case = read_case(path)
    ref = paper_case("hsp-40-70", 573.15, 0.0)
    np.testing.assert_allclose(sweep(case).phasor, sweep(ref).phasor, rtol=1e-9)


def test_simulate_preset_writes_csv_and_figure(tmp_path, capsys):
    csv, png = tmp_path / "r.csv", tmp_path / "r.png"
    code, out, _ = run(["mpr", "simulate", "--preset", "hsp-40-70", "--temperature", "300degC",
                        "--velocity", "10mm/s", "--out", str(csv), "--plot", str(png)], capsys)
    assert code == 0 and "theta_s" in out
    lines = csv.read_text().splitlines()
    assert lines[0] == "frequency_Hz,amplitude_K,phase_deg" and len(lines) == 11
    expected = sweep(paper_case("hsp-40-70", 573.15, 0.010))
    got = np.loadtxt(csv, delimiter=",", skiprows=1)
    np.testing.assert_allclose(got[:, 1], expected.amplitude, rtol=1e-6)
    assert png.stat().st_size > 1000


@pytest.mark.parametrize("text, message", [
    ("[source]\nheat_flux = 1\nbogus = 2\n", "source.bogus: unknown key"),
    ("[source]\nheat_flux = -5\n", "source.heat_flux: expected a positive value"),
    ("[source]\nheat_flux = nan\n", "source.heat_flux: expected a finite number"),
    ("[source\n", "not valid TOML"),
])
def test_bad_case_files_give_one_line_and_exit_2(tmp_path, capsys, text, message):
    path = tmp_path / "bad.toml"
    path.write_text(text)
    out_csv = tmp_path / "out.csv"
    code, _, err = run(["mpr", "simulate", str(path), "--out", str(out_csv)], capsys)
    assert code == 2
    assert message in err and str(path) in err
    assert len(err.strip().splitlines()) == 1
    assert not out_csv.exists() and not list(tmp_path.glob(".out.csv*"))


def test_entry_point_error_has_no_traceback(tmp_path):
    proc = subprocess.run([sys.executable, "-m", "granheat", "mpr", "simulate",
                           str(tmp_path / "missing.toml")], capture_output=True, text=True)
    assert proc.returncode == 2
    assert "Traceback" not in proc.stderr and "no such file" in proc.stderr


@pytest.mark.parametrize("args, message", [
    (["reproduce"], "granheat reproduce: Missing option '--out'"),
    (["reproduce", "--out", "x", "--bogus"], "No such option: --bogus"),
    (["keff"], "granheat keff: Missing argument"),
    (["no-such-command"], "No such command 'no-such-command'"),
    (["reproduce", "--out", "x"], "give a STUDY file or --preset"),
    (["reproduce", "s.toml", "--preset", "quick", "--out", "x"], "or --preset, not both")])
def test_usage_errors_are_one_line_with_exit_2(capsys, args, message):
    """click's usage errors (raised by the click that typer vendors, since typer 0.2x) and
    the commands' own argument checks: one line naming the command, exit code 2."""
    code, _, err = run(args, capsys)
    assert code == 2
    assert message in err and len(err.strip().splitlines()) == 1 and "Traceback" not in err


def test_case_command_writes_an_editable_case(tmp_path, capsys):
    code, out, _ = run(["mpr", "case", "--preset", "cp-40-100", "--temperature", "450 degC"],
                       capsys)
    assert code == 0
    path = tmp_path / "c.toml"
    path.write_text(out)
    assert read_case(path) == paper_case("cp-40-100", 723.15, 0.0)


def test_case_command_names_the_gas_so_an_edited_temperature_is_followed(tmp_path, capsys):
    """The written case names air and the materials at the temperature instead of giving
    their properties: moving the air gap from 450 to 300 degC in the file changes its
    conductivity from CoolProp's 0.0530 W/m/K at 450 degC to its 0.0444 W/m/K at 300 degC
    (compared with PropsSI itself), and the coating's and the bed's to the material
    tables'."""
    import tomllib
    from dataclasses import replace

    from CoolProp.CoolProp import PropsSI

    from granheat.materials import material

    code, out, _ = run(["mpr", "case", "--preset", "cp-40-100", "--temperature", "450 degC"],
                       capsys)
    assert code == 0
    layers = {x["name"]: x for x in tomllib.loads(out)["layers"]}
    assert layers["air_gap"]["gas"] == "air" and layers["air_gap"]["temperature"] == 723.15
    assert layers["coating"]["material"] == "pyromark-2500"
    assert not any(k in x for x in layers.values()
                   for k in ("conductivity", "density", "specific_heat"))
    bed = tomllib.loads(out)["bed"]
    assert bed["material"] == "cp-40-100" and "specific_heat" not in bed
    path = tmp_path / "c.toml"
    path.write_text(out.replace("temperature = 723.15", "temperature = 573.15"))
    case = read_case(path)
    gap = case.layer("air_gap")
    # CoolProp's values, through granheat's one-atmosphere table: within its 2e-10 above
    # 300 K (docs/materials.md, "Air")
    assert gap.conductivity == pytest.approx(PropsSI("L", "T", 573.15, "P", 101325.0, "Air"),
                                             rel=2e-10)
    assert gap.conductivity == pytest.approx(0.0444, abs=1e-4)
    assert gap.density == pytest.approx(PropsSI("D", "T", 573.15, "P", 101325.0, "Air"),
                                        rel=2e-10)
    assert case.layer("coating").conductivity == material("pyromark-2500").value(
        "conductivity", 573.15)
    assert case.bed.specific_heat == material("cp-40-100").value("specific_heat", 573.15)
    # every temperature edited: the case at 300 degC, but for k_eff, the bed's own number
    at_300 = paper_case("cp-40-100", 573.15)
    assert case == replace(at_300, bed=replace(at_300.bed, conductivity=case.bed.conductivity))


def test_a_changed_property_is_written_beside_its_gas(tmp_path):
    """A property that is not the gas's at its temperature (a fitted conductivity) is
    written as the layer's own, so the case read back keeps it; the record of
    :func:`case_to_dict` keeps every value."""
    from dataclasses import replace

    from granheat.mpr.case import case_to_dict

    case = paper_case("hsp-40-70", 573.15).with_layer("air_gap", conductivity=0.05)
    case = replace(case, bed=replace(case.bed, specific_heat=1234.0))
    path = tmp_path / "case.toml"
    path.write_text(case_to_toml(case))
    assert read_case(path) == case
    assert "conductivity = 0.05" in path.read_text()
    assert "specific_heat = 1234.0" in path.read_text()
    gap = case_to_dict(case)["layers"][2]
    assert gap["gas"] == "air" and gap["density"] == case.layer("air_gap").density


def test_version_and_help(capsys):
    code, out, _ = run(["--version"], capsys)
    assert code == 0 and out.startswith("granheat ")
    code, out, _ = run(["mpr", "simulate", "--help"], capsys)
    assert code == 0 and "--preset" in out


@pytest.fixture(scope="module")
def demo(tmp_path_factory):
    """``granheat demo`` run once: (its output folder, exit code, what it printed)."""
    folder = tmp_path_factory.mktemp("demo")
    printed = io.StringIO()
    with contextlib.redirect_stdout(printed):
        try:
            main(["demo", "--out", str(folder)])
            code = 0
        except SystemExit as exc:
            code = exc.code
    return folder, code, printed.getvalue()


def test_demo_prints_and_writes_figures_and_report(demo):
    """The README's first command: forward-model figure, then the short study's report."""
    folder, code, out = demo
    assert code == 0 and "HSP 40/70" in out and "claims" in out
    assert (folder / "fig1d_forward.png").stat().st_size > 1000
    rows = (folder / "fig1d_forward.csv").read_text().splitlines()
    assert len(rows) == 1 + 4 * 10
    assert (folder / "study" / "report.html").stat().st_size > 10000


def test_demo_report_passes_a_look_in_a_browser(demo, browser):
    """The demo's report (one temperature) in headless Chromium: every figure loads at its
    PNG's size, no table number breaks over two lines, the figures' band is not blank."""
    look = browser(demo[0] / "study" / "report.html")
    assert len(look["images"]) >= 14 and all(i["loaded"] for i in look["images"])
    assert [(i["width"], i["height"]) for i in look["images"]] == look["decoded"]
    assert look["numbers"] > 500 and look["wrapped"] == []
    assert look["figure_ink"] > 0.01


def test_exit_codes_of_commands_reach_the_shell(capsys):
    """typer.Exit(n) inside a command becomes the process exit code (click returns it in
    non-standalone mode instead of raising)."""
    import typer

    from granheat.cli import app

    @app.command("zz-exit-code-probe", hidden=True)
    def probe():
        raise typer.Exit(3)

    try:
        code, _, _ = run(["zz-exit-code-probe"], capsys)
    finally:  # the app is shared: leave no probe for the tests after this one
        app.registered_commands.pop()
    assert code == 3
