"""Micromechanics input/output: LAMMPS dump reading, HDF5 vs dump equivalence, the analyze
pipeline, its table and the ``granheat analyze`` command."""

import csv
import math

import numpy as np
import pytest

from granheat.cli import main
from granheat.errors import ConfigError, DataError
from granheat.inputs import read_sidecar
from granheat.micromechanics import (
    TABLE_COLUMNS,
    AnalysisOptions,
    ContactCriterion,
    DumpUnits,
    analyze_run,
    cut_samples,
    read_dump,
    write_dump,
    write_profiles_csv,
)
from granheat.micromechanics.lammps_dump import dump_walls
from granheat.micromechanics.synthetic import lattice_flow
from granheat.packing import read_packing
from granheat.testing import fcc
from granheat.trajectory import read_metadata, walls_of, write_frames

R = 2.0e-4
DUMP = """ITEM: TIMESTEP
100
ITEM: NUMBER OF ATOMS
2
ITEM: BOX BOUNDS pp ff pp
0 0.2
0 0.1
0 0.3
ITEM: ATOMS vx radius id ys x z vz vy omegaz omegax omegay diameter
1.0 0.02 7 0.5 0.05 0.1 3.0 2.0 0.5 0.1 0.2 0.04
-1.0 0.02 3 0.25 0.15 0.2 0.0 0.0 0.0 0.0 0.0 0.04
ITEM: UNITS
cgs
ITEM: TIME
2.5e-4
ITEM: TIMESTEP
200
ITEM: NUMBER OF ATOMS
2
ITEM: BOX BOUNDS pp ff pp
0 0.2
0 0.1
0 0.3
ITEM: ATOMS vx radius id ys x z vz vy omegaz omegax omegay diameter
1.0 0.02 7 0.5 0.06 0.1 3.0 2.0 0.5 0.1 0.2 0.04
-1.0 0.02 3 0.25 0.15 0.2 0.0 0.0 0.0 0.0 0.0 0.04
"""


def test_dump_columns_by_name_in_cgs(tmp_path):
    path = tmp_path / "flow.dump"
    path.write_text(DUMP)
    frames = list(read_dump(path, DumpUnits.parse("cgs"), dt=1e-6))
    assert len(frames) == 2
    f = frames[0]
    np.testing.assert_array_equal(f.ids, [3, 7])                  # sorted by id
    # cm -> m, scaled ys -> ylo + ys (yhi - ylo)
    np.testing.assert_allclose(f.positions[1], [0.05e-2, 0.05e-2, 0.1e-2], rtol=1e-14)
    np.testing.assert_allclose(f.velocities[1], [1e-2, 2e-2, 3e-2], rtol=1e-14)
    np.testing.assert_allclose(f.angular_velocities[1], [0.1, 0.2, 0.5], rtol=1e-14)
    np.testing.assert_allclose(f.radii, 0.02e-2)                  # radius wins over diameter
    np.testing.assert_array_equal(f.periodic, [True, False, True])
    np.testing.assert_allclose(f.box, [[0, 0, 0], [0.2e-2, 0.1e-2, 0.3e-2]], rtol=1e-14)
    assert f.time == pytest.approx(100e-6) and frames[1].step == 200
    # LAMMPS writes UNITS and TIME before TIMESTEP (as LAMMPS 2024 does with dump_modify
    # time yes); ITEM: TIME wins over step x dt
    assert frames[1].time == pytest.approx(2.5e-4)
    axis, walls = dump_walls(path, DumpUnits.parse("cgs"))
    assert axis == 1 and walls == ((0.0, 1), (pytest.approx(0.1e-2), -1))
    three = tmp_path / "fff.dump"
    three.write_text(DUMP.replace("pp ff pp", "ff ff ff"))
    with pytest.raises(DataError, match="3 'ff' axes"):
        dump_walls(three)
    assert dump_walls(three, axis=0)[1] == ((0.0, 1), (0.2, -1))
    with pytest.raises(DataError, match="periodic"):
        dump_walls(path, axis=0)
    # explicit unit strings override the style
    g = next(read_dump(path, DumpUnits.parse("si", length="mm", time="ms")))
    np.testing.assert_allclose(g.velocities[1], [1.0, 2.0, 3.0], rtol=1e-14)
    assert math.isnan(g.time)


