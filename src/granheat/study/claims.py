"""The paper's claims, each with a three-level verdict computed from the study's CSV tables.

Every function takes the tables as read from the CSV files the report links (lists of dicts
with typed values, as :func:`~granheat.study.tables.read_table` returns them; rows of their
CSV text are typed by the table's schema, :func:`~granheat.study.tables.typed_rows`) and
returns a :class:`Claim`. The test suite re-derives the verdicts from the same files, so the
report cannot say "holds" by hand.

**Verdicts.** Each rule is a set of checks "margin > 0" with the margin's standard error
(from the MPR fits' own errors combined with their replicates' scatter, the blocks of the
DEM frames or the independent samples). A check *holds* where its margin exceeds ``SIGMAS``
(2) standard errors, *does not hold* where it is below minus that, and is *inconclusive* in
between. A claim does not hold if any check does not hold, is inconclusive if any check is,
and holds otherwise. It is also inconclusive if its verdict flips under an equally
defensible definition shown beside it: the other layer layout of
:data:`~granheat.micromechanics.layers.LAYER_LAYOUTS` for the layer claims, the other
readings of Eq. 4 (:data:`~granheat.micromechanics.readings.READINGS`) for the L_D claims. A
claim the study cannot test (no flowing case, no stationary one, frames too sparse for the
MSD at D_p/U, a bed too narrow) is *not testable here*, with the reason.
"""

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from granheat.study import tables
from granheat.study.tables import condition_key, typed_rows, velocity_key

HOLDS, FAILS, INCONCLUSIVE = "holds", "does not hold", "inconclusive"
NOT_TESTABLE = "not testable here"
#: The verdicts a claim may get
VERDICTS = (HOLDS, FAILS, INCONCLUSIVE, NOT_TESTABLE)
#: A check is decided where its margin lies beyond this many combined standard errors.
SIGMAS = 2.0


@dataclass(frozen=True)
class Claim:
    """One claim of the paper and what granheat found.

    Parameters
    ----------
    key : str
        The claim's key.
    claim : str
        The claim, in words.
    found : str
        What granheat found.
    verdict : str
        One of :data:`~granheat.study.claims.VERDICTS`.
    source : str
        The table the verdict comes from.
    rule : str, optional
        The rule of the verdict, with the layout or reading it uses.
    alternatives : str, optional
        The verdicts under the alternatives (empty where the claim has none).
    """

    key: str
    claim: str
    found: str
    verdict: str
    source: str
    rule: str = ""
    alternatives: str = ""


def check(margin: float, error: float) -> str:
    """The outcome of one check "margin > 0" with the margin's standard ``error``: holds
    beyond ``SIGMAS`` errors, does not hold below minus that, inconclusive between (an
    unknown error counts as 0: the check is then strict). NaN margin: not testable."""
    if not math.isfinite(margin):
        return NOT_TESTABLE
    e = error if math.isfinite(error) else 0.0
    if margin > SIGMAS * e:
        return HOLDS
    if margin < -SIGMAS * e:
        return FAILS
    return INCONCLUSIVE


def combine(outcomes) -> str:
    """One verdict from the outcomes of a claim's checks (see module docstring)."""
    outcomes = [o for o in outcomes if o != NOT_TESTABLE]
    if not outcomes:
        return NOT_TESTABLE
    if FAILS in outcomes:
        return FAILS
    return INCONCLUSIVE if INCONCLUSIVE in outcomes else HOLDS


def within_factor(ratio: float, error: float, factor: float = 2.0) -> str:
    """The check "1/factor <= ratio <= factor" with the ratio's standard ``error``."""
    return check(min(ratio - 1.0 / factor, factor - ratio), error)


def ratio_error(a, ea, b, eb) -> tuple[float, float]:
    """a/b and its first-order standard error from those of a and b."""
    if not (math.isfinite(a) and math.isfinite(b)) or b == 0:
        return math.nan, math.nan
    ea, eb = (x if math.isfinite(x) else 0.0 for x in (ea, eb))
    r = a / b
    return r, abs(r) * math.hypot(ea / a if a else 0.0, eb / b)


def _flip(verdict: str, alternatives: dict, defensible) -> str:
    """``verdict`` made inconclusive where a defensible alternative's verdict differs
    (both testable and decided)."""
    others = {alternatives[k] for k in defensible if k in alternatives}
    decided = {v for v in others | {verdict} if v in (HOLDS, FAILS)}
    return INCONCLUSIVE if verdict != NOT_TESTABLE and len(decided) > 1 else verdict


def _alt_text(alternatives: dict) -> str:
    return "; ".join(f"{k}: {v}" for k, v in alternatives.items())


def independent_samples(rows: list[dict], column: str, key) -> dict:
    """{key(row): [value, ...]}: ``column`` of the DEM sample rows (keff.csv,
    wall_resistance.csv, mpr_view.csv, voxel_check.csv; typed rows) averaged over the frames
    of each independent sample, one value per (position, wall). Frames a few milliseconds
    apart hold nearly the same packing (a stopped bed exactly the same), so they are not
    independent; the positions along the measurement section and the two walls are."""
    units: dict = {}
    for r in rows:
        # tables written before the positions existed hold one position
        units.setdefault((key(r), r.get("position", 0), r["wall"]), []).append(r[column])
    out: dict = {}
    for (k, _, _), values in units.items():
        out.setdefault(k, []).append(float(np.mean(values)))
    return out


def mean_and_error(values) -> tuple[float, float]:
    """Mean and standard error of the mean (NaN below two values)."""
    v = np.asarray(values, float)
    return float(v.mean()), (float(v.std(ddof=1) / math.sqrt(v.size)) if v.size > 1
                             else math.nan)


# --------------------------------------------------------------------------- MPR fits

