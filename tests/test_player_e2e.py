"""3v2 keepaway end to end on our server: the coach runs episodes, benchmark policies play them.

Checks that episodes complete through the coach (the .kwy log fills with well-formed lines) in
synchronous and in real-time mode, that the keepers keep the ball for a while (mean episode of
at least 15 cycles in synchronous mode), and that every player exits 0 on SIGTERM.  The takers
cover Hand-coded-T, All-to-ball and Random-T (BlockPass).
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


def _spawn(args: list[str], log: Path) -> subprocess.Popen:
    return subprocess.Popen([sys.executable, *args], cwd=ROOT, stdout=log.open("w"),
                            stderr=subprocess.STDOUT, start_new_session=True,
                            env=dict(os.environ, PYTHONPATH=str(ROOT)))


def _wait_connected(logs: list[Path], side: str, timeout: float = 20.0) -> None:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if all(p.exists() and f"connected as {side} " in p.read_text() for p in logs):
            return
        time.sleep(0.1)
    raise AssertionError("players did not connect: " + " | ".join(p.read_text() for p in logs))


def _episodes(kwy: Path) -> list[list[str]]:
    if not kwy.exists():
        return []
    return [ln.split("\t") for ln in kwy.read_text().splitlines() if ln[:1].isdigit()]


@pytest.mark.timeout(150)
@pytest.mark.parametrize("keeper_policy,taker_policy,synch,n_episodes,min_mean", [
    ("handcoded", "handcoded", "true", 8, 15),
    ("random", "all-to-ball", "true", 8, 15),
    ("random", "random", "false", 2, 0),  # real time: 100 ms cycles, so only a couple of episodes
])
def test_3v2_episodes_through_coach(start_server, tmp_path, keeper_policy, taker_policy, synch,
                                    n_episodes, min_mean):
    server = start_server(f"server::synch_mode={synch}", "server::coach=true")
    kwy = tmp_path / "k.kwy"
    procs: list[subprocess.Popen] = []
    try:
        common = ["--port", str(server.port), "--keepers", "3", "--takers", "2", "--field", "20"]
        for i in range(3):
            procs.append(_spawn(["-m", "player.keeper", *common, "--policy", keeper_policy,
                                 "--seed", str(i)], tmp_path / f"k{i}.log"))
        _wait_connected([tmp_path / f"k{i}.log" for i in range(3)], "l")  # keepers = left side
        for i in range(2):
            procs.append(_spawn(["-m", "player.taker", *common, "--policy", taker_policy,
                                 "--seed", str(10 + i)], tmp_path / f"t{i}.log"))
        coach = _spawn(["-m", "coach", "--port", str(server.coach_port), "--keepers", "3",
                        "--takers", "2", "--field", "20", "--log", str(kwy), "--seed", "1"],
                       tmp_path / "coach.log")
        procs.append(coach)
        deadline = time.monotonic() + 100
        while len(_episodes(kwy)) < n_episodes and time.monotonic() < deadline:
            assert server.alive()
            assert all(p.poll() is None for p in procs), "a process died"
            time.sleep(0.5)
        eps = _episodes(kwy)
        assert len(eps) >= n_episodes, (tmp_path / "coach.log").read_text()[-2000:]
        for e in eps:
            assert len(e) == 5 and e[4].strip() in ("o", "t")
            assert int(e[3]) == int(e[2]) - int(e[1]) > 0
        mean = sum(int(e[3]) for e in eps) / len(eps)
        assert mean >= min_mean, f"episodes too short ({mean:.1f} cycles): the keepers do not keep the ball"
        for p in procs[:5]:
            os.killpg(p.pid, signal.SIGTERM)
        for i, p in enumerate(procs[:5]):
            assert p.wait(timeout=10) == 0, (tmp_path / ("k%d.log" % i if i < 3 else "t%d.log" % (i - 3))).read_text()
        log = (tmp_path / "k0.log").read_text()
        assert "decisions" in log  # the keeper reports its cycle count and cost on exit
    finally:
        for p in procs:
            if p.poll() is None:
                os.killpg(p.pid, signal.SIGKILL)
                p.wait(timeout=5)
