"""DEM recipes: validation, injection safety, derived numbers, presets (no LAMMPS runs)."""

import math

import pytest

from granheat.dem import deck
from granheat.dem.presets import PRESETS, estimate_run_time, preset
from granheat.dem.recipe import load_recipe, recipe_from_dict, recipe_to_data
from granheat.errors import ConfigError

CHANNEL = {"kind": "channel", "flow": {"velocity": "10 mm/s"}}


def _all_commands(recipe):
    pl = deck.plan(recipe)
    return (deck.box_commands(recipe, pl) + deck.interaction_commands(recipe, pl) +
            deck.fill_commands(recipe, pl, "/tmp/fill.data") +
            deck.outlet_commands(recipe, pl, 7, 0.01) +
            deck.feed_commands(recipe, pl, 100, 7, pl.bed_height))


@pytest.mark.parametrize("where,key,value", [
    ("flow", "velocity", "0.5\nshell rm -rf /"),
    ("flow", "velocity", "0.01 ; shell touch /tmp/x"),
    ("particles", "friction", "${x}"),
    ("geometry", "width_dp", "8 $(shell)"),
    ("stiffness", "modulus_factor", [1]),
    ("particles", "material", "hsp-40-70\nshell ls"),
    ("geometry", "spanwise", "periodic & shell ls"),
])
def test_injected_text_is_rejected_before_lammps(where, key, value):
    data = {"kind": "channel", "flow": {"velocity": 0.01}}
    data.setdefault(where, {})[key] = value
    with pytest.raises(ConfigError) as info:
        recipe_from_dict(data)
    assert key in str(info.value)


def test_commands_hold_only_numbers_and_known_words():
    # every token of every command is a number, a LAMMPS keyword granheat wrote, or a path
    # it chose: no token comes from user text (the recipe holds only floats and enums)
    recipe = recipe_from_dict(dict(CHANNEL, seed=5))
    for line in _all_commands(recipe):
        assert "\n" not in line and "$" not in line and "shell" not in line


def test_unknown_keys_and_out_of_range_values_are_errors(tmp_path):
    path = tmp_path / "r.toml"
    path.write_text('kind = "channel"\n[flow]\nvelocity = "10 mm/s"\nspeed = 3\n')
    with pytest.raises(ConfigError, match="flow.speed: unknown key"):
        load_recipe(path)
    with pytest.raises(ConfigError, match="restitution"):
        recipe_from_dict({"kind": "bed", "particles": {"restitution": 1.5}})
    with pytest.raises(ConfigError, match="only a channel"):
        recipe_from_dict({"kind": "bed", "flow": {"velocity": 0.01}})
    # the drift test of the stationarity check needs two blocks in each half of its window
    with pytest.raises(ConfigError, match="sampling.window"):
        recipe_from_dict({"kind": "channel", "sampling": {"window": 3}})
    with pytest.raises(ConfigError, match="flow.stop: expected true or false"):
        recipe_from_dict({"kind": "channel", "flow": {"stop": "yes"}})
    with pytest.raises(ConfigError, match="flow.driving: expected one of 'conveyor', "
                       "'body-force'"):
        recipe_from_dict({"kind": "channel", "flow": {"driving": "gate"}})
    # a flow-periodic channel has no outlet to shut
    with pytest.raises(ConfigError, match='flow.stop: .* only driving = "conveyor"'):
        recipe_from_dict({"kind": "channel", "flow": {"stop": True, "driving": "body-force"}})
    with pytest.raises(ConfigError, match="flow.axial_stress: only a flow-periodic channel"):
        recipe_from_dict({"kind": "channel", "flow": {"axial_stress": "50 Pa"}})
    with pytest.raises(ConfigError, match="flow.axial_stress"):
        recipe_from_dict({"kind": "channel", "flow": {"axial_stress": -5,
                                                      "driving": "body-force"}})


def test_unsafe_run_paths_are_refused(tmp_path):
    with pytest.raises(ConfigError, match="run folder path"):
        deck.safe_path(tmp_path / "a b")
    with pytest.raises(ConfigError, match="run folder path"):
        deck.safe_path(tmp_path / "x;shell")


def test_recipe_round_trips_through_its_data():
    recipe = recipe_from_dict({"kind": "channel", "seed": 9,
                               "flow": {"velocity": "7 mm/s", "stop": True},
                               "particles": {"size_class": [
                                   {"diameter": "350 um", "fraction": 1},
                                   {"diameter": "450 um", "fraction": 3}]}})
    again = recipe_from_dict(recipe_to_data(recipe))
    assert again == recipe
    # the packing test is off unless asked for, and then it round-trips too (TOML has no
    # None: an unset tolerance is left out of the data)
    assert recipe.sampling.packing_tolerance is None
    assert "packing_tolerance" not in recipe_to_data(recipe)["sampling"]
    asked = recipe_from_dict({"kind": "channel", "sampling": {"packing_tolerance": 0.002}})
    assert recipe_from_dict(recipe_to_data(asked)).sampling.packing_tolerance == 0.002
    # number-mean diameter of the classes (exact arithmetic)
    assert recipe.particles.diameter == pytest.approx(0.25 * 350e-6 + 0.75 * 450e-6)


