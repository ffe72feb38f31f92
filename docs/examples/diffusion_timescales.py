"""Kinetic-theory D_yy of the wall layer against its mean-square displacement.

    python docs/examples/diffusion_timescales.py [FIGURE.png]   # one demo channel, minutes

See docs/micromechanics.md ("Kinetic theory against the trajectories"). Runs the ``demo``
channel (6 x 6 D_p, 20 mm/s) and samples 400 frames 0.25 ms apart (0.1 s, five times
D_p / U). For the particles that start in the first layer (centres within D_p of a wall)
it compares three things:

- the measured wall-normal MSD(tau) (:class:`granheat.micromechanics.diffusion.TransverseMSD`);
- the ballistic limit v'_y^2 tau^2, with v'_y of Eq. (3);
- the diffusive line 2 D_KT tau of the kinetic theory (Eq. 4 in the Savage & Dai form).

It prints D_yy from the MSD's local slope at lags around D_p / U (the time of Eq. 6) next to
D_KT and writes the log-log plot. Where the MSD runs below the kinetic-theory line at
tau ~ D_p / U, Eq. (6) with D_KT overstates L_D by the square root of the ratio.
"""

import sys
import tempfile
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

from granheat.dem.presets import preset
from granheat.dem.recipe import recipe_from_dict, recipe_to_data
from granheat.dem.run import run_recipe
from granheat.micromechanics.diffusion import TransverseMSD
from granheat.micromechanics.pipeline import AnalysisOptions, analyze_run, open_trajectory
from granheat.outputs import save_figure

out = Path(sys.argv[1]) if len(sys.argv) > 1 else Path("diffusion_timescales.png")
data = recipe_to_data(preset("demo"))
data["sampling"].update(frames=400, interval=2.5e-4, checkpoint_frames=100)
with tempfile.TemporaryDirectory() as tmp:
    folder = run_recipe(recipe_from_dict(data), Path(tmp) / "run", progress=True)
    options = AnalysisOptions(msd_max_lag=0, contacts=None)
    run = analyze_run(folder, options)
    d_p, u = run.profiles.diameter, run.velocity
    layer = run.first_layer
    d_kt, v_y = layer["D_yy"][0], layer["v_fluct_y"][0]
    traj = open_trajectory(folder, options)
    msd = TransverseMSD(traj.geometry, [0.0, d_p], max_lag=200, origin_stride=4,
                        window=traj.options.window)  # the run's measurement section
    result = msd.run(traj.frames()).result
tau, curve = result.tau, result.msd()[:, 0]
slope = np.gradient(curve, tau) / 2.0  # local D_yy(tau) = (1/2) dMSD/dtau
t_eq6 = d_p / u
near = (tau > 0.5 * t_eq6) & (tau < 2.0 * t_eq6)
d_msd = float(np.mean(slope[near]))
print(f"U = {u * 1e3:.2f} mm/s, D_p/U = {t_eq6 * 1e3:.1f} ms, first-layer v'_y = "
      f"{v_y * 1e3:.2f} mm/s")
print(f"D_yy: kinetic theory {d_kt:.2e} m2/s; MSD slope at 0.5-2 D_p/U {d_msd:.2e} m2/s "
      f"(ratio {d_kt / d_msd:.1f}); L_D {np.sqrt(d_kt * t_eq6) * 1e6:.1f} um against "
      f"{np.sqrt(d_msd * t_eq6) * 1e6:.1f} um")
rms_at_first_lag = np.sqrt(curve[0])
print(f"rms displacement at the first lag ({tau[0] * 1e3:.2f} ms): {rms_at_first_lag * 1e6:.2f} "
      f"um against the ballistic {v_y * tau[0] * 1e6:.2f} um")

fig, ax = plt.subplots(figsize=(5, 4))
ax.loglog(tau * 1e3, curve * 1e12, "k.", label="MSD$_y$, first layer (DEM)")
ax.loglog(tau * 1e3, (v_y * tau) ** 2 * 1e12, "b--", label=r"ballistic $v_y'^2\tau^2$")
ax.loglog(tau * 1e3, 2 * d_kt * tau * 1e12, "r-", label=r"kinetic theory $2D_{KT}\tau$")
ax.axvline(t_eq6 * 1e3, color="0.6", lw=0.8)
ax.text(t_eq6 * 1e3, ax.get_ylim()[0] * 2, " $D_p/U$", color="0.4")
ax.set_xlabel(r"lag $\tau$ (ms)")
ax.set_ylabel(r"MSD$_y$ ($\mu$m$^2$)")
ax.legend(fontsize=8)
save_figure(fig, out)
print(f"figure: {out}")
