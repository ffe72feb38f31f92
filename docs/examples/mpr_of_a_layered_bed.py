"""What MPR's two-parameter model reports for a bed whose wall resistance is spread out.

    python docs/examples/mpr_of_a_layered_bed.py [FIGURE.png]   # about a minute
    python docs/examples/mpr_of_a_layered_bed.py --slab SLAB.npz --velocity 5mm/s [--direction y]

See docs/conduction.md ("Near-wall resistance"). The MPR model puts the whole near-wall
resistance R_NW into a stagnant air gap D_air = R_NW k_air at the wall, in front of a
uniform bed of conductivity k_eff. In a packing the extra resistance lies in the first
layer, spread over about a diameter. This script builds, for the paper's HSP 40/70 case at
300 degC (Table S1), two beds with the same steady resistance from the wall to any depth
beyond 1.3 D_p, using the paper-size DEM values of docs/conduction.md:

- gap model: an air gap of D_air = R_NW k_air, then the interior k (the MPR model itself);
- layered: no gap; the first L conduct L/(R_NW + L/k) (WallResistance.
  layer_conductivity), then the interior k; L = 0.5 D_p (the wall to the first layer's
  centres, where the particle-wall gaps are) and 1.3 D_p (the paper's slab).

It computes the forward sweep of each (0.03-20 Hz) and fits the gap model's k_eff and
D_air to the layered bed's sweep without noise: the difference between the fitted and
the true (D_air, k) is the bias of concentrating the resistance at the wall; the rms misfit
(in % of |theta_s|) says whether the two-parameter model can represent the layered bed at
all. The bed's heat capacity is the same in both (the solid fraction's dip at the wall is
left out).

With ``--slab`` it does the same for a DEM packing: a wall-to-wall slab (as written by
``granheat analyze RUN --samples DIR``) gives, through the thermal network, the layers in
front of its first wall (WallResistance.profile: the conductivity and solid fraction of
each layer between the wall, the mean depths of the particle centres in four bins over
2 D_p, and the interior), moving at ``--velocity``; the fit says what MPR would report
for that bed.
"""

import argparse

import matplotlib.pyplot as plt
import numpy as np

from granheat.conduction.wall_resistance import wall_resistance
from granheat.materials import material
from granheat.mpr import apparent_parameters, layered_case, paper_case, seen_by_mpr, sweep
from granheat.packing import read_packing
from granheat.units import to_si

D_P = 404e-6   # m, HSP 40/70 (Table I)
T = 573.15     # K
# The paper-size DEM channel, mean over 5 positions x 2 walls (docs/conduction.md):
# U [m/s]: (D_air of the packing [m], interior k [W/m/K])
DEM = {0.0: (35.3e-6, 0.453), 0.005: (37.8e-6, 0.443)}
LAYERS = (0.5 * D_P, 1.3 * D_P)  # m: wall to the first layer's centres; the paper's slab


def gap_model(u: float, d_air: float, k: float):
    return paper_case("hsp-40-70", T, u, k_eff=k, d_air=d_air)


def layered(u: float, d_air: float, k: float, thickness: float):
    """No gap; one near-wall layer of L/(R_NW + L/k) over ``thickness`` L [m], of the bed's
    density, moving with the bed, then the interior bed."""
    case = gap_model(u, d_air, k)
    k_air = case.layer("air_gap").conductivity
    k_layer = thickness / (d_air / k_air + thickness / k)
    grain = material("hsp-40-70")
    rho_s = grain.value("particle_density", T)
    phi = case.bed.density / rho_s  # the bed's own heat capacity in the layer
    return layered_case(case, [0.0, thickness], [k_layer], [phi], k, rho_s,
                        case.bed.specific_heat), k_layer


def fit_profile(slab_path, u: float, direction: str = "y"):
    """The paper's case with the layers of a DEM wall-to-wall slab in front of its first
    wall (no gap), then the interior k, through the gap model (``seen_by_mpr``)."""
    slab = read_packing(slab_path)
    axis = "xyz".index(direction)
    walls = sorted(w.position for w in slab.walls if w.axis == axis)
    d_p = float(np.mean(2 * slab.radii))
    res = wall_resistance(slab, T, direction, interior=(2 * d_p, walls[1] - walls[0] - 2 * d_p))
    fit, misfit = seen_by_mpr(res.profile[0], res.conductivity, "hsp-40-70", T, u)
    print(f"{slab_path}: U = {u * 1e3:g} mm/s; the packing: R_NW k_air = "
          f"{res.air_gap[0] * 1e6:.1f} um, interior k = {res.conductivity:.3f} W/m/K; "
          f"{len(res.profile[0].conductivity)} layers over "
          f"{res.profile[0].planes[-1] * 1e6:.0f} um")
    print(f"  through the MPR model: D_air = {fit['d_air'] * 1e6:.1f} um, k_eff = "
          f"{fit['k_eff']:.3f} W/m/K, rms misfit {100 * misfit:.2f} %")


def main(figure=None):
    fig, ax = plt.subplots(figsize=(5.5, 4))
    print("U (mm/s) | true D_air (um), k | layer L (D_p), k | fitted D_air (um), k_eff "
          "| rms misfit | largest |theta| difference to the gap model")
    for u, (d_air, k) in DEM.items():
        truth = sweep(gap_model(u, d_air, k))
        x = 1 / np.sqrt(2 * np.pi * np.asarray(truth.frequencies))
        ax.plot(x, truth.amplitude, "-", label=f"gap model, {u * 1e3:g} mm/s")
        for thickness, marker in zip(LAYERS, "os", strict=True):
            case, k_layer = layered(u, d_air, k, thickness)
            data = sweep(case)
            fit, misfit = apparent_parameters(case, gap_model(u, d_air, k))
            gap = max(abs(truth.amplitude / data.amplitude - 1))
            print(f"{u * 1e3:8g} | {d_air * 1e6:6.1f}, {k:.3f} | {thickness / D_P:.1f}, "
                  f"{k_layer:.3f} | {fit['d_air'] * 1e6:6.1f}, {fit['k_eff']:.3f} | "
                  f"{100 * misfit:.2f} % | {100 * gap:.1f} %")
            ax.plot(x, data.amplitude, marker, mfc="none",
                    label=f"layered over {thickness / D_P:.1f} D_p, {u * 1e3:g} mm/s")
    ax.set_xlabel(r"$1/\sqrt{\omega}$ (s$^{1/2}$)")
    ax.set_ylabel(r"$|\theta_s|$ (K)")
    ax.legend(fontsize=7, frameon=False)
    fig.tight_layout()
    if figure:
        fig.savefig(figure, dpi=150)
        print(f"wrote {figure}")


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("figure", nargs="?", help="PNG of the built-in comparison")
    parser.add_argument("--slab", help="wall-to-wall slab of a DEM run (.npz or .csv)")
    parser.add_argument("--velocity", default="0 m/s", help="bed velocity, e.g. '5 mm/s'")
    parser.add_argument("--direction", default="y", help="wall-normal axis of the slab")
    args = parser.parse_args()
    if args.slab:
        fit_profile(args.slab, to_si(args.velocity, "m/s", "--velocity"), args.direction)
    else:
        main(args.figure)
