"""Server throughput in synchronous mode against the transport floor, measured in the same run.

1. ``python -m server`` in synchronous keepaway mode (3 keepers, 2 takers: 5 players).  One
   client process drives 5 raw UDP players; each answers every ``(think)`` with one command and
   ``(done)``.  We count simulated cycles per second and record, per cycle, the sizes of the
   datagrams each player received.
2. The floor: a bare Python UDP loop that sends every player datagrams of exactly those sizes,
   then ``(think)``, waits for the 5 ``(done)``s and repeats; nothing else.  Like the server
   (and rcssserver) it gives each client its own socket and waits on them with epoll, which is
   what the protocol asks of any server.  The same client process code talks to it.  It
   sleeps in epoll for the (done)s, as the server does.

A short server game first records the sizes.  Then the server and the floor run side by
side and one client process drives them in turn, in slices of a second (the machine is shared,
and its load drifts by 10-20 % within seconds): each server slice is paired with the floor
slice that follows it, and the ratio reported is the median of the slices' ratios.  Prints the
medians of cycles/s, the ratios (target >= 50% of the floor), the CPU per cycle, the server's
peak RSS, and the CPU per cycle of the server's Python work alone (the same game stepped in
this process without sockets).
Run: ``.venv/bin/python bench/bench_server.py [--seconds S] [--slices N]`` (~45 s by default).
"""

from __future__ import annotations

import argparse
import json
import os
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

HOST = "127.0.0.1"
N_PLAYERS = 5


def _free_port() -> int:
    s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    s.bind((HOST, 0))
    p = s.getsockname()[1]
    s.close()
    return p


# ------------------------------------------------------------------ the client process


class Players:
    """5 raw UDP players joined to one target (the server or a floor); while driven, each
    answers every (think) with (dash 50) and (done).  Players left undriven read nothing, so
    their target's game waits for their (done)s: one client process can take several targets
    in turn."""

    def __init__(self, port: int) -> None:
        self.sel = selectors.DefaultSelector()
        self.socks: list[socket.socket] = []
        for i in range(N_PLAYERS):
            s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
            s.bind((HOST, 0))
            s.setblocking(False)
            team = "keepers" if i < 3 else "takers"
            s.sendto(b"(init %s (version 15))\0" % team.encode(), (HOST, port))
            self.sel.register(s, selectors.EVENT_READ, i)
            self.socks.append(s)
        self.peers: list = [None] * N_PLAYERS
        self.sizes: list[list[int]] = [[] for _ in range(N_PLAYERS)]
        self.patterns: list[list[list[int]]] = [[] for _ in range(N_PLAYERS)]
        """Per player, per cycle: the sizes of its datagrams, the (think) last (while
        ``recording``, at most 300 cycles)."""
        self.recording = False
        self.thinks = 0

    def drive(self, seconds: float) -> tuple[int, float]:
        """Play for ``seconds``: (cycles played, seconds elapsed).  A target that is gone
        only makes it wait out the time."""
        cmd = b"(dash 50)\0"
        done = b"(done)\0"
        clock = time.monotonic
        t0 = clock()
        end = t0 + seconds
        n0 = self.thinks
        peers, sizes, patterns = self.peers, self.sizes, self.patterns
        while True:
            left = end - clock()
            if left <= 0.0:
                break
            for key, _ev in self.sel.select(timeout=left):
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
                            self.thinks += 1
                        if self.recording and len(patterns[i]) < 300:
                            patterns[i].append(sizes[i] + [len(data)])
                        sizes[i] = []
                    else:
                        sizes[i].append(len(data))
        return self.thinks - n0, clock() - t0

    def close(self) -> None:
        for s in self.socks:
            s.close()


def run_clients(port: int, seconds: float, warmup: float) -> list:
    """One target for ``warmup`` + ``seconds``: the datagram sizes of the second part
    (``Players.patterns``)."""
    players = Players(port)
    players.drive(warmup)
    players.recording = True
    players.drive(seconds)
    players.close()
    return players.patterns


