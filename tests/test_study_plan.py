"""The plan of a study's DEM cases (:mod:`granheat.study.plan`): the stationary case's
recipe and the estimated run time."""

import pytest

from granheat.study.config import preset_study


def test_estimate_follows_how_the_dem_runs_are_spread():
    """One rank: the sum of the runs' estimates; N ranks each: that sum over N; enough
    side-by-side workers: the longest run."""
    from granheat.dem.presets import estimate_run_time, estimated_steps
    from granheat.study.plan import dem_recipe, dem_runs, estimate_seconds

    study = preset_study("paper")
    # the stationary cases are forked from their finished flowing source: they only come
    # to rest and sample, a small part of a whole channel run
    runs = [estimate_run_time(r, steps=estimated_steps(r, forked=u == 0.0))
            for r, u in ((dem_recipe(study, p, u), u) for p, u, _ in dem_runs(study))]
    whole = estimate_run_time(dem_recipe(study, "hsp-40-70", 0.0))
    assert 0 < runs[0] < 0.1 * whole
    assert estimate_seconds(study)["dem"] == pytest.approx(sum(runs))
    assert estimate_seconds(study, ranks=2)["dem"] == pytest.approx(sum(runs) / 2)
    assert estimate_seconds(study, workers=100)["dem"] == pytest.approx(max(runs))
    assert estimate_seconds(study)["fits"] == 2 * 3 * 4 * 3


def test_estimate_of_a_resumed_study_counts_only_what_is_left(tmp_path):
    """With the study's folder, a finished DEM run counts 0 and a started one its
    remaining_run_time; the others their whole estimate. The printed line says "left"."""
    import json

    from granheat.dem.presets import estimate_run_time, estimated_steps
    from granheat.dem.run import prepare_run
    from granheat.dem.status import remaining_run_time
    from granheat.study.plan import dem_recipe, dem_runs, estimate_seconds, estimate_text

    study = preset_study("paper")
    cases = dem_runs(study)
    folders = [prepare_run(dem_recipe(study, p, u), tmp_path / "dem" / name)
               for p, u, name in cases[:2]]
    (folders[0] / "state.json").write_text(json.dumps(
        {"phase": "done", "step": 36839, "frames": 3, "blocks": []}))
    (folders[1] / "state.json").write_text(json.dumps(
        {"phase": "transient", "step": 400_000, "frames": 0, "blocks": []}))
    left = remaining_run_time(folders[1])
    assert 0 < left < estimate_run_time(dem_recipe(study, *cases[1][:2]))
    rest = sum(estimate_run_time(r, steps=estimated_steps(r, forked=u == 0.0))
               for r, u in ((dem_recipe(study, p, u), u) for p, u, _ in cases[2:]))
    e = estimate_seconds(study, folder=tmp_path)
    assert e["serial"] == pytest.approx(left + rest)
    assert e["dem_done"] == 1
    assert "estimated run time left:" in estimate_text(study, folder=tmp_path)
    assert "1 done" in estimate_text(study, folder=tmp_path)
    assert "left" not in estimate_text(study)
    # and the wall-clock time it would end at, from now
    import time
    before = time.strftime("%Y-%m-%d %H:%M", time.localtime(time.time() + e["total"]))
    text = estimate_text(study, folder=tmp_path)
    after = time.strftime("%Y-%m-%d %H:%M", time.localtime(time.time() + e["total"]))
    assert f"done about {before}" in text or f"done about {after}" in text  # a minute turning


def test_the_stationary_case_is_the_channel_stopped_after_its_slowest_flow():
    """U = 0 is the study's channel with ``flow.stop``, flowing first at the slowest DEM
    velocity of the study; the flowing cases are the same channel at their velocity."""
    from granheat.study.plan import dem_recipe

    study = preset_study("paper")
    still, flowing = dem_recipe(study, "hsp-40-70", 0.0), dem_recipe(study, "hsp-40-70", 0.005)
    assert still.kind == "channel" and still.flow.stop
    assert still.flow.velocity == min(u for u in study.dem.velocities if u > 0) == 0.005
    assert not flowing.flow.stop
    assert still.geometry == flowing.geometry
    # sampled as a bed at rest (3 frames); what shaped the flow is the flowing case's
    assert (still.sampling.frames, still.sampling.interval) == (3, 0.005)
    for key in ("settle_energy", "block_time", "window", "tolerance"):
        assert getattr(still.sampling, key) == getattr(flowing.sampling, key)


def test_each_case_recipe_made_by_replace_is_the_one_the_reader_gives():
    """The case recipes are the study's channel changed with dataclasses.replace; each
    equals the recipe the TOML reader makes of the same data (the channel with the case's
    particles and velocity; for U = 0 stopped, sampled as a bed at rest), the wall's
    contact values that [dem.channel] leaves unset following the particles."""
    from dataclasses import replace

    from granheat.dem.recipe import recipe_from_dict
    from granheat.study.config import channel_data
    from granheat.study.plan import STOPPED_SAMPLING, dem_recipe, dem_runs

    study = preset_study("paper")
    study = replace(study, dem=replace(study.dem, channel=(
        ("geometry", (("height_dp", 40),)), ("wall", (("friction", 0.3),)))))
    for p, u, _ in dem_runs(study):
        data = channel_data("paper", study.dem.channel)
        data["particles"]["material"] = p
        data["flow"]["velocity"] = u or 0.005
        if u == 0.0:
            data["flow"]["stop"] = True
            data["sampling"] = {**data["sampling"], **STOPPED_SAMPLING}
        name = f"paper-{p}-{u * 1e3:g}mm_s"
        assert dem_recipe(study, p, u) == recipe_from_dict(data, name=name)
        assert dem_recipe(study, p, u).wall.friction == 0.3