def _fits_by_condition(summary: list[dict], parameter: str) -> dict:
    """{(material, T [K], U [m/s]): (mean, standard error of the mean)} of the individual
    fits of ``parameter``; the error is the campaign's ``stderr``
    (:func:`granheat.mpr.campaign.summarise`): each fit's own standard error combined with
    the replicates' scatter, a single replicate's fit error alone (0 where the table has
    none, which leaves the rules below strict)."""
    out = {}
    for r in typed_rows(tables.MPR_SUMMARY, summary):
        if r["fit"] == "individual" and r["parameter"] == parameter:
            se = r.get("stderr", math.nan)
            out[(r["material"], *condition_key(r["temperature_K"], r["velocity_m_s"]))] = (
                r["mean"], se if math.isfinite(se) else 0.0)
    return out


def _changes_from_rest(summary: list[dict], parameter: str, top_only: bool) -> list[tuple]:
    """(material, T [K], U [m/s], ratio, error): the fitted ``parameter`` at each flowing
    velocity (or the fastest only) over its value at rest, per material and temperature; the
    error is the ratio's standard error from the two means' (first-order propagation)."""
    fits = _fits_by_condition(summary, parameter)
    out = []
    for (mat, t, u), (v0, e0) in fits.items():
        if u != 0 or not v0:
            continue
        flowing = sorted(uu for (m, tt, uu) in fits if m == mat and tt == t and uu > 0)
        for uu in flowing[-1:] if top_only else flowing:
            v, e = fits[(mat, t, uu)]
            ratio = v / v0
            out.append((mat, t, uu, ratio, math.hypot(ratio * e0, e) / v0))
    return out


def keff_reduction(mpr_summary: list[dict]) -> Claim:
    """k_eff falls 14-26 % from 0 to 15 mm/s (Fig. 2a-b): the fall 1 - k(U_top)/k(0) per
    material and temperature must lie inside the range (margin: the distance to its nearer
    end) with the fall's standard error from the fits' combined errors. When the study's top
    velocity U_top is not 15 mm/s, the range is scaled by U_top/15 mm/s (the paper's trend
    is close to linear)."""
    drops = [(m, t, u, 1 - ratio, err) for m, t, u, ratio, err
             in _changes_from_rest(mpr_summary, "k_eff", top_only=True)]
    outcomes = [check(min(d - 0.14 * min(u / 0.015, 1), 0.26 * min(u / 0.015, 1) - d), e)
                for _, _, u, d, e in drops]
    found = "; ".join(f"{m} {t - 273.15:.0f} °C, 0-{u * 1e3:g} mm/s: {100 * d:.1f} ± "
                      f"{100 * e:.1f} % (expected {14 * min(u / 0.015, 1):.1f}-"
                      f"{26 * min(u / 0.015, 1):.1f} %)" for m, t, u, d, e in drops)
    return Claim("keff_reduction", "k_eff falls by 14-26 % from 0 to 15 mm/s (MPR fits)",
                 found or "no stationary and flowing MPR fits", combine(outcomes),
                 "mpr/summary.csv", "fall inside the range scaled to U_top, 2 s.e.")


def dair_increase(mpr_summary: list[dict]) -> Claim:
    """D_air rises by more than 50 % when the bed flows (Fig. 2c-d): the rise
    D_air(U)/D_air(0) - 1 of every flowing condition above 0.5, decided at 2 standard
    errors of the rise from the fits' combined errors (each fit's own and the replicates'
    scatter).

    The paper's own HSP 40/70 values (20.5 -> 31 um) rise by 51 %: fits of sweeps built
    from them sit at the threshold, and their verdict is inconclusive unless the replicates
    resolve 1 % (a verdict on synthetic sweeps checks the pipeline, not the physics)."""
    rises = [(m, t, u, ratio - 1, err) for m, t, u, ratio, err
             in _changes_from_rest(mpr_summary, "d_air", top_only=False)]
    outcomes = [check(r - 0.5, e) for *_, r, e in rises]
    found = "; ".join(f"{m} {t - 273.15:.0f} °C {u * 1e3:g} mm/s: {100 * r:+.0f} ± "
                      f"{100 * e:.0f} %" for m, t, u, r, e in rises)
    return Claim("dair_increase", "D_air rises by more than 50 % in flowing beds (MPR fits)",
                 found or "no stationary and flowing MPR fits", combine(outcomes),
                 "mpr/summary.csv", "rise - 50 % > 0 at 2 s.e.")


# --------------------------------------------------------------------------- DEM runs

def _flowing(dem_summary: list[dict]) -> list[dict]:
    return [r for r in dem_summary if r["U_target_m_s"] > 0]


def _at_rest(dem_summary: list[dict]) -> dict:
    return {r["particles"]: r for r in dem_summary if r["U_target_m_s"] == 0.0}


def coordination_falls(dem_summary: list[dict]) -> Claim:
    """The mean coordination number falls with U (Fig. 3e): the stationary run's minus the
    fastest run's, per particle type, with their combined standard error."""
    dem_summary = typed_rows(tables.DEM_SUMMARY, dem_summary)
    results = []
    for mat in sorted({r["particles"] for r in dem_summary}):
        rows = sorted((r for r in dem_summary if r["particles"] == mat),
                      key=lambda r: r["U_target_m_s"])
        if len(rows) < 2 or rows[0]["U_target_m_s"] != 0.0:
            continue
        lo, hi = rows[0], rows[-1]
        z0, e0 = lo["coordination"], lo["coordination_err"]
        z1, e1 = hi["coordination"], hi["coordination_err"]
        results.append((mat, z0, z1, check(z0 - z1, math.hypot(e0, e1))))
    found = "; ".join(f"{m}: {z0:.2f} -> {z1:.2f}" for m, z0, z1, _ in results)
    return Claim("coordination_falls", "The coordination number falls with flow velocity "
                 "(DEM; paper: 1.8 -> 1.1 from 0 to 35 mm/s)",
                 found or "needs a stationary and a flowing DEM run per particle type",
                 combine(r[-1] for r in results), "micromechanics/summary.csv",
                 "z(0) - z(U_top) > 0 at 2 combined s.e.")