def test_dump_errors_name_the_line(tmp_path):
    bad = tmp_path / "bad.dump"
    bad.write_text(DUMP.replace("ITEM: BOX BOUNDS pp ff pp", "ITEM: BOX BOUNDS xy xz yz pp ff pp",
                                1))
    with pytest.raises(DataError, match="orthogonal"):
        list(read_dump(bad))
    nosize = tmp_path / "nosize.dump"
    nosize.write_text(DUMP.replace(" radius", " rr").replace(" diameter", " dd"))
    with pytest.raises(DataError, match="radius or diameter"):
        list(read_dump(nosize))
    assert next(read_dump(nosize, radius=1e-4)).radii[0] == 1e-4
    with pytest.raises(ConfigError):
        DumpUnits.parse("lj")


def _run(tmp_path, n_frames=12, cells=(3, 6, 3)):
    p = fcc(cells, R, wall_axis=1)
    frames = lattice_flow(p, n_frames, mean=(0.0, 0.0, -0.01), std=(1e-3, 1e-3, 1e-3),
                          angular_std=3.0, dt=2e-4, seed=1, advect=True)
    walls = [{"axis": 1, "position": w.position, "normal": w.normal} for w in p.walls]
    h5 = tmp_path / "run" / "frames.h5"
    h5.parent.mkdir()
    write_frames(h5, frames, {"walls": walls, "wall_axis": 1, "flow_axis": 2})
    dump = tmp_path / "flow.dump"
    write_dump(dump, frames, DumpUnits.parse("micro"), walls_axis=1)
    return p, h5, dump


def test_hdf5_and_dump_give_identical_results(tmp_path):
    _, h5, dump = _run(tmp_path)
    options = AnalysisOptions(contacts=ContactCriterion(gap_tolerance=1e-12), msd_max_lag=3,
                              n_blocks=3)
    a = analyze_run(h5.parent, options).columns()
    b = analyze_run(dump, AnalysisOptions(**{**options.__dict__,
                                             "units": DumpUnits.parse("micro")})).columns()
    assert set(a) == set(b)
    for key in a:
        if key == "run":
            continue
        # micro units: a x1e6 then x1e-6 round trip, so equal to a few ulp of the value
        # (errors that are zero in exact arithmetic are round-off of the value's size)
        scale = np.nanmax(np.abs(a[key.removesuffix("_err")]), initial=0.0)
        np.testing.assert_allclose(a[key], b[key], rtol=1e-9, atol=1e-12 * scale + 1e-300,
                                   err_msg=key)


def test_table_columns_and_pipeline_numbers(tmp_path):
    p, h5, _ = _run(tmp_path)
    result = analyze_run(h5, AnalysisOptions(contacts=ContactCriterion(gap_tolerance=1e-12),
                                             d_air_stationary=20.5e-6, msd_max_lag=3))
    table = result.columns()
    for name in TABLE_COLUMNS:
        assert name in table
        if name not in ("run", "U_m_s", "y_m", "y_Dp"):
            assert f"{name}_err" in table
    # U is the transit velocity of the centres, carried at exactly 10 mm/s (round-off only)
    assert result.velocity == pytest.approx(0.01, rel=1e-9)
    L = math.sqrt(result.first_layer["D_yy"][0] * 2 * R / result.velocity)
    assert result.diffusion_length == pytest.approx(L, rel=1e-12)
    assert result.air_gap == pytest.approx(20.5e-6 + L, rel=1e-12)
    # fixed lattice: MSD is zero (no displacement)
    np.testing.assert_allclose(table["D_yy_msd"][np.isfinite(table["D_yy_msd"])], 0.0,
                               atol=1e-30)
    out = write_profiles_csv(tmp_path / "p.csv", [result])
    with out.open(newline="") as handle:  # plain CSV: the header row first
        rows = list(csv.DictReader(handle))
    assert len(rows) == len(table["y_m"]) and float(rows[0]["y_Dp"]) == pytest.approx(0.025)
    pandas = pytest.importorskip("pandas")
    frame = pandas.read_csv(out)
    assert list(frame.columns) == list(table) and len(frame) == len(table["y_m"])
    meta = read_sidecar(out, "granheat-micromechanics-profiles")
    assert meta["D_yy"] == {"model": "Savage & Dai (1993)", "temperature": "transverse",
                            "restitution": 0.5}
    assert meta["units"] == "SI" and meta["contacts"].startswith("geometric contact")
    assert meta["columns"]["D_yy_err"] == "m2/s" and set(meta["columns"]) == set(table)


