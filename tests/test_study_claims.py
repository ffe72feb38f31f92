"""The rules of the study's claims (:mod:`granheat.study.claims`), each on rows made by
hand."""

import math

import pytest

from granheat.study import claims as claims_mod


def _layers(run, layout, values, errors=None):
    """layers.csv rows of ``run`` in ``layout`` ("paper" or "half-from-wall") for the
    layers at 0.5, 1.0, 1.5 D_p: ``values`` {column: (v(0.5), v(1.0), v(1.5))}, ``errors``
    the same for the standard errors (default 0)."""
    rows = []
    for i, y in enumerate((0.5, 1.0, 1.5)):
        lo = y - 0.25 if layout == "paper" else y
        row = {"run": run, "layout": layout, "layer_lo_Dp": str(lo),
               "layer_hi_Dp": str(lo + 0.5)}
        for c, v in values.items():
            row[c] = str(v[i])
            row[f"{c}_err"] = str((errors or {}).get(c, (0.0,) * 3)[i])
        rows.append(row)
    return rows


DEM_RUNS = [{"run": "r", "particles": "hsp-40-70", "U_target_m_s": "0.01"},
            {"run": "s", "particles": "hsp-40-70", "U_target_m_s": "0.0"}]


@pytest.mark.parametrize("paper, other, err, verdict", [
    ((1.0, 1.5, 1.2), (1.0, 1.5, 1.2), 0.05, "holds"),
    ((1.5, 1.0, 0.8), (1.5, 1.0, 0.8), 0.05, "does not hold"),
    ((1.0, 1.05, 0.9), (1.0, 1.05, 0.9), 0.05, "inconclusive"),  # 0.05 against 2 x 0.071
    ((1.0, 1.5, 1.2), (1.5, 1.0, 0.8), 0.05, "inconclusive"),    # flips between layouts
])
def test_fluctuation_peak_rule_wants_the_second_layer(paper, other, err, verdict):
    """Fig. 4a-b on the paper's layers: v'_y [mm/s] at 0.5, 1.0, 1.5 D_p, each layer with a
    standard error of 0.05 mm/s (combined 0.071 for a difference). The second layer must
    exceed both neighbours by 2 combined errors; within them the verdict is inconclusive,
    and so it is when the 0.5 D_p layers with edges at the wall ('half-from-wall') decide
    the other way. Without layers, or without a flowing run, it is not testable."""
    rows = (_layers("r", "paper", {"v_fluct_y": [v * 1e-3 for v in paper]},
                    {"v_fluct_y": (err * 1e-3,) * 3})
            + _layers("r", "half-from-wall", {"v_fluct_y": [v * 1e-3 for v in other]},
                      {"v_fluct_y": (err * 1e-3,) * 3}))
    claim = claims_mod.fluctuation_peak(rows, DEM_RUNS)
    assert claim.verdict == verdict
    assert "layout paper" in claim.rule
    if paper != other:
        assert "half-from-wall: does not hold" in claim.alternatives
    assert claims_mod.fluctuation_peak([], DEM_RUNS).verdict == claims_mod.NOT_TESTABLE
    assert claims_mod.fluctuation_peak(rows, DEM_RUNS[1:]).verdict == claims_mod.NOT_TESTABLE


def test_p_center_is_tested_against_the_bed_at_rest():
    """The issue's numbers: a stopped HSP bed reads 0.551 +- 0.030 in its first layer. A
    flowing first layer at 0.560 +- 0.010 is above 0.5 by 6 errors (holds), but not above
    the bed at rest (0.009 against 2 x 0.032: inconclusive); at 0.66 +- 0.01 it is (holds).
    Without the stationary run the flow test is not testable."""
    def rows(p, e):
        return (_layers("r", "paper", {"P_center": (p, 0.5, 0.5)}, {"P_center": (e, 0, 0)})
                + _layers("s", "paper", {"P_center": (0.551, 0.5, 0.5)},
                          {"P_center": (0.030, 0, 0)}))

    assert claims_mod.p_center_above_half(rows(0.56, 0.01), DEM_RUNS).verdict == "holds"
    assert claims_mod.p_center_above_rest(rows(0.56, 0.01), DEM_RUNS).verdict == "inconclusive"
    assert claims_mod.p_center_above_rest(rows(0.66, 0.01), DEM_RUNS).verdict == "holds"
    alone = claims_mod.p_center_above_rest(rows(0.66, 0.01), DEM_RUNS[:1])
    assert alone.verdict == claims_mod.NOT_TESTABLE and "stationary" in alone.found


