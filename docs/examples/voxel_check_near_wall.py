"""The near-wall results of the thermal network checked against the resolved voxel solution.

    python docs/examples/voxel_check_near_wall.py STUDY/dem/RUN_AT_REST STUDY/dem/RUN_FLOWING
        [--ratio 10] [--resolution 12] [--jump-ratios 10,100] [--inflation 1.03]

See docs/conduction.md ("The jump checked against the resolved voxel solution") and the
claim `network_tracks_voxel` (docs/reproduce.md). Both checks use continuum gas of k_g = 1 W/m/K and
solid of k_s = ratio k_g, with no radiation, in both solvers, so that they see the same
physics. The network uses geometric contacts, as the voxel grid sees the undeformed spheres.

1. Near-wall slabs (the paper's 10 x 8 x 1.3 D_p, Fig. 3a) of the last frame of each run, at
   every position and wall the study cuts: the network's Eq. 2 value against the voxel's,
   both with the far face held as a plane at 1.3 D_p (the network's cut face). The question
   is whether both fall from the first run to the second, and by as much. Prints each slab
   and the means with standard errors.
2. The wall jump R_NW (wall_resistance against voxel_wall_resistance) of a 5 x 5 D_p (or
   what the box holds) wall-to-wall slab of each run's last frame, radii inflated 3 %
   (``--inflation``) so that the necks are resolvable, at each of ``--jump-ratios``; in um
   of gas of k_g = 1, mean of both walls; and the interior k and the conductivities of the
   near-wall layers (the line's ``WallLayers``, mean of both walls) of both solvers, which
   show whether the two part at the wall or in the interior; and, particle by particle, the
   resistance from the hot wall to the particle's centre in both solvers, for the
   first-layer particles that touch the wall, the others, and the second layer.

A few minutes on a 2-core machine at the default resolution.
"""

import argparse
import time
from collections import deque
from dataclasses import replace
from pathlib import Path

import numpy as np

from granheat.conduction.properties import continuum_properties
from granheat.conduction.wall_resistance import voxel_wall_resistance, wall_resistance
from granheat.micromechanics.pipeline import AnalysisOptions, open_trajectory
from granheat.micromechanics.samples import WALL_INTERIOR_DP, wall_to_wall_slab
from granheat.study.claims import mean_and_error
from granheat.study.steps.conduction import samples_of, voxel_check_row

INFLATION = 1.03  # the default radii of the wall-jump check: necks of ~0.25 r


def slab_values(folder: Path, ratio: float, resolution: int) -> np.ndarray:
    """(network, voxel) k_eff [W/m/K] of each near-wall slab of the run's last frame: the
    rows the study writes to conduction/voxel_check.csv (``voxel_check_row``)."""
    values = []
    for sample, _, position, wall, packing, _ in samples_of(folder, n_frames=1):
        if sample != "near_wall":
            continue
        start = time.perf_counter()
        row = voxel_check_row(packing, packing.walls[0].axis, {}, ratio, resolution)
        values.append((row["k_network"], row["k_voxel"]))
        print(f"  {folder.name} position {position} wall {wall}: {packing.n} particles, "
              f"network {row['k_network']:.4f}, voxel {row['k_voxel']:.4f} W/m/K "
              f"({time.perf_counter() - start:.0f} s)")
    return np.array(values)


def wall_jumps(folder: Path, ratios, resolution: int, inflation: float = INFLATION) -> None:
    traj = open_trajectory(folder, AnalysisOptions())
    frame = deque(traj.frames(), maxlen=1)[0]
    g = traj.geometry
    diameter = float(np.mean(2 * frame.radii))
    box = np.asarray(frame.box, float)
    face = tuple(min(5.0, 0.999 * (box[1, a] - box[0, a]) / diameter)  # what fits
                 for a in (g.flow_axis, g.lateral_axis))
    slab = wall_to_wall_slab(frame, g, size_dp=face)
    slab = replace(slab, radii=slab.radii * inflation)
    lo, hi = sorted(w.position for w in slab.walls)
    margin = WALL_INTERIOR_DP * diameter
    window = (margin, hi - lo - margin)
    axis = g.axis
    for ratio in ratios:
        net = wall_resistance(slab, 573.15, axis, interior=window,
                              properties=continuum_properties(ratio, 1.0, diameter),
                              contact="geometric")
        vox = voxel_wall_resistance(slab, ratio, 1.0, axis, interior=window,
                                    resolution=resolution)
        print(f"  k_s/k_g = {ratio:g}: R_NW network {np.mean(net.resistance) * 1e6:.2f}, "
              f"voxel {np.mean(vox.resistance) * 1e6:.2f} um of gas ({slab.n} particles); "
              f"interior k network {net.conductivity:.3f}, voxel {vox.conductivity:.3f} W/m/K")
        for name, res in (("network", net), ("voxel", vox)):
            layers = np.mean([w.conductivity for w in res.profile], axis=0)
            print(f"    near-wall layers, {name}: " + ", ".join(f"{k:.3f}" for k in layers)
                  + " W/m/K")
        print("    wall-to-particle resistance, network / voxel (mean +- s.e. over the "
              "particles): " + particle_resistances(slab, axis, ratio, resolution, diameter))


