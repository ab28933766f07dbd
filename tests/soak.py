"""Soak: a multiprocess 3v2 learning run under faults and hostile input, with checks.

    python -m tests.soak --duration 1800      (make soak DURATION=1800)

It runs ``python -m launch`` (synchronous mode, learning keepers) and, while it plays:
  * injects faults: kill -9 of a keeper, a taker and the coach (each must be restarted by the
    launcher and the game go on), SIGSTOP of a player for 3 s (the synchronous timeout keeps the
    game going; the player catches up after SIGCONT), kill -9 of a keeper while it writes its
    weights (the previous file must survive);
  * sends hostile datagrams (hypothesis-generated, mutated real messages from the conformance
    captures, random bytes, out-of-range commands, 65 KB datagrams) to the server's three ports,
    to the server's per-client ports and to every client's own port, from stranger sockets; and
    out-of-range commands from a short-lived registered player and online coach;
  * samples the server's RSS, the simulated cycles and every weights file (each must load).
At the end it checks: no process exit other than the injected ones; .kwy episode numbers
contiguous and durations consistent with the cycle counts; server RSS growth <= 10% after
warm-up; cycles per second not decaying (figures with the load average) nor the stack's CPU time
per cycle growing; every weights read succeeded; restarted players back with their own uniform
numbers; and writes ``soak-summary.json`` in the run directory (also printed). Exit status 0 when all checks pass.
"""

from __future__ import annotations

import argparse
import json
import os
import random
import re
import signal
import socket
import subprocess
import sys
import threading
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from tests.shared import CONFORMANCE  # noqa: E402

from launch.kwy import KwyLog, read_kwy  # noqa: E402
from launch.ports import free_base_port  # noqa: E402

_REGISTERING = re.compile(rb"\s*\(\s*(init|reconnect|dispinit)")
EXPECTED_ANSWERS = {
    "P: error unknown_command",               # a stranger's non-init datagram on the player port
    "P+1: error already_have_offline_coach",  # anything from a stranger while the coach is connected
    "P+1: error illegal_command_form",        # a non-init datagram while no coach is (the coach kill)
    "P+2: error illegal_command_form",        # a non-init datagram on the online-coach port
}
"""What rcssserver 19 answers strangers (conformance/bad_input_*.txt); nothing else may come back,
and nothing at all from a per-client port (those sockets only talk to their own client)."""
_REPLY_KIND = re.compile(rb"\((\w+)(?: ([\w-]+))?")
_CONNECTED = re.compile(r"connected as ([lr]) (\d+) ")
"""The line a player client logs when the server accepts its init (player.client)."""


# --------------------------------------------------------------------------- processes
def rss_kb(pid: int) -> int | None:
    try:
        for line in Path(f"/proc/{pid}/status").read_text().splitlines():
            if line.startswith("VmRSS:"):
                return int(line.split()[1])
    except OSError:
        return None
    return None


_TICK = os.sysconf("SC_CLK_TCK")


def cpu_s(pid: int) -> float | None:
    """User + system CPU seconds a process has used so far."""
    try:
        f = Path(f"/proc/{pid}/stat").read_text().rsplit(") ", 1)[1].split()
        return (int(f[11]) + int(f[12])) / _TICK
    except (OSError, IndexError, ValueError):
        return None


def udp_ports(pid: int) -> list[int]:
    """Local UDP ports of a process."""
    return [port for _addr, port in udp_sockets(pid)]


def udp_sockets(pid: int) -> list[tuple[str, int]]:
    """(local IPv4 address, port) of each UDP socket of a process, from /proc."""
    inodes = set()
    try:
        for fd in os.listdir(f"/proc/{pid}/fd"):
            try:
                link = os.readlink(f"/proc/{pid}/fd/{fd}")
            except OSError:
                continue
            if link.startswith("socket:["):
                inodes.add(link[8:-1])
    except OSError:
        return []
    ports = []
    try:
        for line in Path("/proc/net/udp").read_text().splitlines()[1:]:
            f = line.split()
            if len(f) > 9 and f[9] in inodes:
                addr, port = f[1].split(":")
                ip = ".".join(str(int(addr[i:i + 2], 16)) for i in (6, 4, 2, 0))
                ports.append((ip, int(port, 16)))
    except OSError:
        pass
    return ports


def alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
        return Path(f"/proc/{pid}/stat").read_text().split(") ")[1][0] != "Z"
    except (ProcessLookupError, PermissionError, OSError, IndexError):
        return False


_IN_CREATE = 0x100


def inotify_created(directory: Path, suffix: str, timeout: float):
    """Names of files created in ``directory`` ending in ``suffix``, as they appear (Linux
    inotify through ctypes: a save lasts milliseconds, too short to catch by polling)."""
    import ctypes
    import select
    import struct
    libc = ctypes.CDLL(None, use_errno=True)
    fd = libc.inotify_init1(os.O_NONBLOCK)
    if fd < 0:
        return
    try:
        if libc.inotify_add_watch(fd, str(directory).encode(), _IN_CREATE) < 0:
            return
        deadline = time.monotonic() + timeout
        while (left := deadline - time.monotonic()) > 0:
            if not select.select([fd], [], [], left)[0]:
                continue
            buf = os.read(fd, 65536)
            i = 0
            while i + 16 <= len(buf):
                _wd, _mask, _cookie, n = struct.unpack_from("iIII", buf, i)
                name = buf[i + 16:i + 16 + n].rstrip(b"\0").decode(errors="replace")
                i += 16 + n
                if name.endswith(suffix):
                    yield name
    finally:
        os.close(fd)


# --------------------------------------------------------------------------- hostile input
def conformance_messages() -> tuple[list[bytes], list[bytes]]:
    """(client->server, server->client) messages from the real rcssserver captures."""
    to_server, to_client = [], []
    for f in sorted(CONFORMANCE.glob("*.txt")):
        for line in f.read_text(errors="replace").splitlines():
            parts = line.split(" ", 3)
            if len(parts) < 4 or parts[1] not in "<>":
                continue
            msg = parts[3]
            if ": (" in msg[:12]:
                msg = msg.split(": ", 1)[1]
            msg = msg.split(" ...<", 1)[0].replace(" <SENT-WITHOUT-NUL>", "")
            (to_server if parts[1] == ">" else to_client).append(msg.encode("latin-1", "replace"))
    if not to_server:
        to_server = [b"(dash 50)", b"(turn 30)", b"(kick 50 0)", b"(move -10 0)", b"(say hi)"]
    if not to_client:
        to_client = [b"(think)", b"(sense_body 1 (view_mode high normal))", b"(hear 1 referee play_on)"]
    return to_server, to_client


def mutate(rng: random.Random, msg: bytes) -> bytes:
    b = bytearray(msg)
    for _ in range(rng.randint(1, 4)):
        op = rng.randrange(6)
        pos = rng.randrange(len(b) + 1)
        if op == 0 and b:
            b[min(pos, len(b) - 1)] = rng.randrange(256)
        elif op == 1:
            b[pos:pos] = bytes(rng.choice(b"()\" \0\n-9.e") for _ in range(rng.randint(1, 5)))
        elif op == 2:
            del b[pos:pos + rng.randint(1, 8)]
        elif op == 3:
            b = b[:pos]
        elif op == 4 and b:
            s = rng.randrange(len(b))
            b[pos:pos] = b[s:s + rng.randint(1, 40)]
        else:
            b += b"\0" if rng.random() < 0.5 else b")"
    return bytes(b)


COMMANDS = ("dash", "turn", "kick", "move", "turn_neck", "change_view", "say", "catch", "tackle",
            "pointto", "attentionto", "score", "sense_body", "done", "ear", "synch_see",
            "compression", "gaussian_see", "change_focus", "eye", "look", "change_mode",
            "recover", "check_ball", "change_player_type", "team_names", "start")
WILD = ("1e309", "-1e309", "nan", "inf", "-inf", "99999999999999999999", "-0", "1e-400",
        "0x10", "300", "-300", "181", "-181", "l", "r", "wide", "narrow", "ultra", "high",
        "\"quoted\"", "(nested (deep))", "")


def out_of_range(rng: random.Random) -> bytes:
    args = " ".join(rng.choice(WILD) for _ in range(rng.randint(0, 4)))
    if rng.random() < 0.1:
        args = "x" * rng.randint(100, 9000)
    return f"({rng.choice(COMMANDS)} {args})".encode() + (b"\0" if rng.random() < 0.8 else b"")


