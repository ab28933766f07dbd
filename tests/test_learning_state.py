"""State variables and tile widths (paper section 3.1; keepaway 0.6 ``WorldModelKeepaway.cc``
``keeperStateVars``)."""

import math

import numpy as np
import pytest

from player.learning.state import (n_state_vars, order_by_distance, state_names, state_vars,
                                   tile_widths)

# K1 at (0,0) holding the ball; K2 at (5,0); K3 at (0,10); T1 at (3,4); T2 at (-6,-8).
KEEPERS = [(0.0, 0.0), (5.0, 0.0), (0.0, 10.0)]
TAKERS = [(3.0, 4.0), (-6.0, -8.0)]
CENTER = (1.0, 1.0)


def test_full_3v2_values_in_code_order():
    s = state_vars(KEEPERS, TAKERS, CENTER)
    ang_k2_t1 = math.degrees(math.atan2(4, 3))           # K2 on the x axis, T1 at 53.13 deg
    ang_k3_t1 = 90.0 - ang_k2_t1
    expected = [
        math.hypot(1, 1),                                  # dist(K1,C)
        5.0, 10.0,                                         # dist(K1,K2), dist(K1,K3)
        5.0, 10.0,                                         # dist(K1,T1), dist(K1,T2)
        math.hypot(4, 1), math.hypot(1, 9),                # dist(K2,C), dist(K3,C)
        math.hypot(2, 3), math.hypot(7, 9),                # dist(T1,C), dist(T2,C)
        min(math.hypot(2, 4), math.hypot(11, 8)),          # min dist(K2,T)
        min(math.hypot(3, 6), math.hypot(6, 18)),          # min dist(K3,T)
        ang_k2_t1, ang_k3_t1,                              # min ang(K2,K1,T), min ang(K3,K1,T)
    ]
    assert s.shape == (13,)
    np.testing.assert_allclose(s, expected, rtol=1e-12)


def test_five_and_extra_variants():
    full = state_vars(KEEPERS, TAKERS, CENTER)
    five = state_vars(KEEPERS, TAKERS, CENTER, "five")
    np.testing.assert_allclose(five, full[[3, 9, 10, 11, 12]])
    ang = state_vars(KEEPERS, TAKERS, CENTER, "plus-angles")
    np.testing.assert_allclose(ang[:13], full)
    k1, k2, k3 = (np.subtract(p, CENTER) for p in KEEPERS)
    def at_c(a, b):
        return math.degrees(math.acos(a @ b / np.linalg.norm(a) / np.linalg.norm(b)))
    np.testing.assert_allclose(ang[13:], [at_c(k1, k2), at_c(k1, k3)])
    rnd = state_vars(KEEPERS, TAKERS, CENTER, "plus-random", rng=np.random.default_rng(1))
    assert rnd.shape == (15,) and np.all(np.abs(rnd[13:]) <= 90.0)
    np.testing.assert_allclose(rnd[:13], full)


@pytest.mark.parametrize("n,m,count", [(3, 2, 13), (4, 3, 19), (5, 4, 25), (2, 1, 7)])
def test_counts_generalise(n, m, count):
    rng = np.random.default_rng(n * 10 + m)
    s = state_vars(rng.uniform(-10, 10, (n, 2)), rng.uniform(-10, 10, (m, 2)))
    assert s.shape == (count,) == (n_state_vars(n, m),)
    assert len(state_names(n, m, "five")) == 2 * n - 1
    assert np.all(s[-(n - 1):] >= 0) and np.all(s[-(n - 1):] <= 180)


def test_degenerate_positions_stay_finite():
    s = state_vars([(0, 0), (0, 0), (1, 1)], [(0, 0), (0, 0)], (0, 0))
    assert np.all(np.isfinite(s))


def test_code_tile_widths_match_original_formula():
    np.testing.assert_array_equal(tile_widths(3, 2, scheme="code"),
                                  [2, 2, 3, 2, 3, 2, 3, 3, 3, 4, 4, 10, 10])
    np.testing.assert_array_equal(tile_widths(4, 3, scheme="code"),
                                  [2, 2, 2, 3, 3, 3, 3, 2, 2, 3, 3, 3, 3, 4, 4, 4, 10, 10, 10])
    np.testing.assert_array_equal(tile_widths(5, 4, scheme="code"),
                                  [2, 2, 2, 2, 3, 3, 3, 3, 3, 2, 2, 2, 3, 3, 3, 3, 3]
                                  + [4] * 4 + [10] * 4)
    np.testing.assert_array_equal(tile_widths(3, 2, "five", "code"), [2, 4, 4, 10, 10])
    with pytest.raises(ValueError, match="paper"):
        tile_widths(2, 1, scheme="code")


def test_paper_tile_widths():
    w = tile_widths(3, 2)
    np.testing.assert_array_equal(w, [3.0] * 11 + [10.0] * 2)
    np.testing.assert_array_equal(tile_widths(3, 2, "plus-angles")[13:], [10.0, 10.0])


def test_order_by_distance():
    assert list(order_by_distance([(5, 0), (1, 0), (3, 0)], (0, 0))) == [1, 2, 0]