def _fig4d(ld_hsp, ld_cp, d_hsp=10.5e-6, d_cp=16.8e-6, notes=""):
    return [{"particles": p, "U_m_s": "0.01", "L_D_m": str(ld), "L_D_m_err": "0",
             "L_D_msd_m": "nan", "L_D_msd_m_err": "nan", "dD_air_m": str(dd),
             "dD_air_m_err": "0.5e-6", "notes": notes}
            for p, ld, dd in (("hsp-40-70", ld_hsp, d_hsp), ("cp-40-100", ld_cp, d_cp))]


def _readings(values):
    """readings.csv rows: {(T, nu source): (L_D HSP, L_D CP)} at 10 mm/s."""
    return [{"particles": p, "U_target_m_s": "0.01", "temperature": t,
             "solid_fraction_source": nu, "L_D_m": str(ld[i]), "L_D_m_err": "0"}
            for (t, nu), ld in values.items() for i, p in enumerate(("hsp-40-70", "cp-40-100"))]


def test_diffusion_length_rule_is_decided_under_every_reading():
    """L_D against ΔD_air (HSP 10.5 um, CP 16.8 um, the paper's increments; errors 0.5 um):
    L_D = 12 and 10.5 um hold on the default reading; if another reading of Eq. 4 gives
    47 um (4.5 x, the issue's least favourable case) the verdict flips and is inconclusive.
    The cross-particle test: L_D(CP)/L_D(HSP) = 0.875 against ΔD_air(CP)/ΔD_air(HSP) =
    1.6 +- 0.09 (first-order from the 0.5 um errors) is 0.55 +- 0.03 of it (inconclusive,
    within 2 s.e. of 1/2); 7 um for CP gives 0.58/1.6 = 0.36 +- 0.02 (does not hold) on
    every reading that keeps the two types' ratio."""
    fig4d = _fig4d(12e-6, 10.5e-6)
    default = {("transverse", "first-layer"): (12e-6, 10.5e-6)}
    agree = _readings({**default, ("isotropic", "bulk"): (11e-6, 9.625e-6)})
    flips = _readings({**default, ("isotropic", "bulk"): (47e-6, 41e-6)})
    assert claims_mod.diffusion_explains_air_gap(fig4d, agree).verdict == "holds"
    claim = claims_mod.diffusion_explains_air_gap(fig4d, flips)
    assert claim.verdict == "inconclusive"
    assert "T isotropic, nu bulk: does not hold" in claim.alternatives
    cross = claims_mod.cross_particle_ratio(fig4d, agree)
    assert cross.verdict == "inconclusive" and "L_D ratio 0.87" in cross.found
    slow = _fig4d(12e-6, 7e-6)
    apart = _readings({**{k: (12e-6, 7e-6) for k in default},
                       ("isotropic", "bulk"): (11e-6, 6.4e-6)})
    assert claims_mod.cross_particle_ratio(slow, apart).verdict == "does not hold"
    assert claims_mod.cross_particle_ratio(fig4d[:1], agree).verdict == claims_mod.NOT_TESTABLE


def test_diffusion_length_claims_say_why_they_cannot_be_tested():
    """A run without L_D (its notes give the reason) makes the claim not testable, with the
    reason in the found text; so does a table without flowing rows."""
    fig4d = _fig4d("nan", "nan", notes="no L_D, predicted D_air or MSD diffusivity: U not "
                   "resolved: 1 frame(s) give no error of U")
    claim = claims_mod.diffusion_explains_air_gap(fig4d)
    assert claim.verdict == claims_mod.NOT_TESTABLE and "U not resolved" in claim.found
    assert claims_mod.trajectory_diffusion_explains_air_gap([]).verdict == \
        claims_mod.NOT_TESTABLE