class _Layers:
    """Lookup of micromechanics/layers.csv: the value and error of a column in the layer of
    a layout that contains y [D_p], per run."""

    def __init__(self, rows: list[dict]):
        self.by: dict = {}
        for r in rows:
            self.by.setdefault((r["run"], r["layout"]), []).append(
                (r["layer_lo_Dp"], r["layer_hi_Dp"], r))

    def get(self, run: str, layout: str, y_dp: float, column: str) -> tuple[float, float]:
        for lo, hi, r in self.by.get((run, layout), ()):
            if lo - 1e-9 <= y_dp < hi - 1e-9:
                return r.get(column, math.nan), r.get(f"{column}_err", math.nan)
        return math.nan, math.nan


def _layered(key: str, text: str, rule: str, layers: list[dict], dem_summary: list[dict],
             checks, needs_rest: bool = False) -> Claim:
    """A claim on the layers of every flowing run, decided on the default layout and
    re-decided on every other (:data:`~granheat.micromechanics.layers.LAYOUTS`).
    ``checks(get, rest_get)`` gives ([(margin, error), ...], found text) for one run, where
    ``get(y_dp, column)`` reads that run's layer and ``rest_get`` the stationary run's of
    the same particles (None without one)."""
    from granheat.micromechanics.layers import DEFAULT_LAYOUT, LAYER_LAYOUTS, LAYOUTS

    layers = typed_rows(tables.LAYERS, layers)
    dem_summary = typed_rows(tables.DEM_SUMMARY, dem_summary)
    table, flowing, rest = _Layers(layers), _flowing(dem_summary), _at_rest(dem_summary)
    if not flowing or not layers:
        return Claim(key, text, "no flowing DEM run" if not flowing else
                     "no micromechanics/layers.csv", NOT_TESTABLE,
                     "micromechanics/layers.csv", rule)
    if needs_rest and not any(r["particles"] in rest for r in flowing):
        return Claim(key, text, "no stationary DEM run of the same particles", NOT_TESTABLE,
                     "micromechanics/layers.csv", rule)
    verdicts, founds = {}, {}
    for layout in LAYOUTS:
        outcomes, parts = [], []
        for r in flowing:
            stopped = rest.get(r["particles"])
            if needs_rest and stopped is None:
                continue
            margins, found = checks(
                lambda y, c, run=r["run"], lay=layout: table.get(run, lay, y, c),
                None if stopped is None else
                (lambda y, c, run=stopped["run"], lay=layout: table.get(run, lay, y, c)))
            outcomes += [check(m, e) for m, e in margins]
            parts.append(f"{r['run']}: {found}")
        verdicts[layout], founds[layout] = combine(outcomes), "; ".join(parts)
    verdict = verdicts.pop(DEFAULT_LAYOUT)
    flipped = _flip(verdict, verdicts, LAYER_LAYOUTS)
    found = founds[DEFAULT_LAYOUT]
    if verdict == NOT_TESTABLE:
        found = f"the layers at 0.5-1.5 D_p are missing ({found})"
    elif flipped != verdict:
        found += f" (the {verdict!r} of the paper's layers flips on the other 0.5 D_p layers)"
    return Claim(key, text, found, flipped, "micromechanics/layers.csv",
                 f"{rule}; layout {DEFAULT_LAYOUT} (0.5 D_p layers at 0.5, 1.0, 1.5 D_p)",
                 _alt_text(verdicts))


def _difference(a, b) -> tuple[float, float]:
    """a - b and its error for (value, error) pairs."""
    return a[0] - b[0], math.hypot(a[1] if math.isfinite(a[1]) else 0.0,
                                   b[1] if math.isfinite(b[1]) else 0.0)


def p_center_above_half(layers: list[dict], dem_summary: list[dict]) -> Claim:
    """P_center > 0.5 in the first layer (y = 0.5 D_p) of flowing beds (Fig. 5), at 2
    standard errors."""
    def checks(get, _):
        p = get(0.5, "P_center")
        return [(p[0] - 0.5, p[1])], f"{p[0]:.3f} ± {p[1]:.3f}"

    return _layered("p_center", "P_center > 0.5 next to the wall in flowing beds (DEM)",
                    "P_center(0.5 D_p) - 0.5 > 0 at 2 s.e.", layers, dem_summary, checks)


def p_center_above_rest(layers: list[dict], dem_summary: list[dict]) -> Claim:
    """What makes P_center > 0.5 a flow effect: the first layer's P_center in flow above the
    stationary bed's own (a bed at rest already reads above 0.5: its first layer rests on
    the wall, and the centre fraction of a settled layer is not 0.5)."""
    def checks(get, rest):
        p, p0 = get(0.5, "P_center"), rest(0.5, "P_center")
        return ([_difference(p, p0)],
                f"{p[0]:.3f} ± {p[1]:.3f} against {p0[0]:.3f} ± {p0[1]:.3f} at rest")

    return _layered("p_center_flow", "P_center next to the wall is higher in flow than in "
                    "the same bed at rest (what makes Fig. 5's P_center > 0.5 a flow effect)",
                    "P_center(U) - P_center(0) > 0 at 2 combined s.e.", layers, dem_summary,
                    checks, needs_rest=True)