def particle_resistances(slab, axis: int, ratio: float, resolution: int,
                         diameter: float) -> str:
    """R_i = (T_wall - T_i)/q from the hot wall to each particle's centre in both solvers
    (the network's node temperature, the voxel mean over the sphere), as the ratio
    network/voxel per particle, averaged over the first layer's particles that touch the
    wall (gap below 0.03 r), its others, and the second layer (centres 1-2 D_p deep)."""
    from granheat.conduction.network import ThermalNetwork
    from granheat.conduction.voxel import VoxelConduction, sphere_means

    net = ThermalNetwork(continuum_properties(ratio, 1.0, diameter), wall_boundary=True,
                         contact="geometric").compute(slab, axis)
    vox = VoxelConduction(ratio, 1.0, resolution=resolution).compute(slab, axis)
    hot = next(w for w in slab.walls if w.axis == axis and w.normal == 1)
    r_net = (1.0 - net.temperatures[0]) / (net.result.value / net.result.length)
    r_vox = (1.0 - sphere_means(slab, vox.temperatures)) / (vox.result.value
                                                            / vox.result.length)
    depth = slab.centres[:, axis] - hot.position
    gap = depth - slab.radii
    first = depth < diameter
    groups = (("touching", first & (gap < 0.015 * diameter)),
              ("others of the first layer", first & (gap >= 0.015 * diameter)),
              ("second layer", (depth >= diameter) & (depth < 2 * diameter)))
    parts = []
    for name, mask in groups:
        ratios = (r_net / r_vox)[mask]
        ratios = ratios[np.isfinite(ratios)]
        if ratios.size:
            mean, err = mean_and_error(ratios)
            parts.append(f"{name} {mean:.3f} +- {err:.3f} ({ratios.size})")
    return "; ".join(parts)


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("runs", nargs=2, type=Path, help="DEM run folders (rest, flowing)")
    parser.add_argument("--ratio", type=float, default=10.0, help="k_s/k_g of the slab check")
    parser.add_argument("--resolution", type=int, default=12, help="voxels per diameter")
    parser.add_argument("--jump-ratios", default="10,100", help="k_s/k_g of the jump check")
    parser.add_argument("--jump-resolution", type=int, default=16,
                        help="voxels per diameter of the jump check")
    parser.add_argument("--inflation", type=float, default=INFLATION,
                        help="radius factor of the jump check (1: the DEM's own contacts)")
    args = parser.parse_args(argv)
    print(f"near-wall 1.3 D_p slabs, k_s/k_g = {args.ratio:g}, {args.resolution} voxels/D:")
    means = {}
    for folder in args.runs:
        values = slab_values(folder, args.ratio, args.resolution)
        means[folder.name] = [mean_and_error(values[:, k]) for k in (0, 1)]
    first, second = (means[f.name] for f in args.runs)
    for k, name in enumerate(("network", "voxel")):
        (a, ea), (b, eb) = first[k], second[k]
        change = (b - a) / a
        print(f"{name}: {a:.4f} +- {ea:.4f} -> {b:.4f} +- {eb:.4f} W/m/K, "
              f"{100 * change:+.1f} +- {100 * np.hypot(ea, eb) / a:.1f} %")
    for folder in args.runs:
        print(f"wall jump of a 5 x 5 D_p wall-to-wall slab of {folder.name} (radii x "
              f"{args.inflation:g}):")
        wall_jumps(folder, [float(r) for r in args.jump_ratios.split(",")],
                   args.jump_resolution, args.inflation)


if __name__ == "__main__":
    main()
