"""Layers as the paper names them (y = 0.5 D_p, y = D_p) and the readings of Eq. 4."""

import math

import numpy as np
import pytest

from granheat.errors import ConfigError
from granheat.micromechanics import WallGeometry, WallProfiles
from granheat.micromechanics.kinetic_theory import carnahan_starling_g0
from granheat.micromechanics.layers import LAYOUTS, layer_at, layer_bounds, layer_table
from granheat.micromechanics.readings import (
    DEFAULT_READING,
    READINGS,
    S2_SOLID_FRACTION,
    eq4_readings,
)
from granheat.micromechanics.synthetic import lattice_flow
from granheat.testing import fcc

R = 2.0e-4


def _profile():
    p = fcc((3, 8, 3), R, wall_axis=1)
    g = WallGeometry(1, tuple((w.position, w.normal) for w in p.walls), 2)
    frames = lattice_flow(p, 10, std=(1e-3, 2e-3, 1.5e-3), dt=1e-3, seed=5)
    return WallProfiles(g, bin_width=R / 10, contacts=None).run(frames).result


def test_the_layer_at_y_is_the_one_that_contains_it():
    """'paper': 0.5 D_p layers centred on 0.5, 1.0, 1.5 D_p; 'half-from-wall': edges at
    0, 0.5, 1.0 D_p; fine layouts: bins of their width from the wall."""
    assert layer_bounds("paper", 0.5) == (0.25, 0.75)
    assert layer_bounds("paper", 1.0) == (0.75, 1.25)
    assert layer_bounds("half-from-wall", 0.5) == (0.5, 1.0)
    assert layer_bounds("half-from-wall", 1.0) == (1.0, 1.5)
    assert layer_bounds("twentieth", 1.0) == pytest.approx((1.0, 1.05))
    with pytest.raises(ConfigError, match="before its first layer"):
        layer_bounds("paper", 0.1)
    with pytest.raises(ConfigError, match="unknown layer layout"):
        layer_bounds("thirds", 0.5)


def test_layers_are_the_exact_merge_of_the_fine_bins():
    """A layer of every layout equals the profile re-binned with the layer's edges (the
    merge is over particles, not an average of bins), and layer_table lists each layer
    whose range holds a fine bin centre."""
    res = _profile()
    d = res.diameter
    p = fcc((3, 8, 3), R, wall_axis=1)
    g = WallGeometry(1, tuple((w.position, w.normal) for w in p.walls), 2)
    frames = lattice_flow(p, 10, std=(1e-3, 2e-3, 1.5e-3), dt=1e-3, seed=5)
    coarse = WallProfiles(g, edges=[0.75 * d, 1.25 * d], contacts=None).run(frames).result
    merged = layer_at(res, "paper", 1.0)
    for name in ("v_fluct_y", "solid_fraction", "E_rot", "P_center"):
        assert merged[name][0] == pytest.approx(coarse.value(name)[0], rel=1e-12)
    rows = layer_table(res, "paper", ["v_fluct_y"], y_max_dp=2.0)
    assert [r["y_Dp"] for r in rows] == pytest.approx([0.5, 1.0, 1.5])
    assert set(LAYOUTS) >= {"paper", "half-from-wall", "quarter", "tenth", "twentieth"}


def test_default_reading_is_the_profiles_own_first_layer_diffusivity():
    """eq4_readings recomputes D_yy from the layer's v' and nu: on the default reading it
    equals the profile's own first-layer D_yy_transverse (the same Savage & Dai form by
    another path), isotropic with v'_x = v'_y = v'_z equals transverse, nu 'S2' is
    2278/3480, and L_D is Eq. 6 of each D_yy."""
    res = _profile()
    layer = res.first_layer()
    rows = eq4_readings(layer, 0.58, res.diameter, res.restitution, 0.01, 0.0)
    assert len(rows) == len(READINGS) == 6
    by = {(r["temperature"], r["solid_fraction_source"]): r for r in rows}
    default = by[(DEFAULT_READING.temperature, DEFAULT_READING.solid_fraction)]
    assert default["D_yy"] == pytest.approx(layer["D_yy_transverse"][0], rel=1e-12)
    assert by[("transverse", "S2")]["nu"] == pytest.approx(0.65460, abs=1e-5)
    assert S2_SOLID_FRACTION == pytest.approx(2278 / 3480)
    # the nu readings scale D by nu g0(nu) exactly
    nu1 = layer["solid_fraction"][0]
    ratio = by[("transverse", "bulk")]["D_yy"] / default["D_yy"]
    assert ratio == pytest.approx(nu1 * carnahan_starling_g0(nu1)
                                  / (0.58 * carnahan_starling_g0(0.58)), rel=1e-12)
    for r in rows:
        assert r["L_D_m"] == pytest.approx(math.sqrt(r["D_yy"] * res.diameter / 0.01),
                                           rel=1e-12)
    iso = {k: (1e-3, 1e-5) for k in ("v_fluct_x", "v_fluct_y", "v_fluct_z")}
    iso["solid_fraction"] = (0.4, 0.0)
    a, b = (eq4_readings(iso, 0.58, 4e-4, 0.5, 0.01)[i] for i in (0, 3))
    assert (a["temperature"], b["temperature"]) == ("transverse", "isotropic")
    assert a["D_yy"] == pytest.approx(b["D_yy"], rel=1e-12)
    assert np.isnan(eq4_readings(iso, 0.58, 4e-4, 0.5, math.nan)[0]["L_D_m"])
