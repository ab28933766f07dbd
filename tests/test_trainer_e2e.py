"""The trainer and monitor ports of ``python -m server`` over raw UDP (127.0.0.1, free ports)."""

import os
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

import pytest

from protocol.sexp import parse1

ROOT = Path(__file__).resolve().parents[1]


def free_ports(n):
    socks = []
    for _ in range(n):
        s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        s.bind(("127.0.0.1", 0))
        socks.append(s)
    ports = [s.getsockname()[1] for s in socks]
    for s in socks:
        s.close()
    return ports


class Client:
    def __init__(self, port):
        self.s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.s.bind(("127.0.0.1", 0))
        self.init_port = ("127.0.0.1", port)
        self.peer = None

    def send_init(self, text):
        self.s.sendto(text.encode() + b"\0", self.init_port)

    def send(self, text):
        self.s.sendto(text.encode() + b"\0", self.peer)

    def recv(self, timeout=3.0):
        self.s.settimeout(timeout)
        data, addr = self.s.recvfrom(65536)
        return data.rstrip(b"\0").decode("latin-1"), addr

    def wait_for(self, prefix, timeout=5.0):
        end = time.monotonic() + timeout
        while time.monotonic() < end:
            try:
                text, addr = self.recv(max(0.05, end - time.monotonic()))
            except socket.timeout:
                break
            if text.startswith(prefix):
                return text, addr
        raise AssertionError(f"no {prefix!r} within {timeout}s")

    def close(self):
        self.s.close()


def start_server(*params: str, stderr=subprocess.DEVNULL):
    """``python -m server`` on three free loopback ports; returns (process, ports)."""
    ports = free_ports(3)
    proc = subprocess.Popen(
        [sys.executable, "-m", "server", f"server::port={ports[0]}",
         f"server::coach_port={ports[1]}", f"server::olcoach_port={ports[2]}", *params],
        cwd=ROOT, start_new_session=True, stdout=subprocess.DEVNULL, stderr=stderr)
    return proc, ports


def stop(proc) -> None:
    """SIGTERM the process group, SIGKILL it if it does not end within 5 s."""
    if proc.poll() is None:
        try:
            os.killpg(proc.pid, signal.SIGTERM)
        except ProcessLookupError:
            return
        try:
            proc.wait(timeout=5)
        except subprocess.TimeoutExpired:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait()


def first_reply(client, init: str, timeout: float = 10.0):
    """Send ``init`` until the (starting) server answers; the reply text and its address."""
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        client.send_init(init)
        try:
            return client.recv(0.3)
        except socket.timeout:
            continue
    raise AssertionError(f"no reply to {init!r}")


@pytest.fixture
def server():
    proc, ports = start_server("server::coach=1", "server::game_logging=0",
                               "server::text_logging=0", "server::keepaway_logging=0")
    try:
        yield ports
    finally:
        stop(proc)


def connect_trainer(cport):
    t = Client(cport)
    text, t.peer = first_reply(t, "(init (version 15))")
    assert text == "(init ok)"
    return t


def test_trainer_and_monitor_over_udp(server):
    port, cport, oport = server
    t = connect_trainer(cport)
    mon = Client(port)
    p = Client(port)
    try:
        assert t.peer[1] != cport  # replies come from a new per-client socket
        t.wait_for("(player_type (id 17)")
        # a player so that see_global lists someone
        p.send_init("(init Keepers (version 15))")
        text, p.peer = p.wait_for("(init l 1 ")
        t.send("(eye on)")
        t.wait_for("(ok eye on)")
        text, _ = t.wait_for("(see_global ")
        assert '((p "Keepers" 1) -3 -37 0 0 0 0)' in text
        t.send("(move (ball) 12.5 -7.25)")
        t.wait_for("(ok move)")
        t.send("(look)")
        text, _ = t.wait_for("(ok look ")
        assert "((b) 12.5 -7.25 0 0)" in text
        t.send("(change_mode nonsense)")
        t.wait_for("(error illegal_mode)")
        t.send("(foo)")
        t.wait_for("(error unknown_command)")
        # a second trainer is refused from the trainer port
        t2 = Client(cport)
        t2.send_init("(init (version 15))")
        text, addr = t2.recv()
        assert (text, addr[1]) == ("(error already_have_offline_coach)", cport)
        t2.close()
        # a raw UDP monitor sees the ball where the trainer put it
        mon.send_init("(dispinit version 5)")
        text, mon.peer = mon.wait_for("(server_param ")
        text, _ = mon.wait_for("(show ")
        show = parse1(text.encode())
        assert show[2] == ["pm", 1]
        assert show[4] == [["b"], 12.5, -7.25, 0, 0]
        assert show[5][0] == ["l", 1] and show[5][2] == "0x1"
        mon.send("(dispfoo)")
        mon.wait_for('(msg ')
        # the online coach of the left team
        oc = Client(oport)
        oc.send_init("(init Nobody (version 15))")
        assert oc.recv()[0] == "(error no_such_team)"
        oc.send_init("(init Keepers (version 15))")
        text, oc.peer = oc.wait_for("(init ")
        assert text == "(init l ok)" and oc.peer[1] != oport
        oc.send("(look)")
        text, _ = oc.wait_for("(ok look ")
        assert "((b) 12.5 -7.25 0 0)" in text
        oc.close()
    finally:
        for c in (t, mon, p):
            c.close()


def test_trainer_refused_without_coach_mode():
    proc, (_port, cport, _oport) = start_server("server::game_logging=0", "server::text_logging=0")
    t = Client(cport)
    try:
        text, _ = first_reply(t, "(init (version 15))")
        assert text == "(error connected_offline_coach_without_coach_mode)"
        assert proc.poll() is None  # bad input never kills the server
    finally:
        t.close()
        stop(proc)


def test_game_log_complete_after_sigterm(tmp_path):
    """A real-time server with game logging: the trainer starts play, SIGTERM, the .rcg is whole."""
    from server.gamelog import read_rcg

    proc, (_port, cport, _oport) = start_server(
        "server::coach=1", "server::game_logging=1", f"server::game_log_dir={tmp_path}",
        "server::game_log_fixed=1", "server::game_log_fixed_name=g", "server::text_logging=1",
        f"server::text_log_dir={tmp_path}", "server::text_log_fixed=1",
        "server::text_log_fixed_name=g", "server::keepaway_logging=0")
    t = None
    try:
        t = connect_trainer(cport)
        t.send("(move (ball) 3 4)")
        t.wait_for("(ok move)")
        t.send("(change_mode play_on)")
        t.wait_for("(ok change_mode)")
        t.send("(eye on)")
        for _ in range(5):
            t.wait_for("(see_global ")
        os.killpg(proc.pid, signal.SIGTERM)
        assert proc.wait(timeout=10) == 0
    finally:
        if t:
            t.close()
        stop(proc)
    rcg = read_rcg((tmp_path / "g.rcg").read_text())
    kinds = [k for k, _ in rcg]
    assert kinds[0] == "header" and kinds.count("show") >= 4
    assert kinds[-2:] == ["msg", "team"]
    first = parse1([line for k, line in rcg if k == "show"][0].encode())
    assert first[2][:3] == [["b"], 3, 4]
    rcl = (tmp_path / "g.rcl").read_text()
    assert "\t(referee play_on)\n" in rcl