def hypothesis_pool(n: int, seed: int) -> list[bytes]:
    """Datagrams generated by hypothesis: raw bytes and S-expression-shaped text."""
    from hypothesis import HealthCheck, Phase, given, settings, strategies as st

    atom = st.one_of(st.sampled_from(COMMANDS), st.sampled_from(WILD),
                     st.floats(allow_nan=True, allow_infinity=True).map(repr),
                     st.integers(-2**70, 2**70).map(str),
                     st.text(st.characters(min_codepoint=1, max_codepoint=255), max_size=12))
    sexp = st.recursive(atom, lambda c: st.lists(c, max_size=5).map(lambda xs: "(" + " ".join(xs) + ")"),
                        max_leaves=20)
    datagram = st.one_of(st.binary(max_size=9000),
                         sexp.map(lambda s: s.encode("latin-1", "replace") + b"\0"))
    out: list[bytes] = []

    @settings(max_examples=n, database=None, deadline=None, phases=[Phase.generate],
              suppress_health_check=list(HealthCheck))
    @given(datagram)
    def collect(d: bytes) -> None:
        out.append(d)

    random.seed(seed)
    collect()
    return out


class Hostile(threading.Thread):
    """Sends hostile datagrams at a steady rate and classifies the answers."""

    def __init__(self, host: str, base: int, targets, rate: float, total: int, seed: int,
                 pool_size: int = 3000) -> None:
        super().__init__(daemon=True)
        self.host, self.base, self.targets = host, base, targets
        self.rate, self.total = rate, total
        self.rng = random.Random(seed)
        self.to_server, self.to_client = conformance_messages()
        self.pool = hypothesis_pool(pool_size, seed)
        self.sent = 0
        self.by_kind: dict[str, int] = {}
        self.by_target: dict[str, int] = {}
        self.answers: dict[str, int] = {}
        self.recent: dict[int, dict[int, bytes]] = {base: {}, base + 1: {}, base + 2: {}}
        """The last datagram each stranger socket sent to each well-known port."""
        self.odd_examples: list[str] = []
        self.stop = threading.Event()
        self.socks = []
        for _ in range(16):
            s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
            s.bind(("127.0.0.1", 0))
            s.setblocking(False)
            self.socks.append(s)

    def payload(self, to_client: bool) -> tuple[str, bytes]:
        r = self.rng.random()
        if r < 0.35:
            src = self.to_client if to_client else self.to_server
            return "mutated", mutate(self.rng, self.rng.choice(src))
        if r < 0.65:
            return "hypothesis", self.rng.choice(self.pool)
        if r < 0.9:
            return "out-of-range", out_of_range(self.rng)
        return "random", self.rng.randbytes(self.rng.randint(0, 9000))

    def send(self, kind: str, data: bytes, port: int, label: str) -> None:
        if port in (self.base, self.base + 1, self.base + 2) and _REGISTERING.match(data):
            data = b"x" + data  # never register a client by accident (the registered test is apart)
        sock = self.rng.choice(self.socks)
        try:
            sock.sendto(data, (self.host, port))
        except OSError:
            return
        if port in self.recent:
            self.recent[port][sock.fileno()] = data[:200]
        self.sent += 1
        self.by_kind[kind] = self.by_kind.get(kind, 0) + 1
        self.by_target[label] = self.by_target.get(label, 0) + 1

    def drain(self) -> None:
        """Count the answers by the port they came from and their first words."""
        names = {self.base: "P", self.base + 1: "P+1", self.base + 2: "P+2"}
        for s in self.socks:
            while True:
                try:
                    data, src = s.recvfrom(65536)
                except (BlockingIOError, ConnectionRefusedError, OSError):
                    break
                m = _REPLY_KIND.match(data)
                kind = (m.group(1) + (b" " + m.group(2) if m.group(2) else b"")).decode("latin-1") if m else "other"
                key = f"{names.get(src[1], 'other port')}: {kind}"
                self.answers[key] = self.answers.get(key, 0) + 1
                if key not in EXPECTED_ANSWERS and len(self.odd_examples) < 10:
                    sent = self.recent.get(src[1], {}).get(s.fileno())
                    self.odd_examples.append(f"{key} <- last sent {sent!r}")

    def run(self) -> None:
        t0 = time.monotonic()
        big_every, next_big = 60.0, t0 + 5.0
        while not self.stop.is_set() and self.sent < self.total:
            now = time.monotonic()
            well_known, own = self.targets()
            if now >= next_big:
                big = b"(" + b"a" * 65000 + b")\0"
                for p in well_known:
                    self.send("65KB", big, p, "well-known")
                for label, p in own:
                    self.send("65KB", big, p, label)
                next_big = now + big_every
            for _ in range(20):
                if self.rng.random() < 0.5 or not own:
                    port, label, to_client = self.rng.choice(well_known), "well-known", False
                else:
                    (label, port), to_client = self.rng.choice(own), True
                    to_client = not label.startswith("server")
                kind, data = self.payload(to_client)
                self.send(kind, data, port, label.split(":")[0])
            self.drain()
            behind = self.sent / self.rate - (time.monotonic() - t0)
            if behind > 0:
                self.stop.wait(behind)
        self.drain()


