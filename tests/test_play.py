"""Keepaway is played, on fixed seeds through ``python -m launch``: hand-coded keepers keep the
ball longer than Always Hold, and a 4v3 game is played to its end.

A seeded synchronous run is a replay, so these are exact statements about fixed games, not
statistics: on the same seeds (the same start layouts and see phases) each comparison comes out
the same every time.
"""

from __future__ import annotations

import sys
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import pytest

from launch.kwy import read_kwy
from launch.ports import free_base_port
from tests.conftest import run_in_group

SEEDS = (1, 2)
EPISODES = 12


def _launch(run: Path, seed: int, *args: str) -> None:
    code, out = run_in_group(
        [sys.executable, "-m", "launch", "--seed", str(seed), "--port", str(free_base_port()),
         "--run-dir", str(run), "--quiet", *args], timeout=120)
    assert code == 0, out[-3000:]


@pytest.mark.timeout(300)
def test_handcoded_keepers_keep_the_ball_longer_than_always_hold(tmp_path):
    runs = {(policy, seed): tmp_path / f"{policy}-{seed}"
            for policy in ("handcoded", "hold") for seed in SEEDS}
    with ThreadPoolExecutor(2) as pool:
        for f in [pool.submit(_launch, run, seed, "--keeper-policy", policy, "--no-learn",
                              "--episodes", str(EPISODES))
                  for (policy, seed), run in runs.items()]:
            f.result()
    mean = {k: read_kwy(r / "keepaway.kwy").mean_seconds() for k, r in runs.items()}
    for k, r in runs.items():
        assert read_kwy(r / "keepaway.kwy").episodes == EPISODES, k
    for seed in SEEDS:
        assert mean["handcoded", seed] > 1.2 * mean["hold", seed], mean


@pytest.mark.timeout(200)
def test_4v3_is_played_to_its_end(tmp_path):
    run = tmp_path / "4v3"
    _launch(run, 4, "--keepers", "4", "--takers", "3", "--field", "30",
            "--keeper-policy", "handcoded", "--no-learn", "--episodes", "5")
    log = read_kwy(run / "keepaway.kwy")
    assert log.header == {"Keepers": "4", "Takers": "3", "Region": "30 x 30"}
    assert log.episodes == 5 and set(log.codes) <= {"o", "t"}
    assert all(d > 0 for d in log.durations)
    for name in [f"keeper-{i}" for i in range(1, 5)] + [f"taker-{i}" for i in range(1, 4)]:
        assert f"the referee ended the game at {log.ends[-1] + 1}; leaving" in (
            run / f"{name}.log").read_text(), name
