"""A study of the user's own particles: a material file named in the study, measured sweeps
for every condition, and the whole chain (MPR fits, DEM, micromechanics, conduction,
report) on them. docs/reproduce.md, "Your own particles"."""

import math
import os
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from granheat.errors import ConfigError
from granheat.materials import MATERIALS_ENV, material, read_material
from granheat.mpr.forward import surface_temperature_phasor
from granheat.mpr.presets import paper_case
from granheat.mpr.sweep_data import SweepMetadata, read_sweep, sweep_from_phasor, write_sweep
from granheat.study.config import read_study
from granheat.study.runner import StudyRun, fingerprint
from granheat.study.tables import TABLES, read_table

HSP = Path(__file__).parents[1] / "src" / "granheat" / "materials" / "data" / "hsp-40-70.toml"
DIAMETER = 500e-6       # the own particles: HSP 40/70 made larger, so the DEM must use it
K_TRUE, D_TRUE = 0.28, 25e-6   # the "measured" bed's k_eff [W/m/K] and D_air [m]
FREQUENCIES = (0.03, 0.05, 0.1, 0.2, 0.5, 1, 2, 5, 10, 20)


def own_material(folder: Path, name: str = "my-beads", drop: str | None = None) -> Path:
    text = HSP.read_text().replace('name = "hsp-40-70"', f'name = "{name}"')
    text = text.replace("value = 404e-6", f"value = {DIAMETER!r}")
    if drop:
        head, rest = text.split(f"[properties.{drop}]")
        text = head + (rest.split("\n\n", 1)[1] if "\n\n" in rest else "")
    path = folder / f"{name}.toml"
    path.write_text(text)
    return path


def study_text(particles: str, sweeps: str = "", temperatures='["300 degC"]') -> str:
    return f"""[study]
name = "own particles"
particles = ["{particles}"]

[mpr]
temperatures = {temperatures}
velocities = ["0 mm/s", "10 mm/s"]
replicates = 1
frequencies = {list(FREQUENCIES)}
{sweeps}
[dem]
preset = "demo"
velocities = ["0 mm/s", "10 mm/s"]

[conduction]
temperatures = ["300 degC"]
"""

def measured_sweeps(folder: Path, monkeypatch) -> str:
    """Sweeps of the own particles' case at K_TRUE, D_TRUE with 0.5 % noise, written as a
    user's measured files, and their [[mpr.sweep]] tables."""
    monkeypatch.setenv(MATERIALS_ENV, str(folder))
    rng = np.random.default_rng(7)
    tables = []
    for u in (0.0, 0.010):
        case = replace(paper_case("my-beads", 573.15, u, k_eff=K_TRUE, d_air=D_TRUE),
                       frequencies=FREQUENCIES)
        truth = surface_temperature_phasor(case)
        noisy = (np.abs(truth) * (1 + 0.005 * rng.standard_normal(len(truth)))
                 * np.exp(1j * (np.angle(truth) + 0.005 * rng.standard_normal(len(truth)))))
        name = f"beads_{u * 1e3:g}mm_s.csv"
        write_sweep(folder / name, sweep_from_phasor(
            FREQUENCIES, noisy, amplitude_std=0.005 * np.abs(truth), phase_std=0.005,
            metadata=SweepMetadata(material="my-beads", temperature=573.15, velocity=u,
                                   replicate=1)))
        tables.append(f'[[mpr.sweep]]\nfile = "{name}"\nparticles = "my-beads"\n'
                      f'temperature = "300 degC"\nvelocity = "{u * 1e3:g} mm/s"\n')
    return "\n".join(tables)


def test_materials_are_found_in_the_folders_of_the_environment(tmp_path, monkeypatch):
    path = own_material(tmp_path, "search-path-beads")
    with pytest.raises(ConfigError, match=MATERIALS_ENV):
        material("search-path-beads")
    monkeypatch.setenv(MATERIALS_ENV, f"/nonexistent{':'}{tmp_path}")
    assert material("search-path-beads").value("particle_diameter") == DIAMETER
    assert material("search-path-beads") == read_material(path)
    assert material("hsp-40-70").value("particle_diameter") == 404e-6  # built-ins first
    # an edited file is read again (cached by path and modification time)
    path.write_text(path.read_text().replace(f"value = {DIAMETER!r}", "value = 6e-4"))
    os.utime(path, ns=(path.stat().st_atime_ns, path.stat().st_mtime_ns + 10**9))
    assert material("search-path-beads").value("particle_diameter") == 6e-4


