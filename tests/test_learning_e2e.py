"""Learning keepers on the real stack: every keeper's episodes end (end_episode reaches the
learner), so its weights file records several episodes. Once with the server's built-in
keepaway referee, once through `python -m launch` (our coach process referees)."""

from __future__ import annotations

import os
import re
import signal
import subprocess
import sys
import time
from pathlib import Path

from launch.ports import free_base_port
from player.learning.weights import WeightsError, read_config

ROOT = Path(__file__).resolve().parent.parent
KEEPAWAY = ["server::keepaway=true", "server::keepaway_start=1", "server::synch_mode=true",
            "server::half_time=-1", "server::use_offside=false",
            "server::forbid_kick_off_offside=false", "server::stamina_inc_max=3500",
            "server::keepaway_length=20", "server::keepaway_width=20"]
MIN_EPISODES = 5
CONNECTED = re.compile(r"player \(keepers \d+\) connected")
"""The server's line for each keeper it accepts (stdout, kept in ServerProcess.lines)."""


def _episodes(path: Path) -> int:
    """Episodes recorded in a keeper's weights file (0 while it does not exist)."""
    try:
        return int(read_config(str(path))["episodes"])
    except (WeightsError, OSError, KeyError):
        return 0


def _wait_until(what: str, done, procs, timeout: float, every: float = 0.05) -> None:
    """Poll ``done()`` every ``every`` s until it holds; fail at the deadline or as soon as a
    process exits."""
    deadline = time.monotonic() + timeout
    while not done():
        dead = [p.args for p in procs if p.poll() is not None]
        assert not dead, f"waiting for {what}: {dead} exited"
        assert time.monotonic() < deadline, f"no {what} within {timeout} s"
        time.sleep(every)


def _kill(procs) -> None:
    for p in procs:
        if p.poll() is None:
            try:
                os.killpg(p.pid, signal.SIGKILL)
            except ProcessLookupError:
                pass
        p.wait(timeout=10)


def test_builtin_referee_ends_learning_episodes(start_server, tmp_path):
    server = start_server(*KEEPAWAY)
    common = ["--host", "127.0.0.1", "--port", str(server.port), "--keepers", "3", "--takers", "2",
              "--field", "20"]
    procs = []
    try:
        for u in (1, 2, 3):
            procs.append(subprocess.Popen(
                [sys.executable, "-m", "player.keeper", *common, "--policy", "learned",
                 "--seed", str(u), "--weights", str(tmp_path / f"keeper-{u}.w"),
                 "--save-every", str(MIN_EPISODES)],
                cwd=ROOT, start_new_session=True, stdout=subprocess.DEVNULL,
                stderr=subprocess.DEVNULL))
        # keepers are the left team: the takers start once the server has the three keepers
        _wait_until("3 keepers on the server",
                    lambda: sum(bool(CONNECTED.search(x)) for x in server.lines) >= 3,
                    [server.proc, *procs], 30)
        for u in (1, 2):
            procs.append(subprocess.Popen(
                [sys.executable, "-m", "player.taker", *common, "--policy", "handcoded"],
                cwd=ROOT, start_new_session=True, stdout=subprocess.DEVNULL,
                stderr=subprocess.DEVNULL))
        files = [tmp_path / f"keeper-{u}.w" for u in (1, 2, 3)]
        _wait_until(f"weights file recording {MIN_EPISODES} episodes",
                    lambda: max(_episodes(f) for f in files) >= MIN_EPISODES,
                    [server.proc, *procs], 90, every=0.5)  # a read loads the weights
    finally:
        _kill(procs)


def test_launch_run_ends_learning_episodes(tmp_path):
    run = tmp_path / "run"
    proc = subprocess.Popen(
        [sys.executable, "-m", "launch", "--keepers", "3", "--takers", "2", "--field", "20",
         "--episodes", "20", "--port", str(free_base_port()), "--run-dir", str(run),
         "--seed", "3", "--quiet"],
        cwd=ROOT, start_new_session=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        proc.wait(timeout=150)
    finally:
        _kill([proc])
    counts = [_episodes(run / "weights" / f"keeper-{u}.w") for u in (1, 2, 3)]
    assert max(counts) >= MIN_EPISODES, (
        f"learning keepers saw no episode end in a 20-episode launch run (episodes per keeper "
        f"{counts}): the keeper must take the trainer's (hear T coach \"training Keepaway 1\") "
        f"as an episode reset (player/client.py)")
