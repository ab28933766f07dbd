"""Shared fixtures: a real ``python -m server`` on free loopback ports, and a raw UDP client.

The server runs in its own process group and is killed at teardown; every socket has a
timeout, so no test can hang on the network.
"""

from __future__ import annotations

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


def run_in_group(cmd: list[str], timeout: float, cwd: Path = ROOT) -> tuple[int, str]:
    """Run ``cmd`` in a process group of its own: (exit code, stdout and stderr).  Past
    ``timeout`` it gets SIGTERM (so that it can stop what it started) and 15 s to end; the
    group is killed in any case, so nothing it started outlives the test."""
    p = subprocess.Popen(cmd, cwd=cwd, start_new_session=True, stdout=subprocess.PIPE,
                         stderr=subprocess.STDOUT, text=True)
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
    return p.returncode, out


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