def test_table_i_defaults_and_stiffness_scaling():
    recipe = recipe_from_dict(CHANNEL)
    assert recipe.particles.youngs_modulus == 240e9  # Table I
    assert recipe.particles.rolling_friction == 0.28
    pl = deck.plan(recipe)
    assert pl.youngs_modulus == pytest.approx(24e6)  # default factor 1e-4
    # time step: the smaller of 0.2 t_R and t_c/20 (both at the scaled E), exact
    assert pl.timestep == pytest.approx(min(0.2 * pl.rayleigh_time, pl.hertz_time / 20))
    # scaling E by 1e-4 multiplies t_R by 1e2 exactly (t_R ~ E^-1/2)
    stiff = deck.plan(recipe_from_dict(dict(CHANNEL, stiffness={"modulus_factor": 1.0})))
    assert pl.rayleigh_time / stiff.rayleigh_time == pytest.approx(100.0, rel=1e-12)


def test_epsd2_rolling_stiffness_equals_tangential_stiffness_at_typical_overlap():
    recipe = recipe_from_dict(CHANNEL)
    pl = deck.plan(recipe)
    from granheat.dem import contact

    g = contact.effective_shear_modulus(pl.youngs_modulus, 0.26)
    k_t = contact.tangential_stiffness(pl.typical_overlap, pl.diameter / 4, g)
    assert pl.pair_law.rolling_stiffness == pytest.approx(k_t, rel=1e-12)
    # the typical overlap stays small at the default stiffness (< 0.5 % of D_p)
    assert pl.typical_overlap / pl.diameter < 5e-3


def test_flow_interval_meters_the_target_rate():
    # one removal per N steps at rate r: N = 1/(r dt), rounded (exact within 0.5 step)
    assert deck.flow_interval(1000.0 / deck.FEED_EXCESS, 1e-6) == 1000
    with pytest.raises(ConfigError, match="flow.velocity"):
        deck.flow_interval(1e6, 1e-6)


def test_presets_are_valid_and_paper_presets_are_the_papers_size():
    for name in PRESETS:
        preset(name)
    pl = deck.plan(preset("paper-hsp-40-70"))
    # "over 45,000 particles" in a 15 D_p x 15 D_p channel (paper, p. 3)
    assert pl.n_particles > 45000
    assert pl.width == pytest.approx(15 * 404e-6)
    assert estimate_run_time(preset("paper-hsp-40-70")) > 10 * estimate_run_time(
        preset("demo"))
    with pytest.raises(ConfigError, match="unknown DEM preset"):
        preset("nope")
    assert math.isclose(preset("demo", velocity=0.005).flow.velocity, 0.005)


def test_parts_made_with_replace_are_the_ones_the_reader_gives():
    """A recipe changed with dataclasses.replace (other particles, another velocity,
    stopped) equals the one the TOML reader makes of the same data."""
    from dataclasses import replace

    from granheat.dem.recipe import Particles, stopped_channel

    channel = recipe_from_dict(CHANNEL)
    read = recipe_from_dict({"kind": "channel", "flow": {"velocity": "20 mm/s"},
                             "particles": {"material": "cp-40-100", "friction": 0.4}})
    assert replace(channel, particles=Particles.of_material("cp-40-100", friction=0.4),
                   flow=replace(channel.flow, velocity=0.02)) == replace(
        read, wall=channel.wall)  # (the reader's wall takes the particles' friction)
    stopped = recipe_from_dict({"kind": "channel", "flow": {"velocity": "10 mm/s",
                                                            "stop": True},
                                "sampling": {"frames": 3, "interval": 0.005}})
    assert stopped_channel(channel, {"frames": 3, "interval": 0.005}) == stopped
    with pytest.raises(ConfigError, match="block_time: a fork keeps the source's"):
        stopped_channel(channel, {"block_time": 0.01})


@pytest.mark.parametrize("part, key, value", [
    ("particles", "restitution", 1.5), ("particles", "youngs_modulus", 1e300),
    ("particles", "twisting", "spin"), ("wall", "friction", 11.0),
    ("geometry", "width_dp", 2.0), ("geometry", "spanwise", "open"),
    ("stiffness", "hertz_steps", 5), ("flow", "velocity", -0.01),
    ("flow", "driving", "gate"), ("flow", "axial_stress", 50.0),
    ("sampling", "window", 3), ("sampling", "contacts", "yes"),
    ("sampling", "packing_tolerance", 2.0),
])
def test_a_part_given_an_invalid_value_raises_the_readers_error(part, key, value):
    """Each part of a recipe checks itself: a value out of range given in Python raises
    the message the reader gives for it in a file (which also names the file)."""
    from dataclasses import replace

    channel = recipe_from_dict(CHANNEL)
    with pytest.raises(ConfigError) as made:
        replace(getattr(channel, part), **{key: value})
    data = {**CHANNEL, part: {**CHANNEL.get(part, {}), key: value}}
    with pytest.raises(ConfigError) as read:
        recipe_from_dict(data)
    assert str(read.value) == f"<recipe>: {made.value}"
    assert str(made.value).startswith(part)
