"""Cycles per second of the whole run-3v2 stack (learning on), next to the transport floor.

The floor is measured in the same run: one echo "server" process and the same number of client
processes as the stack (5 players and the coach/trainer), exchanging datagrams of the stack's
sizes in the stack's synchronous pattern (per cycle the server sends each player sense_body,
a see every second cycle and (think), the trainer see_global and (think); every client answers
one command and (done); the next cycle starts when the last (done) is in) and doing nothing else.

    .venv/bin/python bench/bench_stack.py [--seconds 20]
Target (issue 8): >= 1000 cycles/s and >= 20% of the floor on the 2-core machine.
"""

from __future__ import annotations

import argparse
import multiprocessing as mp
import os
import signal
import socket
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from launch.kwy import KwyLog  # noqa: E402
from launch.ports import free_base_port  # noqa: E402

SENSE_BODY, SEE, THINK, SEE_GLOBAL = 260, 1400, 8, 900
COMMAND, DONE = 22, 7
PLAYERS, TRAINERS = 5, 1


def _floor_client(port: int, answer: bytes) -> None:
    s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    s.connect(("127.0.0.1", port))
    s.send(b"(init)\0")
    while True:
        msg = s.recv(65536)
        if msg[:1] == b"x":
            return
        if msg[:6] == b"(think":
            s.send(answer)


def floor(seconds: float) -> float:
    """Cycles per second of the bare exchange."""
    srv = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    srv.bind(("127.0.0.1", 0))
    port = srv.getsockname()[1]
    ctx = mp.get_context("fork")
    procs = []
    n = PLAYERS + TRAINERS
    for i in range(n):
        answer = b"(dash 50)\0" if i < PLAYERS else b""
        p = ctx.Process(target=_floor_client, args=(port, answer + b"(done)\0"), daemon=True)
        p.start()
        procs.append(p)
    clients = []
    while len(clients) < n:
        _, addr = srv.recvfrom(64)
        clients.append(addr)
    players, trainers = clients[:PLAYERS], clients[PLAYERS:]
    sb, see, think, sg = b"s" * SENSE_BODY, b"v" * SEE, b"(think)\0", b"g" * SEE_GLOBAL
    cycles = 0
    t0 = time.perf_counter()
    end = t0 + seconds
    while time.perf_counter() < end:
        for a in players:
            srv.sendto(sb, a)
            if cycles & 1:
                srv.sendto(see, a)
            srv.sendto(think, a)
        for a in trainers:
            srv.sendto(sg, a)
            srv.sendto(think, a)
        done = 0
        while done < n:
            msg = srv.recv(65536)
            done += msg.count(b"(done)")
        cycles += 1
    rate = cycles / (time.perf_counter() - t0)
    for a in clients:
        srv.sendto(b"x", a)
    for p in procs:
        p.join(2)
        if p.is_alive():
            p.kill()
    srv.close()
    return rate


def stack(seconds: float, warmup: float) -> tuple[float, dict]:
    """Cycles per second of ``python -m launch`` 3v2 with learning on (from its .kwy)."""
    run_dir = Path(tempfile.mkdtemp(prefix="bench-stack-"))
    port = free_base_port()
    cmd = [sys.executable, "-m", "launch", "--keepers", "3", "--takers", "2", "--field", "20",
           "--port", str(port), "--run-dir", str(run_dir), "--quiet"]
    p = subprocess.Popen(cmd, cwd=ROOT, start_new_session=True, stdout=subprocess.DEVNULL,
                         stderr=subprocess.PIPE, text=True)
    log = KwyLog(run_dir / "keepaway.kwy")
    try:
        deadline = time.monotonic() + 60
        while log.poll() == 0 and log.episodes == 0:
            if p.poll() is not None or time.monotonic() > deadline:
                raise RuntimeError(f"the stack did not start: {p.stderr.read()[-2000:]}")
            time.sleep(0.2)
        time.sleep(warmup)
        log.poll()
        t1, c1, e1 = time.monotonic(), log.ends[-1], log.episodes
        time.sleep(seconds)
        log.poll()
        t2, c2, e2 = time.monotonic(), log.ends[-1], log.episodes
        if p.poll() is not None:
            raise RuntimeError(f"the stack stopped: {p.stderr.read()[-2000:]}")
    finally:
        p.send_signal(signal.SIGINT)
        try:
            p.wait(15)
        except subprocess.TimeoutExpired:
            os.killpg(p.pid, signal.SIGKILL)
    return (c2 - c1) / (t2 - t1), {"episodes": e2 - e1, "run_dir": str(run_dir),
                                    "mean_s": log.mean_seconds(last=e2 - e1 or 1)}


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seconds", type=float, default=20.0, help="measuring time of the stack")
    ap.add_argument("--warmup", type=float, default=5.0)
    ap.add_argument("--floor-seconds", type=float, default=5.0)
    ap.add_argument("--floor-only", action="store_true")
    a = ap.parse_args()
    f = floor(a.floor_seconds)
    print(f"transport floor ({PLAYERS} players + {TRAINERS} trainer, bare UDP, same pattern): "
          f"{f:8.0f} cycles/s")
    if a.floor_only:
        return 0
    try:
        s, info = stack(a.seconds, a.warmup)
    except RuntimeError as e:
        print(f"full stack: FAILED: {e}")
        return 1
    print(f"full run-3v2 stack, learning on:                      {s:8.0f} cycles/s "
          f"({s / 10:.0f}x real time) over {info['episodes']} episodes")
    print(f"ratio to the floor:                                    {s / f:8.1%}   "
          f"(targets: >= 1000 cycles/s, >= 20%)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
