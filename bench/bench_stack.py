"""Cycles per second of the whole run-3v2 stack (learning on), next to the transport floor.

The floor is measured in the same run: one echo "server" process and the same number of client
processes as the stack (5 players and the coach/trainer), exchanging datagrams of the stack's
sizes in the stack's synchronous pattern and doing nothing else.  Sizes and pattern are those of
a 3v2 run at protocol 15, measured on the stack itself:

* each client has its own server socket (rcssserver answers from a per-client port, and the
  server waits on all of them with epoll, as the real one's event loop does);
* per cycle the server sends every player its sense_body (352 B), then a see (~450 B) in two
  cycles of three (the 150 ms normal view), then the trainer its see_global (~393 B), then every
  client (think);
* every player answers one datagram of commands and (done) (~32 B), the trainer (done); the next
  cycle starts when the last (done) is in.

It also reads each process's CPU time from /proc over the measured window: microseconds per
cycle per process, which the machine's load inflates much less than the cycle rate.

    .venv/bin/python bench/bench_stack.py [--seconds 20] [--launch-arg=--rules=rcssserver19]

A/B against another tree: run each tree's copy in turn, several rounds in one sitting, and
compare the medians (one run swings by several per cent with the machine's state).
"""

from __future__ import annotations

import argparse
import json
import multiprocessing as mp
import os
import select
import shutil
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

SENSE_BODY, SEE, SEE_GLOBAL = 352, 450, 393
ANSWER = b"(dash 95.5)(turn_neck 32)(done)\0"
"""Bytes (with the NUL) of a 3v2 run's messages, means measured on the stack (protocol 15);
a player's answer is 32 bytes, as its commands and (done) are on average."""
PLAYERS, TRAINERS = 5, 1
SEE_CYCLES = 3, 2
"""A see in 2 cycles of every 3 (150 ms view period, 100 ms cycles)."""

_CLK = os.sysconf("SC_CLK_TCK")


def _floor_client(port: int, answer: bytes) -> None:
    s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    s.sendto(b"(init)\0", ("127.0.0.1", port))
    _, peer = s.recvfrom(64)  # the reply comes from this client's own server socket
    while True:
        msg, _ = s.recvfrom(65536)
        if msg[:1] == b"x":
            return
        if msg[:6] == b"(think":
            s.sendto(answer, peer)


def floor(seconds: float) -> tuple[float, float, float]:
    """(cycles per second, server CPU us per cycle, CPU us per cycle of one client) of the
    bare exchange."""
    lsock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    lsock.bind(("127.0.0.1", 0))
    port = lsock.getsockname()[1]
    ctx = mp.get_context("fork")
    procs = []
    n = PLAYERS + TRAINERS
    t_start = os.times()
    for i in range(n):
        answer = ANSWER if i < PLAYERS else b"(done)\0"
        p = ctx.Process(target=_floor_client, args=(port, answer), daemon=True)
        p.start()
        procs.append(p)
    socks = []
    while len(socks) < n:
        _, addr = lsock.recvfrom(64)
        s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        s.bind(("127.0.0.1", 0))
        s.connect(addr)
        s.send(b"(init ok)\0")
        socks.append(s)
    ep = select.epoll()
    by_fd = {}
    for s in socks:
        s.setblocking(False)
        ep.register(s.fileno(), select.EPOLLIN)
        by_fd[s.fileno()] = s
    players, trainers = socks[:PLAYERS], socks[PLAYERS:]
    sb, see, sg, think = (b"s" * SENSE_BODY, b"v" * SEE, b"g" * SEE_GLOBAL, b"(think)\0")
    period, with_see = SEE_CYCLES
    cycles = 0
    t0 = time.perf_counter()
    c0 = os.times()
    end = t0 + seconds
    while time.perf_counter() < end:
        for s in players:
            s.send(sb)
        if cycles % period < with_see:
            for s in players:
                s.send(see)
        for s in trainers:
            s.send(sg)
        for s in socks:
            s.send(think)
        done = 0
        while done < n:
            for fd, _ in ep.poll():
                try:
                    while True:
                        done += by_fd[fd].recv(65536).count(b"(done)")
                except BlockingIOError:
                    pass
        cycles += 1
    rate = cycles / (time.perf_counter() - t0)
    c1 = os.times()
    for s in socks:
        s.send(b"x")
    for p in procs:
        p.join(2)
        if p.is_alive():
            p.kill()
    t_end = os.times()
    for s in socks:
        s.close()
    lsock.close()
    ep.close()
    server_us = 1e6 * (c1.user + c1.system - c0.user - c0.system) / cycles
    # the clients' time includes their start and stop, a few ms against seconds of exchange
    clients_us = 1e6 * (t_end.children_user + t_end.children_system
                        - t_start.children_user - t_start.children_system) / cycles / n
    return rate, server_us, clients_us