@pytest.mark.parametrize("entry, sweeps, message", [
    ("nothing.toml", "", "no material file 'nothing.toml'"),
    ("my-beads.toml", "", r"no values for 'my-beads'.*missing: 300 degC 0 mm/s, 300 degC "
                          "10 mm/s"),
    ("hsp-40-70.toml", "", "name of the built-in material 'hsp-40-70'"),
    ("thin.toml", "", "needs the properties rolling_friction"),
    ("wall.toml", "", "material.kind is 'solid'"),
])
def test_own_particles_are_checked_when_the_study_is_read(tmp_path, entry, sweeps, message):
    """The file must exist, have a name of its own, be particles and give every property the
    chain reads, and the paper has no values to make synthetic sweeps of it from, so every condition
    needs a measured sweep."""
    own_material(tmp_path)
    own_material(tmp_path, "hsp-40-70")
    own_material(tmp_path, "thin", drop="rolling_friction")
    wall = own_material(tmp_path, "wall")
    wall.write_text(wall.read_text().replace('kind = "particles"', 'kind = "solid"'))
    path = tmp_path / "study.toml"
    path.write_text(study_text(entry, sweeps))
    with pytest.raises(ConfigError, match=message):
        read_study(path)


def test_a_study_runs_the_whole_chain_on_own_particles(tmp_path, monkeypatch):
    """Own particles (HSP 40/70 made 500 um) with measured sweeps: the fits recover the
    sweeps' k_eff and D_air (0.5 % noise: within 3 % and 2 um, a few standard errors), the
    DEM runs with the file's diameter, the report is written with every claim computed, and
    Fig. 1d says the data are measured. Editing the material file changes the study's
    fingerprint, so that its steps run again."""
    own_material(tmp_path)
    sweeps = measured_sweeps(tmp_path, monkeypatch)
    # the study must find its own file by itself, before a same-named one of the user's
    other = tmp_path / "elsewhere"
    other.mkdir()
    (other / "my-beads.toml").write_text((tmp_path / "my-beads.toml").read_text()
                                         .replace(f"value = {DIAMETER!r}", "value = 3e-4"))
    monkeypatch.setenv(MATERIALS_ENV, str(other))
    study_file = tmp_path / "study.toml"
    study_file.write_text(study_text("my-beads.toml", sweeps))
    study = read_study(study_file)
    assert study.particles == ("my-beads",)
    run = StudyRun(study, tmp_path / "out", progress=False).run(log=lambda *_: None)

    fits = {(r["velocity_m_s"], r["parameter"]): r["mean"]
            for r in read_table(run.folder, TABLES["mpr/summary.csv"])}
    for u in (0.0, 0.01):
        assert fits[(u, "k_eff")] == pytest.approx(K_TRUE, rel=0.03)
        assert abs(fits[(u, "d_air")] - D_TRUE) < 2e-6
    recipe = (run.folder / "dem" / "my-beads_10mm_s" / "recipe.toml").read_text()
    assert 'material = "my-beads"' in recipe and "diameter = 0.0005" in recipe
    summary = read_table(run.folder, TABLES["micromechanics/summary.csv"])
    assert {r["run"] for r in summary} == {"my-beads_0mm_s", "my-beads_10mm_s"}
    verdicts = {r["key"]: r["verdict"] for r in read_table(run.folder, TABLES["claims.csv"])}
    assert verdicts["coordination_falls"] != "not testable here"
    assert (run.folder / "report.html").is_file()
    assert math.isfinite(read_table(run.folder, TABLES["conduction/keff.csv"])[0]["k_eff"])

    before = fingerprint(study)
    own_material(tmp_path).write_text((tmp_path / "my-beads.toml").read_text()
                                      .replace("value = 2278", "value = 2200"))
    assert fingerprint(read_study(study_file)) != before


EXPECTED = """[mpr.expected.my-beads]
k_eff = ["0.28 W/m/K", "0.35 W/m/K"]
k_eff_temperatures = ["300 degC", "650 degC"]
d_air_stationary = "18 um"
d_air_flowing = "27 um"
"""


@pytest.mark.parametrize("edit, message", [
    (("[mpr.expected.my-beads]", "[mpr.expected.hsp-40-70]"),
     "expected values are for the study's own particles"),
    (('k_eff_temperatures = ["300 degC", "650 degC"]', 'k_eff_temperatures = ["300 degC"]'),
     "as many rising temperatures as k_eff values"),
    (('d_air_flowing = "27 um"', 'd_air_flowing = "27 um"\nbogus = 1'), "bogus: unknown key"),
])
def test_expected_values_are_checked(tmp_path, edit, message):
    own_material(tmp_path)
    path = tmp_path / "study.toml"
    path.write_text(study_text("my-beads.toml").replace("[dem]", EXPECTED.replace(*edit)
                                                        + "\n[dem]"))
    with pytest.raises(ConfigError, match=message):
        read_study(path)