def registered_hostile(host: str, port: int, seed: int) -> dict:
    """A player that joins the takers, sends out-of-range commands for a few cycles, and leaves;
    and an online coach that does the same on port+2. Returns what the server answered."""
    rng = random.Random(seed)
    answers: dict[str, int] = {}
    s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    s.settimeout(2.0)
    s.sendto(b"(init takers (version 19))\0", (host, port))
    try:
        reply, peer = s.recvfrom(8192)
    except socket.timeout:
        return {"player": "no answer to init"}
    if not reply.startswith(b"(init "):
        return {"player": reply.rstrip(b"\0").decode("latin-1")}
    end = time.monotonic() + 2.0
    while time.monotonic() < end:
        try:
            msg = s.recv(65536)
        except socket.timeout:
            break
        if msg.startswith(b"(think)"):
            s.sendto(out_of_range(rng), peer)
            s.sendto(b"(done)\0", peer)
        elif msg.startswith((b"(error", b"(warning")):
            k = _REPLY_KIND.match(msg)
            key = "player " + k.group(0).decode("latin-1", "replace")[1:]
            answers[key] = answers.get(key, 0) + 1
    s.sendto(b"(bye)\0", peer)
    s.close()
    c = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    c.settimeout(1.0)
    c.sendto(b"(init takers (version 19))\0", (host, port + 2))
    try:
        reply, peer = c.recvfrom(8192)
        answers["olcoach init " + reply[:30].decode("latin-1", "replace")] = 1
        for cmd in (b"(change_player_type 99 -5)", b"(say (freeform \"" + b"x" * 9000 + b"\"))",
                    b"(eye maybe)", b"(team_names)", b"(look)", b"(ear on off on)", b"(bye)"):
            c.sendto(cmd + b"\0", peer)
    except socket.timeout:
        answers["olcoach init: no answer"] = 1
    c.close()
    return answers


