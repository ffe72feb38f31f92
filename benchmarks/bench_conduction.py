"""Benchmark of the effective-conductivity models (python benchmarks/bench_conduction.py).

1. the thermal network of a 45,900-particle periodic random packing of HSP 40/70 at 300 degC
   (a 1,700-particle random packing tiled 3 x 3 x 3; target under 2 s);
2. the voxel finite-volume solve of a 5 D_p cube (periodic random packing, k_s/k_g of HSP at
   300 degC) at 16 voxels per diameter;
3. the network of the same 5 D_p cube (baseline), and ZBS;
4. the wall resistance (R_NW, D_air) of a 1,000-particle random bed between two walls, and
   the plain Eq. 2 solve of the same bed (baseline: the line fit's overhead);
5. the voxel wall resistance (the resolved check) of a 300-particle walled bed at 12
   voxels per diameter, and the plain voxel Eq. 2 solve of that bed (baseline: the
   overhead of the particle means and the line).
Prints wall times and the ratios voxel/network, network(45,900)/network(cube),
wall resistance/Eq. 2 and voxel wall resistance/voxel Eq. 2.
"""

import argparse
import time

import numpy as np

from granheat.conduction import bed_properties, effective_conductivity
from granheat.conduction.network import ThermalNetwork, pair_network
from granheat.conduction.voxel import VoxelConduction
from granheat.conduction.wall_resistance import voxel_wall_resistance, wall_resistance
from granheat.packing import Packing
from granheat.testing import random_packing

DIAMETER = 404e-6


def tiled(packing: Packing, times: int) -> Packing:
    """``packing`` (periodic) repeated ``times`` along each axis."""
    shifts = np.stack(np.meshgrid(*[np.arange(times)] * 3, indexing="ij"), -1).reshape(-1, 3)
    centres = (packing.centres[None, :, :] + shifts[:, None, :] * packing.size).reshape(-1, 3)
    radii = np.tile(packing.radii, len(shifts))
    return Packing(centres, radii, packing.lo, packing.lo + times * packing.size)


def timed(function, repeat=1):
    best = np.inf
    for _ in range(repeat):
        start = time.perf_counter()
        value = function()
        best = min(best, time.perf_counter() - start)
    return value, best


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--resolution", type=int, default=16, help="voxels per diameter")
    args = parser.parse_args(argv)
    props = bed_properties(573.15)
    start = time.perf_counter()
    base = random_packing(1700, DIAMETER / 2, seed=1)
    big = tiled(base, 3)
    cube_n = int(round(0.60 * 125 / (np.pi / 6)))  # 5 D_p cube at solid fraction 0.60
    cube = random_packing(cube_n, DIAMETER / 2, seed=2)
    print(f"packings: {big.n} particles (tiled) and {cube.n} (5 D_p cube), generated in "
          f"{time.perf_counter() - start:.1f} s")

    _, t_pairs = timed(lambda: pair_network(big, props), 2)
    big_result, t_big = timed(lambda: ThermalNetwork(props).compute(big, "y").result, 2)
    print(f"network, {big.n} particles: k_eff = {big_result.value:.4f} W/m/K in {t_big:.2f} s "
          f"({big_result.details['solver']}, {big_result.details['iterations']} iterations, "
          f"heat balance {big_result.heat_balance_error:.1e}); of which pairs and "
          f"conductances {t_pairs:.2f} s")
    cube_result, t_cube = timed(lambda: ThermalNetwork(props).compute(cube, "y").result, 3)
    print(f"network, 5 D_p cube ({cube.n}): k_eff = {cube_result.value:.4f} W/m/K in "
          f"{t_cube * 1e3:.1f} ms")
    voxel = VoxelConduction(props.solid_conductivity, props.gas_conductivity,
                            resolution=args.resolution)
    vox_result, t_vox = timed(lambda: voxel.compute(cube, "y").result)
    print(f"voxel, 5 D_p cube at {args.resolution}/D ({vox_result.details['voxels']} voxels): "
          f"k_eff = {vox_result.value:.4f} W/m/K (continuum gas, no radiation) in {t_vox:.1f} s "
          f"({vox_result.details['solver']}, {vox_result.details['iterations']} iterations)")
    zbs, t_zbs = timed(lambda: effective_conductivity(cube, 573.15, "y", "zbs"), 3)
    print(f"ZBS: k_eff = {zbs.value:.4f} W/m/K in {t_zbs * 1e3:.2f} ms")
    print(f"ratio voxel(5 D_p cube)/network(5 D_p cube) = {t_vox / t_cube:.0f}")
    print(f"ratio voxel(5 D_p cube)/network({big.n}) = {t_vox / t_big:.1f}")
    print(f"ratio network({big.n})/network(5 D_p cube) = {t_big / t_cube:.0f} "
          f"for {big.n / cube.n:.0f} x the particles")
    bed = random_packing(1000, DIAMETER / 2, seed=3, wall_axis=1)
    gap = bed.hi[1] - bed.lo[1]
    walled, t_wall = timed(lambda: wall_resistance(bed, 573.15, "y", properties=props,
                                                   interior=(2 * DIAMETER, gap - 2 * DIAMETER)),
                           3)
    plain, t_plain = timed(lambda: ThermalNetwork(props).compute(bed, "y").result, 3)
    print(f"wall resistance, {bed.n} particles between walls: D_air = "
          f"{walled.air_gap[0] * 1e6:.1f}, {walled.air_gap[1] * 1e6:.1f} um, interior k = "
          f"{walled.conductivity:.4f} W/m/K in {t_wall * 1e3:.1f} ms; Eq. 2 of the same bed "
          f"{plain.value:.4f} W/m/K in {t_plain * 1e3:.1f} ms")
    print(f"ratio wall resistance/Eq. 2 = {t_wall / t_plain:.2f}")
    on_walls = [(w, np.flatnonzero(bed.wall_gaps(w) <= 0.5 * DIAMETER / 2)) for w in bed.walls]
    _, t_feet = timed(lambda: [bed.wall_footprints(w, p) for w, p in on_walls], 5)
    _, t_net = timed(lambda: pair_network(bed, props), 5)
    print(f"wall footprints (2D Voronoi) of its {sum(p.size for _, p in on_walls)} wall "
          f"particles: {t_feet * 1e3:.1f} ms; pair network of the bed {t_net * 1e3:.1f} ms; "
          f"ratio {t_feet / t_net:.2f}")
    small = random_packing(300, DIAMETER / 2, solid_fraction=0.58, seed=3, wall_axis=1)
    gap = small.hi[1] - small.lo[1]
    ks, kg = props.solid_conductivity, props.gas_conductivity
    vox_wall, t_vox_wall = timed(lambda: voxel_wall_resistance(
        small, ks, kg, "y", interior=(DIAMETER, gap - DIAMETER), resolution=12), 2)
    vox_plain, t_vox_plain = timed(lambda: VoxelConduction(ks, kg, resolution=12)
                                   .compute(small, "y").result, 2)
    print(f"voxel wall resistance, {small.n} particles at 12/D "
          f"({vox_plain.details['voxels']} voxels): D_air = {vox_wall.air_gap[0] * 1e6:.1f}, "
          f"{vox_wall.air_gap[1] * 1e6:.1f} um (continuum gas) in {t_vox_wall:.1f} s; voxel "
          f"Eq. 2 of the same bed in {t_vox_plain:.1f} s")
    print(f"ratio voxel wall resistance/voxel Eq. 2 = {t_vox_wall / t_vox_plain:.2f}")


if __name__ == "__main__":
    main()
