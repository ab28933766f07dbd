"""Client runtime: reconnect after a server restart, clean exits on SIGINT and without a server."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from tests.conftest import free_udp_ports

ROOT = Path(__file__).resolve().parents[1]
ENV = dict(os.environ, PYTHONPATH=str(ROOT))


def _server(ports: list[int], log: Path) -> subprocess.Popen:
    return subprocess.Popen([sys.executable, "-m", "server", f"server::port={ports[0]}",
                             f"server::coach_port={ports[1]}", f"server::olcoach_port={ports[2]}",
                             "server::game_logging=false", "server::text_logging=false"],
                            cwd=ROOT, env=ENV, stdout=log.open("w"), stderr=subprocess.STDOUT,
                            start_new_session=True)


def _taker(port: int, log: Path) -> subprocess.Popen:
    return subprocess.Popen([sys.executable, "-m", "player.taker", "--port", str(port)],
                            cwd=ROOT, env=ENV, stdout=log.open("w"), stderr=subprocess.STDOUT,
                            start_new_session=True)


def _wait_for(path: Path, text: str, count: int, timeout: float) -> None:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if path.exists() and path.read_text().count(text) >= count:
            return
        time.sleep(0.1)
    raise AssertionError(f"{text!r} x{count} not in {path}: {path.read_text() if path.exists() else ''}")


def _kill(p: subprocess.Popen) -> None:
    if p.poll() is None:
        os.killpg(p.pid, signal.SIGKILL)
    p.wait(timeout=5)


@pytest.mark.timeout(60)
def test_reconnects_after_server_restart_and_exits_on_sigint(tmp_path):
    ports = free_udp_ports(3)
    log = tmp_path / "taker.log"
    s1 = _server(ports, tmp_path / "s1.log")
    player = _taker(ports[0], log)
    s2 = None
    try:
        _wait_for(log, "connected as", 1, 20)
        _kill(s1)
        s2 = _server(ports, tmp_path / "s2.log")
        _wait_for(log, "connected as", 2, 25)  # silent for 5 s -> init again
        os.killpg(player.pid, signal.SIGINT)
        assert player.wait(timeout=10) == 0
    finally:
        _kill(player)
        _kill(s1)
        if s2 is not None:
            _kill(s2)


@pytest.mark.timeout(60)
def test_a_stalled_server_keeps_its_client(tmp_path):
    """A server stopped past the client's idle timeout still holds the session when it resumes:
    the client's init draws only_init_allowed_on_init_port, and it carries on (it used to exit)."""
    ports = free_udp_ports(3)
    log = tmp_path / "taker.log"
    srv = _server(ports, tmp_path / "s.log")
    player = _taker(ports[0], log)
    try:
        _wait_for(log, "connected as", 1, 20)
        os.killpg(srv.pid, signal.SIGSTOP)
        _wait_for(log, "reconnecting", 1, 15)          # silent for 5 s
        os.killpg(srv.pid, signal.SIGCONT)
        _wait_for(log, "still connected as", 1, 10)
        time.sleep(1.0)
        assert player.poll() is None, log.read_text()
        assert log.read_text().count("connected as") == 2      # no new session was opened
    finally:
        if srv.poll() is None:
            os.killpg(srv.pid, signal.SIGCONT)
        _kill(player)
        _kill(srv)


@pytest.mark.timeout(30)
def test_gives_up_without_a_server(tmp_path):
    port = free_udp_ports(1)[0]
    r = subprocess.run([sys.executable, "-m", "player.taker", "--port", str(port), "--give-up", "2"],
                       cwd=ROOT, env=ENV, capture_output=True, text=True, timeout=20)
    assert r.returncode == 0
    assert "no server" in r.stderr


def _udp_port_of(pid: int) -> int:
    """The local port of a process's UDP socket, from /proc (no external tools)."""
    inodes = {os.readlink(f"/proc/{pid}/fd/{fd}")[8:-1] for fd in os.listdir(f"/proc/{pid}/fd")
              if os.readlink(f"/proc/{pid}/fd/{fd}").startswith("socket:[")}
    for line in Path("/proc/net/udp").read_text().splitlines()[1:]:
        cols = line.split()
        if cols[9] in inodes:
            return int(cols[1].split(":")[1], 16)
    raise AssertionError(f"no UDP socket for pid {pid}")


@pytest.mark.timeout(60)
def test_strangers_junk_never_delays_the_answer_to_think(start_server, tmp_path):
    """A stranger flooding a player's own port must not hold back its (done) (soak finding)."""
    import socket

    s = start_server("server::synch_mode=true")
    log = tmp_path / "taker.log"
    p = subprocess.Popen([sys.executable, "-m", "player.taker", "--port", str(s.port)],
                         cwd=ROOT, env=ENV, stdout=log.open("w"), stderr=subprocess.STDOUT,
                         start_new_session=True)
    try:
        _wait_for(log, "connected as", 1, 20)
        port = _udp_port_of(p.pid)
        junk = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        end = time.monotonic() + 4.0
        while time.monotonic() < end:
            junk.sendto(b"(think)\0", ("127.0.0.1", port))
            time.sleep(0.0005)
        junk.close()
        assert p.poll() is None
        missed = [line for line in s.lines if "missed a cycle" in line]
        assert not missed, missed
    finally:
        _kill(p)