def _cpu(pid: int) -> float:
    """User + system CPU seconds of a process so far (0 if it is gone)."""
    try:
        with open(f"/proc/{pid}/stat") as f:
            fields = f.read().rsplit(")", 1)[1].split()
    except OSError:
        return 0.0
    return (int(fields[11]) + int(fields[12])) / _CLK


def stack(seconds: float, warmup: float, extra: list[str] = ()) -> tuple[float, dict]:
    """Cycles per second of ``python -m launch`` 3v2 with learning on (from its .kwy), and
    the CPU microseconds per cycle of each of its processes; ``extra``: more launcher options."""
    run_dir = Path(tempfile.mkdtemp(prefix="bench-stack-"))
    port = free_base_port()
    cmd = [sys.executable, "-m", "launch", "--keepers", "3", "--takers", "2", "--field", "20",
           "--port", str(port), "--run-dir", str(run_dir), "--quiet", *extra]
    p = subprocess.Popen(cmd, cwd=ROOT, start_new_session=True, stdout=subprocess.DEVNULL,
                         stderr=subprocess.PIPE, text=True)
    log = KwyLog(run_dir / "keepaway.kwy")
    try:
        deadline = time.monotonic() + 60
        while log.poll() == 0 and log.episodes == 0:
            if p.poll() is not None:
                raise RuntimeError(f"the stack stopped before its first episode (logs in "
                                   f"{run_dir}): {p.stderr.read()[-2000:]}")
            if time.monotonic() > deadline:  # (its stderr is not read: it is still open)
                raise RuntimeError(f"no episode within 60 s (logs in {run_dir})")
            time.sleep(0.2)
        time.sleep(warmup)
        pids = json.loads((run_dir / "pids.json").read_text())["children"]
        log.poll()
        t1, c1, e1 = time.monotonic(), log.ends[-1], log.episodes
        cpu1 = {name: _cpu(pid) for name, pid in pids.items()}
        time.sleep(seconds)
        log.poll()
        t2, c2, e2 = time.monotonic(), log.ends[-1], log.episodes
        cpu2 = {name: _cpu(pid) for name, pid in pids.items()}
        if p.poll() is not None:
            raise RuntimeError(f"the stack stopped (logs in {run_dir}): "
                               f"{p.stderr.read()[-2000:]}")
    finally:
        p.send_signal(signal.SIGINT)
        try:
            p.wait(15)
        except subprocess.TimeoutExpired:
            os.killpg(p.pid, signal.SIGKILL)
    cycles = max(c2 - c1, 1)
    cpu = {name: 1e6 * (cpu2[name] - cpu1[name]) / cycles for name in pids}
    shutil.rmtree(run_dir, ignore_errors=True)  # kept only when the run failed, for its logs
    return (c2 - c1) / (t2 - t1), {"episodes": e2 - e1, "cpu": cpu}


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seconds", type=float, default=20.0, help="measuring time of the stack")
    ap.add_argument("--warmup", type=float, default=5.0)
    ap.add_argument("--floor-seconds", type=float, default=5.0)
    ap.add_argument("--floor-only", action="store_true")
    ap.add_argument("--launch-arg", action="append", default=[], metavar="ARG",
                    help="an option for the stack's launcher, e.g. --launch-arg=--rules=rcssserver19 "
                         "(to compare with a tree that plays rcssserver 19's rules)")
    a = ap.parse_args()
    # SIGTERM (a test's timeout) ends the run through stack()'s finally: the stack is stopped
    signal.signal(signal.SIGTERM, lambda *_: sys.exit("bench_stack: terminated"))
    print(f"load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} CPUs")
    f, f_server, f_client = floor(a.floor_seconds)
    print(f"transport floor ({PLAYERS} players + {TRAINERS} trainer, bare UDP, same sizes and "
          f"pattern): {f:8.0f} cycles/s")
    print(f"  CPU per cycle: echo server {f_server:5.0f} us, each client {f_client:5.0f} us")
    if a.floor_only:
        return 0
    try:
        s, info = stack(a.seconds, a.warmup, a.launch_arg)
    except RuntimeError as e:
        print(f"full stack: FAILED: {e}")
        return 1
    print(f"full run-3v2 stack, learning on:                      {s:8.0f} cycles/s "
          f"({s / 10:.0f}x real time) over {info['episodes']} episodes")
    print(f"ratio to the floor:                                    {s / f:8.1%}")
    cpu = info["cpu"]
    print("  CPU per cycle: " + ", ".join(f"{k} {v:.0f} us" for k, v in cpu.items())
          + f"; all {sum(cpu.values()):.0f} us")
    print(f"load average {os.getloadavg()[0]:.1f} at the end")
    return 0


if __name__ == "__main__":
    sys.exit(main())