def fluctuation_peak(layers: list[dict], dem_summary: list[dict]) -> Claim:
    """v'_y peaks at y = D_p (second layer), not at 0.5 D_p (first layer) (Fig. 4a-b): the
    second layer's v'_y above both the first's and the third's (1.5 D_p), each at 2
    combined standard errors, in every flowing run."""
    def checks(get, _):
        v1, v2, v3 = (get(y, "v_fluct_y") for y in (0.5, 1.0, 1.5))
        return ([_difference(v2, v1), _difference(v2, v3)],
                f"v'_y {v1[0] * 1e3:.3g}, {v2[0] * 1e3:.3g}, {v3[0] * 1e3:.3g} mm/s at 0.5, "
                f"1.0, 1.5 D_p (± {v2[1] * 1e3:.2g})")

    return _layered("vy_peak", "v'_y peaks at y = D_p, not at 0.5 D_p (DEM, Fig. 4a-b)",
                    "v'_y(1.0 D_p) above v'_y(0.5 D_p) and v'_y(1.5 D_p) at 2 s.e.", layers,
                    dem_summary, checks)


def energy_exchange(layers: list[dict], dem_summary: list[dict],
                    reading: str = "paper") -> Claim:
    """Rotational energy is high in the first layer and converted to translational energy in
    the second (S7, Fig. S11): from the first (y = 0.5 D_p) to the second layer (y = D_p)
    E_rot falls and E_trans rises, each at 2 combined standard errors, in every flowing run.

    ``reading`` "paper": the mean energies per particle, as S7 defines them; "fluct" (beyond
    the paper): their fluctuating parts, the translational one in the x-y plane of Fig. 3a
    (``E_rot_fluct``, ``E_trans_fluct_xy``), which leave out the mean flow, the mean spin
    and the streamwise scatter that a soft column's ringing inflates. The found text gives
    the first layer's E_r/E_t too (S7: about 2)."""
    key, trans, rot, text = {
        "paper": ("energy_exchange", "E_trans", "E_rot", "Rotational energy of the first "
                  "layer is converted to translational energy in the second (DEM, Fig. S11)"),
        "fluct": ("energy_exchange_fluct", "E_trans_fluct_xy", "E_rot_fluct", "The same "
                  "exchange in the fluctuating energies, translational in the x-y plane "
                  "(beyond the paper; Fig. S11c-d)")}[reading]

    def checks(get, _):
        t1, t2 = get(0.5, trans), get(1.0, trans)
        r1, r2 = get(0.5, rot), get(1.0, rot)
        ratio = r1[0] / t1[0] if t1[0] else math.nan
        return ([_difference(r1, r2), _difference(t2, t1)],
                f"E_t {t1[0]:.2e}->{t2[0]:.2e} J, E_r {r1[0]:.2e}->{r2[0]:.2e} J "
                f"(first layer E_r/E_t {ratio:.2f})")

    return _layered(key, text, f"{rot}(0.5 D_p) > {rot}(1.0 D_p) and {trans}(1.0 D_p) > "
                    f"{trans}(0.5 D_p) at 2 s.e.", layers, dem_summary, checks)


# --------------------------------------------------------------------------- L_D, Fig. 4d

def _reading_lengths(readings: list[dict]) -> dict:
    """{reading name: {(particles, U_target [m/s]): (L_D, error)}} of readings.csv."""
    from granheat.micromechanics.readings import Reading

    out: dict = {}
    for r in typed_rows(tables.READINGS, readings):
        name = Reading(r["temperature"], r["solid_fraction_source"]).name
        out.setdefault(name, {})[(r["particles"], velocity_key(r["U_target_m_s"]))] = (
            r["L_D_m"], r["L_D_m_err"])
    return out


def _length_checks(rows, lengths, label: str):
    """Outcomes and found text of "L within a factor of 2 of ΔD_air" for fig4d ``rows``
    with ``lengths`` {(particles, U): (L, error)}; a row without L gives its notes."""
    outcomes, parts, reasons = [], [], []
    for r in rows:
        key = (r["particles"], velocity_key(r["U_m_s"]))
        L, eL = lengths.get(key, (math.nan, math.nan))
        dd, edd = r["dD_air_m"], r.get("dD_air_m_err", math.nan)
        where = f"{r['particles']} {r['U_m_s'] * 1e3:g} mm/s"
        if not math.isfinite(L) or not dd > 0:
            reasons.append(f"{where}: " + (r.get("notes") or f"no {label}" if math.isfinite(dd)
                                           else "no ΔD_air"))
            continue
        q, eq = ratio_error(L, eL, dd, edd)
        outcomes.append(within_factor(q, eq))
        parts.append(f"{where}: {label} {L * 1e6:.1f} ± {eL * 1e6:.1f} um vs ΔD_air "
                     f"{dd * 1e6:.1f} ± {edd * 1e6:.1f} um (ratio {q:.2f} ± {eq:.2f})")
    return outcomes, "; ".join(parts) or "; ".join(reasons), reasons


def _length_claim(key, text, fig4d, column, label, readings=()) -> Claim:
    rows = [r for r in typed_rows(tables.FIG4D, fig4d) if r["U_m_s"] > 0]
    if not rows:
        return Claim(key, text, "no flowing velocity in both the DEM and MPR parts",
                     NOT_TESTABLE, "fig4d.csv", "1/2 <= L / ΔD_air <= 2 at 2 s.e.")
    lengths = {(r["particles"], velocity_key(r["U_m_s"])): (r.get(column, math.nan),
                                                           r.get(f"{column}_err", math.nan))
               for r in rows}
    outcomes, found, reasons = _length_checks(rows, lengths, label)
    verdict, alternatives, rule = combine(outcomes), {}, "1/2 <= L / ΔD_air <= 2 at 2 s.e."
    if readings:
        from granheat.micromechanics.readings import DEFAULT_READING

        alternatives = {name: combine(_length_checks(rows, ls, label)[0])
                        for name, ls in _reading_lengths(readings).items()
                        if name != DEFAULT_READING.name}
        flipped = _flip(verdict, alternatives, alternatives)
        if flipped != verdict:
            found += f" (the {verdict!r} of the default reading flips under other readings)"
        verdict, rule = flipped, f"{rule}; Eq. 4 reading {DEFAULT_READING.name}"
    if verdict == NOT_TESTABLE:
        found = "; ".join(reasons)
    return Claim(key, text, found, verdict, "fig4d.csv", rule, _alt_text(alternatives))


