"""Weights files: round trip, mismatch refusal, and survival of a SIGKILL during a save."""

import os
import signal
import subprocess
import sys
import textwrap
import time

import numpy as np
import pytest

from player.learning.sarsa import LearnerConfig, SmdpAgent
from player.learning.state import tile_widths
from player.learning.weights import WeightsError, load_weights, read_config, save_weights

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
META = {"keepers": 3, "takers": 2, "state_vars": "full", "tile_widths_scheme": "paper"}


def trained_agent(seed=0, episodes=20):
    ag = SmdpAgent(tile_widths(3, 2), 3, LearnerConfig(), seed=seed)
    rng = np.random.default_rng(seed)
    for _ in range(episodes):
        ag.start_episode(rng.uniform(0, 20, 13))
        for _ in range(5):
            ag.step(float(rng.integers(1, 10)), rng.uniform(0, 20, 13))
        ag.end_episode(3.0)
    return ag, rng


def test_round_trip_restores_values_hashing_and_counters(tmp_path):
    ag, rng = trained_agent()
    path = str(tmp_path / "keeper-1.npz")
    save_weights(path, ag, META)
    fresh = SmdpAgent(tile_widths(3, 2), 3, LearnerConfig(), seed=9)
    config = load_weights(path, fresh, META)
    assert config["learner"]["alpha"] == 0.125 and config["meta"] == META
    np.testing.assert_array_equal(fresh.weights, ag.weights)
    np.testing.assert_array_equal(fresh.coder.table.data, ag.coder.table.data)
    assert fresh.episodes == ag.episodes == 20
    assert fresh.coder.table.stats() == ag.coder.table.stats()
    for s in rng.uniform(0, 20, (20, 13)):               # new states claim the same slots too
        np.testing.assert_array_equal(fresh.q_values(s), ag.q_values(s))
        np.testing.assert_array_equal(fresh.coder.tiles(s), ag.coder.tiles(s))
    assert os.path.getsize(path) < 2_000_000              # sparse: only used slots are stored
    assert [p for p in os.listdir(tmp_path) if p.endswith(".tmp")] == []


def test_mismatched_configuration_is_refused_with_the_fields(tmp_path):
    ag, _ = trained_agent(episodes=2)
    path = str(tmp_path / "w.npz")
    save_weights(path, ag, META)
    other = SmdpAgent(tile_widths(3, 2, scheme="code"), 3, LearnerConfig())
    before = other.weights.copy()
    with pytest.raises(WeightsError, match="tile_widths"):
        load_weights(path, other, META)
    np.testing.assert_array_equal(other.weights, before)
    with pytest.raises(WeightsError, match="n_actions"):
        load_weights(path, SmdpAgent(tile_widths(4, 3)[:13], 4, LearnerConfig()), META)
    with pytest.raises(WeightsError, match="state_vars"):
        load_weights(path, SmdpAgent(tile_widths(3, 2), 3), dict(META, state_vars="plus-random"))
    with pytest.raises(WeightsError, match="memory_size"):
        load_weights(path, SmdpAgent(tile_widths(3, 2), 3, memory_size=1 << 16), META)


def test_corrupt_or_foreign_files_are_refused(tmp_path):
    ag = SmdpAgent(tile_widths(3, 2), 3)
    for name, content in [("empty", b""), ("junk", b"not a weights file" * 100)]:
        p = tmp_path / name
        p.write_bytes(content)
        with pytest.raises(WeightsError, match="not a readable"):
            load_weights(str(p), ag)
    np.savez(tmp_path / "foreign.npz", config=np.array('{"format": "other"}'))
    with pytest.raises(WeightsError):
        read_config(str(tmp_path / "foreign.npz"))


SAVER = textwrap.dedent("""
    import sys, numpy as np
    from player.learning.sarsa import SmdpAgent
    from player.learning.state import tile_widths
    from player.learning.weights import save_weights
    ag = SmdpAgent(tile_widths(3, 2), 3, memory_size=1 << 22)
    n = 2_000_000                        # many used slots: each save takes a while
    ag.coder.table.data[:n] = np.arange(n)
    ag.coder.table.stored = n
    k = 0
    while True:
        k += 1
        ag.weights[:n] = k
        ag.episodes = k
        save_weights(sys.argv[1], ag)
        print(k, flush=True)
""")


def test_sigkill_during_save_leaves_previous_file_loadable(tmp_path):
    path = str(tmp_path / "keeper-1.npz")
    rng = np.random.default_rng(0)
    last_seen = 0
    for attempt in range(3):
        proc = subprocess.Popen([sys.executable, "-c", SAVER, path], cwd=ROOT, stdout=subprocess.PIPE,
                                start_new_session=True, text=True)
        try:
            first = proc.stdout.readline()                 # one complete save exists
            assert first.strip(), "saver produced no save"
            time.sleep(float(rng.uniform(0.05, 0.4)))      # then kill it at a random moment
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait(timeout=10)
        finally:
            if proc.poll() is None:
                os.killpg(proc.pid, signal.SIGKILL)
                proc.wait(timeout=10)
        ag = SmdpAgent(tile_widths(3, 2), 3, memory_size=1 << 22)
        load_weights(path, ag)                             # never a torn file
        k = ag.episodes
        assert k >= 1 and np.all(ag.weights[:2_000_000] == k) and ag.coder.table.stored == 2_000_000
        last_seen = k
    assert last_seen >= 1
    # the kills landed mid-save (their temporary files remain), yet the target never broke
    files = os.listdir(tmp_path)
    assert any(p.endswith(".tmp") for p in files)
    assert all(p.endswith(".tmp") or p == "keeper-1.npz" for p in files)


def test_original_linear_sarsa_format_round_trip(tmp_path):
    from player.learning.weights import ORIGINAL_SIZE, save_original_weights
    ag, rng = trained_agent(episodes=5)
    path = str(tmp_path / "weights.dat")
    save_original_weights(path, ag)
    assert os.path.getsize(path) == ORIGINAL_SIZE == 16_777_252
    raw = np.fromfile(path, dtype=np.uint8)
    np.testing.assert_array_equal(raw[:8 << 20].view(np.float64), ag.weights)
    np.testing.assert_array_equal(raw[(8 << 20) + 36:].view(np.int64), ag.coder.table.data)
    fresh = SmdpAgent(tile_widths(3, 2), 3)
    assert load_weights(path, fresh, META)["format"] == "linear-sarsa-agent"
    for s in rng.uniform(0, 20, (5, 13)):
        np.testing.assert_array_equal(fresh.q_values(s), ag.q_values(s))
    with pytest.raises(WeightsError, match="memory_size"):
        load_weights(path, SmdpAgent(tile_widths(3, 2), 3, memory_size=1 << 16))


def test_save_removes_temporaries_left_by_a_killed_save(tmp_path):
    ag, _ = trained_agent(episodes=2)
    path = tmp_path / "keeper-1.w"
    stale, fresh = tmp_path / "keeper-1.w.abc123.tmp", tmp_path / "keeper-1.w.def456.tmp"
    other = tmp_path / "keeper-2.w.abc123.tmp"
    for f in (stale, fresh, other):
        f.write_bytes(b"partial")
    old = time.time() - 3600
    os.utime(stale, (old, old))
    os.utime(other, (old, old))
    save_weights(str(path), ag, META)
    assert not stale.exists()
    assert fresh.exists()  # possibly another save in progress: never touched
    assert other.exists()  # another keeper's file
    assert path.exists()
