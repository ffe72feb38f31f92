"""The command line's shared conventions, from the user's side: bare numbers are SI."""

import pytest

from granheat.cli import main


def run(argv, capsys):
    with pytest.raises(SystemExit) as exc:
        main(argv)
        raise SystemExit(0)
    out = capsys.readouterr()
    return exc.value.code, out.out, out.err


@pytest.mark.parametrize("argv, bare, with_unit", [
    (["mpr", "case"], ["--temperature", "573.15", "--velocity", "0.01"],
     ["--temperature", "573.15 K", "--velocity", "0.01 m/s"]),
    (["mpr", "case"], ["--temperature", "573.15", "--velocity", "0.01"],
     ["--temperature", "300 degC", "--velocity", "10 mm/s"]),
    (["materials", "hsp-40-70"], ["-T", "723.15"], ["-T", "450 degC"]),
])
def test_a_bare_number_is_the_same_value_in_si(argv, bare, with_unit, capsys):
    code, out_bare, _ = run(argv + bare, capsys)
    assert code == 0
    code, out_unit, _ = run(argv + with_unit, capsys)
    assert code == 0 and out_bare == out_unit


def test_frequencies_take_units_and_bare_hertz(tmp_path, capsys):
    code, case, _ = run(["mpr", "case"], capsys)
    (tmp_path / "case.toml").write_text(case)
    argv = ["mpr", "sensitivity", str(tmp_path / "case.toml"), "--params", "k_eff,d_air",
            "--design", "3"]
    outs = [run(argv + ["--fmin", low, "--fmax", high], capsys)
            for low, high in (("0.05", "5"), ("50 mHz", "5 Hz"))]
    assert outs[0] == outs[1] and outs[0][0] == 0 and "0.05, 0.5, 5 Hz" in outs[0][1]
    code, _, err = run(argv + ["--fmin", "0.05 s"], capsys)
    assert code == 2 and err.startswith("granheat: error: --fmin: '0.05 s' is not convertible")


def test_bare_numbers_in_lists_and_pairs_are_si():
    from granheat.cli.mpr_inverse import _pairs, _si_unit

    assert _pairs("k_eff=0.3,d_air=3e-5", "--initial", _si_unit) == pytest.approx(
        _pairs("k_eff=0.3 W/m/K,d_air=30 um", "--initial", _si_unit))
    assert _pairs("k_eff=0.02,d_air=2%", "--budget") == {"k_eff": 0.02, "d_air": "2%"}


@pytest.mark.parametrize("argv, option", [
    (["mpr", "case", "--temperature", "5 m"], "--temperature"),
    (["mpr", "case", "--velocity", "3 K"], "--velocity"),
    (["keff", "missing.npz", "-T", "300 degC,2 s"], "--temperature"),
])
def test_a_unit_of_the_wrong_dimension_is_one_line_naming_the_option(argv, option, capsys):
    code, out, err = run(argv, capsys)
    assert code == 2 and not out
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith(f"granheat: error: {option}")
    assert "not convertible" in lines[0]


@pytest.mark.parametrize("text", ["nan", "inf", "1e999"])
def test_a_bare_number_that_is_not_finite_is_refused(text, capsys):
    code, _, err = run(["mpr", "case", "--temperature", text], capsys)
    assert code == 2 and err.startswith("granheat: error: --temperature")


def test_the_documented_error_is_the_commands(capsys):
    """docs/cli.md's example of a wrong unit prints what the command prints."""
    import re
    import shlex
    from pathlib import Path

    doc = (Path(__file__).resolve().parents[1] / "docs" / "cli.md").read_text()
    command, shown = re.search(r"```text\n\$ granheat (.*)\n(.*)\n```", doc).groups()
    code, _, err = run(shlex.split(command), capsys)
    assert code == 2 and err.strip() == shown
