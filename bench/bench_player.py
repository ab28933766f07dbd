"""Keeper CPU cost per cycle: record a real 3v2 game on our server, then replay it offline.

1. Runs our server (synchronous mode) with the coach, 3 hand-coded keepers and 2 hand-coded
   takers for a while; keeper 1 records every message it receives (``--record``).
2. Replays that recording through the keeper's message handling, world model and decisions
   (no network), timing every cycle, split into cycles without and with the ball, and prints
   a cProfile summary.  Target: <= 150 us per cycle for a keeper without the ball.

Run: ``.venv/bin/python bench/bench_player.py`` (about 40 s).
"""

from __future__ import annotations

import argparse
import cProfile
import os
import pstats
import signal
import socket
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from player.client import Client, make_world  # noqa: E402
from player.confidence import RULES  # noqa: E402
from player.keeper_agent import KeeperAgent  # noqa: E402
from player.policies.handcoded import HandCodedPolicy  # noqa: E402


def _free_ports(n: int) -> list[int]:
    socks = []
    for _ in range(n):
        s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        s.bind(("127.0.0.1", 0))
        socks.append(s)
    ports = [s.getsockname()[1] for s in socks]
    for s in socks:
        s.close()
    return ports


def record_game(out: Path, seconds: float) -> None:
    port, cport, oport = _free_ports(3)
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    procs = []

    def spawn(*args: str) -> subprocess.Popen:
        p = subprocess.Popen([sys.executable, *args], cwd=ROOT, env=env, start_new_session=True,
                             stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
        procs.append(p)
        return p

    try:
        spawn("-m", "server", f"server::port={port}", f"server::coach_port={cport}",
              f"server::olcoach_port={oport}", "server::synch_mode=true", "server::coach=true",
              "server::game_logging=false", "server::text_logging=false")
        time.sleep(1.5)
        common = ["--port", str(port), "--keepers", "3", "--takers", "2"]
        for i in range(3):
            extra = ["--record", str(out)] if i == 0 else []
            spawn("-m", "player.keeper", *common, "--policy", "handcoded", *extra)
            time.sleep(0.8)
        for _ in range(2):
            spawn("-m", "player.taker", *common)
        spawn("-m", "coach", "--port", str(cport), "--keepers", "3", "--takers", "2",
              "--log", str(out.with_suffix(".kwy")))
        time.sleep(seconds)
    finally:
        for p in reversed(procs):
            if p.poll() is None:
                os.killpg(p.pid, signal.SIGTERM)
        for p in procs:
            try:
                p.wait(timeout=5)
            except subprocess.TimeoutExpired:
                os.killpg(p.pid, signal.SIGKILL)


class _Replay(Client):
    def _send(self, text: str) -> None:  # offline: nothing goes out
        pass


def replay(lines: list[str]) -> tuple[list[float], list[float]]:
    """Per-cycle seconds (without ball, with ball) for one pass over the recording."""
    wm = make_world("keepers", 3, 2, RULES["paper"])
    wm.unum = 1
    agent = KeeperAgent(wm, HandCodedPolicy(3, 2), 3, 2, (20.0, 20.0))
    c = _Replay("127.0.0.1", 9, "keepers", 19, wm, agent)
    c.server = ("127.0.0.1", 9)
    without, with_ball = [], []
    t_cycle = 0.0
    clock = time.thread_time  # CPU time: other processes on the machine do not inflate it
    for text in lines:
        if text.startswith("(sense_body") and t_cycle:
            (with_ball if wm.kickable() else without).append(t_cycle)
            t_cycle = 0.0
        t0 = clock()
        c._handle(text)
        if c.think_pending:
            c.think_pending = False
            c._act(done=True)
        t_cycle += clock() - t0
    c.sock.close()
    return without, with_ball


def _stats(xs: list[float]) -> str:
    xs = sorted(xs)
    n = len(xs)
    if not n:
        return "n=0"
    mean = sum(xs) / n
    return (f"n={n:5d} mean {1e6 * mean:6.1f} us  median {1e6 * xs[n // 2]:6.1f} us  "
            f"p90 {1e6 * xs[int(0.9 * n)]:6.1f} us")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seconds", type=float, default=20.0, help="length of the recorded game")
    args = ap.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        rec = Path(tmp) / "keeper1.msgs"
        t0 = time.monotonic()
        record_game(rec, args.seconds)
        lines = rec.read_text().splitlines() if rec.exists() else []
        kwy = rec.with_suffix(".kwy")
        episodes = sum(1 for ln in kwy.read_text().splitlines() if ln[:1].isdigit()) if kwy.exists() else 0
    cycles = sum(1 for ln in lines if ln.startswith("(sense_body"))
    print(f"recorded {cycles} cycles ({episodes} episodes) of keeper 1 in {time.monotonic() - t0:.1f} s")
    if cycles < 100:
        sys.exit("bench_player: too few cycles recorded (is the server working?)")
    best = None
    for _ in range(3):
        w, b = replay(lines)
        if best is None or sum(w) < sum(best[0]):
            best = (w, b)
    print("replay, all handling per cycle (parse + world model + decision), best of 3 passes:")
    print(f"  without the ball: {_stats(best[0])}   (target <= 150 us)")
    print(f"  with the ball:    {_stats(best[1])}")
    prof = cProfile.Profile()
    prof.enable()
    replay(lines)
    prof.disable()
    print("profile of one replay pass (top 12 by own time):")
    st = pstats.Stats(prof)
    st.sort_stats("tottime").print_stats(12)


if __name__ == "__main__":
    main()