def run_interleaved(ports: list[int], slices: int, seconds: float, settle: float) -> dict:
    """Several targets in turn, ``slices`` times each: ``settle`` seconds unmeasured (the
    target's caches recover from its pause), then ``seconds`` measured.
    Slices of a second put every target under the same machine load: the load drifts by
    10-20 % within seconds, which separate rounds of a few seconds each do not cancel."""
    groups = [Players(port) for port in ports]
    for g in groups:
        g.drive(1.0)  # join and warm up
    rates: list[list[float]] = [[] for _ in ports]
    for _ in range(slices):
        for g, rate in zip(groups, rates):
            g.drive(settle)
            cycles, elapsed = g.drive(seconds)
            rate.append(cycles / elapsed)
    for g in groups:
        g.close()
    return {"rates": rates, "total_cycles": [g.thinks for g in groups]}


# ------------------------------------------------------------------ the floor


def run_floor(port: int, patterns_file: str) -> None:
    """A bare UDP loop: per cycle, datagrams of the recorded sizes to each player, (think),
    then wait for every (done) in epoll.  No parsing beyond spotting '(done'.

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
        _floor_loop(socks, blobs, ep, index, think)
    except ConnectionRefusedError:  # the clients are gone: the round is over
        return


def _floor_loop(socks: list, blobs: list, ep, index: dict, think: bytes) -> None:
    """Per cycle: each player's datagrams and (think), then wait for every (done)."""
    k = 0
    while True:
        for i, s in enumerate(socks):
            pat = blobs[i]
            for b in pat[k % len(pat)] if pat else ():
                s.send(b)
            s.send(think)
        k += 1
        waiting = set(range(N_PLAYERS))
        while waiting:
            for fd, _ev in ep.poll():
                s = socks[index[fd]]
                while True:
                    try:
                        data = s.recv(65536)
                    except BlockingIOError:
                        break
                    if b"(done" in data:
                        waiting.discard(index[fd])


# ------------------------------------------------------------------ the server's own work


def python_work(cycles: int = 4000) -> float:
    """CPU microseconds per cycle of the server's Python work alone: the same 3v2 synchronous
    game stepped in this process, every datagram sent into a sink (no sockets, no event loop)."""
    sys.path.insert(0, str(ROOT))
    from protocol.params import PlayerParam, ServerParam
    from server import roster
    from server.clients import Client, Kind
    from server.core import Core, make_world

    sp = ServerParam()
    for k, v in dict(synch_mode=True, keepaway=True, keepaway_start=0, keepaway_logging=False,
                     game_logging=False, text_logging=False, half_time=-1).items():
        sp.set(k, v)
    core = Core(make_world(sp, PlayerParam(), 1), synch=True)
    for i in range(N_PLAYERS):
        p = roster.add_player(core.world, "keepers" if i < 3 else "takers", 15.0, False)
        c = Client(Kind.PLAYER, p, (HOST, 9), 15.0)
        c.send = len
        core.add(c)

    def run(n: int) -> None:
        for _ in range(n):
            for c in core.clients.active:
                c.pending = [b"(dash 50)\0", b"(done)\0"]
            if core.synch_cycle() is not None:
                core.send_think()
            core.start_think()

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


def _client_process(*args: str, timeout: float):
    out = subprocess.run([sys.executable, __file__, *args], capture_output=True, text=True,
                         timeout=timeout)
    return json.loads(out.stdout)


def _kill(proc: subprocess.Popen) -> None:
    if proc.poll() is None:
        os.killpg(proc.pid, signal.SIGKILL)
    proc.wait()


def _start_server(env: dict, think_timeout: float) -> tuple[subprocess.Popen, int]:
    port, cport, oport = _free_port(), _free_port(), _free_port()
    server = subprocess.Popen(
        [sys.executable, "-m", "server", f"server::port={port}", f"server::coach_port={cport}",
         f"server::olcoach_port={oport}", "server::synch_mode=true", "server::keepaway=true",
         "server::keepaway_start=0", "server::keepaway_logging=false",
         "server::game_logging=false", "server::text_logging=false", "server::half_time=-1",
         "server::use_offside=false", "--seed", "1", "--think-timeout", f"{think_timeout:g}"],
        cwd=ROOT, env=env, stdout=subprocess.PIPE, stderr=subprocess.DEVNULL,
        start_new_session=True)
    for line in server.stdout:
        if b"ready" in line:
            break
    return server, port