# --------------------------------------------------------------------------- the soak
class Soak:
    def __init__(self, a: argparse.Namespace) -> None:
        self.a = a
        self.port = a.port or free_base_port()
        self.dir = Path(a.run_dir or f"runs/soak-{time.strftime('%Y%m%d-%H%M%S')}").resolve()
        self.kwy = KwyLog(self.dir / "keepaway.kwy")
        self.samples: list[dict] = []
        self.cpu: dict[int, float] = {}
        """CPU seconds of every process of the stack seen so far (the dead ones' last value)."""
        self.weights_reads = 0
        self.weights_failures: list[str] = []
        self.faults: list[dict] = []
        self.seen_pids: set[int] = set()
        self.registered: list[dict] = []
        self.launcher: subprocess.Popen | None = None
        self.hostile: Hostile | None = None
        self._own: list[tuple[str, int]] = []
        self.server_binds: list[str] = []
        self._t_targets = 0.0

    def children(self) -> dict[str, int]:
        try:
            data = json.loads((self.dir / "pids.json").read_text())
            pids = data["children"]
        except (OSError, ValueError, KeyError):
            return {}
        self.seen_pids.update(p for ps in data.get("started", {}).values() for p in ps)
        return pids

    def targets(self):
        """Ports to attack: the three well-known ones; every other UDP port of every process."""
        wk = [self.port, self.port + 1, self.port + 2]
        now = time.monotonic()
        if now - self._t_targets > 5.0:
            own = []
            for name, pid in self.children().items():
                for p in udp_ports(pid):
                    if p not in wk:
                        own.append((("server-private" if name == "server" else name), p))
            self._own, self._t_targets = own, now
        return wk, self._own

    def start(self) -> None:
        self.dir.mkdir(parents=True, exist_ok=True)
        cmd = [sys.executable, "-m", "launch", "--keepers", "3", "--takers", "2", "--field", "20",
               "--port", str(self.port), "--run-dir", str(self.dir), "--quiet",
               "--max-restarts", "50", "--seed", str(self.a.seed),
               f"--keeper-arg=--save-every={self.a.save_every}"]
        self.err_path = self.dir / "launcher.err"
        self.launcher = subprocess.Popen(cmd, cwd=ROOT, start_new_session=True,
                                         stdout=subprocess.DEVNULL, stderr=open(self.err_path, "w"))

    def bound_addresses(self) -> list[str]:
        """Addresses the server's sockets are bound to (security default: loopback only)."""
        pid = self.children().get("server")
        return sorted({ip for ip, _ in udp_sockets(pid)}) if pid else []

    def wait_started(self, timeout: float) -> None:
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            if self.launcher.poll() is not None:
                raise RuntimeError(f"launcher exited {self.launcher.returncode}: "
                                   f"{self.err_path.read_text()[-3000:]}")
            self.kwy.poll()
            if self.kwy.episodes > 0 and len(self.children()) == 7:
                self.server_binds = self.bound_addresses()
                return
            time.sleep(0.2)
        raise RuntimeError("no episode finished within the start timeout")

    def sample(self) -> None:
        self.kwy.poll()
        pids = self.children()
        srv = pids.get("server")
        for pid in pids.values():
            c = cpu_s(pid)
            if c is not None:
                self.cpu[pid] = c
        self.samples.append({"t": round(time.monotonic() - self.t0, 2),
                             "cycles": self.kwy.ends[-1] if self.kwy.episodes else 0,
                             "episodes": self.kwy.episodes,
                             "server_rss_kb": rss_kb(srv) if srv else None,
                             "server_cpu_s": self.cpu.get(srv, 0.0),
                             "stack_cpu_s": round(sum(self.cpu.values()), 2),
                             "load1": round(os.getloadavg()[0], 2)})

    def check_weights(self) -> None:
        from player.learning.weights import WeightsError, read_config
        for f in sorted((self.dir / "weights").glob("keeper-*.w")):
            self.weights_reads += 1
            try:
                read_config(str(f))
            except (WeightsError, OSError) as e:
                self.weights_failures.append(f"{time.monotonic() - self.t0:.1f}s {e}")

    # ---------------------------------------------------------------- faults
    def kill(self, name: str, label: str) -> None:
        pid = self.children().get(name)
        if pid is None:
            self.faults.append({"fault": label, "target": name, "injected": False})
            return
        episodes = self.kwy.episodes
        os.kill(pid, signal.SIGKILL)
        self.faults.append({"fault": label, "target": name, "pid": pid, "injected": True,
                            "t": round(time.monotonic() - self.t0, 1), "episodes_before": episodes,
                            "restarted": None, "episodes_went_on": None})

    def sigstop(self, name: str, seconds: float = 3.0) -> None:
        pid = self.children().get(name)
        if pid is None:
            return
        c0 = self.samples[-1]["cycles"] if self.samples else 0
        os.kill(pid, signal.SIGSTOP)
        time.sleep(seconds)
        self.kwy.poll()
        os.kill(pid, signal.SIGCONT)
        self.faults.append({"fault": "SIGSTOP 3 s", "target": name, "pid": pid, "injected": True,
                            "t": round(time.monotonic() - self.t0, 1),
                            "cycles_during_stop": (self.kwy.ends[-1] if self.kwy.episodes else 0) - c0,
                            "still_same_process": None, "episodes_went_on": None,
                            "episodes_before": self.kwy.episodes})

    def kill_during_save(self, timeout: float) -> None:
        """Wait (inotify) for a save's temporary file to appear; kill its writer right then."""
        wdir = self.dir / "weights"
        before = {f.name for f in wdir.glob("keeper-*.w")}
        for name in inotify_created(wdir, ".tmp", timeout):
            keeper = name.split(".w.")[0]
            pid = self.children().get(keeper)
            if pid:
                os.kill(pid, signal.SIGKILL)
                self.faults.append({"fault": "kill -9 during weights save", "target": keeper,
                                    "pid": pid, "injected": True, "caught_tmp": name,
                                    "tmp_still_there": (wdir / name).exists(),
                                    "t": round(time.monotonic() - self.t0, 1),
                                    "episodes_before": self.kwy.episodes, "restarted": None,
                                    "episodes_went_on": None, "previous_file_loads": None,
                                    "had_previous": keeper + ".w" in before})
                return
        self.faults.append({"fault": "kill -9 during weights save", "injected": False,
                            "note": f"no save seen within {timeout:.0f} s"})

    def verify_faults(self) -> None:
        from player.learning.weights import WeightsError, read_config
        pids = self.children()
        self.kwy.poll()
        for f in self.faults:
            if not f.get("injected"):
                continue
            if "restarted" in f:
                f["restarted"] = pids.get(f["target"]) not in (None, f["pid"])
            if "still_same_process" in f:
                f["still_same_process"] = pids.get(f["target"]) == f["pid"]
            f["episodes_went_on"] = self.kwy.episodes > f["episodes_before"]
            if "previous_file_loads" in f:
                try:
                    read_config(str(self.dir / "weights" / (f["target"] + ".w")))
                    f["previous_file_loads"] = True
                except (WeightsError, OSError) as e:
                    f["previous_file_loads"] = f"{e}"

    def uniform_numbers(self) -> dict[str, list[str]]:
        """Side and number each player process connected with, in order, across its restarts
        (a restarted agent must take back its own place, not join beside a ghost)."""
        out = {}
        for f in sorted(self.dir.glob("*.log")):
            found = _CONNECTED.findall(f.read_text(errors="replace"))
            if found:
                out[f.stem] = [f"{side} {unum}" for side, unum in found]
        return out

    def client_errors(self) -> dict[str, int]:
        """Tracebacks and failed decisions in the players' and coach's logs."""
        out = {}
        for f in self.dir.glob("*.log"):
            text = f.read_text(errors="replace")
            n = text.count("Traceback") + text.count("decision failed")
            if n:
                out[f.stem] = n
        return out

    # ---------------------------------------------------------------- main
    def run(self) -> dict:
        a = self.a
        # the hypothesis pool takes seconds to draw: before the clock of the schedule starts
        self.hostile = Hostile("127.0.0.1", self.port, self.targets, a.hostile_rate,
                               a.hostile_total, a.seed)
        self.t0 = time.monotonic()
        self.start()
        try:
            self.wait_started(a.start_timeout)
            self.t0 = time.monotonic()
            warm = min(60.0, 0.15 * a.duration)
            span = a.duration - warm
            schedule = [(warm + span * x, f) for x, f in (
                (0.15, lambda: self.kill("keeper-2", "kill -9 keeper")),
                (0.30, lambda: self.kill("taker-1", "kill -9 taker")),
                (0.45, lambda: self.kill("coach", "kill -9 coach")),
                (0.55, lambda: self.sigstop("taker-2")),
                (0.62, lambda: self.kill_during_save(min(60.0, 0.2 * span))),
                (0.85, lambda: self.registered.append(registered_hostile("127.0.0.1", self.port, a.seed))),
            )] if not a.no_faults else []
            hostile_started = False
            next_sample = next_weights = 0.0
            while (el := time.monotonic() - self.t0) < a.duration:
                if self.launcher.poll() is not None:
                    break
                if not hostile_started and el >= warm * 0.5:
                    self.hostile.start()
                    hostile_started = True
                if el >= next_sample:
                    self.sample()
                    next_sample = el + a.sample_every
                if el >= next_weights:
                    self.check_weights()
                    next_weights = el + 10.0
                if schedule and el >= schedule[0][0]:
                    schedule.pop(0)[1]()
                time.sleep(0.05)
            self.sample()
            self.verify_faults()
        finally:
            if self.hostile is not None:
                self.hostile.stop.set()
            self.children()
            rc = self.stop()
        return self.summary(rc, warm)

    def stop(self) -> int | None:
        p = self.launcher
        if p.poll() is None:
            p.send_signal(signal.SIGTERM)
        try:
            return p.wait(15)
        except subprocess.TimeoutExpired:
            os.killpg(p.pid, signal.SIGKILL)
            p.wait(5)
            return None

    def summary(self, rc: int | None, warm: float) -> dict:
        log = read_kwy(self.dir / "keepaway.kwy")
        checks: dict[str, object] = {}
        problems: list[str] = []
        # launcher and processes
        err = self.err_path.read_text(errors="replace")
        restarts: dict[str, int] = {}
        for m in re.finditer(r"launch: (\S+) .*?; restarting it", err):
            restarts[m.group(1)] = restarts.get(m.group(1), 0) + 1
        expected: dict[str, int] = {}
        for f in self.faults:
            if f.get("injected") and "restarted" in f:
                expected[f["target"]] = expected.get(f["target"], 0) + 1
        unexpected = {k: v - expected.get(k, 0) for k, v in restarts.items() if v > expected.get(k, 0)}
        if unexpected:
            problems.append(f"unexpected process exits: {unexpected}")
        if rc not in (143, 0):
            problems.append(f"launcher exit status {rc}: {err[-1500:]}")
        time.sleep(0.5)
        left = sorted(p for p in self.seen_pids if alive(p))
        if left:
            problems.append(f"processes left behind: {left}")
        # .kwy
        nums = list(log.numbers)
        contiguous = nums == list(range(1, len(nums) + 1))
        consistent = all(e - s == d for s, e, d in zip(log.starts, log.ends, log.durations))
        breaks = sum(1 for i in range(1, len(nums)) if log.starts[i] != log.ends[i - 1])
        coach_kills = sum(1 for f in self.faults if f.get("injected") and f.get("target") == "coach")
        chained = breaks <= coach_kills  # a restarted coach starts its first episode afresh
        if not contiguous:
            problems.append("kwy episode numbers are not contiguous")
        if not consistent:
            problems.append("kwy durations differ from end - start")
        if not chained:
            problems.append(f"kwy start times break the chain {breaks} times "
                            f"({coach_kills} coach restarts)")
        # RSS and speed after warm-up
        post = [s for s in self.samples if s["t"] >= warm and s["server_rss_kb"]]
        rss_growth = None
        if len(post) >= 2:
            base = post[0]["server_rss_kb"]
            rss_growth = max(s["server_rss_kb"] for s in post) / base - 1.0
            if rss_growth > 0.10:
                problems.append(f"server RSS grew {rss_growth:.1%} after warm-up (limit 10%)")
        third = len(post) // 3
        speed = None
        if third >= 2:
            def rate(ss):
                return (ss[-1]["cycles"] - ss[0]["cycles"]) / max(1e-9, ss[-1]["t"] - ss[0]["t"])
            def cost(ss, key):
                return (ss[-1][key] - ss[0][key]) * 1e3 / max(1, ss[-1]["cycles"] - ss[0]["cycles"])

            def load(ss):
                return sum(x["load1"] for x in ss) / len(ss)
            a, b = post[:third], post[-third:]
            first, last = rate(a), rate(b)
            cpu_first, cpu_last = cost(a, "stack_cpu_s"), cost(b, "stack_cpu_s")
            speed = {"first_third_cycles_per_s": round(first, 1), "last_third_cycles_per_s": round(last, 1),
                     "first_third_load1": round(load(a), 1), "last_third_load1": round(load(b), 1),
                     "first_third_stack_cpu_ms_per_cycle": round(cpu_first, 3),
                     "last_third_stack_cpu_ms_per_cycle": round(cpu_last, 3),
                     "first_third_server_cpu_ms_per_cycle": round(cost(a, "server_cpu_s"), 3),
                     "last_third_server_cpu_ms_per_cycle": round(cost(b, "server_cpu_s"), 3)}
            if first > 0 and last < self.a.min_speed_ratio * first:
                problems.append(f"cycles per second decayed: {first:.0f} -> {last:.0f} (load average "
                                f"{speed['first_third_load1']} -> {speed['last_third_load1']})")
            # what the stack itself spends per cycle, whatever else the machine runs
            if cpu_first > 0 and cpu_last * self.a.min_speed_ratio > cpu_first:
                problems.append(f"CPU per cycle grew: {cpu_first:.2f} -> {cpu_last:.2f} ms")
        if self.server_binds != ["127.0.0.1"]:
            problems.append(f"server sockets bound to {self.server_binds}, not only 127.0.0.1")
        # weights and faults
        if self.weights_reads == 0:
            problems.append("no weights file was written while the run went on: a keeper killed "
                            "with -9 loses everything it learned")
        if self.weights_failures:
            problems.append(f"weights failed to load: {self.weights_failures[:3]}")
        for f in self.faults:
            if not f.get("injected"):
                if f["fault"] != "kill -9 during weights save":
                    problems.append(f"fault not injected: {f}")
                continue
            bad = [k for k in ("restarted", "episodes_went_on", "still_same_process",
                               "previous_file_loads") if k in f and f[k] is not True]
            if bad:
                problems.append(f"no recovery from {f['fault']} of {f.get('target')}: {bad}")
        h = self.hostile
        want = self.a.hostile_min
        if want is None:  # a short soak sends fewer: what the rate gives over the duration
            want = int(0.8 * self.a.hostile_rate * self.a.duration)
        if h is not None and h.sent < min(self.a.hostile_total, want):
            problems.append(f"only {h.sent} hostile datagrams sent")
        if h is not None:
            odd = {k: v for k, v in h.answers.items() if k not in EXPECTED_ANSWERS}
            if odd:
                problems.append(f"answers rcssserver would not give: {odd}")
        numbers = self.uniform_numbers()
        moved = {k: v for k, v in numbers.items() if len(set(v)) > 1}
        if moved:
            problems.append(f"restarted players came back with another number: {moved}")
        failing = self.client_errors()
        if failing:
            problems.append(f"clients report errors: {failing}")
        elapsed = self.samples[-1]["t"] if self.samples else 0
        cycles = log.ends[-1] if log.episodes else 0
        summary = {
            "duration_s": self.a.duration, "run_dir": str(self.dir), "port": self.port,
            "cycles": cycles, "episodes": log.episodes, "sim_hours": round(log.sim_hours, 3),
            "mean_cycles_per_s": round(cycles / elapsed, 1) if elapsed else None,
            "speed": speed, "server_rss_growth_after_warmup": rss_growth,
            "rss_kb_over_time": [(s["t"], s["server_rss_kb"]) for s in self.samples[:: max(1, len(self.samples) // 60)]],
            "load1_over_time": [(s["t"], s["load1"]) for s in self.samples[:: max(1, len(self.samples) // 60)]],
            "faults": self.faults, "restarts_reported": restarts, "uniform_numbers": numbers,
            "weights_reads": self.weights_reads, "weights_failures": self.weights_failures,
            "hostile": None if h is None else {"sent": h.sent, "by_kind": h.by_kind,
                                               "by_target": h.by_target, "answers": h.answers,
                                               "unexpected_examples": h.odd_examples},
            "registered_hostile": self.registered, "server_binds": self.server_binds,
            "kwy": {"contiguous": contiguous, "durations_consistent": consistent, "chained": chained},
            "launcher_exit": rc, "problems": problems, "passed": not problems,
        }
        (self.dir / "soak-summary.json").write_text(json.dumps(summary, indent=1))
        return summary


def parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="python -m tests.soak", description=__doc__.splitlines()[0])
    p.add_argument("--duration", type=float, default=1800.0, help="seconds of play (default 1800)")
    p.add_argument("--port", type=int, help="base port (default: a free one)")
    p.add_argument("--run-dir", type=Path)
    p.add_argument("--seed", type=int, default=1)
    p.add_argument("--hostile-rate", type=float, default=70.0, help="hostile datagrams per second")
    p.add_argument("--hostile-total", type=int, default=120_000)
    p.add_argument("--hostile-min", type=int,
                   help="fail if fewer were sent (default 80 %% of rate x duration; capped by "
                        "--hostile-total)")
    p.add_argument("--save-every", type=int, default=20, help="keepers save weights every N episodes")
    p.add_argument("--sample-every", type=float, default=2.0)
    p.add_argument("--start-timeout", type=float, default=120.0)
    p.add_argument("--no-faults", action="store_true")
    p.add_argument("--min-speed-ratio", type=float, default=0.75,
                   help="the last third's cycles/s must be at least this share of the first's")
    return p


def main(argv: list[str] | None = None) -> int:
    a = parser().parse_args(argv)
    s = Soak(a).run()
    printable = {k: v for k, v in s.items() if not k.endswith("_over_time")}
    print(json.dumps(printable, indent=1))
    print("soak:", "PASSED" if s["passed"] else "FAILED: " + "; ".join(s["problems"]))
    return 0 if s["passed"] else 1


if __name__ == "__main__":
    sys.exit(main())