def diffusion_explains_air_gap(fig4d: list[dict], readings: list[dict] = ()) -> Claim:
    """L_D (Eq. 6) matches the measured D_air increment (Fig. 4d): within a factor of 2, at
    2 standard errors of the ratio, at every flowing velocity present in both the DEM and
    MPR parts; decided on the default reading of Eq. 4 and re-decided on the others
    (readings.csv), inconclusive where they disagree."""
    return _length_claim("ld_vs_dair", "The diffusion length L_D matches the D_air increment "
                         "(Fig. 4d; within a factor of 2)", fig4d, "L_D_m", "L_D", readings)


def trajectory_diffusion_explains_air_gap(fig4d: list[dict]) -> Claim:
    """Beyond the paper: the same test with the D_yy that the first layer's mean-square
    displacement at D_p/U gives instead of the kinetic theory's, i.e. whether the spreading
    the trajectories show during D_p/U explains the air gap."""
    return _length_claim("ld_msd_vs_dair", "The diffusion length with the D_yy of the "
                         "trajectories' mean-square displacement at D_p/U matches the D_air "
                         "increment (beyond the paper; within a factor of 2)", fig4d,
                         "L_D_msd_m", "L_D (MSD)")


def packing_increment_explains_air_gap(fig4d: list[dict]) -> Claim:
    """Beyond the paper: the increment of the packings' own wall resistance, as an air gap
    (R_NW k_air of the wall-to-wall slabs), against the measured D_air increment: whether
    the change of the near-wall structure alone, without the particles' motion, explains it
    (within a factor of 2 at 2 s.e. at every common flowing velocity)."""
    return _length_claim("packing_dair_increment", "The change of the packing's wall "
                         "resistance matches the D_air increment (beyond the paper; within a "
                         "factor of 2)", fig4d, "dD_air_packing_m", "packing ΔD_air")


def cross_particle_ratio(fig4d: list[dict], readings: list[dict] = ()) -> Claim:
    """Beyond the paper, a test its own data can fail: at a common U, L_D of one particle
    type over another's must match their measured D_air increments' ratio, within a factor
    of 2 at 2 s.e. (L_D ~ D_p sqrt(v'_y / U) at fixed mechanics, so a reading of Eq. 4 that
    fits one type's ΔD_air must fit the other's too). Decided on the default reading and
    re-decided on the others."""
    from granheat.micromechanics.readings import DEFAULT_READING

    key = "cross_particle"
    text = ("L_D of the two particle types stand in the ratio of their D_air increments "
            "(beyond the paper; within a factor of 2)")
    rule = f"1/2 <= (L_a/L_b) / (ΔD_a/ΔD_b) <= 2 at 2 s.e.; Eq. 4 reading {DEFAULT_READING.name}"
    rows = {(r["particles"], velocity_key(r["U_m_s"])): r
            for r in typed_rows(tables.FIG4D, fig4d) if r["U_m_s"] > 0}
    pairs = []
    for u in sorted({u for _, u in rows}):
        types = sorted(p for p, uu in rows if uu == u)
        pairs += [(types[0], b, u) for b in types[1:]]
    if not pairs:
        return Claim(key, text, "needs two particle types at a common flowing velocity",
                     NOT_TESTABLE, "fig4d.csv", rule)
    default = {k: (r["L_D_m"], r["L_D_m_err"]) for k, r in rows.items()}

    def decide(lengths):
        outcomes, parts = [], []
        for a, b, u in pairs:
            ql = ratio_error(*lengths.get((a, u), (math.nan,) * 2),
                             *lengths.get((b, u), (math.nan,) * 2))
            ra, rb = rows[(a, u)], rows[(b, u)]
            qd = ratio_error(ra["dD_air_m"], ra.get("dD_air_m_err", math.nan),
                             rb["dD_air_m"], rb.get("dD_air_m_err", math.nan))
            q = ratio_error(*ql, *qd)
            outcomes.append(within_factor(*q) if math.isfinite(q[0]) and q[0] > 0
                            else NOT_TESTABLE)
            parts.append(f"{a}/{b} at {u * 1e3:g} mm/s: L_D ratio {ql[0]:.2f} ± {ql[1]:.2f}, "
                         f"ΔD_air ratio {qd[0]:.2f} ± {qd[1]:.2f}")
        return combine(outcomes), "; ".join(parts)

    verdict, found = decide(default)
    alternatives = {name: decide(ls)[0] for name, ls in _reading_lengths(readings).items()
                    if name != DEFAULT_READING.name}
    flipped = _flip(verdict, alternatives, alternatives)
    if flipped != verdict:
        found += f" (the {verdict!r} of the default reading flips under other readings)"
    return Claim(key, text, found, flipped, "fig4d.csv", rule, _alt_text(alternatives))


