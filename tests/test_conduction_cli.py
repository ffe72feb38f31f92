"""The ``granheat keff`` command and the k_eff(T) sweep, as shown in docs/conduction.md."""

import json

import numpy as np
import pytest

from granheat.cli import main
from granheat.conduction.temperature_dependence import (
    keff_vs_temperature,
    plot_keff_temperature,
)
from granheat.packing import write_packing
from granheat.testing import random_packing

D = 404e-6


def bulk_and_slab():
    """The docs example: a periodic bulk cube and a near-wall slab 1.3 D thick."""
    bulk = random_packing(150, D / 2, seed=1)
    bed = random_packing(400, D / 2, seed=2, wall_axis=1)
    slab = bed.crop(bed.lo, [bed.hi[0], 1.3 * D, bed.hi[2]], periodic=(True, False, True),
                    walls=[(1, 0.0, +1)])
    return bulk, slab


def test_cli_single_value_and_json(tmp_path, capsys):
    bulk, _ = bulk_and_slab()
    path = write_packing(tmp_path / "bulk.csv", bulk)
    main(["keff", str(path), "--temperature", "300degC", "--direction", "y"])
    out = capsys.readouterr().out
    assert "k_eff (network, y, T = 300.0 degC)" in out
    main(["keff", str(path), "-T", "650degC", "--model", "zbs", "--json"])
    data = json.loads(capsys.readouterr().out)
    assert data[0]["model"] == "zbs" and 0.3 < data[0]["value"] < 1.0


def test_cli_sweep_table_and_figure(tmp_path, capsys):
    bulk, slab = bulk_and_slab()
    a = write_packing(tmp_path / "bulk.npz", bulk)
    b = write_packing(tmp_path / "slab.npz", slab)
    main(["keff", str(a), str(b), "-T", "300degC,650degC", "--table", str(tmp_path / "k.csv"),
          "--figure", str(tmp_path / "k.png")])
    lines = (tmp_path / "k.csv").read_text().splitlines()
    assert lines[0].startswith("T_degC,k_eff_bulk_W_m_K,k_eff_slab_W_m_K")
    assert (tmp_path / "k.png").stat().st_size > 1000
    values = np.array([[float(x) for x in line.split(",")] for line in lines[1:]])
    assert np.all(values[1, 1:3] > values[0, 1:3])  # k_eff rises with T (gas, radiation)
    assert np.all(values[:, 2] < values[:, 1])  # the near-wall slab conducts less (Fig. 3c)


def test_cli_bad_input_is_one_line(tmp_path, capsys):
    bad = tmp_path / "bad.csv"
    bad.write_text("x_m,y_m,z_m,radius_m\n0,0,0,1\n")
    with pytest.raises(SystemExit) as code:
        main(["keff", str(bad)])
    assert code.value.code == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "bad.csv" in err


def test_sweep_plot_returns_axes():
    bulk, slab = bulk_and_slab()
    sweep = keff_vs_temperature({"bulk": bulk, "near wall": slab}, [573.15, 923.15],
                                progress=False)
    ax = plot_keff_temperature(sweep, reference=("ZBS", [573.15, 923.15], [0.43, 0.54]))
    assert len(ax.lines) == 3
    assert sweep.values.shape == (2, 2)


def test_cli_wall_gap_prints_and_tabulates_both_walls(tmp_path, capsys):
    # the walled random bed of the docs example: walls at y = 0 and at the top of the box
    bed = random_packing(400, D / 2, seed=2, wall_axis=1)
    path = write_packing(tmp_path / "bed.npz", bed)
    main(["wall-gap", str(path), "-T", "300degC,650degC", "-d", "y", "--interior", "1.5",
          "--table", str(tmp_path / "gap.csv")])
    out = capsys.readouterr().out
    assert out.count("D_air =") == 4 and "interior k" in out
    lines = (tmp_path / "gap.csv").read_text().splitlines()
    assert lines[0].startswith("T_degC,wall,position_m,R_NW_m2K_W")
    rows = [[float(x) for x in line.split(",")] for line in lines[1:]]
    assert [r[:2] for r in rows] == [[300, 0], [300, 1], [650, 0], [650, 1]]
    for r in rows:  # D_air = R_NW k_air, with k_air of air at T (CoolProp)
        from granheat.materials import air

        assert r[5] == pytest.approx(r[3] * air.conductivity(r[0] + 273.15), rel=1e-6)


