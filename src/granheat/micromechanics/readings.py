"""Readings of Eq. (4): which granular temperature and which solid fraction it takes.

The printed Eq. (4) is dimensionally wrong (:mod:`.kinetic_theory` implements the Savage &
Dai form it comes from) and does not say where its nu is taken. Each choice below is a
defensible reading of the paper:

- T (:data:`~granheat.micromechanics.kinetic_theory.TEMPERATURE_MODES`): ``"transverse"``
  T = v'_y^2 (the paper analyses y-direction properties only, and Eq. 4 contains only
  v'_y) or ``"isotropic"`` T = (v'_x^2 + v'_y^2 + v'_z^2) / 3 (Savage & Dai's granular
  temperature, what the printed "/3" suggests);
- nu: ``"first-layer"`` the solid fraction of the first layer itself (y = 0.5 D_p, the
  ``"paper"`` layer of :mod:`.layers`), which includes the empty gap against the wall;
  ``"bulk"`` the bed centre's measured value; ``"S2"`` the bulk value the paper gives in S2,
  rho_bed / rho_p = 2278 / 3480 = 0.655 for HSP 40/70 (taken for every particle type: the
  paper gives none for CP).

The default, (``"transverse"``, ``"first-layer"``), evaluates Eq. 4 where the paper says it
does (y = 0.5 D_p) with the only velocity component it names. The first layer is the
loosest of the three solid fractions, so nu g0(nu) is smallest there and this reading gives
the largest D_yy and L_D of the three at a given T. Because no reading is singled out by
the paper, every claim that uses L_D is also decided under each reading, and a verdict that
changes between them is inconclusive (:mod:`granheat.study.claims`).
"""

import math
from dataclasses import dataclass

import numpy as np

from granheat.errors import ConfigError
from granheat.micromechanics.kinetic_theory import (
    TEMPERATURE_MODES,
    diffusion_length,
    diffusion_length_error,
    savage_dai_self_diffusivity,
)

#: S2 of the paper: bed density 2278 kg/m3 over the HSP 40/70 particle density 3480 kg/m3.
S2_SOLID_FRACTION = 2278.0 / 3480.0
SOLID_FRACTIONS = ("first-layer", "bulk", "S2")


@dataclass(frozen=True)
class Reading:
    """One reading of Eq. 4: ``temperature`` (transverse, isotropic) and the source of nu
    (first-layer, bulk, S2)."""

    temperature: str
    solid_fraction: str

    @property
    def name(self) -> str:
        return f"T {self.temperature}, nu {self.solid_fraction}"


#: The readings of Eq. 4: each temperature mode at each solid fraction
READINGS = tuple(Reading(t, nu) for t in TEMPERATURE_MODES for nu in SOLID_FRACTIONS)
DEFAULT_READING = Reading("transverse", "first-layer")


def _temperature(layer: dict, mode: str) -> tuple[float, float]:
    """T [m2/s2] and its standard error from the layer's v'_i and their errors [m/s]
    (first-order: dT = 2 v' dv' per component)."""
    if mode == "transverse":
        v, e = layer["v_fluct_y"]
        return v * v, 2.0 * abs(v) * e
    if mode == "isotropic":
        parts = [layer[f"v_fluct_{c}"] for c in "xyz"]
        t = sum(v * v for v, _ in parts) / 3.0
        return t, math.sqrt(sum((2.0 * v * e) ** 2 for v, e in parts)) / 3.0
    raise ConfigError(f"temperature reading {mode!r}: expected one of "
                      f"{', '.join(TEMPERATURE_MODES)}")


def eq4_readings(layer: dict, bulk_solid_fraction: float, diameter: float,
                 restitution: float, velocity: float, velocity_err: float = 0.0,
                 readings=READINGS) -> list[dict]:
    """D_yy (Eq. 4, Savage & Dai form) and L_D (Eq. 6) of one first layer under each of
    ``readings``.

    ``layer`` {column: (value, standard error)} of the first layer (``v_fluct_x|y|z``
    [m/s], ``solid_fraction`` [-]); ``bulk_solid_fraction`` nu at the bed centre [-];
    ``diameter`` D_p [m]; ``restitution`` e_p [-]; ``velocity`` U and its error [m/s] (NaN:
    no L_D). Returns one dict per reading: ``temperature``, ``solid_fraction_source``,
    ``nu`` [-], ``D_yy`` and ``D_yy_err`` [m2/s], ``L_D_m`` and ``L_D_m_err`` [m]. The
    error of D_yy is that of sqrt(T) (nu is taken as exact; a given value is).
    """
    nus = {"first-layer": layer["solid_fraction"][0], "bulk": bulk_solid_fraction,
           "S2": S2_SOLID_FRACTION}
    out = []
    for r in readings:
        if r.solid_fraction not in nus:
            raise ConfigError(f"solid fraction reading {r.solid_fraction!r}: expected one of "
                              f"{', '.join(SOLID_FRACTIONS)}")
        t, t_err = _temperature(layer, r.temperature)
        nu = float(nus[r.solid_fraction])
        d = float(savage_dai_self_diffusivity(diameter, t, restitution, nu))
        d_err = d * t_err / (2.0 * t) if t > 0 else math.nan
        if math.isfinite(velocity) and velocity > 0 and d >= 0:
            L = float(diffusion_length(d, diameter, velocity))
            L_err = float(diffusion_length_error(d, d_err, diameter, velocity,
                                                 velocity_err if np.isfinite(velocity_err)
                                                 else 0.0))
        else:
            L = L_err = math.nan
        out.append({"temperature": r.temperature, "solid_fraction_source": r.solid_fraction,
                    "nu": nu, "D_yy": d, "D_yy_err": d_err, "L_D_m": L, "L_D_m_err": L_err})
    return out
