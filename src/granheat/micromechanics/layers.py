"""Particle layers next to the wall, as the paper names them: y = 0.5 D_p, y = D_p, ...

The paper speaks of "the first layer of particles adjacent to the wall (at y = 0.5 D_p)" and
"y = 0.5 D_p and y = D_p correspond to the first and second layers" (Fig. 4, S7). A *layout*
cuts the wall distance into layers of one width; each layer is the particle-weighted merge
of the fine profile bins whose centres fall in it
(:meth:`~granheat.micromechanics.ProfileResult.layer`, exact), so a layer's value is that of all
its particles, however few sit between two particle layers.

:data:`LAYOUTS` (widths and first edges in D_p):

- ``"paper"`` (the default): 0.5 D_p layers centred at 0.5, 1.0, 1.5 ... D_p, the paper's
  y = 0.5 D_p, y = D_p, ...;
- ``"half-from-wall"``: 0.5 D_p layers with edges at 0, 0.5, 1.0 ... D_p;
- ``"quarter"``, ``"tenth"``, ``"twentieth"``: bins of D_p/4, D_p/10, D_p/20 from the wall.
  Fine bins between two particle layers hold a few particles per frame (3-8 against ~96 in
  the wall-contact bin of a demo channel), and those few are, by selection, the moving ones:
  they show how a "peak" of fine bins depends on the bin width, not a layer's value.

In every layout "the layer at y" is the layer that contains y (:func:`layer_at`), so the
first, second and third layers are those at 0.5, 1.0 and 1.5 D_p in each of them.
"""

import math
from dataclasses import dataclass

import numpy as np

from granheat.errors import ConfigError


@dataclass(frozen=True)
class Layout:
    """Layers of ``width`` D_p whose first edge is ``offset`` D_p from the wall [-]."""

    name: str
    width: float
    offset: float
    description: str

    def edges(self, y_max_dp: float) -> np.ndarray:
        """Layer edges [D_p] from the first edge to at most ``y_max_dp``."""
        n = int(math.floor((y_max_dp - self.offset) / self.width + 1e-9))
        return self.offset + self.width * np.arange(n + 1)


#: The layouts by name
LAYOUTS = {layout.name: layout for layout in (
    Layout("paper", 0.5, 0.25, "0.5 D_p layers centred at 0.5, 1.0, 1.5 ... D_p (the paper's "
           "y = 0.5 D_p, y = D_p)"),
    Layout("half-from-wall", 0.5, 0.0, "0.5 D_p layers with edges at 0, 0.5, 1.0 ... D_p"),
    Layout("quarter", 0.25, 0.0, "D_p/4 bins from the wall"),
    Layout("tenth", 0.1, 0.0, "D_p/10 bins from the wall"),
    Layout("twentieth", 0.05, 0.0, "D_p/20 bins from the wall (the fine profile)"),
)}
DEFAULT_LAYOUT = "paper"
#: Layouts that are layers of particles, and so an equally defensible reading of the paper's
#: "y = 0.5 D_p" and "y = D_p": a claim whose verdict flips between them is inconclusive.
LAYER_LAYOUTS = ("paper", "half-from-wall")


def layout(name: str) -> Layout:
    """The :class:`Layout` named ``name`` (one of :data:`LAYOUTS`)."""
    if name not in LAYOUTS:
        raise ConfigError(f"unknown layer layout {name!r}; known: {', '.join(LAYOUTS)}")
    return LAYOUTS[name]


def layer_bounds(name: str, y_dp: float) -> tuple[float, float]:
    """(lo, hi) [D_p] of the layer of layout ``name`` that contains ``y_dp`` [D_p]."""
    lay = layout(name)
    k = math.floor((y_dp - lay.offset) / lay.width + 1e-9)
    if k < 0:
        raise ConfigError(f"layout {name!r}: y = {y_dp:g} D_p lies before its first layer")
    lo = lay.offset + k * lay.width
    return lo, lo + lay.width


def layer_at(result, name: str, y_dp: float) -> dict:
    """Every profile column of the layer of layout ``name`` that contains ``y_dp`` [D_p] of
    the :class:`~granheat.micromechanics.profiles.ProfileResult` ``result``, merged exactly
    over its particles: {column: (value, standard error)} (units of
    :data:`~granheat.micromechanics.profiles.COLUMNS`)."""
    lo, hi = layer_bounds(name, y_dp)
    return result.layer(lo * result.diameter, hi * result.diameter)


def layer_table(result, name: str, columns, y_max_dp: float = 3.0) -> list[dict]:
    """Rows {``layer_lo_Dp``, ``layer_hi_Dp``, ``y_Dp`` (centre), column, column_err ...} of
    every layer of layout ``name`` up to ``y_max_dp`` [D_p] (or the profile's end) that
    holds a fine bin centre."""
    end = min(y_max_dp, float(result.edges[-1] / result.diameter))
    edges = layout(name).edges(end)
    rows = []
    for lo, hi in zip(edges[:-1], edges[1:], strict=True):
        centres = result.y_dp
        if not np.any((centres >= lo) & (centres < hi)):
            continue
        values = result.layer(lo * result.diameter, hi * result.diameter)
        row = {"layer_lo_Dp": float(lo), "layer_hi_Dp": float(hi), "y_Dp": 0.5 * (lo + hi)}
        for c in columns:
            row[c], row[f"{c}_err"] = values[c]
        rows.append(row)
    return rows
