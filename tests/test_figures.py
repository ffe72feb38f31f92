"""Library manners of the figures: granheat never picks a matplotlib backend or touches
pyplot's state; its plot functions draw on a Figure of their own or on the caller's axes."""

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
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


@pytest.mark.parametrize("values, expected", [
    ([10.0, 10.0], (-0.75, 15.75)),       # one velocity [mm/s]: 0 to 1.5 U, 5 % margins
    ([300.0], (-22.5, 472.5)),            # one temperature [degC]
    ([0.0009], (-0.05, 1.05)),            # a bed at rest, measured: 0 to at_least
    ([-4.0], (-6.3, 0.3)),
])
def test_a_lone_value_gets_an_axis_from_zero(values, expected):
    from matplotlib.figure import Figure

    from granheat.plotting import span_from_zero

    ax = Figure().subplots()
    ax.plot(values, values, "o")
    span_from_zero(ax, values)
    span_from_zero(ax, values, "y")
    assert ax.get_xlim() == pytest.approx(expected) and ax.get_ylim() == pytest.approx(expected)


def test_several_values_keep_matplotlibs_axis():
    from matplotlib.figure import Figure

    from granheat.plotting import span_from_zero

    ax = Figure().subplots()
    ax.plot([5.0, 10.0], [1.0, 2.0], "o")
    before = ax.get_xlim()
    span_from_zero(ax, [5.0, 10.0, float("nan")])
    assert ax.get_xlim() == before


def test_fig2_with_one_velocity_has_an_axis_from_zero():
    from granheat.mpr.campaign import plot_campaign

    rows = [{"fit": "individual", "material": "hsp-40-70", "temperature_K": t,
             "velocity_m_s": 0.01, "parameter": p, "mean": v, "stderr": 0.01 * v}
            for t in (573.15, 923.15) for p, v in (("k_eff", 0.3), ("d_air", 3e-5))]
    for ax in plot_campaign(rows).axes:
        assert ax.get_xlim() == pytest.approx((-0.75, 15.75))


@pytest.fixture(scope="module")
def flowing_run(tmp_path_factory):
    """The analysis of a lattice carried downward (-z) at 10 mm/s."""
    from granheat.micromechanics import AnalysisOptions, ContactCriterion, analyze_run

    folder = lattice_run(tmp_path_factory.mktemp("lattice") / "run")
    return analyze_run(folder, AnalysisOptions(contacts=ContactCriterion(gap_tolerance=1e-12),
                                               msd_max_lag=3, n_blocks=3))


def test_figS5_plots_the_downward_flow_as_a_positive_speed(flowing_run):
    """Fig. S5 as in the paper: the bed flows down (v_z = -10 mm/s in the lab) and the curve
    reads +10 mm/s, with the run's U dotted at the same height."""
    from granheat.micromechanics.plots import plot_velocity

    lab = flowing_run.profiles.value("v_mean_z")  # NaN in the bins between lattice planes
    # bin means of 1 mm/s fluctuations over tens of particles and 12 frames: within 5 %
    assert lab[np.isfinite(lab)] == pytest.approx(-0.01, rel=0.05)
    ax = plot_velocity([flowing_run])
    curve, u_line = np.asarray(ax.lines[0].get_ydata()), ax.lines[-1].get_ydata()
    assert curve[np.isfinite(lab)] == pytest.approx(-1e3 * lab[np.isfinite(lab)], rel=1e-12)
    assert u_line[0] == pytest.approx(10.0, rel=1e-6)


def test_figures_against_U_with_one_run_start_at_zero(flowing_run):
    from granheat.micromechanics.plots import (
        plot_air_gap,
        plot_coordination,
        plot_first_layer_diffusivity,
    )

    for ax in (plot_first_layer_diffusivity([flowing_run]), plot_air_gap([flowing_run]),
               plot_coordination([flowing_run])[0]):
        assert ax.get_xlim() == pytest.approx((-0.75, 15.75), rel=1e-6), ax.get_xlabel()


def test_fig4ab_has_one_legend_for_both_axes_below_them(flowing_run):
    """Circles (v'_y, left axis) and squares (D_yy, right axis) in one legend, outside the
    axes where neither axis's data can hide it."""
    from granheat.micromechanics.plots import plot_fluctuation_and_diffusivity

    ax1, ax2 = plot_fluctuation_and_diffusivity([flowing_run])
    legend = ax1.get_legend()
    assert ax2.get_legend() is None
    assert [t.get_text().split(",")[0] for t in legend.get_texts()] == ["v'_y", "D_yy"]
    ax1.figure.draw_without_rendering()
    assert legend.get_window_extent().y1 < ax1.get_window_extent().y0
