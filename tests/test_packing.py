"""Packing container, files and the known-answer packings of granheat.testing."""

import math

import numpy as np
import pytest

from granheat.errors import DataError
from granheat.packing import Packing, Wall, lens_volume, read_packing, write_packing
from granheat.testing import fcc, random_packing, simple_cubic, two_spheres

R = 2.0e-4


def test_simple_cubic_exact_fraction_and_coordination():
    p = simple_cubic(4, R)
    # exact: pi/6 for touching spheres; rounding only (1e-12)
    assert p.solid_fraction() == pytest.approx(math.pi / 6.0, rel=1e-12)
    assert p.coordination(1e-12 * R) == 6.0


def test_simple_cubic_overlap_lens_volume():
    delta = 0.02 * R
    p = simple_cubic(3, R, overlap=delta)
    a = 2 * R - delta
    # 3 lenses per sphere; lens of equal spheres pi (4r + d)(2r - d)^2 / 12 (closed form)
    lens = math.pi * (4 * R + a) * (2 * R - a) ** 2 / 12.0
    exact = (4.0 / 3.0 * math.pi * R**3 - 3 * lens) / a**3
    assert p.solid_fraction() == pytest.approx(exact, rel=1e-12)
    assert lens_volume(R, R, a) == pytest.approx(lens, rel=1e-14)


def test_fcc_exact_fraction_and_coordination():
    p = fcc(3, R)
    assert p.n == 108
    assert p.solid_fraction() == pytest.approx(math.pi / (3 * math.sqrt(2)), rel=1e-12)
    assert p.coordination(1e-12 * R) == 12.0


def test_walls_touch_outer_layers_and_fraction_counts_box():
    p = simple_cubic(3, R, wall_axis=2)
    assert not p.periodic[2] and p.periodic[:2].all()
    for wall in p.walls:
        gaps = p.wall_gaps(wall)
        assert gaps.min() == pytest.approx(0.0, abs=1e-15)
        assert np.sum(np.isclose(gaps, 0.0, atol=1e-15)) == 9
    # box height equals 3 diameters, so the fraction is still pi/6 (exact)
    assert p.solid_fraction() == pytest.approx(math.pi / 6.0, rel=1e-12)
    # interior spheres have 6 neighbours, the 18 at the walls 5: mean (9*6 + 18*5)/27
    assert p.coordination(1e-12 * R) == pytest.approx((9 * 6 + 18 * 5) / 27)


def test_two_spheres_gap():
    pairs, dist, gaps = two_spheres(R, 1e-6).neighbour_pairs(1e-5)
    assert pairs.tolist() == [[0, 1]]
    assert gaps[0] == pytest.approx(1e-6, rel=1e-9)


def test_neighbour_pairs_match_brute_force_with_mixed_periodicity():
    rng = np.random.default_rng(3)
    x = rng.uniform(0, 1e-2, (300, 3))
    r = rng.uniform(2e-4, 4e-4, 300)
    p = Packing(x, r, np.zeros(3), np.full(3, 1e-2), [True, False, True])
    pairs, _, gaps = p.neighbour_pairs(5e-4)
    i, j = np.triu_indices(300, 1)
    d = p.displacement(i, j)
    h = np.linalg.norm(d, axis=1) - r[i] - r[j]
    brute = {(a, b) for a, b, g in zip(i, j, h, strict=True) if g <= 5e-4}
    assert {tuple(q) for q in pairs.tolist()} == brute


def test_cap_volume_outside_nonperiodic_face():
    p = Packing([[0.0, 0.5, 0.5]], [0.1], np.zeros(3), np.ones(3), [False, True, True])
    # half the sphere is outside the x = 0 face (hemisphere, exact)
    assert p.solid_fraction() == pytest.approx(2.0 / 3.0 * math.pi * 0.1**3, rel=1e-12)


@pytest.mark.parametrize("suffix", [".csv", ".npz"])
def test_round_trip(tmp_path, suffix):
    p = random_packing(40, R, solid_fraction=0.4, wall_axis=1, polydispersity=0.2, seed=2)
    p = Packing(p.centres, p.radii, p.lo, p.hi, p.periodic, p.walls, np.arange(40) + 7,
                [[0, 1], [2, 3]] if suffix == ".npz" else None)
    back = read_packing(write_packing(tmp_path / f"p{suffix}", p))
    np.testing.assert_array_equal(back.centres, p.centres)  # 17 digits: exact round trip
    np.testing.assert_array_equal(back.radii, p.radii)
    np.testing.assert_array_equal(back.lo, p.lo)
    np.testing.assert_array_equal(back.hi, p.hi)
    np.testing.assert_array_equal(back.periodic, p.periodic)
    np.testing.assert_array_equal(back.ids, p.ids)
    assert back.walls == p.walls
    if suffix == ".npz":
        np.testing.assert_array_equal(back.contact_pairs, p.contact_pairs)


