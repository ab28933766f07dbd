"""Server throughput in synchronous mode against the transport floor, measured in the same run.

1. ``python -m server`` in synchronous keepaway mode (3 keepers, 2 takers: 5 players).  One
   client process drives 5 raw UDP players; each answers every ``(think)`` with one command and
   ``(done)``.  We count simulated cycles per second and record, per cycle, the sizes of the
   datagrams each player received.
2. The floor: a bare Python UDP loop that sends every player datagrams of exactly those sizes,
   then ``(think)``, waits for the 5 ``(done)``s and repeats; nothing else.  Like the server
   (and rcssserver) it gives each client its own socket and waits on them with epoll, which is
   what the protocol asks of any server.  The same client process code talks to it.  It
   sleeps in epoll for the (done)s, as issue 3 defines it.
3. The busy floor: the same loop waiting as the server waits, by the server's own busy-wait
   policy (server.busywait), so that what the server gains by polling is not mistaken for
   less work of its own: polling helps a bare loop far more than it helps the server.

Server and floors are measured in alternating rounds (the machine is shared, so load drifts);
prints the medians of cycles/s, the ratios (target >= 50% of the floor), the CPU per cycle, the
server's peak RSS, and the CPU per cycle of the server's Python work alone (the same game
stepped in this process without sockets).
Run: ``.venv/bin/python bench/bench_server.py [--seconds S] [--rounds N]`` (< 60 s by default).
"""

from __future__ import annotations

import argparse
import json
import os
import re
import select
import selectors
import signal
import socket
import statistics
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from server.busywait import BUDGET_US, BusyWait  # noqa: E402
HOST = "127.0.0.1"
N_PLAYERS = 5


def _free_port() -> int:
    s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    s.bind((HOST, 0))
    p = s.getsockname()[1]
    s.close()
    return p


# ------------------------------------------------------------------ the client process


def run_clients(port: int, seconds: float, warmup: float) -> dict:
    """5 players: join, then answer each (think) with (dash 50) and (done)."""
    sel = selectors.DefaultSelector()
    socks = []
    for i in range(N_PLAYERS):
        s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        s.bind((HOST, 0))
        s.setblocking(False)
        team = "keepers" if i < 3 else "takers"
        s.sendto(b"(init %s (version 15))\0" % team.encode(), (HOST, port))
        sel.register(s, selectors.EVENT_READ, i)
        socks.append(s)
    peers: list = [None] * N_PLAYERS
    sizes: list[list[int]] = [[] for _ in range(N_PLAYERS)]
    patterns: list[list[list[int]]] = [[] for _ in range(N_PLAYERS)]
    thinks = 0
    t_start = time.monotonic()
    t_measure = None
    measured = 0
    cmd = b"(dash 50)\0"
    done = b"(done)\0"
    while True:
        now = time.monotonic()
        if t_measure is None and now - t_start > warmup:
            t_measure = now
            measured = thinks
        if t_measure is not None and now - t_measure > seconds:
            break
        if now - t_start > warmup + seconds + 30:
            break
        for key, _ev in sel.select(timeout=1.0):
            s = key.fileobj
            i = key.data
            while True:
                try:
                    data, addr = s.recvfrom(65536)
                except BlockingIOError:
                    break
                if peers[i] is None:
                    peers[i] = addr
                if data.startswith(b"(think)"):
                    s.sendto(cmd, peers[i])
                    s.sendto(done, peers[i])
                    if i == 0:
                        thinks += 1
                    if t_measure is not None and len(patterns[i]) < 300:
                        patterns[i].append(sizes[i] + [len(data)])
                    sizes[i] = []
                else:
                    sizes[i].append(len(data))
    elapsed = time.monotonic() - (t_measure or t_start)
    for s in socks:
        s.close()
    return {"cycles": thinks - measured, "seconds": elapsed, "patterns": patterns,
            "total_cycles": thinks}


# ------------------------------------------------------------------ the floor


def run_floor(port: int, patterns_file: str, busy_us: float) -> None:
    """A bare UDP loop: per cycle, datagrams of the recorded sizes to each player, (think),
    then wait for every (done).  No parsing beyond spotting '(done'.  With ``busy_us`` > 0 it
    waits as the server does, by the server's own policy (server.busywait): polling for up to
    that long while recent answers came fast, else sleeping in epoll.

    Each client gets its own socket, which sends its datagrams and reads its answers, and the
    loop waits on all of them with epoll: that is the protocol's pattern (rcssserver answers
    from a per-client port), so the floor pays what any server of this protocol must."""
    patterns = json.loads(Path(patterns_file).read_text())
    wellknown = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    wellknown.bind((HOST, port))
    print("ready", flush=True)
    socks: list[socket.socket] = []
    peers: list = []
    while len(peers) < N_PLAYERS:
        data, addr = wellknown.recvfrom(65536)
        if addr not in peers:
            s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
            s.bind((HOST, 0))
            s.connect(addr)
            s.setblocking(False)
            s.send(b"(init l %d before_kick_off)\0" % (len(peers) + 1))
            peers.append(addr)
            socks.append(s)
    blobs = [[[b"x" * (n - 1) + b"\0" for n in cyc[:-1]] for cyc in pat] for pat in patterns]
    think = b"(think)\0"
    ep = select.epoll()
    for i, s in enumerate(socks):
        ep.register(s.fileno(), select.EPOLLIN)
    index = {s.fileno(): i for i, s in enumerate(socks)}
    try:
        _floor_loop(socks, blobs, ep, index, think, BusyWait(busy_us))
    except ConnectionRefusedError:  # the clients are gone: the round is over
        return


