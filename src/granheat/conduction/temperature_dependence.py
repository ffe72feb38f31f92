"""k_eff against temperature for several samples (bulk cube, near-wall slab), as in Fig. 3c.

The paper's Fig. 3c sets the simulated k_eff of the bulk cube (the region the THW probe
sees) beside that of the near-wall slab (the region the MPR sees). :func:`keff_vs_temperature`
computes both over 300-650 degC with any model; :func:`plot_keff_temperature` draws them
in that form, and :meth:`TemperatureSweep.table` gives the numbers.
"""

from dataclasses import dataclass

import numpy as np

from granheat.conduction.result import KeffResult
from granheat.errors import ConfigError
from granheat.packing import Packing
from granheat.results import Result


@dataclass(frozen=True)
class TemperatureSweep(Result):
    """k_eff [W/m/K] of each sample (``labels``) at each of ``temperatures`` [K]
    (``values`` (n_samples, n_T)), with the full ``results`` (one :class:`KeffResult` per
    sample and temperature) and the ``model`` used."""

    model: str
    labels: tuple[str, ...]
    temperatures: np.ndarray
    values: np.ndarray
    results: tuple[tuple[KeffResult, ...], ...]

    def table(self) -> list[dict]:
        """One row per temperature: ``T_degC``, then k_eff [W/m/K] of each sample
        (``k_eff_LABEL_W_m_K``), then the ratio of the last sample to the first."""
        rows = []
        for k, t in enumerate(self.temperatures):
            row = {"T_degC": round(float(t) - 273.15, 6)}
            row.update({f"k_eff_{label}_W_m_K": float(self.values[s, k])
                        for s, label in enumerate(self.labels)})
            if len(self.labels) > 1:
                row[f"ratio_{self.labels[-1]}_to_{self.labels[0]}"] = float(
                    self.values[-1, k] / self.values[0, k])
            rows.append(row)
        return rows

    def report(self) -> str:
        """:meth:`table` as aligned text (k_eff in W/m/K)."""
        rows = self.table()
        width = max(12, *(len(k) for k in rows[0]))
        lines = ["".join(f"{k:>{width + 1}s}" for k in rows[0])]
        lines += ["".join(f"{v:>{width + 1}.5g}" for v in row.values()) for row in rows]
        return "\n".join(lines)


def keff_vs_temperature(samples: dict, temperatures, direction="y", model: str = "network",
                        *, particles: str = "hsp-40-70", progress: bool = True,
                        **options) -> TemperatureSweep:
    """k_eff of each packing in ``samples`` (label -> :class:`~granheat.packing.Packing`) at
    each of ``temperatures`` [K], with :func:`granheat.conduction.effective_conductivity`
    (``model`` and ``options`` as there). Shows its progress (:mod:`granheat.progress`) when
    ``progress``."""
    from granheat.conduction import effective_conductivity
    from granheat.progress import progress as display

    if not samples:
        raise ConfigError("keff_vs_temperature: give at least one sample")
    for label, packing in samples.items():
        if not isinstance(packing, Packing):
            raise ConfigError(f"sample {label!r} is not a Packing")
    temps = np.asarray(temperatures, dtype=float)
    values = np.zeros((len(samples), len(temps)))
    results = []
    with display(enabled=progress, transient=True) as bar:
        task = bar.add_task("k_eff vs T", total=values.size)
        for s, packing in enumerate(samples.values()):
            row = []
            for k, t in enumerate(temps):
                result: KeffResult = effective_conductivity(packing, float(t), direction, model,
                                                            particles=particles, **options)
                values[s, k] = result.value
                row.append(result)
                bar.advance(task)
            results.append(tuple(row))
    return TemperatureSweep(model, tuple(samples), temps, values, tuple(results))


def plot_keff_temperature(sweep: TemperatureSweep, ax=None, *, reference=None):
    """k_eff against T [degC] for each sample, in the form of Fig. 3c (bulk beside near
    wall). ``reference``: optional (label, temperatures [K], values [W/m/K]) drawn as a
    dashed line (e.g. ZBS, or measured values). Returns the axes."""
    from matplotlib.figure import Figure

    if ax is None:
        ax = Figure(figsize=(4.5, 3.5)).subplots()
    markers = "osD^v"
    for s, label in enumerate(sweep.labels):
        ax.plot(sweep.temperatures - 273.15, sweep.values[s], marker=markers[s % 5],
                label=f"{label} ({sweep.model})")
    if reference is not None:
        name, t_ref, v_ref = reference
        ax.plot(np.asarray(t_ref) - 273.15, v_ref, "k--", label=name)
    ax.set_xlabel("Temperature (°C)")
    ax.set_ylabel(r"$k_{eff}$ (W m$^{-1}$ K$^{-1}$)")
    ax.legend(frameon=False, fontsize=8)
    return ax


__all__ = ["TemperatureSweep", "keff_vs_temperature", "plot_keff_temperature"]
