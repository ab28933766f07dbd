"""Shared fixtures: a real ``python -m server`` on free loopback ports, and a raw UDP client.

The server runs in its own process group and is killed at teardown; every socket has a
timeout, so no test can hang on the network.

No test leaves a process behind, whatever it started and however it ended: the test process
is a child subreaper (Linux ``PR_SET_CHILD_SUBREAPER``), so every process started under it
stays its descendant even when its parent dies or it starts a session of its own, and after
each test (the autouse ``no_process_left`` fixture, torn down after every other fixture) any
descendant that test left running is killed and the test fails with its command line.
"""

from __future__ import annotations

import itertools
import os
import select
import signal
import socket
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
HOST = "127.0.0.1"


def free_udp_ports(n: int) -> list[int]:
    """``n`` distinct UDP ports that are free right now (never the rcssserver defaults)."""
    socks, ports = [], []
    while len(ports) < n:
        s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        s.bind((HOST, 0))
        port = s.getsockname()[1]
        if port in (6000, 6001, 6002):
            s.close()
            continue
        socks.append(s)
        ports.append(port)
    for s in socks:
        s.close()
    return ports


def _set_child_subreaper() -> bool:
    """Make this process the reaper of its orphaned descendants (Linux 3.4+)."""
    try:
        import ctypes
        return ctypes.CDLL(None, use_errno=True).prctl(36, 1, 0, 0, 0) == 0  # PR_SET_CHILD_SUBREAPER
    except (OSError, AttributeError):
        return False


SUBREAPER = _set_child_subreaper()


def descendants(pid: int | None = None) -> dict[int, str]:
    """Running (not zombie) descendants of ``pid`` (default: this process): pid -> command."""
    todo, found = [os.getpid() if pid is None else pid], {}
    while todo:
        p = todo.pop()
        try:
            tasks = os.listdir(f"/proc/{p}/task")
        except OSError:
            continue
        for t in tasks:
            try:
                kids = Path(f"/proc/{p}/task/{t}/children").read_text().split()
            except OSError:
                continue
            for k in map(int, kids):
                if k in found:
                    continue
                try:
                    stat = Path(f"/proc/{k}/stat").read_text()
                    cmd = Path(f"/proc/{k}/cmdline").read_bytes().replace(b"\0", b" ").decode()
                except OSError:
                    continue
                if stat.rsplit(") ", 1)[1][:1] != "Z":
                    found[k] = cmd.strip()
                todo.append(k)
    return found


def _marked(pid: int, mark: bytes | None) -> bool:
    if mark is None:
        return True
    try:
        return mark in Path(f"/proc/{pid}/environ").read_bytes().split(b"\0")
    except OSError:
        return False


def kill_descendants(keep=(), grace: float = 0.0, mark: bytes | None = None) -> dict[int, str]:
    """SIGKILL every running descendant of this process not in ``keep`` (and, with ``mark``,
    only those whose environment holds that ``NAME=VALUE``), after up to ``grace`` seconds for
    them to end by themselves; returns those killed."""
    def remaining() -> dict[int, str]:
        return {k: c for k, c in descendants().items() if k not in keep and _marked(k, mark)}

    deadline = time.monotonic() + grace
    left = remaining()
    while left and time.monotonic() < deadline:
        time.sleep(0.05)
        left = remaining()
    for k in left:
        try:
            os.kill(k, signal.SIGKILL)
        except ProcessLookupError:
            pass
    for k in left:  # reap those that are (or, orphaned, became) our children
        try:
            os.waitpid(k, 0)
        except ChildProcessError:
            pass
    return left


@pytest.fixture(autouse=True)
def no_process_left():
    """Fail (after killing them) if the test left any process running."""
    before = set(descendants())
    yield
    left = kill_descendants(keep=before, grace=5.0)
    assert not left, f"the test left {len(left)} process(es) running (killed now): " + "; ".join(
        f"{k}: {c[:160]}" for k, c in left.items())


def run_in_group(cmd: list[str], timeout: float, cwd: Path = ROOT) -> tuple[int, str]:
    """Run ``cmd`` in a process group of its own: (exit code, stdout and stderr).  Past
    ``timeout`` it gets SIGTERM (so that it can stop what it started) and 15 s to end; then
    the group, and every process it started in a session of its own, is killed, so nothing
    it started outlives the call.  Its processes are told apart from those of other calls
    (other threads) by a mark in their inherited environment."""
    token = f"{os.getpid()}-{next(_RUNS)}"
    env = dict(os.environ, KEEPAWAY_TEST_RUN=token)
    p = subprocess.Popen(cmd, cwd=cwd, start_new_session=True, stdout=subprocess.PIPE,
                         stderr=subprocess.STDOUT, text=True, env=env)
    try:
        try:
            out, _ = p.communicate(timeout=timeout)
        except subprocess.TimeoutExpired:
            p.terminate()
            out, _ = p.communicate(timeout=15)
            out += f"\n[killed after {timeout:g} s]"
    finally:
        try:
            os.killpg(p.pid, signal.SIGKILL)
        except ProcessLookupError:
            pass
        kill_descendants(mark=f"KEEPAWAY_TEST_RUN={token}".encode())
    return p.returncode, out


