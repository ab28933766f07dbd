"""A seeded synchronous learning run is a replay, to its end: the episode log, every keeper's
final weights and the curve are the same bit for bit, and ``--episodes N`` and ``--sim-hours H``
end the game at the same episode, in the log and in every keeper.

The coach ends the game at the bound (``training Keepaway end``) and every player leaves by
itself after closing its last episode, so when the launcher then stops the processes changes
nothing.  Before that, the launcher stopped the run from its poll of the ``.kwy``: a run could
log an extra episode, and a keeper could learn into it or be stopped before its last update.
"""

from __future__ import annotations

import itertools
import re
from concurrent.futures import ThreadPoolExecutor
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from coach.rules import CYCLE_SECONDS
from launch.kwy import read_kwy
from launch.ports import free_base_port
from tests.conftest import run_in_group

ROOT = Path(__file__).resolve().parent.parent
EPISODES = 15
SEED = 11
LEFT = re.compile(r"the referee ended the game at (\d+); leaving")


def _launch(run: Path, *bound: str) -> str:
    code, out = run_in_group(
        [sys.executable, "-m", "launch", "--keepers", "3", "--takers", "2", "--field", "20",
         "--seed", str(SEED), "--port", str(free_base_port()), "--run-dir", str(run),
         "--quiet", *bound], timeout=120)
    assert code == 0, out[-3000:]
    assert "still playing" not in out, out[-3000:]
    return out


def _weights(path: Path) -> dict[str, np.ndarray]:
    with np.load(path) as f:  # the arrays; the zip's own timestamps are not the run's
        return {k: f[k] for k in f.files}


def _left_at(run: Path, name: str) -> int:
    """The simulated time at which a player said it left the game (its log)."""
    found = LEFT.findall((run / f"{name}.log").read_text())
    assert len(found) == 1, f"{name} did not leave the game by itself once: {found}"
    return int(found[0])


@pytest.mark.timeout(300)
def test_episodes_and_sim_hours_end_the_same_seeded_run_identically(tmp_path):
    a, b = tmp_path / "episodes", tmp_path / "hours"
    _launch(a, "--episodes", str(EPISODES))
    log_a = read_kwy(a / "keepaway.kwy")
    assert log_a.episodes == EPISODES
    assert list(log_a.numbers) == list(range(1, EPISODES + 1))
    # a bound half a cycle past the end of episode N-1: it is the end of episode N that reaches it
    cum = list(itertools.accumulate(log_a.durations))
    hours = (cum[EPISODES - 2] + 0.5) * CYCLE_SECONDS / 3600.0
    _launch(b, "--sim-hours", repr(hours))

    assert (a / "keepaway.kwy").read_bytes() == (b / "keepaway.kwy").read_bytes()
    assert (a / "curve.csv").read_bytes() == (b / "curve.csv").read_bytes()
    end = log_a.ends[-1]
    for i in (1, 2, 3):
        wa, wb = (_weights(r / "weights" / f"keeper-{i}.w") for r in (a, b))
        assert wa.keys() == wb.keys()
        for k in wa:
            assert np.array_equal(wa[k], wb[k]), f"keeper-{i}.w differs in {k}"
        assert wa["counters"][3] > 0, f"keeper {i} closed no episode"
        # each player closed episode N (the next cycle after its end) and learnt nothing after
        for run in (a, b):
            assert _left_at(run, f"keeper-{i}") == end + 1
    for run in (a, b):
        for t in (1, 2):
            assert _left_at(run, f"taker-{t}") == end + 1

    # what was learnt changes the play: the learnt weights, frozen, against untrained keepers
    # (all-zero weights: ties broken by the same seeded draws) on the same seed
    assert any(np.any(_weights(a / "weights" / f"keeper-{i}.w")["weights"] != 0) for i in (1, 2, 3))
    frozen, untrained = tmp_path / "frozen", tmp_path / "untrained"
    with ThreadPoolExecutor(2) as pool:
        for f in [pool.submit(_launch, frozen, "--episodes", "8", "--no-learn", "--load-weights",
                              str(a / "weights")),
                  pool.submit(_launch, untrained, "--episodes", "8", "--no-learn")]:
            f.result()
    games = [read_kwy(r / "keepaway.kwy") for r in (frozen, untrained)]
    assert [g.episodes for g in games] == [8, 8]
    assert list(games[0].durations) != list(games[1].durations)


@pytest.mark.timeout(200)
def test_the_built_in_referee_ends_a_bounded_run_at_its_episode(tmp_path):
    """``--referee server``: the server's keepaway referee ends the game at the bound as the
    coach does: the log holds exactly the bound's episodes, the same on a second run of the
    seed, and every player closes the last one and leaves by itself."""
    runs = [tmp_path / "one", tmp_path / "two"]
    for run in runs:
        _launch(run, "--referee", "server", "--episodes", "6")
    log = read_kwy(runs[0] / "keepaway.kwy")
    assert log.episodes == 6 and list(log.numbers) == list(range(1, 7))
    assert (runs[0] / "keepaway.kwy").read_bytes() == (runs[1] / "keepaway.kwy").read_bytes()
    for name in ("keeper-1", "keeper-2", "keeper-3", "taker-1", "taker-2"):
        # the server's referee announces within the step, so its end is heard a cycle before
        # the coach's (which says it after seeing the step)
        assert _left_at(runs[0], name) == log.ends[-1]
    assert np.load(runs[0] / "weights" / "keeper-1.w")["counters"][3] > 0
