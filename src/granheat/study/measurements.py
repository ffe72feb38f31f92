"""The measurement part of a study: sweeps (synthetic or the user's) and their fits.

The paper's raw sweeps are not public. :func:`synthetic_sweep` makes measurement-like ones
from the forward model with the paper's reported k_eff trend and D_air values
(``presets/paper_results.toml``) and this noise model: independent Gaussian errors per
frequency and replicate, 1-sigma ``noise`` x |theta_s| in amplitude and ``noise`` rad in
phase (the lock-in relation for white detector noise: a relative amplitude error epsilon
goes with a phase error of epsilon rad). Every synthetic file says so in its metadata.
"""

import math
from dataclasses import replace
from pathlib import Path

import numpy as np

from granheat.mpr.forward import surface_temperature_phasor
from granheat.mpr.presets import paper_case, reported_d_air, reported_k_eff
from granheat.mpr.sweep_data import SweepMetadata, sweep_from_phasor, write_sweep
from granheat.study.config import MprPlan, Study
from granheat.study.tables import condition_key, temperature_key


def synthetic_sweep(particles: str, temperature: float, velocity: float, frequencies,
                    noise: float, rng: np.random.Generator, replicate: int = 1,
                    expected: dict | None = None):
    """One synthetic sweep of the paper's case (temperature [K], velocity [m/s],
    frequencies [Hz], relative noise [-]) with the noise model of the module docstring, at
    the paper's reported k_eff and D_air or at a study's ``expected`` values of its own
    particles (:meth:`granheat.study.config.MprPlan.expected_values`)."""
    k = reported_k_eff(particles, temperature, velocity, expected)
    d = reported_d_air(particles, velocity, expected)
    case = replace(paper_case(particles, temperature, velocity, k_eff=k, d_air=d),
                   frequencies=tuple(frequencies))
    truth = surface_temperature_phasor(case)
    amp = np.abs(truth) * (1.0 + noise * rng.standard_normal(len(truth)))
    phase = np.angle(truth) + noise * rng.standard_normal(len(truth))
    meta = SweepMetadata(material=particles, temperature=temperature, velocity=velocity,
                         replicate=replicate,
                         notes=(f"SYNTHETIC: forward model with the "
                                f"{'study' if expected else 'paper'}'s "
                                f"{'expected' if expected else 'reported'} k_eff = {k:.4g} "
                                f"W/m/K and D_air = {d * 1e6:.3g} um, Gaussian noise "
                                f"{noise:g} relative / {noise:g} rad"))
    return sweep_from_phasor(case.frequencies, amp * np.exp(1j * phase),
                             amplitude_std=noise * np.abs(truth), phase_std=noise,
                             metadata=meta, source="synthetic")


def conditions(study: Study):
    """The (particles, temperature [K], velocity [m/s]) conditions of the MPR part."""
    return [(p, t, u) for p in study.particles for t in study.mpr.temperatures
            for u in study.mpr.velocities]


def write_sweeps(study: Study, folder: Path) -> list[dict]:
    """Write the study's sweeps (the user's where given, else synthetic) into ``folder``;
    returns one dataset entry per file for the campaign manifest."""
    plan: MprPlan = study.mpr
    rng = np.random.default_rng(plan.seed)
    entries = []
    user = {(s.particles, *condition_key(s.temperature, s.velocity)): s for s in plan.sweeps}
    for particles, t, u in conditions(study):
        key = (particles, *condition_key(t, u))
        if key in user:
            entries.append({"file": str(user[key].file.resolve()), "material": particles,
                            "temperature": t, "velocity": u, "replicate": 1,
                            "synthetic": False})
            continue
        for r in range(1, plan.replicates + 1):
            data = synthetic_sweep(particles, t, u, plan.frequencies, plan.noise, rng, r,
                                   plan.expected_values(particles))
            name = f"{particles}_{t - 273.15:.0f}C_{u * 1e3:g}mm_s_r{r}.csv"
            write_sweep(folder / name, data)
            entries.append({"file": name, "material": particles, "temperature": t,
                            "velocity": u, "replicate": r, "synthetic": True})
    return entries