def stationary_gap_is_the_packing(wall_gap: list[dict]) -> Claim:
    """Beyond the paper: the paper attributes the stationary bed's air gap to "an average
    particle-wall distance" (the solid fraction vanishes at the wall); the stationary DEM
    packing's own wall resistance as an air gap (R_NW k_air) is within a factor of 2 of the
    MPR D_air at U = 0, per particle type. The errors are the tables' ``D_air_std``, the
    spread of the samples and of the replicate fits (larger than the errors of the means:
    the rule leans towards "inconclusive")."""
    values: dict = {}
    for r in typed_rows(tables.WALL_GAP, wall_gap):
        if r["U_m_s"] == 0.0:
            values.setdefault(r["particles"], {})[r["source"]] = (r["D_air_m"],
                                                                   r.get("D_air_std", math.nan))
    nan = (math.nan, math.nan)
    pairs = [(p, v["DEM packing"], v["MPR fit"]) for p, v in sorted(values.items())
             if math.isfinite(v.get("DEM packing", nan)[0]) and v.get("MPR fit", nan)[0] > 0]
    outcomes = [within_factor(*ratio_error(*d, *m)) for _, d, m in pairs]
    found = "; ".join(f"{p}: packing {d[0] * 1e6:.1f} um vs MPR {m[0] * 1e6:.1f} um"
                      for p, d, m in pairs)
    return Claim("stationary_gap_packing", "The stationary bed's D_air is the packing's own "
                 "wall resistance (paper: an average particle-wall distance; beyond the "
                 "paper, within a factor of 2)", found or "no stationary DEM and MPR values",
                 combine(outcomes), "wall_gap.csv", "1/2 <= packing / MPR <= 2 at 2 s.e.")


# --------------------------------------------------------------------------- conduction

def _rest_and_fastest(rows: list[dict], column: str, group) -> list[tuple]:
    """Per ``group(row)``: (group, U_top [m/s], stationary mean, fastest run's mean, their
    combined standard error) of ``column`` over the independent samples, for the groups
    with a stationary run and a flowing one."""
    by: dict = {}
    for key, values in independent_samples(
            rows, column, lambda r: (group(r), r["U_target_m_s"])).items():
        by.setdefault(key[0], {})[key[1]] = mean_and_error(values)
    out = []
    for g, by_u in sorted(by.items()):
        if len(by_u) >= 2 and min(by_u) == 0.0:
            (v0, e0), (v1, e1) = by_u[0.0], by_u[max(by_u)]
            out.append((g, max(by_u), v0, v1, math.hypot(e0, e1)))
    return out


def _view_trend(view: list[dict], column: str):
    """Per particle type (at the lowest temperature of the table): the stationary and the
    fastest run's mean of ``column`` of mpr_view.csv, each packing seen at rest (its
    structure alone), and the combined standard error, over the independent samples."""
    view = [r for r in typed_rows(tables.MPR_VIEW, view) if r["seen_at_m_s"] == 0.0]
    if not view:
        return []
    t_low = min(r["temperature_K"] for r in view)
    return [(mat, t_low, u, v0, v1, e) for mat, u, v0, v1, e in _rest_and_fastest(
        [r for r in view if r["temperature_K"] == t_low], column,
        lambda r: r["particles"])]


def _view_claim(view, column: str, key: str, text: str, margins, scale: float, unit: str,
                rule: str):
    rows = _view_trend(view, column)
    outcomes = [check(m, e) for *_, v0, v1, e in rows for m in margins(v0, v1)]
    found = "; ".join(f"{m} {t - 273.15:.0f} °C: {v0 * scale:.3g} -> {v1 * scale:.3g} ± "
                      f"{e * scale:.2g} {unit} (0 -> {u * 1e3:g} mm/s)"
                      for m, t, u, v0, v1, e in rows)
    return Claim(key, text, found or "no stationary and flowing DEM samples",
                 combine(outcomes), "conduction/mpr_view.csv", rule)


def mpr_view_keff_falls(view: list[dict]) -> Claim:
    """Beyond the paper's method, its claim from the packings: the DEM packings seen through
    the MPR model (their near-wall layers in the MPR stack, the gap model fitted,
    :mod:`granheat.mpr.layered_bed`), each at rest so that only its structure differs, give
    a k_eff that falls with U: the stationary minus the fastest run's mean, at 2 combined
    standard errors, per particle type (Fig. 2a-b)."""
    return _view_claim(view, "k_eff", "mpr_view_keff_falls",
                       "k_eff falls with U, in the structure of the DEM packings seen through "
                       "the MPR model (Fig. 2a-b from the packings; beyond the paper)",
                       lambda k0, k1: (k0 - k1,), 1.0, "W/m/K",
                       "k(0) - k(U_top) > 0 at 2 combined s.e.")


def mpr_view_dair_rises(view: list[dict]) -> Claim:
    """The same for D_air: the paper measures a rise of more than 50 % (Fig. 2c-d); here
    the fastest run's D_air must exceed 1.5 times the stationary run's, at 2 combined
    standard errors."""
    return _view_claim(view, "D_air_m", "mpr_view_dair_rises",
                       "D_air rises by more than 50 % with U, in the structure of the DEM "
                       "packings seen through the MPR model (Fig. 2c-d from the packings; "
                       "beyond the paper)", lambda d0, d1: (d1 - 1.5 * d0,), 1e6, "um",
                       "D(U_top) - 1.5 D(0) > 0 at 2 combined s.e.")


