"""The study's HTML report: tables in display units and significant figures, and a look in
a real browser (headless Chromium) at a report made here from small results."""

import math

import pytest

from granheat.study.report import (
    Figure,
    ReportContent,
    display_unit,
    format_number,
    write_report,
)

#: A per-run table in SI as the study writes it, and the MPR summary (units by row).
RUNS = """particles,U_target_m_s,temperature_K,L_D_m,L_D_m_err,first_layer_D_yy,tau_s,steps,notes
hsp-40-70,0.01,573.15,1.3667124117184415e-05,5.929616817771588e-07,4.607e-09,0.0405,87121,
hsp-40-70,0,923.15,nan,nan,1.8285e-10,nan,96614,"no L_D: bed at rest, U = 0"
"""
SUMMARY = """fit,material,temperature_K,velocity_m_s,parameter,mean,std,n
individual,hsp-40-70,573.15,0.01,d_air,3.149e-05,4.2e-08,2
individual,hsp-40-70,573.15,0.01,k_eff,0.2652,0.0018515,2
"""


@pytest.mark.parametrize("value, digits, text", [
    (2.605e-05, 4, "2.605×10⁻⁵"), (0.2972399, 4, "0.2972"), (0.0018515, 2, "0.0019"),
    (13.667, 4, "13.67"), (96614.5, 4, "96614"), (1.2345e7, 4, "1.234×10⁷"),
    (9.99996e-5, 4, "1.000×10⁻⁴"), (-3.2e-12, 2, "-3.2×10⁻¹²"), (0.0, 4, "0"),
    (math.nan, 4, "—"), (math.inf, 4, "∞"),
])
def test_numbers_to_significant_figures(value, digits, text):
    assert format_number(value, digits) == text


@pytest.mark.parametrize("column, unit, factor, offset", [
    ("U_target_m_s", "mm/s", 1e3, 0.0), ("L_D_m_err", "µm", 1e6, 0.0),
    ("temperature_K", "°C", 1.0, -273.15), ("temperature_K_err", "°C", 1.0, 0.0),
    ("D_air_err", "µm", 1e6, 0.0), ("first_layer_D_yy", "10⁻⁹ m²/s", 1e9, 0.0),
    ("tau_s", "s", 1.0, 0.0), ("steps_per_s", "1/s", 1.0, 0.0),
    ("R_NW_m2K_W", "m²K/W", 1.0, 0.0), ("k_eff_std", "W/m/K", 1.0, 0.0),
    ("k_s_over_k_g", "", 1.0, 0.0), ("steps", "", 1.0, 0.0),
])
def test_display_units_of_the_study_columns(column, unit, factor, offset):
    assert display_unit(column) == (unit, factor, offset)


def _report(folder, with_figures=True):
    from granheat.mpr.campaign import plot_campaign
    from granheat.mpr.forward import sweep
    from granheat.mpr.plots import plot_sweeps
    from granheat.mpr.presets import paper_case
    from granheat.outputs import save_figure

    (folder / "runs.csv").write_text(RUNS)
    (folder / "summary.csv").write_text(SUMMARY)
    figures = []
    if with_figures:
        case = paper_case("hsp-40-70", 573.15, 0.010)
        save_figure(plot_sweeps([sweep(case)], ["U = 10 mm/s"]).figure,
                    folder / "figures" / "fig1d.png")
        rows = [{"fit": "individual", "material": "hsp-40-70", "temperature_K": 573.15,
                 "velocity_m_s": u, "parameter": p, "mean": v, "stderr": 0.02 * v}
                for u in (0.0, 0.01) for p, v in (("k_eff", 0.3), ("d_air", 2e-5 + 1e-3 * u))]
        save_figure(plot_campaign(rows), folder / "figures" / "fig2.png")
        figures = [Figure("fig1d", "Fig. 1d", "figures/fig1d.png", "runs.csv"),
                   Figure("fig2", "Fig. 2", "figures/fig2.png", "summary.csv")]
    return write_report(ReportContent(title="test report", inputs="(none)", figures=figures,
                                      tables=[("Runs", "runs.csv"),
                                              ("MPR fits", "summary.csv")]), folder)


def test_tables_show_display_units_and_significant_figures(tmp_path):
    page = _report(tmp_path, with_figures=False).read_text()
    assert "<th title='L_D_m_err'>L_D_err<br>(µm)</th>" in page
    assert "<th title='temperature_K'>temperature<br>(°C)</th>" in page
    assert "<th title='tau_s'>tau_s<br>(s)</th>" in page
    for cell in ("13.67", "0.59", "10.00", "0", "300.0", "650.0", "4.607", "0.04050",
                 "87121", "—"):
        assert f"<td class='num'>{cell}</td>" in page, cell
    assert "<td class='text'>no L_D: bed at rest, U = 0</td>" in page
    # the MPR summary: a unit column, each row's values in its parameter's unit
    assert "<td class='text'>d_air</td><td class='text'>µm</td><td class='num'>31.49</td>" \
           "<td class='num'>0.042</td>" in page
    assert "<td class='text'>k_eff</td><td class='text'>W/m/K</td><td class='num'>0.2652" \
           "</td><td class='num'>0.0019</td>" in page
    tables = page.split("<h2>Runs</h2>")[1].split("<h2>Run times</h2>")[0]
    assert "e-0" not in tables  # no raw SI floats
    assert "td.num{white-space:nowrap}" in page


def test_report_passes_a_look_in_a_browser(tmp_path, browser):
    """Headless Chromium loads every embedded figure at the size the PNG has, lays out no
    number over two lines (the report's CSS keeps each on one; without it the old raw
    floats broke at their minus sign), and the screenshot's figure band is not blank: the
    two figures ink 3 % of it, two blank figures with their captions 0.2 %."""
    look = browser(_report(tmp_path))
    assert [i["loaded"] for i in look["images"]] == [True, True]
    assert [(i["width"], i["height"]) for i in look["images"]] == look["decoded"]
    assert all(i["shown"] > 300 for i in look["images"])
    assert look["numbers"] >= 20 and look["wrapped"] == []
    assert look["figure_ink"] > 0.01