def test_csv_is_plain_csv_with_the_box_in_its_sidecar(tmp_path):
    """A user's csv.DictReader and pandas.read_csv (no options) read the packing CSV: the
    header row comes first; the box and walls are in packing.csv.json."""
    import csv
    import json

    pandas = pytest.importorskip("pandas")
    p = simple_cubic(2, R, wall_axis=1)
    path = write_packing(tmp_path / "packing.csv", p)
    with path.open(newline="") as handle:
        rows = list(csv.DictReader(handle))
    assert list(rows[0]) == ["x_m", "y_m", "z_m", "radius_m"] and len(rows) == 8
    assert float(rows[1]["z_m"]) == p.centres[1, 2]
    frame = pandas.read_csv(path)
    assert list(frame.columns) == ["x_m", "y_m", "z_m", "radius_m"] and len(frame) == 8
    np.testing.assert_array_equal(frame[["x_m", "y_m", "z_m"]].to_numpy(), p.centres)
    meta = json.loads((tmp_path / "packing.csv.json").read_text())
    assert meta["format"] == "granheat-packing" and meta["box_hi_m"] == p.hi.tolist()
    assert meta["periodic"] == [True, False, True]
    assert meta["walls"] == [{"axis": 1, "position_m": 0.0, "normal": 1},
                             {"axis": 1, "position_m": p.hi[1], "normal": -1}]


def test_packing_csv_needs_its_sidecar_or_a_box_written_by_hand(tmp_path):
    """Without its sidecar a packing CSV has no box: one line that names the sidecar. A
    corrupt or foreign sidecar names itself. A CSV written by hand with the box in '#'
    lines is read as before; the box in both places is refused."""
    p = simple_cubic(2, R, wall_axis=1)
    path = write_packing(tmp_path / "bed.csv", p)
    sidecar = tmp_path / "bed.csv.json"
    text = sidecar.read_text()
    sidecar.unlink()
    with pytest.raises(DataError, match=r"bed.csv: no box: expected its sidecar bed.csv.json"):
        read_packing(path)
    for broken, message in [("{", r"bed.csv.json: not valid JSON \(line 1"),
                            ("[1, 2]", "bed.csv.json: expected a JSON object"),
                            (text.replace("granheat-packing", "granheat-sweep"),
                             "bed.csv.json: format 'granheat-sweep', expected"),
                            (text.replace('"periodic"', '"periodical"'),
                             "bed.csv.json: unknown keys periodical"),
                            (text.replace("true", "1", 1), "periodic must be a list of 3"),
                            (text.replace('"axis": 1', '"axis": 5', 1),
                             "axis must be 0-2")]:
        sidecar.write_text(broken)
        with pytest.raises(DataError, match=message) as err:
            read_packing(path)
        assert "\n" not in str(err.value)
    sidecar.unlink()
    hand = tmp_path / "hand.csv"
    hand.write_text("# box_lo_m = 0, 0, 0\n# box_hi_m = 1, 1, 1\n# periodic = true, true, "
                    "false\n# wall = 2, 0.0, +1\nx_m,y_m,z_m,radius_m\n0.5,0.5,0.5,0.1\n")
    back = read_packing(hand)
    assert back.hi.tolist() == [1.0, 1.0, 1.0] and back.walls == (Wall(2, 0.0, 1),)
    write_packing(tmp_path / "other.csv", back)
    (tmp_path / "other.csv.json").rename(tmp_path / "hand.csv.json")
    with pytest.raises(DataError, match="the box both in '#' lines and in hand.csv.json"):
        read_packing(hand)


def test_documented_packing_sidecar_is_read(tmp_path):
    """The sidecar docs/conduction.md shows, beside the module docstring's CSV row."""
    import re
    from pathlib import Path

    doc = (Path(__file__).resolve().parents[1] / "docs" / "conduction.md").read_text()
    (shown,) = re.findall(r"```json\n(.*?)```", doc, flags=re.S)
    (tmp_path / "bed.csv").write_text("x_m,y_m,z_m,radius_m\n0.0002,0.0002,0.0002,0.0002\n")
    (tmp_path / "bed.csv.json").write_text(shown)
    bed = read_packing(tmp_path / "bed.csv")
    assert bed.hi.tolist() == [0.004] * 3 and bed.walls == (Wall(2, 0.0, 1),)
    assert bed.periodic.tolist() == [True, True, False]


def test_csv_errors_name_file_and_row(tmp_path):
    path = tmp_path / "bad.csv"
    path.write_text("# box_lo_m = 0, 0, 0\n# box_hi_m = 1, 1, 1\nx_m,y_m,z_m,radius_m\n"
                    "0.5,0.5,0.5,0.1\n0.2,0.2,zz,0.1\n")
    with pytest.raises(DataError, match=r"bad.csv:5: not a number"):
        read_packing(path)
    path.write_text("# box_lo_m = 0, 0, 0\nx_m,y_m,z_m,radius_m\n0.5,0.5,0.5,0.1\n")
    with pytest.raises(DataError, match=r"bad.csv: header lines"):
        read_packing(path)
    path.write_text("# box_lo_m = 0, 0, 0\n# box_hi_m = 1, 1, 1\nx_m,y_m,z_m,radius_m\n"
                    "0.5,0.5,0.5,-0.1\n")
    with pytest.raises(DataError, match=r"bad.csv:4: radius_m must be positive"):
        read_packing(path)
    with pytest.raises(DataError, match="no such file"):
        read_packing(tmp_path / "missing.csv")


