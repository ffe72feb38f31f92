"""Study files (:mod:`granheat.study.config`): the examples, the presets and the errors."""

from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from granheat.errors import ConfigError
from granheat.study.config import preset_study, quick_version, read_study

EXAMPLE = Path(__file__).parent.parent / "docs" / "examples" / "study" / "hsp-quick.toml"


def test_example_study_file_is_the_quick_preset():
    study = read_study(EXAMPLE)
    quick = preset_study("quick")
    assert study.particles == quick.particles
    assert study.mpr.velocities == quick.mpr.velocities
    assert study.dem == quick.dem
    assert np.allclose(study.mpr.temperatures, quick.mpr.temperatures)


def test_paper_matrix_example_is_the_paper_study_with_the_demo_channel():
    study = read_study(EXAMPLE.with_name("paper-demo-dem.toml"))
    paper = preset_study("paper")
    assert study.particles == paper.particles
    assert study.mpr == paper.mpr and study.conduction.temperatures == pytest.approx(
        paper.conduction.temperatures)
    assert study.dem.velocities == pytest.approx(paper.dem.velocities)
    assert study.dem.preset == "demo"


def test_short_channel_example_is_the_paper_study_on_a_changed_channel():
    """docs/examples/study/paper-short-channel.toml: the paper's matrix, and its DEM cases
    are the paper channel with only the [dem.channel] changes (height, stiffness, blocks,
    sampling); the particles, velocities and the stopped U = 0 case stay the study's."""
    from granheat.study.plan import dem_recipe
    from granheat.study.runner import fingerprint

    study = read_study(EXAMPLE.with_name("paper-short-channel.toml"))
    paper = preset_study("paper")
    assert study.particles == paper.particles and study.mpr == paper.mpr
    assert study.dem.velocities == pytest.approx(paper.dem.velocities)
    assert fingerprint(study) != fingerprint(paper)
    for p in study.particles:
        for u in (0.005, 0.035):
            short, full = dem_recipe(study, p, u), dem_recipe(paper, p, u)
            assert short.particles == full.particles and short.flow == full.flow
            assert short.geometry == replace(full.geometry, height_dp=40.0)
            assert short.stiffness == replace(full.stiffness, modulus_factor=1e-5)
            assert short.sampling == replace(full.sampling, block_time=0.05, window=5,
                                             max_transient_time=2.0, frames=20)
        still = dem_recipe(study, p, 0.0)
        assert still.flow.stop and still.flow.velocity == 0.005
        assert still.geometry.height_dp == 40.0 and still.sampling.frames == 3


def test_a_study_without_channel_changes_hashes_as_before():
    """The paper study's fingerprint (recorded with its steps since the second session)
    must not change when [dem.channel] is added to the code but not to the study, or its
    finished steps would run again."""
    from granheat.study.runner import fingerprint

    assert preset_study("paper").dem.channel == ()
    assert fingerprint(preset_study("paper")).startswith("f8fba60c")


def test_quick_version_of_the_paper_study_has_a_common_velocity():
    q = quick_version(preset_study("paper"))
    assert q.particles == ("hsp-40-70",) and q.dem.preset == "demo"
    assert set(q.mpr.velocities) == set(q.dem.velocities) == {0.0, 0.015}


@pytest.mark.parametrize("edit, message", [
    (("[dem]", "[dem]\nbogus = 1"), "dem.bogus: unknown key"),
    (('velocities = ["0 mm/s", "10 mm/s"]\nreplicates', 'velocities = ["10 mm/s"]\nreplicates'),
     "including 0"),
    (('particles = ["hsp-40-70"]', 'particles = ["sand"]'), "unknown 'sand'"),
    (("[dem]", "[dem.channel]\nparticles = { material = 'x' }\n[dem]"),
     "dem.channel.particles: unknown key"),
    (("[dem]", "[dem.channel]\nflow = { velocity = '1 m/s' }\n[dem]"),
     "dem.channel.flow.velocity: the study sets it"),
    (("[dem]", "[dem.channel]\ngeometry = { height_dp = -4 }\n[dem]"),
     "dem.channel.geometry.height_dp"),
    (("[dem]", "[dem.channel]\nsampling = { frame = 3 }\n[dem]"),
     "dem.channel.sampling.frame: unknown key"),
    (("[dem]", "[dem.channel]\nstiffness = 3\n[dem]"), "dem.channel.stiffness: expected a table"),
])
def test_bad_study_files_are_rejected(tmp_path, edit, message):
    text = EXAMPLE.read_text().replace(*edit)
    path = tmp_path / "study.toml"
    path.write_text(text)
    with pytest.raises(ConfigError, match=message):
        read_study(path)
