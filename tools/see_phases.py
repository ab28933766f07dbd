"""Which see phases a synchronous server gives v15 players: ours (by seed) or another one.

    .venv/bin/python tools/see_phases.py RUN_DIR --sessions 10 [--server-binary rcssserver]

Each session starts the server with the launcher's options and the built-in keepaway referee
(``tools/crossplay.py``), connects five v15 players one after another the way the launcher
starts its processes (each waits for the previous one's init reply plus a random 0.2-1.0 s of
start-up), kicks off with a monitor's ``(dispstart)`` and records, for 24 cycles of play, in
which cycles each player got a see before its ``(think)`` (``P``: the see shows the step the
player is about to act on) or after its ``(done)`` (``L``: seen one cycle late).  A normal/high
v15 player gets 8 visual ticks per 3 cycles and sees on every 4th, so its pattern repeats every
3 cycles, written as its smallest rotation: ``-PP`` (two sees before the think) or ``-PL``
(one before, one after).  Prints each player's pattern and the share of each.  Session s of ours
runs with ``--seed s``; rcssserver's phases come from when each player connected.
"""

from __future__ import annotations

import argparse
import random
import select
import socket
import sys
import time
from collections import Counter
from pathlib import Path

from crossplay import run_args, start_process, stop

CYCLES = 24


def _pattern(marks: list[str]) -> str:
    """The 3-cycle pattern of per-cycle marks, as its smallest rotation (``-PL``, ``-PP``)."""
    p = "".join(marks[-12:])[:3]
    return min(p[r:] + p[:r] for r in range(3))


def session(run_dir: Path, seed: int, port: int, binary: str | None, rng: random.Random) -> list[str]:
    run_dir.mkdir(parents=True, exist_ok=True)
    _args, cmd = run_args(run_dir, "hold", seed, port, binary)
    procs = [start_process(cmd, run_dir, "server")]
    socks: list[socket.socket] = []
    try:
        time.sleep(1.0)
        peers: dict[socket.socket, tuple] = {}
        for i in range(5):
            s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
            s.bind(("127.0.0.1", 0))
            socks.append(s)
            deadline = time.monotonic() + 20
            resend = 0.0
            while s not in peers:  # (the server may still be starting up)
                now = time.monotonic()
                if now > deadline:
                    raise RuntimeError("no init reply")
                if now >= resend:
                    s.sendto(b"(init %s (version 15))\0" % (b"keepers" if i < 3 else b"takers"),
                             ("127.0.0.1", port))
                    resend = now + 1.0
                _answer(socks, peers, None)
            end = time.monotonic() + rng.uniform(0.2, 1.0)  # the next process starting up
            while time.monotonic() < end:
                _answer(socks, peers, None)
        mon = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        mon.bind(("127.0.0.1", 0))
        mon.sendto(b"(dispinit version 4)\0", ("127.0.0.1", port))
        time.sleep(0.3)
        _, maddr = mon.recvfrom(65536)
        mon.sendto(b"(dispstart)\0", maddr)
        marks: dict[socket.socket, dict[int, str]] = {s: {} for s in socks}
        state = {s: [0, False] for s in socks}  # last sense_body time, thought since then
        deadline = time.monotonic() + 60
        while min(st[0] for st in state.values()) < CYCLES + 3 and time.monotonic() < deadline:
            _answer(socks, peers, (marks, state))
            while select.select([mon], [], [], 0)[0]:
                mon.recv(65536)
        mon.close()
        out = []
        for s in socks:
            t0 = min(t for t in marks[s] if t > 0) if marks[s] else 1
            seq = [marks[s].get(t, "-") for t in range(t0 + 3, t0 + 3 + CYCLES)]
            out.append(_pattern(seq))
        return out
    finally:
        for s in socks:
            s.close()
        stop(procs)


def _answer(socks, peers, rec) -> None:
    """Read what arrived; answer every (think) with (done); record see marks when asked."""
    ready, _, _ = select.select(socks, [], [], 0.01)
    for s in ready:
        data, addr = s.recvfrom(65536)
        if s not in peers:
            peers[s] = addr
        if data.startswith(b"(think)"):
            s.sendto(b"(done)\0", peers[s])
            if rec:
                rec[1][s][1] = True
        elif rec and data.startswith(b"(sense_body "):
            rec[1][s] = [int(data.split(b" ", 2)[1]), False]
        elif rec and data.startswith(b"(see "):
            t = int(data.split(b" ", 2)[1])
            last, thought = rec[1][s]
            if t == last and t > 0:
                rec[0][s][t] = "L" if thought else "P"


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("run_dir", type=Path)
    ap.add_argument("--sessions", type=int, default=10)
    ap.add_argument("--port", type=int, default=6000)
    ap.add_argument("--server-binary")
    a = ap.parse_args(argv)
    rng = random.Random(1)
    counts: Counter = Counter()
    for i in range(1, a.sessions + 1):
        pats = session(a.run_dir / f"s{i}", i, a.port, a.server_binary, rng)
        counts.update(pats)
        print(f"session {i}: " + " ".join(pats), flush=True)
    n = sum(counts.values())
    print(f"{n} players: " + ", ".join(f"{k} {v} ({100 * v / n:.0f} %)"
                                       for k, v in counts.most_common()))
    return 0


if __name__ == "__main__":
    sys.exit(main())