def campaign_of(entries: list[dict], sweeps: Path, output: Path, workers: int):
    """The campaign (:class:`granheat.mpr.campaign.Campaign`) that fits k_eff and D_air
    of every sweep of ``entries`` (:func:`write_sweeps`, their files relative to
    ``sweeps``), in ``workers`` processes, its outputs in ``output``."""
    from granheat.mpr.campaign import Campaign, DatasetEntry

    datasets = tuple(DatasetEntry(sweeps / e["file"], e["material"], e["temperature"],
                                  e["velocity"], e["replicate"], None) for e in entries)
    return Campaign(datasets, ("k_eff", "d_air"), use_phase=False, method="least_squares",
                    workers=workers, output=output, case=None, shared=(), group_by=(),
                    source=str(sweeps / "manifest.toml"))


def fitted_values(summary: list[dict]) -> dict:
    """{(particles, T [K], U [m/s]): {"k_eff": (mean, std), "d_air": (mean, std)}} from a
    campaign summary (individual fits)."""
    out: dict = {}
    for r in summary:
        if r["fit"] != "individual":
            continue
        key = (r["material"], *condition_key(r["temperature_K"], r["velocity_m_s"]))
        out.setdefault(key, {})[r["parameter"]] = (r["mean"], r["std"])
    return out


def plot_sweeps_and_fits(study: Study, sweeps_dir: Path, entries: list[dict], fitted: dict,
                         particles: str, temperature: float, ax=None):
    """Fig. 1d / S8: |theta_s| vs 1/sqrt(omega), data (mean +- std over replicates) and the
    model at the fitted k_eff and D_air, one colour per velocity. Returns the axes."""
    from matplotlib.figure import Figure

    from granheat.mpr.sweep_data import read_sweep

    if ax is None:
        ax = Figure(figsize=(5.5, 4.2)).subplots()
    for u in study.mpr.velocities:
        files = [e for e in entries if e["material"] == particles
                 and condition_key(e["temperature"], e["velocity"])
                 == condition_key(temperature, u)]
        if not files:
            continue
        data = [read_sweep(Path(e["file"]) if Path(e["file"]).is_absolute()
                           else sweeps_dir / e["file"]) for e in files]
        f = data[0].frequency
        amps = np.array([d.amplitude for d in data])
        x = 1.0 / np.sqrt(2 * math.pi * f)
        std = amps.std(axis=0, ddof=1) if len(amps) > 1 else np.zeros(len(f))
        line = ax.errorbar(x, amps.mean(axis=0), yerr=std, fmt="o", ms=4, capsize=2,
                           label=f"U = {u * 1e3:g} mm/s")
        fit = fitted.get((particles, *condition_key(temperature, u)))
        if fit and "k_eff" in fit and "d_air" in fit:
            case = replace(paper_case(particles, temperature, u, k_eff=fit["k_eff"][0],
                                      d_air=fit["d_air"][0]))
            fine = np.geomspace(f.min(), f.max(), 60)
            model = np.abs(surface_temperature_phasor(case, fine))
            ax.plot(1.0 / np.sqrt(2 * math.pi * fine), model, "-",
                    color=line[0].get_color(), lw=1)
    ax.set_xlabel(r"$1/\sqrt{\omega}$ (s$^{1/2}$)")
    ax.set_ylabel(r"$|\theta_s|$ (K)")
    kinds = {e.get("synthetic", True) for e in entries if e["material"] == particles
             and temperature_key(e["temperature"]) == temperature_key(temperature)}
    data = {frozenset({True}): "synthetic data", frozenset({False}): "measured data"}.get(
        frozenset(kinds), "synthetic and measured data")
    ax.set_title(f"{particles}, {temperature - 273.15:.0f} °C ({data}; lines: fits)",
                 fontsize=9)
    ax.legend(fontsize=7, frameon=False)
    return ax