def test_cli_analyze_two_runs_with_plots(tmp_path, capsys):
    _, h5, dump = _run(tmp_path)
    out = tmp_path / "profiles.csv"
    main(["analyze", str(h5), str(dump), "--units", "micro", "--out", str(out),
          "--plot", str(tmp_path / "figs"), "--gap-tolerance", "1e-12 m",
          "--d-air0", "20.5 um", "--msd-lag", "3", "--blocks", "3"])
    header = out.read_text().splitlines()[0]
    assert {"run", "y_m", "y_Dp", "solid_fraction", "solid_fraction_err", "D_yy",
            "D_yy_err", "P_center_err", "coordination_err", "E_rot_err"} <= set(header.split(","))
    summary = tmp_path / "profiles_summary.csv"
    with summary.open(newline="") as handle:
        runs = list(csv.DictReader(handle))
    assert len(runs) == 2 and list(runs[0])[:2] == ["run", "U_m_s"]
    pandas = pytest.importorskip("pandas")
    assert pandas.read_csv(summary)["run"].tolist() == [r["run"] for r in runs]
    contacts = "geometric contact: surface gap <= 1e-12 m"
    assert read_sidecar(out, "granheat-micromechanics-profiles")["contacts"] == contacts
    assert read_sidecar(summary, "granheat-micromechanics-summary")["contacts"] == contacts
    figs = sorted(q.name for q in (tmp_path / "figs").iterdir())
    assert len(figs) == 8 and "fig3d_solid_fraction.png" in figs
    assert "L_D =" in capsys.readouterr().out


def test_cli_bad_input_is_one_line_and_exit_2(tmp_path, capsys):
    _, h5, _ = _run(tmp_path, n_frames=2)
    with pytest.raises(SystemExit) as stop:
        main(["analyze", str(h5), "--out", str(tmp_path / "x.csv"), "--temperature", "hot"])
    assert stop.value.code == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "temperature" in err[0]
    assert not (tmp_path / "x.csv").exists()


def test_cli_cuts_the_fig3a_samples(tmp_path, capsys):
    # 8.5 x 12.7 D_p: room for both, the slab's 10 D_p within 0.8 of the 12.7 D_p period
    p, h5, _ = _run(tmp_path, n_frames=2, cells=(6, 8, 9))
    main(["analyze", str(h5), "--out", str(tmp_path / "p.csv"), "--msd-lag", "0",
          "--gap-tolerance", "1e-12 m", "--samples", str(tmp_path / "samples")])
    slab = read_packing(tmp_path / "samples" / "run_near_wall_slab.npz")
    cube = read_packing(tmp_path / "samples" / "run_bulk_cube.npz")
    np.testing.assert_allclose(slab.size[[2, 0, 1]] / (2 * R), [10, 8, 1.3], rtol=1e-12)
    np.testing.assert_allclose(cube.size / (2 * R), 5, rtol=1e-12)
    assert len(slab.walls) == 1 and len(slab.contact_pairs) > 0
    # the wall-to-wall slab spans the gap with both walls, for granheat wall-gap
    across = read_packing(tmp_path / "samples" / "run_wall_to_wall_slab.npz")
    assert len(across.walls) == 2
    assert across.size[1] == pytest.approx(abs(across.walls[1].position
                                               - across.walls[0].position))
    # the same cut through the Python API
    same = cut_samples(h5, AnalysisOptions(contacts=ContactCriterion(gap_tolerance=1e-12)))
    np.testing.assert_array_equal(same["near_wall_slab"].centres, slab.centres)
    assert "bulk cube" in capsys.readouterr().out


def _still(tmp_path, n_frames, meta=None):
    p = fcc((3, 6, 3), R, wall_axis=1)
    frames = lattice_flow(p, n_frames, std=(1e-4, 1e-4, 1e-4), dt=1e-4, seed=2)  # mean U = 0
    walls = [{"axis": 1, "position": w.position, "normal": w.normal} for w in p.walls]
    write_frames(tmp_path / "still.h5", frames, {"walls": walls, "wall_axis": 1,
                                                 "flow_axis": 2, **(meta or {})})
    return tmp_path / "still.h5"