def _floor_loop(socks: list, blobs: list, ep, index: dict, think: bytes, policy) -> None:
    """Per cycle: each player's datagrams and (think), then wait for every (done)."""
    k = 0
    clock = time.perf_counter
    while True:
        for i, s in enumerate(socks):
            pat = blobs[i]
            for b in pat[k % len(pat)] if pat else ():
                s.send(b)
            s.send(think)
        k += 1
        waiting = set(range(N_PLAYERS))
        t0 = clock()
        spin_end = t0 + policy.budget if policy.wanted() else t0
        while waiting:
            for fd, _ev in ep.poll(0 if clock() < spin_end else -1):
                s = socks[index[fd]]
                while True:
                    try:
                        data = s.recv(65536)
                    except BlockingIOError:
                        break
                    if b"(done" in data:
                        waiting.discard(index[fd])
        policy.record(clock() - t0)


# ------------------------------------------------------------------ the server's own work


def python_work(cycles: int = 4000) -> float:
    """CPU microseconds per cycle of the server's Python work alone: the same 3v2 synchronous
    game stepped in this process, every datagram sent into a sink (no sockets, no event loop)."""
    sys.path.insert(0, str(ROOT))
    from protocol.params import PlayerParam, ServerParam
    from server import roster
    from server.app import Server
    from server.network import Session

    sp = ServerParam()
    for k, v in dict(synch_mode=True, keepaway=True, keepaway_start=0, keepaway_logging=False,
                     game_logging=False, text_logging=False, half_time=-1).items():
        sp.set(k, v)
    srv = Server(sp, PlayerParam(), seed=1)

    class _Loop:  # the timers synch_cycle asks for are not needed here
        def call_later(self, *_a): return None
        def call_at(self, *_a): return None
        def time(self): return 0.0

    srv.loop = _Loop()
    for i in range(N_PLAYERS):
        p = roster.add_player(srv.world, "keepers" if i < 3 else "takers", 15.0, False)
        s = Session("player", p, (HOST, 9), 15.0, srv._on_session, srv._on_session_error)
        s.send = len
        srv.player_sessions[p.index] = s
    srv._rebuild_active()

    def run(n: int) -> None:
        for _ in range(n):
            for s in srv.active:
                s.pending = [b"(dash 50)\0", b"(done)\0"]
            srv.synch_cycle()

    run(300)
    best = float("inf")
    for _ in range(3):
        t0 = time.thread_time()
        run(cycles // 3)
        best = min(best, (time.thread_time() - t0) / (cycles // 3) * 1e6)
    return best


# ------------------------------------------------------------------ driver


def _cpu_s(pid: int) -> float:
    """User + system CPU seconds of a process so far."""
    fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


def _rss_kb(pid: int) -> int:
    try:
        for line in Path(f"/proc/{pid}/status").read_text().splitlines():
            if line.startswith("VmHWM:"):
                return int(line.split()[1])
    except OSError:
        pass
    return -1


def _clients(port: int, seconds: float, warmup: float) -> dict:
    out = subprocess.run([sys.executable, __file__, "--client", str(port), str(seconds),
                          str(warmup)], capture_output=True, text=True, timeout=seconds + warmup + 60)
    return json.loads(out.stdout)


def _kill(proc: subprocess.Popen) -> None:
    if proc.poll() is None:
        os.killpg(proc.pid, signal.SIGKILL)
    proc.wait()


def _server_round(env: dict, seconds: float) -> tuple[dict, int]:
    port, cport, oport = _free_port(), _free_port(), _free_port()
    server = subprocess.Popen(
        [sys.executable, "-m", "server", f"server::port={port}", f"server::coach_port={cport}",
         f"server::olcoach_port={oport}", "server::synch_mode=true", "server::keepaway=true",
         "server::keepaway_start=0", "server::keepaway_logging=false",
         "server::game_logging=false", "server::text_logging=false", "server::half_time=-1",
         "server::use_offside=false", "--seed", "1"],
        cwd=ROOT, env=env, stdout=subprocess.PIPE, stderr=subprocess.DEVNULL,
        start_new_session=True)
    try:
        for line in server.stdout:
            if b"ready" in line:
                break
        cpu0 = _cpu_s(server.pid)
        res = _clients(port, seconds, 1.5)
        res["cpu_per_cycle"] = (_cpu_s(server.pid) - cpu0) / max(1, res["total_cycles"])
        rss = _rss_kb(server.pid)
        os.killpg(server.pid, signal.SIGTERM)  # it prints how many cycles ended in a busy wait
        out = server.communicate(timeout=10)[0].decode("latin-1")
        m = re.search(r"stopped after (\d+) steps; (\d+) cycles ended in a busy wait", out)
        res["busy_share"] = int(m.group(2)) / max(1, int(m.group(1))) if m else float("nan")
        return res, rss
    finally:
        _kill(server)


def _floor_round(env: dict, seconds: float, pfile: Path, busy_us: float) -> dict:
    fport = _free_port()
    floor = subprocess.Popen([sys.executable, __file__, "--floor", str(fport), str(pfile),
                              str(busy_us)],
                             env=env, stdout=subprocess.PIPE, start_new_session=True)
    try:
        floor.stdout.readline()  # "ready": bound (a client's init sent earlier would be lost)
        cpu0 = _cpu_s(floor.pid)
        res = _clients(fport, seconds, 1.0)
        res["cpu_per_cycle"] = (_cpu_s(floor.pid) - cpu0) / max(1, res["total_cycles"])
        return res
    finally:
        _kill(floor)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--seconds", type=float, default=4.0, help="measurement per round")
    ap.add_argument("--rounds", type=int, default=3, help="alternating server/floor rounds")
    ap.add_argument("--client", nargs=3)
    ap.add_argument("--floor", nargs=3)
    a = ap.parse_args()
    if a.client:
        print(json.dumps(run_clients(int(a.client[0]), float(a.client[1]), float(a.client[2]))))
        return
    if a.floor:
        run_floor(int(a.floor[0]), a.floor[1], float(a.floor[2]))
        return
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    pfile = Path(f"/tmp/bench_server_patterns_{os.getpid()}.json")
    srv, srv_cpu, busy, rss = [], [], [], 0
    floors: dict[float, tuple[list[float], list[float]]] = {0.0: ([], []), BUDGET_US: ([], [])}
    sizes: list[int] = []
    try:
        for k in range(a.rounds):
            res, r = _server_round(env, a.seconds)
            rss = max(rss, r)
            srv.append(res["cycles"] / res["seconds"])
            srv_cpu.append(res["cpu_per_cycle"])
            busy.append(res["busy_share"])
            if k == 0:
                pfile.write_text(json.dumps(res["patterns"]))
                sizes = [sum(c[:-1]) for p in res["patterns"] for c in p]
            for budget, (rates, cpus) in floors.items():
                fres = _floor_round(env, a.seconds, pfile, budget)
                rates.append(fres["cycles"] / fres["seconds"])
                cpus.append(fres["cpu_per_cycle"])
    finally:
        pfile.unlink(missing_ok=True)
    s_med = statistics.median(srv)
    (flo, flo_cpu), (bflo, _bcpu) = floors[0.0], floors[BUDGET_US]
    f_med, b_med = statistics.median(flo), statistics.median(bflo)
    print("bench_server: synchronous mode, 5 players (3v2 keepaway), each (think) answered with "
          "one command + (done); server and floors measured in alternating rounds")
    print(f"  server:          {s_med:8.1f} cycles/s  median of {', '.join(f'{x:.0f}' for x in srv)}"
          f"; {100.0 * statistics.median(busy):.0f} % of its cycles ended in a busy wait "
          f"(server/busywait.py)")
    print(f"  transport floor: {f_med:8.1f} cycles/s  median of {', '.join(f'{x:.0f}' for x in flo)}"
          f"  (bare Python UDP, same message sizes: {sum(sizes) / max(1, len(sizes)):.0f} "
          f"bytes/player/cycle + think; sleeps in epoll for the (done)s)")
    print(f"  ratio:           {100.0 * s_med / f_med:8.1f} %  (target >= 50 %)")
    print(f"  busy floor:      {b_med:8.1f} cycles/s  median of {', '.join(f'{x:.0f}' for x in bflo)}"
          f"  (the same floor waiting by the server's busy-wait policy): ratio "
          f"{100.0 * s_med / b_med:.1f} %")
    sc, fc = statistics.median(srv_cpu) * 1e6, statistics.median(flo_cpu) * 1e6
    print(f"  CPU per cycle:   server {sc:.0f} us, floor {fc:.0f} us  (medians; less sensitive to "
          f"machine load than cycles/s)")
    print(f"  best CPU/cycle:  server {min(srv_cpu) * 1e6:.0f} us, floor {min(flo_cpu) * 1e6:.0f} us"
          f"  (the least disturbed round)")
    print(f"  server peak RSS: {rss / 1024:8.1f} MB  (target <= 80 MB)")
    print(f"  server Python work alone: {python_work():.0f} us CPU per cycle  (same game in "
          f"process, no sockets; the rest of the server's CPU is uvloop and the kernel)")


if __name__ == "__main__":
    main()
