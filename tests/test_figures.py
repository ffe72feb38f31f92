"""Library manners of the figures: granheat never picks a matplotlib backend or touches
pyplot's state; its plot functions draw on a Figure of their own or on the caller's axes."""

import os
import subprocess
import sys
from pathlib import Path

import pytest

SRC = Path(__file__).parent.parent / "src" / "granheat"

#: A fresh interpreter: a backend chosen first, then granheat's plot modules imported and a
#: figure of each kind drawn and saved; prints the backend and whether pyplot was imported.
SCRIPT = """
import sys
from pathlib import Path

import matplotlib

matplotlib.use("svg")

import granheat.conduction.temperature_dependence
import granheat.hx.figures
import granheat.micromechanics.plots as micromechanics_plots
import granheat.mpr.campaign as campaign
import granheat.mpr.fit
import granheat.mpr.fv_reference
import granheat.mpr.plots as mpr_plots
import granheat.mpr.sensitivity as sensitivity
import granheat.study.measurements
import granheat.study.steps
from granheat.micromechanics import AnalysisOptions, ContactCriterion, analyze_run
from granheat.mpr.forward import sweep
from granheat.mpr.presets import paper_case
from granheat.outputs import save_figure

out = Path(sys.argv[1])
case = paper_case("hsp-40-70", 573.15, 0.010)
ax = mpr_plots.plot_sweeps([sweep(case)], ["U = 10 mm/s"])
save_figure(ax.figure, out / "fig1d.png")
sens = sensitivity.sensitivities(case, ["k_eff", "d_air"], [0.1, 1.0], rtol=1e-4)
save_figure(sensitivity.plot_sensitivity(sens).figure, out / "figS9.png")
row = {"fit": "individual", "material": "hsp-40-70", "temperature_K": 573.15,
       "velocity_m_s": 0.01, "parameter": "k_eff", "mean": 0.3, "stderr": 0.01}
save_figure(campaign.plot_campaign([row]), out / "fig2.png")
run = analyze_run(sys.argv[2], AnalysisOptions(contacts=ContactCriterion(gap_tolerance=1e-12),
                                               msd_max_lag=3, n_blocks=3))
micromechanics_plots.save_all([run], out)
print(matplotlib.get_backend(), "matplotlib.pyplot" in sys.modules)
"""


def lattice_run(folder: Path, velocity: float = 0.01) -> Path:
    """A run folder with frames.h5 of an FCC lattice between walls carried downward (-z) at
    ``velocity`` [m/s] with Gaussian fluctuations: a cheap stand-in for a DEM run."""
    from granheat.micromechanics.synthetic import lattice_flow
    from granheat.testing import fcc
    from granheat.trajectory import write_frames

    p = fcc((3, 6, 3), 2.0e-4, wall_axis=1)
    frames = lattice_flow(p, 12, mean=(0.0, 0.0, -velocity), std=(1e-3, 1e-3, 1e-3),
                          angular_std=3.0, dt=2e-4, seed=1, advect=True)
    walls = [{"axis": 1, "position": w.position, "normal": w.normal} for w in p.walls]
    h5 = folder / "frames.h5"
    h5.parent.mkdir(parents=True, exist_ok=True)
    write_frames(h5, frames, {"walls": walls, "wall_axis": 1, "flow_axis": 2})
    return folder


def test_plot_modules_keep_the_callers_backend_and_leave_pyplot_alone(tmp_path):
    run = lattice_run(tmp_path / "run")
    env = {k: v for k, v in os.environ.items() if k != "MPLBACKEND"}
    env["PYTHONPATH"] = os.pathsep.join([str(SRC.parent), env.get("PYTHONPATH", "")])
    done = subprocess.run([sys.executable, "-c", SCRIPT, str(tmp_path), str(run)], env=env,
                          capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    assert done.stdout.split() == ["svg", "False"]
    for name in ("fig1d", "figS9", "fig2", "fig4ab_fluctuation_diffusivity",
                 "figS5_velocity"):
        assert (tmp_path / f"{name}.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n", name


@pytest.mark.parametrize("pattern", ["matplotlib.use(", "import matplotlib.pyplot",
                                     "from matplotlib import pyplot"])
def test_no_library_module_selects_a_backend_or_imports_pyplot(pattern):
    """The CLI needs no backend either: a Figure saves through its own canvas."""
    found = [str(p.relative_to(SRC)) for p in SRC.rglob("*.py") if pattern in p.read_text()]
    assert found == []