def test_cli_wall_gap_mpr_view_matches_the_library(tmp_path, capsys):
    # --mpr-view prints and tabulates what seen_by_mpr returns for each wall's layers
    from granheat.conduction.wall_resistance import wall_resistance
    from granheat.mpr.layered_bed import seen_by_mpr

    bed = random_packing(400, D / 2, seed=2, wall_axis=1)
    path = write_packing(tmp_path / "bed.npz", bed)
    main(["wall-gap", str(path), "-T", "300degC", "-d", "y", "--mpr-view", "--velocity",
          "5 mm/s", "--table", str(tmp_path / "gap.csv")])
    assert capsys.readouterr().out.count("through the MPR gap model at 5 mm/s") == 2
    rows = [line.split(",") for line in (tmp_path / "gap.csv").read_text().splitlines()]
    assert rows[0][-4:] == ["mpr_velocity_m_s", "mpr_D_air_m", "mpr_k_eff_W_m_K",
                            "mpr_rms_misfit"]
    gap = bed.hi[1] - bed.lo[1]
    res = wall_resistance(bed, 573.15, "y", interior=(2 * D, gap - 2 * D))
    fit, _ = seen_by_mpr(res.profile[1], res.conductivity, "hsp-40-70", 573.15, 0.005)
    assert float(rows[2][-3]) == pytest.approx(fit["d_air"], rel=1e-6)
    assert float(rows[2][-2]) == pytest.approx(fit["k_eff"], rel=1e-6)


def test_cli_wall_gap_voxel_model_matches_the_library(tmp_path, capsys):
    # --model voxel prints and tabulates voxel_wall_resistance with the bed's k_s and k_air
    from granheat.conduction.properties import bed_properties
    from granheat.conduction.wall_resistance import voxel_wall_resistance

    bed = random_packing(150, D / 2, seed=2, wall_axis=1, solid_fraction=0.58)
    path = write_packing(tmp_path / "bed.npz", bed)
    main(["wall-gap", str(path), "-T", "300degC", "-d", "y", "--interior", "1.5",
          "--model", "voxel", "--resolution", "6", "--table", str(tmp_path / "gap.csv")])
    assert capsys.readouterr().out.count("D_air =") == 2
    props = bed_properties(573.15)
    gap = bed.hi[1] - bed.lo[1]
    res = voxel_wall_resistance(bed, props.solid_conductivity, props.gas_conductivity, "y",
                                interior=(1.5 * D, gap - 1.5 * D), resolution=6)
    rows = [line.split(",") for line in (tmp_path / "gap.csv").read_text().splitlines()]
    assert [float(r[5]) for r in rows[1:]] == pytest.approx(res.air_gap, rel=1e-6)


@pytest.mark.parametrize("args, message", [(["--interior", "-1"], "--interior"),
                                           (["--interior", "4"], "near < far"),
                                           (["-d", "x"], "wall at both faces"),
                                           (["--model", "fem"], "network or voxel"),
                                           (["--model", "voxel", "--mpr-view"], "network model")])
def test_cli_wall_gap_bad_input_is_one_line(tmp_path, capsys, args, message):
    bed = random_packing(400, D / 2, seed=2, wall_axis=1)
    path = write_packing(tmp_path / "bed.npz", bed)
    with pytest.raises(SystemExit) as code:
        main(["wall-gap", str(path), *args])
    assert code.value.code == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and message in err