def test_stationary_bed_has_no_diffusion_length(tmp_path):
    """A bed at rest has no passage time D_p/U: L_D and the predicted D_air are NaN, not a
    number computed from a velocity of noise, and the notes say why: from the measured U
    (not resolved from zero: fixed centres give U = 0 +- 0), and from the run's metadata
    (target velocity 0) even where two frames would give U no error at all."""
    a = analyze_run(_still(tmp_path, 10), AnalysisOptions(contacts=None, msd_max_lag=0,
                                                          d_air_stationary=20.5e-6))
    assert math.isnan(a.diffusion_length) and math.isnan(a.air_gap)
    assert any("not resolved from zero" in note for note in a.notes)
    assert a.velocity == 0.0 <= 3 * a.velocity_err  # fixed centres: no transit at all
    b = analyze_run(_still(tmp_path, 2, {"target_velocity": 0.0}),
                    AnalysisOptions(contacts=None, d_air_stationary=20.5e-6))
    assert math.isnan(b.diffusion_length) and math.isnan(b.air_gap)
    assert math.isnan(b.diffusion_length_msd[0])
    assert any("target velocity is 0" in note for note in b.notes)
    assert "target velocity is 0" in b.summary()["notes"]


def test_cli_prints_no_diffusion_length_for_a_bed_at_rest(tmp_path, capsys):
    """`granheat analyze` of a stopped bed from two frames: exit 0, profiles written, no L_D
    and no D_air in the output, which says why; the summary row has empty L_D and D_air
    cells and the reason in its notes."""
    h5 = _still(tmp_path, 2, {"target_velocity": 0.0})
    out = tmp_path / "p.csv"
    main(["analyze", str(h5), "--out", str(out), "--d-air0", "20.5 um"])
    text = capsys.readouterr().out
    assert "L_D: not computed" in text and "target velocity is 0" in text
    assert "D_air =" not in text
    row = next(csv.DictReader((tmp_path / "p_summary.csv").read_text().splitlines()))
    assert row["L_D_m"] == "" and row["D_air_m"] == "" and "at rest" in row["notes"]


def test_profiles_over_main_frames_and_msd_over_the_tail(tmp_path):
    """A run whose metadata records a fine-frame tail from frame 8: the profiles average the
    8 main frames only (their velocities N(0, 1e-3 m/s); the 6 tail frames carry 1e-2 m/s,
    which would raise v'_y tenfold if they were included) and the MSD uses the tail alone,
    every tail frame but the last a time origin."""
    p = fcc((3, 6, 3), R, wall_axis=1)
    main_frames = lattice_flow(p, 8, std=(1e-3, 1e-3, 1e-3), dt=1e-2, seed=3)
    tail = lattice_flow(p, 6, std=(1e-2, 1e-2, 1e-2), dt=1e-3, seed=4)
    tail = [type(f)(**{**f.__dict__, "time": 0.08 + f.time, "step": 800 + f.step})
            for f in tail]
    walls = [{"axis": 1, "position": w.position, "normal": w.normal} for w in p.walls]
    h5 = tmp_path / "tail.h5"
    write_frames(h5, main_frames + tail, {"walls": walls, "wall_axis": 1, "flow_axis": 2,
                                          "sampling_tail": {"first_frame": 8, "frames": 6,
                                                            "interval": 1e-3}})
    a = analyze_run(h5, AnalysisOptions(contacts=None, n_blocks=2))
    assert a.profiles.n_frames == 8
    assert a.first_layer["v_fluct_y"][0] < 2e-3
    assert a.msd.lags.shape[0] == 5 and a.msd.tau[0] == pytest.approx(1e-3)


def test_profiles_keep_clear_of_spanwise_walls(tmp_path):
    """With walls on the lateral axis in the metadata, the profiles' window keeps 2 D_p
    (the default) inside them, or the given clearance; 0 turns it off."""
    from granheat.micromechanics import open_trajectory

    p = fcc((8, 6, 3), R, wall_axis=1)
    frames = lattice_flow(p, 2, dt=1e-3)
    walls = [{"axis": 1, "position": w.position, "normal": w.normal} for w in p.walls]
    width = float(p.hi[0] - p.lo[0])
    walls += [{"axis": 0, "position": 0.0, "normal": 1},
              {"axis": 0, "position": width, "normal": -1}]
    write_frames(tmp_path / "w.h5", frames, {"walls": walls, "wall_axis": 1, "flow_axis": 2})
    d = 2 * R
    window = open_trajectory(tmp_path / "w.h5").options.window
    assert window == {0: (pytest.approx(2 * d), pytest.approx(width - 2 * d))}
    one = open_trajectory(tmp_path / "w.h5", AnalysisOptions(lateral_clearance=1.0))
    assert one.options.window[0] == (pytest.approx(d), pytest.approx(width - d))
    assert open_trajectory(tmp_path / "w.h5",
                           AnalysisOptions(lateral_clearance=0.0)).options.window is None


