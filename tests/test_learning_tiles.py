"""Tile coding: tiles2-exact hashing, collision table, Figure 6 generalisation."""

import math

import numpy as np
import pytest

from player.learning.sarsa import LearnerConfig, SmdpAgent
from player.learning.tiles import CollisionTable, TileCoder, glibc_rand, unh_table


def test_glibc_rand_matches_known_sequence():
    # glibc: srand(1) (and srand(0), which glibc treats as 1) then rand(), rand(), ...
    assert glibc_rand(1, 5) == [1804289383, 846930886, 1681692777, 1714636915, 1957747793]
    assert glibc_rand(0, 3) == glibc_rand(1, 3)


def _reference_tiles(state, widths, n_actions, tilings, data, mask):
    """Scalar transcription of tiles2's GetTiles1 + hash() with a safe collision table."""
    table = [int(x) for x in unh_table()]

    def unh(coords, m, inc):
        return sum(table[(c + inc * i) % 2048] for i, c in enumerate(coords)) % m

    out = np.zeros((len(widths), n_actions * tilings), dtype=np.int64)
    for v, (s, w) in enumerate(zip(state, widths)):
        q = math.floor(float(np.float32(s / w)) * tilings)
        for a in range(n_actions):
            for j in range(tilings):
                coords = [q - ((q - j) % tilings), j, a, v]
                slot = unh(coords, mask + 1, 449)
                check = unh(coords, 2147483647, 457)
                if data[slot] != check and data[slot] == -1:
                    data[slot] = check
                elif data[slot] != check:
                    step = 1 + 2 * unh(coords, 2147483647 // 4, 449)
                    while True:
                        slot = (slot + step) & mask
                        if data[slot] == check:
                            break
                        if data[slot] == -1:
                            data[slot] = check
                            break
                out[v, a * tilings + j] = slot
    return out


@pytest.mark.parametrize("memory", [1 << 8, 1 << 16])
def test_tiles_match_tiles2_reference_including_probing(memory):
    rng = np.random.default_rng(3)
    widths = [2.0, 10.0]
    coder = TileCoder(widths, n_actions=2, tilings=8, table=CollisionTable(memory))
    data = np.full(memory, -1, dtype=np.int64)
    states = [rng.uniform(-30, 30, 2) for _ in range(6)]
    states += [states[0], states[2] + 0.01]              # revisits go through the memo
    for s in states:
        expected = _reference_tiles(s, widths, 2, 8, data, memory - 1)
        np.testing.assert_array_equal(coder.tiles(s), expected)
    np.testing.assert_array_equal(coder.table.data, data)
    if memory == 1 << 8:
        assert coder.table.stats().displaced > 0          # the small table really probed


def test_tile_offsets_one_tiling_changes_per_quantum():
    coder = TileCoder([1.0], n_actions=1, tilings=32)
    a = coder.tiles([5.0])
    b = coder.tiles([5.0 + 1 / 32])
    assert (a != b).sum() == 1                            # tiling j offset by j/32 of a width
    c = coder.tiles([6.0])
    assert len(np.intersect1d(a, c)) == 0                 # a full width away: no shared tile


def test_distinct_tiles_never_share_slots_and_stats():
    coder = TileCoder([3.0] * 13, n_actions=3, tilings=32)
    rng = np.random.default_rng(0)
    for _ in range(300):
        coder.tiles(rng.uniform(0, 20, 13))
    st = coder.table.stats()
    used = np.flatnonzero(coder.table.data != -1)
    assert st.stored == len(used) > 0
    assert 0 <= st.collision_rate < 0.05 and st.load < 0.05


@pytest.mark.filterwarnings("ignore:overflow encountered in cast:RuntimeWarning")
def test_bad_state_values_do_not_crash():
    coder = TileCoder([3.0, 10.0], n_actions=2, tilings=4)
    block = coder.tiles([float("nan"), float("inf")])
    assert block.shape == (2, 8)
    coder.tiles([1e300, -1e300])


def test_figure6_generalisation_from_one_example():
    """alpha = 0.5, 8 tilings of width 8, one example (8, 16) from all-zero weights.

    Tile boundaries sit at half-integers as in the figure, i.e. the variable is presented as
    x + 0.5 to a grid with boundaries at integers.
    """
    agent = SmdpAgent([8.0], n_actions=1, config=LearnerConfig(alpha=0.5, epsilon=0.0),
                      tilings=8, seed=0)
    agent.start_episode([8.0 + 0.5])
    agent.end_episode(16.0)

    def predict(x):
        return float(agent.q_values([x + 0.5])[0])

    for x in np.linspace(7.51, 8.49, 7):
        assert predict(x) == 8.0                          # all 8 tiles shared: 16 * 0.5
    for x in np.linspace(14.51, 15.49, 5):
        assert predict(x) == 1.0                          # one tile shared: 1/8 of 8
    for k in range(8):                                    # proportional in between, both sides
        assert predict(8.0 + k + 0.2) == 8.0 - k
        assert predict(8.0 - k - 0.2) == 8.0 - k
    assert predict(16.0 + 0.2) == 0.0 and predict(-0.2) == 0.0


def test_full_memory_shares_slots_instead_of_stopping():
    coder = TileCoder([1.0], n_actions=2, tilings=8, table=CollisionTable(16))
    for x in range(20):                                   # 20 values x 16 tiles >> 16 slots
        block = coder.tiles([float(x)])
        assert block.shape == (1, 16) and block.min() >= 0 and block.max() < 16
    st = coder.table.stats()
    assert st.stored == 16 and st.shared > 0
