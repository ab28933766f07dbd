"""Keeper and taker CPU cost per cycle: record a real 3v2 game on our server, replay it offline.

1. Runs our server (synchronous mode) with the coach, 3 hand-coded keepers and 2 hand-coded
   takers for a while; keeper 1 and taker 1 record every message they receive (``--record``).
2. Replays those recordings through the players' message handling, world model and decisions
   (player.replay: no network), timing every cycle (the keeper's split into cycles without
   and with the ball), and prints a cProfile summary of the keeper.
3. Replays them again with the CPU caches evicted before every cycle (a 6 MB write), as the
   stack's other processes evict them between a player's wake-ups: in the stack a player costs
   about this figure plus its socket calls, about twice the warm one.

Run: ``.venv/bin/python bench/bench_player.py`` (about 40 s).
``--write-fixture FILE`` instead writes the equivalence test's recording (tests/data): a stretch of
both recordings with the commands the current code answers them with.  Regenerate it only when
the players' behaviour is meant to change.
"""

from __future__ import annotations

import argparse
import cProfile
import json
import lzma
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

from player import replay as rp  # noqa: E402

FIXTURE_CYCLES = 1500
"""Cycles of each recording kept in the equivalence test's fixture (about 25 episodes)."""
FIXTURE_KEEPER_POLICIES = (("handcoded", None), ("random", 3))
"""(policy, seed) replays of the keeper's recording stored in the fixture."""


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
    """Play a game; keeper 1 records into ``out/keeper1.msgs``, taker 1 into ``out/taker1.msgs``."""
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
            extra = ["--record", str(out / "keeper1.msgs")] if i == 0 else []
            spawn("-m", "player.keeper", *common, "--policy", "handcoded", *extra)
            time.sleep(0.8)
        for i in range(2):
            extra = ["--record", str(out / "taker1.msgs")] if i == 0 else []
            spawn("-m", "player.taker", *common, *extra)
        spawn("-m", "coach", "--port", str(cport), "--keepers", "3", "--takers", "2",
              "--log", str(out / "game.kwy"))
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


EVICT_BYTES = 6 << 20
"""More than a core's L2 cache (2 MB on the project's machine)."""
EVICT_LINES = bytes(EVICT_BYTES // 64)


def timed(client: rp.ReplayClient, lines: list[str],
          evict: bytearray | None = None) -> tuple[list[float], list[float]]:
    """Per-cycle CPU seconds (without the ball, with it) of one pass over a recording; with
    ``evict``, that buffer is rewritten (untimed) before every cycle."""
    wm = client.wm
    without, with_ball = [], []
    t_cycle = 0.0
    clock = time.thread_time  # CPU time: other processes on the machine do not inflate it
    for text in lines:
        if text.startswith("(sense_body"):
            if t_cycle:
                (with_ball if wm.kickable() else without).append(t_cycle)
                t_cycle = 0.0
            if evict is not None:
                evict[::64] = EVICT_LINES  # one byte per cache line
        t0 = clock()
        client.feed(text)
        t_cycle += clock() - t0
    return without, with_ball


def best_of(make, lines: list[str], passes: int = 3,
            evict: bytearray | None = None) -> tuple[list[float], list[float]]:
    best = None
    for _ in range(passes):
        w, b = timed(make(), lines, evict)
        if best is None or sum(w) + sum(b) < sum(best[0]) + sum(best[1]):
            best = (w, b)
    return best


def _stats(xs: list[float]) -> str:
    xs = sorted(xs)
    n = len(xs)
    if not n:
        return "n=0"
    mean = sum(xs) / n
    return (f"n={n:5d} mean {1e6 * mean:6.1f} us  median {1e6 * xs[n // 2]:6.1f} us  "
            f"p90 {1e6 * xs[int(0.9 * n)]:6.1f} us")


def first_cycles(lines: list[str], cycles: int) -> list[str]:
    """The messages up to (not including) the ``cycles``-th sense_body after the first think."""
    out, n, started = [], 0, False
    for text in lines:
        started = started or text.startswith("(think")
        if started and text.startswith("(sense_body"):
            n += 1
            if n > cycles:
                break
        out.append(text)
    return out


def write_fixture(path: Path, keeper_lines: list[str], taker_lines: list[str]) -> None:
    """The equivalence test's data: both recordings' first FIXTURE_CYCLES cycles and the commands
    the current code answers them with."""
    k = first_cycles(keeper_lines, FIXTURE_CYCLES)
    t = first_cycles(taker_lines, FIXTURE_CYCLES)
    data = {
        "keeper": {"messages": k, "commands": {
            f"{pol}:{seed}": rp.commands(rp.keeper(pol, seed), k)
            for pol, seed in FIXTURE_KEEPER_POLICIES}},
        "taker": {"messages": t, "commands": {
            "handcoded:None": rp.commands(rp.taker("handcoded"), t)}},
    }
    with lzma.open(path, "wt") as f:
        json.dump(data, f, separators=(",", ":"))
    print(f"wrote {path} ({path.stat().st_size} bytes): {len(k)} keeper and {len(t)} taker messages")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seconds", type=float, default=20.0, help="length of the recorded game")
    ap.add_argument("--write-fixture", type=Path, default=None, metavar="FILE",
                    help="write the equivalence test's recording and commands instead")
    args = ap.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        t0 = time.monotonic()
        record_game(Path(tmp), args.seconds)
        rec = {name: (Path(tmp) / f"{name}1.msgs") for name in ("keeper", "taker")}
        lines = {name: f.read_text().splitlines() if f.exists() else [] for name, f in rec.items()}
        kwy = Path(tmp) / "game.kwy"
        episodes = sum(1 for ln in kwy.read_text().splitlines() if ln[:1].isdigit()) if kwy.exists() else 0
    cycles = {name: sum(1 for ln in ls if ln.startswith("(sense_body")) for name, ls in lines.items()}
    print(f"recorded {cycles['keeper']} cycles of keeper 1, {cycles['taker']} of taker 1 "
          f"({episodes} episodes) in {time.monotonic() - t0:.1f} s")
    if min(cycles.values()) < 100:
        sys.exit("bench_player: too few cycles recorded (is the server working?)")
    if args.write_fixture is not None:
        write_fixture(args.write_fixture, lines["keeper"], lines["taker"])
        return
    print("replay, all handling per cycle (parse + world model + decision), best of 3 passes:")
    w, b = best_of(rp.keeper, lines["keeper"])
    print(f"  keeper without the ball: {_stats(w)}")
    print(f"  keeper with the ball:    {_stats(b)}")
    w, b = best_of(rp.taker, lines["taker"])
    print(f"  taker (all cycles):      {_stats(w + b)}")
    evict = bytearray(EVICT_BYTES)
    n = min(len(lines["keeper"]), len(lines["taker"]), 8000)  # about 2000 cycles each
    print(f"the same with the caches evicted before every cycle (first {n} messages, one pass):")
    w, b = best_of(rp.keeper, lines["keeper"][:n], 1, evict)
    print(f"  keeper (all cycles):     {_stats(w + b)}")
    w, b = best_of(rp.taker, lines["taker"][:n], 1, evict)
    print(f"  taker (all cycles):      {_stats(w + b)}")
    prof = cProfile.Profile()
    client = rp.keeper()
    prof.enable()
    rp.commands(client, lines["keeper"])
    prof.disable()
    print("profile of one keeper replay pass (top 12 by own time):")
    st = pstats.Stats(prof)
    st.sort_stats("tottime").print_stats(12)


if __name__ == "__main__":
    main()
