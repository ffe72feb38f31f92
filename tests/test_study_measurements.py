"""The study's synthetic sweeps (:mod:`granheat.study.measurements`)."""

from dataclasses import replace

import numpy as np
import pytest

from granheat.mpr.forward import surface_temperature_phasor
from granheat.mpr.presets import paper_case
from granheat.study.measurements import synthetic_sweep


def test_synthetic_sweep_follows_its_noise_model():
    """Noise-free it is the forward model; with noise the normalised amplitude residuals
    have unit standard deviation (chi-square with 200 x 10 degrees of freedom: +-5 %)."""
    rng = np.random.default_rng(1)
    freqs = (0.03, 0.1, 0.3, 1, 3, 10, 20, 0.05, 0.5, 5)
    clean = synthetic_sweep("hsp-40-70", 573.15, 0.01, freqs, 1e-12, rng)
    truth = surface_temperature_phasor(replace(paper_case("hsp-40-70", 573.15, 0.01),
                                               frequencies=freqs))
    np.testing.assert_allclose(clean.amplitude, np.abs(truth), rtol=1e-9)
    z = [(s.amplitude - np.abs(truth)) / s.amplitude_std for s in
         (synthetic_sweep("hsp-40-70", 573.15, 0.01, freqs, 0.01, rng) for _ in range(200))]
    assert np.std(z) == pytest.approx(1.0, abs=0.05)
    assert "SYNTHETIC" in clean.metadata.notes


def test_the_study_campaign_is_the_manifest_it_writes(tmp_path):
    """The MPR step fits the campaign it builds (no manifest read back in the process);
    the manifest it writes for the user reads back to the same campaign."""
    from granheat.mpr.campaign import read_manifest, write_manifest
    from granheat.study.config import preset_study, quick_version
    from granheat.study.measurements import campaign_of, write_sweeps

    study = quick_version(preset_study("paper"))
    sweeps = tmp_path / "mpr" / "sweeps"
    campaign = campaign_of(write_sweeps(study, sweeps), sweeps, tmp_path / "mpr", 2)
    assert campaign.fit == ("k_eff", "d_air") and campaign.workers == 2
    back = read_manifest(write_manifest(campaign, campaign.source))
    assert back == replace(campaign, output=sweeps / "..")
    assert back.output.resolve() == campaign.output.resolve()