def mpr_view_stationary(view: list[dict], mpr_summary: list[dict]) -> Claim:
    """Beyond the paper: the stationary DEM bed seen through the MPR model (its near-wall
    layers in the MPR stack, the gap model fitted, :mod:`granheat.mpr.layered_bed`) gives
    the MPR fit's k_eff and D_air at U = 0, per particle type and temperature: k_eff within
    10 %, below the 14-26 % fall with U that the chain has to resolve, and D_air within a
    factor of 2, as for ``stationary_gap_packing``, each at 2 standard errors. The means
    are over the independent samples (positions and walls) of the stationary run's last
    frame."""
    fits_k = _fits_by_condition(mpr_summary, "k_eff")
    fits_d = _fits_by_condition(mpr_summary, "d_air")
    rest = [r for r in typed_rows(tables.MPR_VIEW, view)
            if r["U_target_m_s"] == 0.0 and r["seen_at_m_s"] == 0.0]

    def key(r):  # the condition at rest
        return (r["particles"], *condition_key(r["temperature_K"], 0.0))

    k_view = independent_samples(rest, "k_eff", key)
    d_view = independent_samples(rest, "D_air_m", key)
    rows, outcomes = [], []
    for (mat, t, u), ks in sorted(k_view.items()):
        kf, df = fits_k.get((mat, t, u)), fits_d.get((mat, t, u))
        if kf and df:
            k, d = mean_and_error(ks), mean_and_error(d_view[(mat, t, u)])
            qk, qd = ratio_error(*k, *kf), ratio_error(*d, *df)
            outcomes += [check(0.10 - abs(qk[0] - 1.0), qk[1]), within_factor(*qd)]
            rows.append((mat, t, k[0], kf[0], d[0], df[0]))
    found = "; ".join(f"{m} {t - 273.15:.0f} °C: k_eff {k:.3f} vs {kf:.3f} W/m/K, D_air "
                      f"{d * 1e6:.1f} vs {df * 1e6:.1f} um" for m, t, k, kf, d, df in rows)
    return Claim("mpr_view_stationary", "The stationary DEM bed seen through the MPR model "
                 "gives the MPR fit's k_eff (within 10 %) and D_air (within a factor of 2) "
                 "at every temperature (beyond the paper)",
                 found or "no stationary DEM view and MPR fit", combine(outcomes),
                 "conduction/mpr_view.csv", "|k/k_fit - 1| < 10 % and 1/2 <= D/D_fit <= 2 "
                 "at 2 s.e.")


def near_wall_below_bulk(keff: list[dict], walls: list[dict] = ()) -> Claim:
    """The near-wall slab conducts less than the bulk (Fig. 3c: THW vs MPR): 1 - near/bulk
    of the means over a run's samples, at 2 standard errors of the ratio, for every run and
    temperature.

    The bulk is the run's 5 D_p cube (THW-like) where its held faces lie at least
    ``WALL_INTERIOR_DP`` (2 D_p) from both walls. In a narrower channel (the demo's 6 D_p)
    the cube's faces fall in the layered zone next to the walls, and the cube measures that
    zone instead of the bulk; there the interior k of the run's wall-to-wall slabs
    (``walls``, the rows of wall_resistance.csv, fitted beyond 2 D_p from the walls) stands
    for it."""
    from granheat.micromechanics.samples import WALL_INTERIOR_DP

    keff = typed_rows(tables.KEFF, keff)
    walls = typed_rows(tables.WALL_RESISTANCE, walls)
    groups: dict = {}
    for r in keff:
        groups.setdefault((r["run"], r["temperature_K"]), {}).setdefault(
            r["sample"], []).append(r)
    gap = {r["run"]: float(r["size_Dp"].split("x")[-1]) for r in walls}
    interior: dict = {}
    for r in walls:
        interior.setdefault((r["run"], r["temperature_K"]), []).append(r["k_interior"])
    ratios, outcomes, replaced = [], [], 0
    for key, samples in groups.items():
        if "near_wall" not in samples or "bulk" not in samples:
            continue
        near = mean_and_error([r["k_eff"] for r in samples["near_wall"]])
        edge = max(float(r["size_Dp"]) for r in samples["bulk"])
        if key in interior and (gap.get(key[0], math.inf) - edge) / 2 < WALL_INTERIOR_DP:
            bulk = mean_and_error(interior[key])
            replaced += 1
        else:
            bulk = mean_and_error([r["k_eff"] for r in samples["bulk"]])
        q, e = ratio_error(*near, *bulk)
        ratios.append(q)
        outcomes.append(check(1.0 - q, e))
    found = (f"mean near-wall/bulk k_eff from {min(ratios):.2f} to {max(ratios):.2f} over "
             f"{len(ratios)} runs x temperatures" if ratios else "no samples")
    if replaced:
        found += (f" (bulk: the wall-to-wall interior k in {replaced}, where the cube's faces "
                  f"come within {WALL_INTERIOR_DP:g} D_p of a wall)")
    return Claim("near_wall_keff", "The near-wall bed conducts less than the bulk "
                 "(DEM samples, Fig. 3c)", found, combine(outcomes), "conduction/keff.csv",
                 "1 - k_near/k_bulk > 0 at 2 s.e.")


def dem_keff_falls(keff: list[dict], sample: str = "near_wall") -> Claim:
    """The near-wall k_eff of the DEM packings falls with U (Fig. 3c, DEM+COMSOL, which the
    paper finds "consistent with values measured by the MPR"): the stationary minus the
    fastest run's mean over its slabs, at 2 combined standard errors, per particle type and
    temperature; the errors count each slab position and wall once
    (:func:`independent_samples`). ``sample`` "near_wall" (the paper's 1.3 D_p slab) or
    "mpr_depth" (3 D_p, what MPR probes; beyond the paper)."""
    results = [(mat, t, u, k0, k1, check(k0 - k1, e)) for (mat, t), u, k0, k1, e in
               _rest_and_fastest([r for r in typed_rows(tables.KEFF, keff)
                                  if r["sample"] == sample], "k_eff",
                                 lambda r: (r["particles"], r["temperature_K"]))]
    found = "; ".join(f"{m} {t - 273.15:.0f} °C: {k0:.3f} -> {k1:.3f} W/m/K (0 -> "
                      f"{u * 1e3:g} mm/s)" for m, t, u, k0, k1, _ in results)
    if sample == "near_wall":
        key, what = "dem_keff_falls", "(DEM samples, Fig. 3c)"
    else:
        key, what = f"dem_keff_falls_{sample}", "(DEM slabs 3 D_p thick, the MPR probing " \
            "depth; beyond the paper)"
    return Claim(key, f"The near-wall k_eff of the DEM packings falls with flow velocity {what}",
                 found or "no stationary and flowing DEM samples",
                 combine(r[-1] for r in results), "conduction/keff.csv",
                 "k(0) - k(U_top) > 0 at 2 combined s.e.")