def test_a_namesake_in_the_folder_of_another_own_file_is_refused(tmp_path, monkeypatch):
    """Own files in two folders, a/beads.toml and b/beads2.toml, and an older beads2.toml
    in a/: the study finds its particles by name, a/ comes first, so it would read the
    wrong beads2; it says so instead (one line, naming both files)."""
    monkeypatch.setenv(MATERIALS_ENV, "")
    for sub, names in (("a", ("beads", "beads2")), ("b", ("beads2",))):
        (tmp_path / sub).mkdir(exist_ok=True)
        for name in names:
            own_material(tmp_path / sub, name)
    tables = "".join(EXPECTED.replace("my-beads", n) for n in ("beads", "beads2"))
    path = tmp_path / "study.toml"
    path.write_text(study_text('a/beads.toml", "b/beads2.toml').replace("[dem]",
                                                                         tables + "\n[dem]"))
    study = read_study(path)
    with pytest.raises(ConfigError, match=r"b/beads2.toml: .*/a/beads2.toml, .* comes first"):
        StudyRun(study, tmp_path / "out", progress=False)


def test_own_particles_without_sweeps_get_synthetic_ones_at_their_expected_values(
        tmp_path, monkeypatch):
    """With [mpr.expected.NAME] instead of measured sweeps, the MPR step makes synthetic
    sweeps at those values (k_eff linear in T between the given points, falling 20 % by
    15 mm/s: 0.28 -> 0.2427 at 300 degC and 10 mm/s; D_air 18 -> 27 um), says so in each
    file, and its fits recover them (noise 1 %, 2 replicates: within 5 % and 2.5 um, a
    few standard errors)."""
    from granheat.study.steps import STEPS

    monkeypatch.setenv(MATERIALS_ENV, "")  # the study's own change of it is undone after
    own_material(tmp_path)
    path = tmp_path / "study.toml"
    path.write_text(study_text("my-beads.toml", temperatures='["300 degC", "650 degC"]')
                    .replace("replicates = 1", "replicates = 2")
                    .replace("[dem]", EXPECTED + "\n[dem]"))
    run = StudyRun(read_study(path), tmp_path / "out", progress=False)
    STEPS["mpr"](run.context())
    notes = read_sweep(run.folder / "mpr" / "sweeps" / "my-beads_300C_10mm_s_r1.csv"
                       ).metadata.notes  # in the sweep's sidecar
    assert "SYNTHETIC: forward model with the study's expected k_eff = 0.2427" in notes
    fits = {(round(r["temperature_K"]), r["velocity_m_s"], r["parameter"]): r["mean"]
            for r in read_table(run.folder, TABLES["mpr/summary.csv"])}
    for (t, u, k, d) in ((573, 0.0, 0.28, 18e-6), (573, 0.01, 0.28 * (1 - 0.2 * 2 / 3),
                                                    27e-6), (923, 0.0, 0.35, 18e-6)):
        assert fits[(t, u, "k_eff")] == pytest.approx(k, rel=0.05)
        assert abs(fits[(t, u, "d_air")] - d) < 2.5e-6


def test_own_particles_example_is_what_the_docs_show():
    """docs/examples/study/own-particles.toml with its my-beads.toml: read as the docs say
    (the file's stem is the name, the expected values are the documented ones)."""
    folder = Path(__file__).parents[1] / "docs" / "examples" / "study"
    study = read_study(folder / "own-particles.toml")
    assert study.name == "my beads" and study.particles == ("my-beads",)
    assert study.material_files == (("my-beads", str((folder / "my-beads.toml").resolve())),)
    values = study.mpr.expected_values("my-beads")
    assert values["k_eff_stationary"] == [0.28, 0.35]
    assert values["d_air_flowing"] == pytest.approx(27e-6)
    assert read_material(folder / "my-beads.toml").value("particle_diameter") == 500e-6


def test_materials_command_lists_and_checks_them(tmp_path, monkeypatch, capsys):
    """``granheat materials``: the built-ins and the GRANHEAT_MATERIALS folders' files; with
    names, each property in SI, interpolated at --temperature (HSP's solid conductivity at
    450 degC: 5.21 + (4.51 - 5.21) 150/350 = 4.91 W/m/K), and whether particles give what
    a study reads; an unknown name is one line and exit code 2."""
    from granheat.cli import main

    own_material(tmp_path)
    own_material(tmp_path, "thin", drop="rolling_friction")
    monkeypatch.setenv(MATERIALS_ENV, str(tmp_path))
    main(["materials"])
    out = capsys.readouterr().out
    assert "built-in: borosilicate, cp-40-100, hsp-40-70" in out
    assert f"{tmp_path}: my-beads, thin" in out
    main(["materials", "hsp-40-70", "thin", "-T", "450degC"])
    out = capsys.readouterr().out
    assert "solid_conductivity = 4.91 W/m/K at 450 degC" in out
    assert "study: gives every property a study reads" in out
    assert "study: missing rolling_friction" in out
    with pytest.raises(SystemExit) as exc:
        main(["materials", "nosuch"])
    assert exc.value.code == 2
    assert capsys.readouterr().err.count("\n") == 1