@pytest.mark.parametrize("flowing, std, n, verdict", [
    (31.0e-6, 1.0e-6, 3, "inconclusive"),    # +51 +- 5 %, the paper's HSP values: at 50 %
    (29.0e-6, 1.0e-6, 3, "inconclusive"),    # +41.5 +- 4.9 %: within 2 s.e. of 50 %
    (27.0e-6, 1.0e-6, 3, "does not hold"),   # +31.7 +- 4.7 %: 3.9 s.e. below
    (40.0e-6, 1.0e-6, 3, "holds"),           # +95 +- 6 %: 7 s.e. above
    (29.0e-6, float("nan"), 1, "does not hold"),  # one replicate: no scatter, strict
])
def test_dair_rise_rule_decides_at_two_standard_errors(flowing, std, n, verdict):
    """The D_air rise against the paper's "more than 50 %": stationary 20.5 um, flowing
    ``flowing``, each the mean of ``n`` replicate fits of sample s.d. ``std``. The rise's
    standard error, by first-order propagation of the two means' (std/sqrt(3) = 0.577 um
    each), is (1 + r) sqrt((0.577/20.5)^2 + (0.577/D)^2): 4.9 % at 29 um, 4.7 % at 27 um
    (worked here by hand). Beyond 2 s.e. of 50 % decides; within them it is inconclusive.
    The k_eff rule uses the same errors: a 20 +- 1.5 % fall is 6 % inside 14-26 % (holds),
    a 40 % fall is 14 % outside (does not hold)."""
    def row(parameter, u, mean, sd):  # fits whose own errors are below the scatter
        return {"fit": "individual", "material": "hsp-40-70", "temperature_K": "573.15",
                "velocity_m_s": str(u), "parameter": parameter, "mean": str(mean),
                "std": str(sd), "n": str(n), "stderr": str(sd / math.sqrt(n))}

    rows = [row("d_air", 0.0, 20.5e-6, std), row("d_air", 0.015, flowing, std)]
    assert claims_mod.dair_increase(rows).verdict == verdict
    k = [row("k_eff", 0.0, 0.30, 0.006), row("k_eff", 0.015, 0.24, 0.006)]
    assert claims_mod.keff_reduction(k).verdict == "holds"
    k[1] = row("k_eff", 0.015, 0.18, 0.006)
    assert claims_mod.keff_reduction(k).verdict == "does not hold"
    assert claims_mod.dair_increase(rows[:1]).verdict == claims_mod.NOT_TESTABLE
    # a flowing fit at zero is a fall of 100 %, not a division by zero
    zero = [rows[0], row("d_air", 0.015, 0.0, std)]
    assert claims_mod.dair_increase(zero).verdict == "does not hold"


def test_mpr_claims_combine_each_fits_error_with_the_replicate_scatter():
    """Three replicate fits at rest (20.4, 20.5, 20.6 um) and flowing (32.7, 32.8, 32.9
    um): a D_air rise of 60 %, 10 % above the claim's 50 %. Their scatter alone gives the
    rise a standard error of 1.6 hypot(0.058/20.5, 0.058/32.8) = 0.5 %, which decides; each
    fit's own error of 2 um (about the 4 % of a fit at 10 mm/s) gives the means 2/sqrt(3) =
    1.15 um and the rise 1.6 hypot(1.15/20.5, 1.15/32.8) = 10.6 %: 10 % lies within 2 of
    those, so the claim is inconclusive. The combined errors come from the campaign's
    summary (mpr/summary.csv), through its CSV text as the study reads it."""
    import csv
    import io

    from granheat.mpr.campaign import SUMMARY_FIELDS, rows_to_csv, summarise

    fits = [{"fit": "individual", "material": "hsp-40-70", "temperature_K": 573.15,
             "velocity_m_s": u, "parameter": "d_air", "value": v * 1e-6, "stderr": 2e-6,
             "converged": True}
            for u, values in ((0.0, (20.4, 20.5, 20.6)), (0.01, (32.7, 32.8, 32.9)))
            for v in values]
    summary = list(csv.DictReader(io.StringIO(rows_to_csv(summarise(fits), SUMMARY_FIELDS))))
    claim = claims_mod.dair_increase(summary)
    assert claim.verdict == "inconclusive" and "+60 ± 11 %" in claim.found
    scatter_only = [dict(r, stderr=r["stderr_scatter"]) for r in summary]
    assert claims_mod.dair_increase(scatter_only).verdict == "holds"


@pytest.mark.parametrize("flowing, verdict", [((0.15, 0.16, 0.14), "holds"),
                                              ((0.195, 0.205, 0.185), "inconclusive"),
                                              ((0.21, 0.22, 0.20), "inconclusive"),
                                              ((0.25, 0.26, 0.24), "does not hold"),
                                              ((), "not testable here")])