def _start_floor(env: dict, pfile: Path) -> tuple[subprocess.Popen, int]:
    port = _free_port()
    floor = subprocess.Popen([sys.executable, __file__, "--floor", str(port), str(pfile)],
                             env=env, stdout=subprocess.PIPE, start_new_session=True)
    floor.stdout.readline()  # "ready": bound (a client's init sent earlier would be lost)
    return floor, port


def _record_sizes(env: dict, seconds: float) -> list:
    """A short server game: the sizes of the datagrams each player gets, cycle by cycle."""
    server, port = _start_server(env, 1.25)
    try:
        return _client_process("--client", str(port), str(seconds), "1.0", timeout=seconds + 60)
    finally:
        _kill(server)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--seconds", type=float, default=1.0, help="measured time of each slice")
    ap.add_argument("--slices", type=int, default=10, help="slices of each target, in turn")
    ap.add_argument("--client", nargs=3)
    ap.add_argument("--interleave", nargs="+")
    ap.add_argument("--floor", nargs=2)
    a = ap.parse_args()
    if a.client:
        print(json.dumps(run_clients(int(a.client[0]), float(a.client[1]), float(a.client[2]))))
        return
    if a.interleave:
        slices, seconds, settle, *ports = a.interleave
        print(json.dumps(run_interleaved([int(p) for p in ports], int(slices), float(seconds),
                                         float(settle))))
        return
    if a.floor:
        run_floor(int(a.floor[0]), a.floor[1])
        return
    # SIGTERM (a test's timeout) ends the run through the finally below: no process left
    signal.signal(signal.SIGTERM, lambda *_: sys.exit("bench_server: terminated"))
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    pfile = Path(f"/tmp/bench_server_patterns_{os.getpid()}.json")
    settle = 0.2
    procs: list[subprocess.Popen] = []
    try:
        patterns = _record_sizes(env, 2.0)
        pfile.write_text(json.dumps(patterns))
        sizes = [sum(c[:-1]) for p in patterns for c in p]
        # the server waits out the others' slices instead of counting missed cycles
        pause = (a.seconds + settle) * 3
        server, sport = _start_server(env, 10.0 * pause + 10.0)
        procs.append(server)
        floor, fport = _start_floor(env, pfile)
        procs.append(floor)
        cpu0 = [_cpu_s(p.pid) for p in procs]
        res = _client_process("--interleave", str(a.slices), str(a.seconds), str(settle),
                              str(sport), str(fport),
                              timeout=a.slices * pause + 120)
        cpu = [(_cpu_s(p.pid) - c0) / max(1, n)
               for p, c0, n in zip(procs, cpu0, res["total_cycles"])]
        rss = _rss_kb(server.pid)
    finally:
        pfile.unlink(missing_ok=True)
        for p in procs:
            _kill(p)
    srv, flo = res["rates"]
    pairs = [100.0 * x / y for x, y in zip(srv, flo)]
    print(f"bench_server: synchronous mode, 5 players (3v2 keepaway), each (think) answered with "
          f"one command + (done); server and floor in turn, {a.slices} slices of "
          f"{a.seconds:g} s each")
    print(f"  server:          {statistics.median(srv):8.1f} cycles/s  (median of slices)")
    print(f"  transport floor: {statistics.median(flo):8.1f} cycles/s  (bare Python UDP, same "
          f"message sizes: {sum(sizes) / max(1, len(sizes)):.0f} bytes/player/cycle + think; "
          f"sleeps in epoll for the (done)s)")
    print(f"  ratio:           {statistics.median(pairs):8.1f} %  (target >= 50 %; median of the "
          f"slices' ratios: {', '.join(f'{r:.1f}' for r in sorted(pairs))})")
    print(f"  CPU per cycle:   server {cpu[0] * 1e6:.0f} us, floor {cpu[1] * 1e6:.0f} us  (less "
          f"sensitive to machine load than cycles/s)")
    print(f"  server peak RSS: {rss / 1024:8.1f} MB  (target <= 80 MB)")
    print(f"  server Python work alone: {python_work():.0f} us CPU per cycle  (same game in "
          f"process, no sockets; the rest of the server's CPU is uvloop and the kernel)")


if __name__ == "__main__":
    main()