def test_walls_are_written_and_read_back_as_packing_walls(tmp_path):
    """A run's walls go into the metadata as dicts and come back as the packing's Wall
    values; a wall that is not an axis, a position and a normal is a DataError."""
    p = fcc((4, 4, 3), R, wall_axis=2)
    frames = lattice_flow(p, 1, dt=1e-3)
    write_frames(tmp_path / "w.h5", frames, {"walls": [w._asdict() for w in p.walls]})
    assert walls_of(read_metadata(tmp_path / "w.h5")) == p.walls
    assert walls_of({}) == ()
    with pytest.raises(DataError, match=r"walls\[0\]"):
        walls_of({"walls": [{"axis": 2, "position": 0.0}]})
    with pytest.raises(DataError, match="normal"):
        walls_of({"walls": [{"axis": 2, "position": 0.0, "normal": 0}]})


def test_diffusion_length_from_the_msd_of_a_random_walk(tmp_path):
    """Beyond the paper: Eq. 6 with the first layer's MSD D_yy, read at tau = D_p/U.
    Walkers with a known D = 2e-8 m2/s carried down the channel at U = 10 mm/s (tau = 40 ms
    for D_p = 0.4 mm, inside the 120 ms that 121 frames 1 ms apart span):
    L_D_msd = sqrt(D_msd D_p / U) exactly for the MSD's D_yy, and within 5 % of
    sqrt(D D_p / U) (half the 10 % of the D_yy test of a random walk,
    test_micromechanics_statistics, since L ~ sqrt(D))."""
    from granheat.micromechanics.synthetic import random_walk

    D, U, dt = 2e-8, 1e-2, 1e-3
    frames = random_walk(3000, 121, diffusivity=D, dt=dt, radius=R, seed=4)
    # carried down the periodic z axis at U (wrapped into the 1 cm box), velocities to match
    frames = [type(f)(**{**f.__dict__, "velocities": np.tile([0.0, 0.0, -U], (f.n, 1)),
                         "positions": f.positions - [0.0, 0.0, U * f.time]})
              for f in frames]
    for f in frames:
        f.positions[:, 2] = np.mod(f.positions[:, 2], 0.01)
    write_frames(tmp_path / "walk.h5", frames, {"walls": [
        {"axis": 1, "position": 0.0, "normal": 1}, {"axis": 1, "position": 0.01, "normal": -1}],
        "wall_axis": 1, "flow_axis": 2})
    a = analyze_run(tmp_path / "walk.h5", AnalysisOptions(contacts=None, msd_max_lag=100))
    d_msd, d_err = a.first_layer_msd
    # the transit velocity: U plus the mean random step along z of 3000 walkers per frame
    # pair, sqrt(2 D dt / 3000) / dt = 3.7e-6 m/s, averaged over 120 pairs: < 0.1 % of U
    assert a.velocity == pytest.approx(U, rel=5e-3)
    L, L_err = a.diffusion_length_msd
    assert L == pytest.approx(math.sqrt(d_msd * 2 * R / a.velocity), rel=1e-12)
    assert L_err == pytest.approx(L * math.hypot(0.5 * d_err / d_msd,
                                                 0.5 * a.velocity_err / a.velocity), rel=1e-9)
    assert L == pytest.approx(math.sqrt(D * 2 * R / U), rel=0.05)
    summary = a.summary()
    assert (summary["L_D_msd_m"], summary["first_layer_D_yy_msd"]) == (L, d_msd)


