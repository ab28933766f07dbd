"""Microseconds to build the see messages of one cycle for 3v2 keepaway (5 players).

A 20 m x 20 m region at the centre spot, three keepers and two takers at random spots with
random body/neck angles, moving; every player gets a see (normal width, high quality), as in the
cycles where all five are due.  Prints the best and mean per-cycle CPU time (thread time, robust
when other processes share the cores), the best wall time and the mean message size.
Run: ``.venv/bin/python bench/bench_see.py`` (about 10 s).  A numpy version (all five observers
x 55 landmarks in one vectorised pass) was measured at the same time and was slower (about
215 vs 185 us CPU per cycle, and 2.4x slower for a single see), so only the plain one is kept.
"""

from __future__ import annotations

import math

import random
import statistics
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from protocol.params import PlayerParam, PlayerType, ServerParam  # noqa: E402
from server.see import see_message  # noqa: E402
from server.world import World  # noqa: E402

CYCLES = 4000
REPEATS = 5


def make_world(seed: int) -> tuple[World, list]:
    sp = ServerParam()
    w = World(sp, PlayerParam(), [PlayerType.default(sp)], seed=seed)
    w.team_l, w.team_r = "keepers", "takers"
    rng = random.Random(seed)
    players = []
    for side, n in (("l", 3), ("r", 2)):
        for unum in range(1, n + 1):
            p = w.player(side, unum)
            p.team = w.team_name(side)
            p.version, p.enabled = 15.0, True
            players.append(p)
    w.refresh_on_pitch()
    return w, players, rng


def scramble(w: World, players: list, rng: random.Random) -> None:
    w.ball.x, w.ball.y = rng.uniform(-10, 10), rng.uniform(-10, 10)
    w.ball.vx, w.ball.vy = rng.uniform(-1, 1), rng.uniform(-1, 1)
    for p in players:
        p.x, p.y = rng.uniform(-10, 10), rng.uniform(-10, 10)
        p.vx, p.vy = rng.uniform(-0.5, 0.5), rng.uniform(-0.5, 0.5)
        p.angle_body = math.radians(rng.uniform(-180, 180))
        p.angle_neck = math.radians(rng.uniform(-90, 90))


def one_by_one(w, players, rng):
    return [see_message(w, p, rng) for p in players]


def measure(build, label: str) -> None:
    w, players, rng = make_world(7)
    see_rng = w.rng_see
    cpu, wall = [], []
    sizes = []
    for _ in range(REPEATS):
        t_cpu = t_wall = 0.0
        for _c in range(CYCLES):
            scramble(w, players, rng)
            c0, w0 = time.thread_time(), time.perf_counter()
            msgs = build(w, players, see_rng)
            t_cpu += time.thread_time() - c0
            t_wall += time.perf_counter() - w0
            sizes.append(len(msgs[0]))
        cpu.append(t_cpu / CYCLES * 1e6)
        wall.append(t_wall / CYCLES * 1e6)
    print(f"see {label}, 3v2, 5 players, v15 normal/high: best {min(cpu):.1f} us CPU/cycle"
          f" (mean {statistics.mean(cpu):.1f}), best {min(wall):.1f} us wall/cycle, over"
          f" {REPEATS} x {CYCLES} cycles (target <= 150);"
          f" mean see {statistics.mean(sizes):.0f} bytes")


def run() -> None:
    measure(one_by_one, "see_message x5")


if __name__ == "__main__":
    run()
