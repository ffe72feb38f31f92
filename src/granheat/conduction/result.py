"""The result of an effective-conductivity calculation, for every model."""

import math
from dataclasses import dataclass, field

from granheat.results import Result

_AXIS_NAMES = "xyz"


@dataclass(frozen=True)
class KeffResult(Result):
    """Effective conductivity of one sample at one temperature.

    The result face of :mod:`granheat.results`: :meth:`report`, :meth:`table`,
    ``to_dict``, ``write_json``.

    Parameters
    ----------
    model : str
        "network", "voxel" or "zbs".
    value : float
        k_eff [W/m/K].
    temperature : float
        Bed temperature [K].
    direction : int
        Axis of the heat flow (0, 1, 2).
    heat_balance_error : float
        Relative heat balance error [-] (see each model); NaN where the model has no heat
        balance.
    solid_fraction : float
        Solid fraction of the sample [-].
    n_particles : int
        Number of particles [-].
    boundary : str
        "periodic", "faces" or "none".
    length : float
        Length L of the sample along the heat flow [m] (Eq. 2).
    area : float
        Cross-section A normal to the heat flow [m2] (Eq. 2).
    details : dict, optional
        Model-specific values (documented in docs/conduction.md).
    """

    model: str
    value: float
    temperature: float
    direction: int
    heat_balance_error: float
    solid_fraction: float
    n_particles: int
    boundary: str
    length: float
    area: float
    details: dict = field(default_factory=dict)

    def report(self) -> str:
        """A short text report."""
        lines = [f"k_eff ({self.model}, {_AXIS_NAMES[self.direction]}, "
                 f"T = {self.temperature - 273.15:.1f} degC) = {self.value:.4f} W/m/K",
                 f"  solid fraction {self.solid_fraction:.4f}, {self.n_particles} particles, "
                 f"boundary: {self.boundary}"]
        if math.isfinite(self.heat_balance_error):
            lines.append(f"  heat balance error {self.heat_balance_error:.2e}")
        for key, value in self.details.items():
            text = f"{value:.4g}" if isinstance(value, float) else str(value)
            lines.append(f"  {key}: {text}")
        return "\n".join(lines)

    def table(self) -> list[dict]:
        """One row: model, direction, T [K], k_eff [W/m/K], solid fraction, particles,
        heat balance error."""
        return [{"model": self.model, "direction": _AXIS_NAMES[self.direction],
                 "temperature_K": self.temperature, "k_eff_W_m_K": self.value,
                 "solid_fraction": self.solid_fraction, "n_particles": self.n_particles,
                 "heat_balance_error": self.heat_balance_error}]