_RUNS = itertools.count()


def read_until(stream, text: str, timeout: float) -> str:
    """Lines of a child's text pipe up to the first that holds ``text``: an event to wait for
    (its lines, for the caller to keep); AssertionError at the deadline or at end of file."""
    got: list[str] = []
    deadline = time.monotonic() + timeout
    while True:
        left = deadline - time.monotonic()
        assert left > 0, f"no {text!r} within {timeout} s: {''.join(got)[-2000:]}"
        if select.select([stream], [], [], left)[0]:
            line = stream.readline()
            assert line, f"end of output before {text!r}: {''.join(got)[-2000:]}"
            got.append(line)
            if text in line:
                return "".join(got)


class ServerProcess:
    """A running server; ``port``, ``coach_port``, ``olcoach_port``; ``output()`` its stdout."""

    def __init__(self, args: list[str], cwd: Path, timeout: float = 10.0) -> None:
        self.port, self.coach_port, self.olcoach_port = free_udp_ports(3)
        cmd = [sys.executable, "-m", "server",
               f"server::port={self.port}", f"server::coach_port={self.coach_port}",
               f"server::olcoach_port={self.olcoach_port}", "server::game_logging=false",
               "server::text_logging=false", "server::keepaway_logging=false", *args]
        env = dict(os.environ, PYTHONPATH=str(ROOT))
        self.proc = subprocess.Popen(cmd, cwd=cwd, env=env, stdout=subprocess.PIPE,
                                     stderr=subprocess.PIPE, start_new_session=True)
        self.lines: list[str] = []
        deadline = time.monotonic() + timeout
        buf = b""
        while time.monotonic() < deadline:
            r, _, _ = select.select([self.proc.stdout], [], [], 0.2)
            if r:
                chunk = os.read(self.proc.stdout.fileno(), 4096)
                if not chunk:
                    break
                buf += chunk
                if b"ready" in buf:
                    self.lines = buf.decode().splitlines()
                    self._drain()
                    return
            elif self.proc.poll() is not None:
                break
        err = self.proc.stderr.read1(4096) if self.proc.poll() is not None else b""
        self.kill()
        raise RuntimeError(f"server not ready: {buf!r} {err!r}")

    def _drain(self) -> None:
        """Keep reading the server's pipes so that a chatty server never blocks on a full pipe."""
        def pump(stream) -> None:
            for line in iter(stream.readline, b""):
                self.lines.append(line.decode("latin-1").rstrip("\n"))
        for stream in (self.proc.stdout, self.proc.stderr):
            threading.Thread(target=pump, args=(stream,), daemon=True).start()

    def kill(self) -> None:
        if self.proc.poll() is None:
            try:
                os.killpg(self.proc.pid, signal.SIGKILL)
            except ProcessLookupError:
                pass
        self.proc.wait(timeout=5)

    def terminate(self, timeout: float = 5.0) -> int:
        """SIGTERM and wait; returns the exit code."""
        os.killpg(self.proc.pid, signal.SIGTERM)
        return self.proc.wait(timeout=timeout)

    def alive(self) -> bool:
        return self.proc.poll() is None


class Client:
    """A raw UDP client, written from the protocol description alone."""

    def __init__(self, port: int, timeout: float = 3.0) -> None:
        self.sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.sock.bind((HOST, 0))
        self.sock.settimeout(timeout)
        self.init_addr = (HOST, port)
        self.addr: tuple[str, int] | None = None

    def send_init(self, text: str | bytes) -> None:
        self.sock.sendto(_b(text), self.init_addr)

    def send(self, text: str | bytes) -> None:
        assert self.addr is not None, "no session yet"
        self.sock.sendto(_b(text), self.addr)

    def recv(self) -> tuple[str, int]:
        """(message without NUL, server port it came from)."""
        data, addr = self.sock.recvfrom(65536)
        if self.addr is None and addr[1] != self.init_addr[1]:
            self.addr = addr
        return data.rstrip(b"\0").decode("latin-1"), addr[1]

    def until(self, prefix: str, limit: int = 400) -> str:
        for _ in range(limit):
            msg, _port = self.recv()
            if msg.startswith(prefix):
                return msg
        raise AssertionError(f"no {prefix!r} within {limit} messages")

    def close(self) -> None:
        self.sock.close()


def _b(text: str | bytes) -> bytes:
    return text if isinstance(text, bytes) else text.encode() + b"\0"


@pytest.fixture
def start_server(tmp_path):
    """Factory: ``start_server(*params)`` -> ServerProcess; all are killed at teardown."""
    procs: list[ServerProcess] = []

    def start(*args: str) -> ServerProcess:
        s = ServerProcess(list(args), tmp_path)
        procs.append(s)
        return s

    yield start
    for s in procs:
        s.kill()


@pytest.fixture
def client_factory():
    clients: list[Client] = []

    def make(port: int, timeout: float = 3.0) -> Client:
        c = Client(port, timeout)
        clients.append(c)
        return c

    yield make
    for c in clients:
        c.close()