def network_tracks_voxel(checks: list[dict]) -> Claim:
    """The thermal network's near-wall k_eff changes with U as the resolved voxel
    solution's does (beyond the paper; voxel_check.csv: the same slabs, continuum gas,
    k_s/k_g = 10). Per particle type, the ratio network/voxel of the fastest run's slabs
    must lie within two combined standard errors of the stationary run's, over the
    independent samples. The ratio is paired slab by slab, so the packings' own scatter
    cancels and a change of the ratio is the network's error in the trend that Fig. 3c
    reports. An equivalence test: it holds or does not hold (no inconclusive band), and
    without two samples per run there is no error to test it with."""
    results = [(mat, u, r0, r1, e, HOLDS if abs(r1 - r0) <= SIGMAS * e else FAILS)
               for mat, u, r0, r1, e in
               _rest_and_fastest(typed_rows(tables.VOXEL_CHECK, checks), "ratio",
                                 lambda r: r["particles"])]
    verdict = (NOT_TESTABLE if not results or any(not math.isfinite(r[4]) for r in results)
               else combine(r[-1] for r in results))
    found = "; ".join(f"{m}: network/voxel {r0:.3f} at rest, {r1:.3f} at {u * 1e3:g} mm/s "
                      f"(change {r1 - r0:+.3f}, two combined standard errors {2 * e:.3f})"
                      for m, u, r0, r1, e, _ in results)
    return Claim("network_tracks_voxel", "The network's near-wall k_eff changes with U as "
                 "the resolved voxel solution's (the same slabs, k_s/k_g = 10; beyond the "
                 "paper)", found or "no stationary and flowing DEM samples", verdict,
                 "conduction/voxel_check.csv", "|ratio(U_top) - ratio(0)| <= 2 combined s.e.")


#: The claims that test the MPR part: on a study's synthetic sweeps (built from the
#: paper's numbers) they check the pipeline, not the physics.
MPR_CLAIMS = ("keff_reduction", "dair_increase")


def all_claims(folder: Path) -> list[Claim]:
    """Every claim, from the CSV tables in a study's output folder.

    Parameters
    ----------
    folder : pathlib.Path
        The study's output folder.

    Returns
    -------
    list of Claim
        The claims with their verdicts.
    """
    def table(name):
        return tables.read_table(folder, tables.TABLES[name])

    mpr = table("mpr/summary.csv")
    dem = table("micromechanics/summary.csv")
    layers = table("micromechanics/layers.csv")
    readings = table("micromechanics/readings.csv")
    fig4d = table("fig4d.csv")
    return [keff_reduction(mpr), dair_increase(mpr), coordination_falls(dem),
            p_center_above_half(layers, dem), p_center_above_rest(layers, dem),
            fluctuation_peak(layers, dem), energy_exchange(layers, dem),
            energy_exchange(layers, dem, "fluct"),
            diffusion_explains_air_gap(fig4d, readings),
            trajectory_diffusion_explains_air_gap(fig4d),
            cross_particle_ratio(fig4d, readings),
            packing_increment_explains_air_gap(fig4d),
            stationary_gap_is_the_packing(table("wall_gap.csv")),
            mpr_view_keff_falls(table("conduction/mpr_view.csv")),
            mpr_view_dair_rises(table("conduction/mpr_view.csv")),
            mpr_view_stationary(table("conduction/mpr_view.csv"), mpr),
            near_wall_below_bulk(table("conduction/keff.csv"),
                                 table("conduction/wall_resistance.csv")),
            dem_keff_falls(table("conduction/keff.csv")),
            dem_keff_falls(table("conduction/keff.csv"), "mpr_depth"),
            network_tracks_voxel(table("conduction/voxel_check.csv"))]


def conclusions(claims: list[Claim], synthetic_mpr: bool) -> list[str]:
    """The report's "what this study shows", written from the computed verdicts only: one
    sentence per verdict class, the MPR claims on synthetic sweeps set apart as pipeline
    checks.

    Parameters
    ----------
    claims : list of Claim
        The claims with their verdicts.
    synthetic_mpr : bool
        Whether the MPR sweeps are synthetic.

    Returns
    -------
    list of str
        The sentences.
    """
    by = {c.key: c for c in claims}
    names = {v: [] for v in VERDICTS}
    pipeline = []
    for c in claims:
        if synthetic_mpr and c.key in MPR_CLAIMS:
            pipeline.append(c)
        else:
            names[c.verdict].append(c.key)
    out = []
    if pipeline:
        out.append("Pipeline checks (the MPR sweeps are synthetic, built from the paper's "
                   "numbers, so these verdicts test the fitting chain, not the physics): "
                   + "; ".join(f"{c.key} {c.verdict}" for c in pipeline) + ".")
    words = {HOLDS: "Tests of the physics that hold", FAILS: "Tests that do not hold",
             INCONCLUSIVE: "Inconclusive (within 2 standard errors of the threshold, or "
                           "changed by an equally defensible definition)",
             NOT_TESTABLE: "Not testable with this study's data"}
    for v in VERDICTS:
        if names[v]:
            out.append(f"{words[v]}: " + ", ".join(names[v]) + ".")
    if "ld_vs_dair" in by and by["ld_vs_dair"].alternatives:
        out.append("L_D against ΔD_air under the readings of Eq. 4: "
                   + by["ld_vs_dair"].alternatives + ".")
    return out
