"""The contacts a DEM frame records: granheat.dem.run.contacts_of against every pair."""

import itertools

import numpy as np
import pytest

from granheat.dem.run import contacts_of


@pytest.mark.parametrize("periodic", [(True, True, True), (False, True, True),
                                      (False, False, False)])
def test_contacts_are_the_overlapping_pairs_of_a_brute_force_search(periodic):
    """Random spheres in a box, some outside it on the periodic axes (unwrapped, as a run
    can give): the contacts are exactly the pairs whose minimum-image distance is below the
    sum of the radii, with that overlap and the unit normal from the first to the second."""
    rng = np.random.default_rng(4)
    n, lo, size = 300, np.array([-1e-3, 0.0, 2e-3]), np.array([8e-3, 6e-3, 7e-3])
    periodic = np.array(periodic)
    radii = rng.uniform(2e-4, 6e-4, n)
    x = lo + rng.random((n, 3)) * size
    x = np.where(periodic & (rng.random((n, 3)) < 0.1), x + size, x)
    pairs, overlap, normal = contacts_of(x, radii, np.array([lo, lo + size]), periodic)

    expected = {}
    for i, j in itertools.combinations(range(n), 2):
        d = x[j] - x[i]
        d = np.where(periodic, d - size * np.round(d / size), d)
        dist = np.linalg.norm(d)
        if dist < radii[i] + radii[j]:
            expected[(i, j)] = (radii[i] + radii[j] - dist, d / dist)
    assert len(expected) > 50
    assert [tuple(p) for p in pairs.tolist()] == sorted(expected)
    want_overlap = np.array([expected[tuple(p)][0] for p in pairs.tolist()])
    want_normal = np.array([expected[tuple(p)][1] for p in pairs.tolist()])
    # rounding only: coordinates of ~1e-2 m give distances to ~1e-18 m
    assert overlap == pytest.approx(want_overlap, rel=0, abs=1e-17)
    assert normal == pytest.approx(want_normal, rel=0, abs=1e-13)


def test_fewer_than_two_spheres_have_no_contacts():
    pairs, overlap, normal = contacts_of(np.zeros((1, 3)), np.array([1e-4]),
                                         np.array([[-1e-3] * 3, [1e-3] * 3]),
                                         np.array([True, True, False]))
    assert pairs.shape == (0, 2) and overlap.shape == (0,) and normal.shape == (0, 3)