def test_dem_keff_rule_wants_a_fall_beyond_the_scatter(flowing, verdict):
    """Fig. 3c from the packings: the fastest run's near-wall slabs must conduct less than
    the stationary run's by more than the combined standard error of the two means. The
    stationary slabs 0.20, 0.19, 0.21 (mean 0.200, s.e. 0.0058; combined s.e. with three
    flowing slabs of the same spread 0.0082): a flowing mean of 0.150 lies 6 s.e. below
    (holds), 0.195 and 0.210 within 2 s.e. (inconclusive), 0.250 6 s.e. above (does not
    hold); without a flowing run there is nothing to compare. Bulk cubes and other runs'
    slower velocities are ignored."""
    def row(u, sample, k, position=0):
        return {"particles": "hsp-40-70", "temperature_K": "573.15", "U_target_m_s": str(u),
                "sample": sample, "k_eff": str(k), "position": str(position), "wall": "0"}

    rows = [row(0.0, "near_wall", k, i) for i, k in enumerate((0.20, 0.19, 0.21))]
    rows += [row(0.0, "bulk", 0.30), row(0.005, "near_wall", 0.30), row(0.01, "bulk", 0.01)]
    rows += [row(0.01, "near_wall", k, i) for i, k in enumerate(flowing)]
    if not flowing:
        rows = [r for r in rows if r["U_target_m_s"] == "0.0"]
    assert claims_mod.dem_keff_falls(rows).verdict == verdict
    # the same rule on the 3 D_p slabs reads only those rows (none here)
    assert claims_mod.dem_keff_falls(rows, "mpr_depth").verdict == claims_mod.NOT_TESTABLE


@pytest.mark.parametrize("flowing, verdict", [((0.905, 0.900, 0.910), "holds"),
                                              ((0.85, 0.84, 0.86), "does not hold"),
                                              ((0.905,), "not testable here"),
                                              ((), "not testable here")])
def test_network_voxel_rule_pairs_the_slabs(flowing, verdict):
    """The ratio network/voxel of the stationary slabs 0.91, 0.915, 0.905 (mean 0.910, s.e.
    0.0029); with three flowing slabs of the same spread the combined s.e. is 0.0041. A
    flowing mean of 0.905 is within two of it (holds); 0.850 is 15 s.e. lower, the network
    falling faster than the voxel (does not hold). One flowing slab has no error, and
    without a flowing run there is nothing to compare (not testable here). Slower runs are
    ignored."""
    def row(u, ratio, position):
        return {"particles": "hsp-40-70", "U_target_m_s": str(u), "ratio": str(ratio),
                "position": str(position), "wall": "0"}

    rows = [row(0.0, r, i) for i, r in enumerate((0.91, 0.915, 0.905))]
    rows += [row(0.005, 0.5, 0)] if flowing else []
    rows += [row(0.01, r, i) for i, r in enumerate(flowing)]
    assert claims_mod.network_tracks_voxel(rows).verdict == verdict


@pytest.mark.parametrize("gap, verdict", [(15, "holds"), (6, "holds"), (None, "holds"),
                                          (9, "does not hold")])
def test_near_wall_rule_takes_the_interior_k_where_the_cube_is_not_bulk(gap, verdict):
    """Near-wall slabs at 0.20 W/m/K against a 5 D_p cube at 0.30 and a wall-to-wall interior
    k of 0.45 (both hold). The cube's faces lie (gap - 5)/2 from the walls: 5 D_p in the
    15 D_p channel (the cube is bulk), 0.5 D_p in a 6 D_p one and 2 D_p in a 9 D_p one. The
    rule takes the interior k only where that distance is below 2 D_p (the 6 D_p channel),
    and the cube without wall-to-wall rows. A cube at 0.15 in the 9 D_p channel is still
    the bulk, so the slabs (0.20) conduct more than it and the claim does not hold."""
    cube = 0.15 if gap == 9 else 0.30
    keff = [{"run": "r", "temperature_K": "573.15", "sample": s, "k_eff": str(k),
             "size_Dp": size} for s, k, size in (("near_wall", 0.20, "10x8x1.3"),
                                                 ("bulk", cube, "5"))]
    walls = [] if gap is None else [
        {"run": "r", "temperature_K": "573.15", "size_Dp": f"10x8x{gap}", "k_interior": "0.45"}]
    claim = claims_mod.near_wall_below_bulk(keff, walls)
    assert claim.verdict == verdict
    ratio = 0.20 / (0.45 if gap == 6 else cube)
    assert f"from {ratio:.2f} to {ratio:.2f}" in claim.found
    assert ("interior k in 1" in claim.found) == (gap == 6)