def test_samples_are_sized_to_a_small_periodic_box_or_refused_before_any_output(tmp_path,
                                                                             capsys):
    """The demo channel's cross-section is 6 D_p: the paper's 8 D_p wide slab does not fit
    its periodic lateral axis. By default each edge is reduced to a fraction of what fits
    (SAMPLE_MARGINS: the slab spans 0.999 of the period); a size given explicitly that does
    not fit the whole edge is refused in one line, exit 2, before the analysis and with
    nothing written."""
    from granheat.micromechanics.samples import near_wall_slab
    from granheat.micromechanics.wall_frame import WallGeometry

    p, h5, _ = _run(tmp_path, n_frames=2, cells=(4, 4, 8))  # 5.7 (periodic) x 5.3 x 11.3 D_p
    d_p = 2 * R
    lateral, flow = p.size[0] / d_p, p.size[2] / d_p
    gap = (p.walls[1].position - p.walls[0].position) / d_p
    out, samples = tmp_path / "p.csv", tmp_path / "samples"
    main(["analyze", str(h5), "--out", str(out), "--msd-lag", "0", "--gap-tolerance",
          "1e-12 m", "--samples", str(samples)])
    text = capsys.readouterr().out
    # the default sizes keep the margins of the study's samples (docs/reproduce.md's numbers)
    assert "slab lateral 5.65 D_p (0.999 of the period along x)" in text
    slab = read_packing(samples / "run_near_wall_slab.npz")
    np.testing.assert_allclose(slab.size[[2, 0, 1]] / d_p, [0.8 * flow, 0.999 * lateral, 1.3],
                               rtol=1e-12)
    # a slab across the period holds every sphere of the wall layer in its flow range
    frame = next(iter(lattice_flow(p, 1, dt=2e-4)))
    in_range = (np.abs(frame.positions[:, 2] - p.size[2] / 2) < 0.4 * flow * d_p) & (
        frame.positions[:, 1] < 1.3 * d_p)
    assert slab.n == int(in_range.sum())
    # pairs that touch only through the periodic boundary are not contacts of the sample
    i, j = slab.contact_pairs.T
    assert np.all(np.abs(slab.centres[i, 0] - slab.centres[j, 0]) < 0.5 * p.size[0])
    np.testing.assert_allclose(np.linalg.norm(slab.centres[i] - slab.centres[j], axis=1),
                               2 * R, rtol=1e-9)
    cube = read_packing(samples / "run_bulk_cube.npz")   # 0.8 of the gap: off both walls
    np.testing.assert_allclose(cube.size / d_p, 0.8 * gap, rtol=1e-12)
    # a slab across the periodic boundary takes the periodic images: at x = 0 it holds what
    # the same slab half a period away holds (the lattice repeats every cell)
    g = WallGeometry(1, tuple((w.position, w.normal) for w in p.walls), 2)
    middle = near_wall_slab(frame, g, size_dp=(4, 3, 1.3), contacts=None)
    edge = near_wall_slab(frame, g, size_dp=(4, 3, 1.3), contacts=None,
                          centre=np.array([0.0, 0.0, p.size[2] / 2]))
    assert edge.n == middle.n and edge.centres[:, 0].min() < 0 < edge.centres[:, 0].max()
    np.testing.assert_allclose(np.sort(edge.centres[:, 0] % p.size[0]),
                               np.sort((middle.centres[:, 0] + p.size[0] / 2) % p.size[0]),
                               atol=1e-12)
    # explicit sizes that do not fit: one line, exit 2, before the analysis, nothing written
    for option, value, words in (("--slab-size", "10x8x1.3", "5.657 D_p"),
                                 ("--cube-edge", "6", "the period along x")):
        fresh = tmp_path / option.strip("-")
        with pytest.raises(SystemExit) as stop:
            main(["analyze", str(h5), "--out", str(fresh / "p.csv"), "--msd-lag", "0",
                  "--samples", str(fresh / "samples"), option, value])
        assert stop.value.code == 2
        captured = capsys.readouterr()
        err = captured.err.strip().splitlines()
        assert len(err) == 1 and option in err[0] and words in err[0], err
        assert "U =" not in captured.out and not fresh.exists()
    for argv in (["--slab-size", "10x8"], ["--cube-edge", "0"], ["--cube-edge", "five"]):
        with pytest.raises(SystemExit) as stop:
            main(["analyze", str(h5), "--out", str(tmp_path / "q.csv"), "--samples",
                  str(tmp_path / "q"), *argv])
        assert stop.value.code == 2
    with pytest.raises(SystemExit) as stop:  # sizes without --samples size nothing
        main(["analyze", str(h5), "--out", str(tmp_path / "q.csv"), "--cube-edge", "3"])
    assert stop.value.code == 2 and not (tmp_path / "q.csv").exists()
