"""The real stack through ``python -m launch``: a bounded 3v2 learning run with a keeper killed
and restarted on the way, and an external keeper slot filled by examples/example_player.py,
stopped with SIGINT."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
import tomllib
from pathlib import Path

import pytest

from launch.kwy import read_kwy
from launch.ports import free_base_port
from player.learning.weights import WeightsError, read_config
from tests.conftest import read_until
from tests.soak import alive

ROOT = Path(__file__).resolve().parent.parent


def _children(run: Path) -> dict[str, int]:
    try:
        return json.loads((run / "pids.json").read_text())["children"]
    except (OSError, ValueError):
        return {}


def _saved_episodes(run: Path, unum: int) -> int:
    """Episodes learnt, as recorded in a keeper's weights file (0 before its first save)."""
    try:
        return int(read_config(str(run / "weights" / f"keeper-{unum}.w"))["episodes"])
    except (WeightsError, OSError, KeyError):
        return 0


def _wait(pred, timeout: float) -> bool:
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        if pred():
            return True
        time.sleep(0.1)
    return False


def _launch(args, run: Path) -> subprocess.Popen:
    cmd = [sys.executable, "-m", "launch", "--keepers", "3", "--takers", "2", "--field", "20",
           "--port", str(free_base_port()), "--run-dir", str(run), "--seed", "7",
           "--progress-every", "1", *args]
    return subprocess.Popen(cmd, cwd=ROOT, start_new_session=True, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)


def _kill_group(p: subprocess.Popen) -> None:
    try:
        os.killpg(p.pid, signal.SIGKILL)
    except ProcessLookupError:
        pass


@pytest.mark.timeout(180)
def test_bounded_3v2_with_a_killed_keeper(tmp_path):
    run = tmp_path / "run"
    episodes = 40
    p = _launch(["--episodes", str(episodes), "--keeper-arg=--save-every=5"], run)
    seen: set[int] = set()
    try:
        assert _wait(lambda: len(_children(run)) == 7, 60), p.stderr.read() if p.poll() is not None else ""
        seen.update(_children(run).values())
        assert _wait(lambda: read_kwy(run / "keepaway.kwy").episodes >= 5, 60)
        assert _wait(lambda: _saved_episodes(run, 2) > 0, 60)
        victim = _children(run)["keeper-2"]
        os.kill(victim, signal.SIGKILL)
        assert _wait(lambda: not alive(victim), 10)
        saved = _saved_episodes(run, 2)  # a killed keeper saves nothing more
        assert _wait(lambda: _children(run).get("keeper-2") not in (None, victim), 20)
        seen.update(_children(run).values())
        n_at_kill = read_kwy(run / "keepaway.kwy").episodes
        out, err = p.communicate(timeout=150)
    finally:
        _kill_group(p)
    assert p.returncode == 0, err[-3000:]
    assert "keeper-2 killed by SIGKILL; restarting it (1/5)" in err
    log = read_kwy(run / "keepaway.kwy")
    assert log.episodes >= episodes > n_at_kill
    assert list(log.numbers) == list(range(1, log.episodes + 1))
    assert (run / "curve.csv").read_text().startswith("episode,sim_hours,mean_episode_s,window")
    for i in (1, 2, 3):
        assert (run / "weights" / f"keeper-{i}.w").stat().st_size > 0
    # the restarted keeper went on from its saved weights: its episode counter continued
    assert f"loaded {run / 'weights' / 'keeper-2.w'} ({saved} episodes learnt)" in (
        run / "keeper-2.log").read_text()
    assert _saved_episodes(run, 2) > saved
    assert "episodes" in out and "cycles/s" in out
    assert not [x for x in seen if alive(x)]


@pytest.mark.timeout(120)
def test_external_keeper_slot_and_sigint(tmp_path):
    run = tmp_path / "run"
    p = _launch(["--external-keepers", "1"], run)
    ext = None
    try:
        read_until(p.stdout, "waiting for 1 external keepers", 60)
        port = tomllib.loads((run / "config.toml").read_text())["run"]["port"]
        # the launcher waits for the third keeper before it starts any taker
        assert set(_children(run)) == {"server", "keeper-1", "keeper-2"}
        ext = subprocess.Popen([sys.executable, str(ROOT / "examples" / "example_player.py"),
                                "--port", str(port), "--team", "keepers"], start_new_session=True,
                               stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        assert _wait(lambda: len(_children(run)) == 6, 60)
        assert _wait(lambda: read_kwy(run / "keepaway.kwy").episodes >= 3, 60)
        pids = list(_children(run).values())
        t0 = time.monotonic()
        p.send_signal(signal.SIGINT)
        assert _wait(lambda: not any(alive(x) for x in pids), 5.0)
        assert time.monotonic() - t0 < 5.0
        p.wait(30)
        assert p.returncode == 130
        assert ext.poll() is None  # our external player is not the launcher's to stop
    finally:
        _kill_group(p)
        if ext is not None:
            _kill_group(ext)
    assert (run / "curve.csv").exists()


@pytest.mark.timeout(120)
def test_built_in_referee(tmp_path):
    run = tmp_path / "run"
    p = _launch(["--episodes", "15", "--referee", "server", "--quiet"], run)
    try:
        out, err = p.communicate(timeout=110)
    finally:
        _kill_group(p)
    assert p.returncode == 0, err[-3000:]
    log = read_kwy(run / "keepaway.kwy")
    assert log.episodes >= 15 and log.header["Region"] == "20 x 20"
    assert not (run / "coach.log").exists()
    assert "server::keepaway=true" in (run / "config.toml").read_text()