@pytest.mark.parametrize("packing, verdict", [(37e-6, "holds"), (45e-6, "does not hold"),
                                              (9e-6, "does not hold"), (None, "not testable here")])
def test_stationary_gap_rule_compares_the_packing_with_the_fit_at_rest(packing, verdict):
    """The stationary D_air of the packing's wall resistance against the MPR fit at U = 0
    (20.5 um, the paper's HSP value): within a factor of 2 holds (37 um, the paper-size
    result), beyond it (45 um, 9 um) does not; the flowing rows are ignored, and without a
    stationary packing there is nothing to compare."""
    rows = [{"particles": "hsp-40-70", "source": "MPR fit", "U_m_s": "0.0",
             "D_air_m": "2.05e-05"},
            {"particles": "hsp-40-70", "source": "DEM packing", "U_m_s": "0.005",
             "D_air_m": "2.0e-05"}]
    if packing is not None:
        rows.append({"particles": "hsp-40-70", "source": "DEM packing", "U_m_s": "0.0",
                     "D_air_m": str(packing)})
    assert claims_mod.stationary_gap_is_the_packing(rows).verdict == verdict


@pytest.mark.parametrize("increment, verdict", [(6.6e-6, "holds"), (4e-6, "does not hold"),
                                                ("nan", "not testable here")])
def test_packing_increment_rule_reads_its_own_column(increment, verdict):
    """The packing's ΔD_air against the measured ΔD_air (10.5 um): 6.6 um (the paper-size
    result at 5 mm/s) is within a factor of 2, 4 um is not; the L_D columns beside it do
    not enter."""
    rows = [{"particles": "hsp-40-70", "U_m_s": "0.005", "L_D_m": "1e-3", "L_D_msd_m": "1e-3",
             "dD_air_m": "1.05e-05", "dD_air_packing_m": str(increment)}]
    assert claims_mod.packing_increment_explains_air_gap(rows).verdict == verdict


@pytest.mark.parametrize("k_650, d_650, verdict", [(0.39, 22e-6, "holds"),
                                                  (0.42, 22e-6, "does not hold"),
                                                  (0.39, 9e-6, "does not hold")])
def test_stationary_view_rule_wants_the_fits_at_rest_at_every_temperature(k_650, d_650,
                                                                         verdict):
    """The stationary bed seen at rest through the MPR model against the MPR fits at U = 0
    (0.298 and 0.370 W/m/K, 20.9 and 21.2 um: the paper-size values at 300 and 650 degC):
    0.302/16.4 um at 300 degC passes (+1 %, 0.78 x); at 650 degC 0.39 W/m/K (+5 %) with
    22 um passes, 0.42 (+13.5 %) fails the 10 % and 9 um (0.42 x) the factor of 2. Flowing
    runs and views of a moving bed are ignored."""
    def view(u, t, k, d, seen=0.0, wall=0):
        return {"particles": "hsp-40-70", "U_target_m_s": str(u), "temperature_K": t,
                "position": "0", "wall": str(wall), "k_eff": str(k), "D_air_m": str(d),
                "seen_at_m_s": str(seen)}

    def fit(t, parameter, mean):
        return {"fit": "individual", "material": "hsp-40-70", "temperature_K": t,
                "velocity_m_s": "0.0", "parameter": parameter, "mean": str(mean)}

    rows = [view(0.0, "573.15", 0.302, 16.4e-6), view(0.0, "923.15", k_650, d_650),
            view(0.01, "573.15", 0.9, 1e-3), view(0.0, "573.15", 0.9, 1e-3, seen=0.01)]
    mpr = [fit("573.15", "k_eff", 0.298), fit("573.15", "d_air", 20.9e-6),
           fit("923.15", "k_eff", 0.370), fit("923.15", "d_air", 21.2e-6)]
    claim = claims_mod.mpr_view_stationary(rows, mpr)
    assert claim.verdict == verdict
    assert "300 °C: k_eff 0.302 vs 0.298" in claim.found
    assert claims_mod.mpr_view_stationary(rows, []).verdict == claims_mod.NOT_TESTABLE