def test_invalid_packings_raise():
    with pytest.raises(DataError, match="periodic"):
        Packing([[0.5, 0.5, 0.5]], [0.1], np.zeros(3), np.ones(3), walls=[Wall(0, 0.0, 1)])
    with pytest.raises(DataError, match="hi"):
        Packing([[0.5, 0.5, 0.5]], [0.1], np.ones(3), np.zeros(3))
    with pytest.raises(DataError, match="not positive"):
        Packing([[0.5, 0.5, 0.5]], [0.0], np.zeros(3), np.ones(3))


def test_select_and_crop_keep_contacts_renumbered():
    p = simple_cubic(4, R)
    p = Packing(p.centres, p.radii, p.lo, p.hi, p.periodic, (), None, [[0, 1], [1, 5], [2, 63]])
    sub = p.select(np.array([1, 5, 2]))
    assert sub.contact_pairs.tolist() == [[0, 1]]
    cube = p.crop([0, 0, 0], [4 * R, 4 * R, 4 * R], walls=[(2, 0.0, 1)])
    assert cube.n == 8 and not cube.periodic.any() and cube.walls == (Wall(2, 0.0, 1),)


def test_random_packing_is_dense_reproducible_and_overlap_free():
    a = random_packing(300, R, seed=5)
    b = random_packing(300, R, seed=5)
    np.testing.assert_array_equal(a.centres, b.centres)
    _, _, gaps = a.neighbour_pairs(0.0)
    assert gaps.min(initial=0.0) >= -1e-3 * 2 * R * (1 + 1e-9)  # the stated tolerance
    assert a.solid_fraction() == pytest.approx(0.60, abs=1e-3)  # residual overlaps only
    # a dense random packing: most spheres have ~6 neighbours within 1 % of a diameter
    assert 5.0 < a.coordination(0.01 * 2 * R) < 7.5


@pytest.mark.parametrize("spread", [1.0, 0.05])
@pytest.mark.parametrize("periodic", [(True, True), (False, False), (True, False)])
def test_wall_footprints_tile_the_face(periodic, spread):
    # Voronoi cells of the projections, cut at the face's edges (bounded) or wrapped
    # (periodic): the areas sum to the face area to round-off, whichever the boundaries.
    # spread 0.05 packs the points into a corner, so that the images near the face do not
    # close the cells and all images are needed.
    rng = np.random.default_rng(1)
    centres = np.column_stack([rng.uniform(0, spread * 1e-3, 20),
                               rng.uniform(0, spread * 2e-3, 20), np.full(20, 1e-4)])
    pk = Packing(centres, np.full(20, 1e-4), [0, 0, 0], [1e-3, 2e-3, 1e-3],
                 [*periodic, False], [(2, 0.0, 1)])
    areas = pk.wall_footprints(pk.walls[0], np.arange(20))
    assert np.all(areas > 0.0)
    assert areas.sum() == pytest.approx(2e-6, rel=1e-12)


def test_wall_footprints_exact_cells():
    # a square array in a periodic face: every cell is the array's square, a^2; one
    # particle owns the whole face; two on a bounded line split it at the bisector
    a = 2.5e-4
    grid = (np.indices((4, 4)).reshape(2, -1).T + 0.5) * a
    pk = Packing(np.column_stack([grid, np.full(16, 1e-4)]), np.full(16, 1e-4), [0, 0, 0],
                 [4 * a, 4 * a, 1e-3], [True, True, False], [(2, 0.0, 1)])
    assert np.allclose(pk.wall_footprints(pk.walls[0], np.arange(16)), a * a, rtol=1e-12)
    two = Packing([[1e-4, 5e-4, 1e-4], [7e-4, 5e-4, 1e-4]], [1e-4, 1e-4], [0, 0, 0],
                  [1e-3, 1e-3, 1e-3], [False, False, False], [(2, 0.0, 1)])
    # bisector at x = 4e-4: areas 0.4 and 0.6 of the 1 mm2 face
    assert np.allclose(two.wall_footprints(two.walls[0], [0, 1]), [4e-7, 6e-7], rtol=1e-12)
    assert two.wall_footprints(two.walls[0], [1]) == pytest.approx([1e-6], rel=1e-12)
    assert two.wall_footprints(two.walls[0], []).size == 0


def test_wall_footprints_of_coincident_projections_are_a_one_line_error():
    pk = Packing([[5e-4, 5e-4, 1e-4], [5e-4, 5e-4, 3e-4]], [1e-4, 1e-4], [0, 0, 0],
                 [1e-3, 1e-3, 1e-3], [True, True, False], [(2, 0.0, 1)])
    with pytest.raises(DataError, match="distinct projections"):
        pk.wall_footprints(pk.walls[0], [0, 1])
