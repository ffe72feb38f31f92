"""``granheat demo``: the main job on built-in inputs, printing results and writing figures."""

import logging
from pathlib import Path

import typer

log = logging.getLogger(__name__)


def demo(out: Path = typer.Option(Path("granheat-demo"), help="Folder for the report, "
                                                                 "figures and CSV.")):
    """A short version of the paper's study on built-in inputs (time: docs/performance.md).

    The forward model of HSP 40/70 at 300 degC for U = 0, 5, 10, 15 mm/s (Fig. 1d form),
    then synthetic sweeps and their fits, a small DEM channel and stationary bed,
    micromechanics, k_eff of DEM samples, and the paper's claims with verdicts, in
    OUT/report.html."""
    from rich.console import Console
    from rich.table import Table as RichTable

    from granheat.mpr.forward import sweep
    from granheat.mpr.plots import plot_sweeps
    from granheat.mpr.presets import paper_case
    from granheat.outputs import save_figure, write_text
    from granheat.study.config import preset_study
    from granheat.study.runner import StudyRun

    console = Console()
    velocities = (0.0, 0.005, 0.010, 0.015)
    results = [sweep(paper_case("hsp-40-70", 573.15, u)) for u in velocities]
    labels = [f"U = {u * 1e3:g} mm/s" for u in velocities]
    table = RichTable(title="HSP 40/70 at 300 degC: |theta_s| (K), forward model (Table S1, "
                            "reported k_eff and D_air)")
    table.add_column("f (Hz)", justify="right")
    for label in labels:
        table.add_column(label, justify="right")
    for i, f in enumerate(results[0].frequencies):
        table.add_row(f"{f:g}", *[f"{r.amplitude[i]:.4g}" for r in results])
    console.print(table)
    out.mkdir(parents=True, exist_ok=True)
    rows = ["velocity_m_s,frequency_Hz,amplitude_K,phase_deg"]
    for u, r in zip(velocities, results, strict=True):
        rows += [f"{u:g},{f:g},{a:.8g},{p:.8g}" for f, a, p in
                 zip(r.frequencies, r.amplitude, r.phase_deg, strict=True)]
    write_text(out / "fig1d_forward.csv", "\n".join(rows) + "\n")
    ax = plot_sweeps(results, labels, title="HSP 40/70, 300 °C (forward model)")
    save_figure(ax.figure, out / "fig1d_forward.png")
    console.print(f"wrote {out / 'fig1d_forward.png'} and {out / 'fig1d_forward.csv'}")

    run = StudyRun(preset_study("demo"), out / "study", inputs_text="preset demo\n")
    run.run(log=log.info)
    claims = RichTable(title="The paper's claims, as this short study finds them")
    for col in ("claim", "found", "verdict"):
        claims.add_column(col)
    from granheat.study.claims import all_claims

    for c in all_claims(run.folder):
        claims.add_row(c.claim, c.found, c.verdict)
    console.print(claims)
    console.print(f"report: {run.folder / 'report.html'} ({run.total_seconds:.0f} s)")