@pytest.mark.parametrize("flowing_k, flowing_d, k_verdict, d_verdict", [
    ((0.25, 0.26), (31e-6, 32e-6), "holds", "holds"),
    ((0.30, 0.31), (17e-6, 18e-6), "inconclusive", "does not hold"),
    ((0.35, 0.36), (31e-6, 32e-6), "does not hold", "holds")])
def test_mpr_view_rules_compare_the_fastest_run_with_the_stationary(flowing_k, flowing_d,
                                                                    k_verdict, d_verdict):
    """The packings through the MPR model: k_eff must fall and D_air rise by more than 50 %,
    decided at 2 combined standard errors of two walls each (stationary 0.30 ± 0.005 and
    20 ± 0.5 um; combined 0.0071 and 0.71 um): 0.255 (6.4 s.e. lower) and 31.5 um (2.1 s.e.
    above 30) hold; 0.305 is within the errors (inconclusive), 0.355 and 17.5 um are beyond
    them on the wrong side (do not hold). A 5 mm/s run in between
    and the 650 °C rows are ignored (the fastest run, the lowest temperature), and so are
    the rows that see a packing moving (the rule compares structures)."""
    def row(u, wall, k, d, t="573.15", seen=0.0):
        return {"particles": "hsp-40-70", "U_target_m_s": str(u), "temperature_K": t,
                "position": "0", "wall": str(wall), "k_eff": str(k), "D_air_m": str(d),
                "seen_at_m_s": str(seen)}

    rows = [row(0.0, 0, 0.295, 19.5e-6), row(0.0, 1, 0.305, 20.5e-6),
            row(0.005, 0, 0.9, 1e-6), row(0.015, 0, 0.1, 1e-3, "923.15"),
            row(0.015, 0, 0.9, 1e-9, seen=0.015)]   # seen moving: not the structure alone
    rows += [row(0.015, w, k, d) for w, (k, d) in enumerate(zip(flowing_k, flowing_d, strict=True))]
    assert claims_mod.mpr_view_keff_falls(rows).verdict == k_verdict
    assert claims_mod.mpr_view_dair_rises(rows).verdict == d_verdict
    assert claims_mod.mpr_view_keff_falls([]).verdict == claims_mod.NOT_TESTABLE


@pytest.mark.parametrize("rot_fluct, err, verdicts", [
    ((3e-13, 2e-13), 0.0, ("does not hold", "holds")),
    ((3e-13, 2e-13), 0.3e-13, ("does not hold", "holds")),
    ((3e-13, 2e-13), 0.5e-13, ("does not hold", "inconclusive")),
    ((3e-13, 4e-13), 0.0, ("does not hold",) * 2),
    (None, 0.0, ("does not hold", "not testable here"))])
def test_energy_exchange_rule_in_both_readings(rot_fluct, err, verdicts):
    """The paper's E_rot falls from layer 1 to 2 (4 -> 3e-13 J) but its E_trans, swollen by
    the streamwise scatter, falls too (9 -> 8e-12 J): the paper's reading does not hold. In
    the x-y fluctuations E_trans rises (3 -> 7e-13 J); the fluctuation reading holds where
    E_rot_fluct falls beyond 2 combined errors, is inconclusive within them, does not hold
    where it rises, and is not testable on a table without its columns. With a layer error
    ``err`` the combined error is err sqrt(2): a fall of 1e-13 J holds at err = 0.3e-13 J
    (2 x 0.42e-13) and is inconclusive at 0.5e-13 J (2 x 0.71e-13)."""
    values = {"E_trans": (9e-12, 8e-12, 8e-12), "E_rot": (4e-13, 3e-13, 3e-13)}
    errors = {}
    if rot_fluct is not None:
        values.update({"E_trans_fluct_xy": (3e-13, 7e-13, 7e-13),
                       "E_rot_fluct": rot_fluct + (rot_fluct[1],)})
        errors = {"E_rot_fluct": (err,) * 3}
    rows = _layers("r", "paper", values, errors)
    claims = (claims_mod.energy_exchange(rows, DEM_RUNS),
              claims_mod.energy_exchange(rows, DEM_RUNS, "fluct"))
    assert tuple(c.verdict for c in claims) == verdicts
    assert "first layer E_r/E_t 0.04" in claims[0].found
