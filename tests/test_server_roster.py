"""The restart race of synchronous mode (server.roster.HeldInits): a player process killed
with -9 while it owes its (done), restarted at once, must get its old uniform number back; a
team-mate that is merely stopped keeps its number and the newcomer gets the next one."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time

import pytest

PLAYER = r"""
import socket, sys
port, stall_after = int(sys.argv[1]), int(sys.argv[2])
s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
s.bind(("127.0.0.1", 0))
s.settimeout(10.0)
if stall_after < 0:              # a restart: wait for the go, then init at once
    sys.stdin.readline()
s.sendto(b"(init keepers (version 19))\0", ("127.0.0.1", port))
thinks = 0
while True:
    data, peer = s.recvfrom(65536)
    if data.startswith(b"(init "):
        print(data.rstrip(b"\0").decode(), flush=True)
    elif data.startswith(b"(think)"):
        thinks += 1
        if thinks == stall_after:  # owe this (done) from now on
            print("stalling", flush=True)
            while True:
                s.recvfrom(65536)
        s.sendto(b"(done)\0", peer)
"""


class Players:
    """Player processes (own process groups), all killed at the end."""

    def __init__(self, port: int) -> None:
        self.port = port
        self.procs: list[subprocess.Popen] = []

    def start(self, stall_after: int) -> subprocess.Popen:
        p = subprocess.Popen([sys.executable, "-c", PLAYER, str(self.port), str(stall_after)],
                             stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True,
                             start_new_session=True)
        self.procs.append(p)
        return p

    def kill_all(self) -> None:
        for p in self.procs:
            try:
                os.killpg(p.pid, signal.SIGKILL)
            except ProcessLookupError:
                pass
            p.wait(5)


def unum(init_line: str) -> int:
    assert init_line.startswith("(init l "), init_line
    return int(init_line.split()[2])


def said(lines: list[str], text: str, wait: float = 3.0) -> bool:
    """Whether the server printed ``text`` (its output is read by a thread: allow a moment)."""
    deadline = time.monotonic() + wait
    while text not in lines:
        if time.monotonic() > deadline:
            return False
        time.sleep(0.05)
    return True


def restart_race(start_server, victim_signal: int) -> tuple[int, int, float, list[str]]:
    """Team-mate 1 plays; player 2 stops answering a (think) and gets ``victim_signal``; a
    new keeper process inits right then.  Returns (victim's number, newcomer's, seconds the
    newcomer waited for its answer, server output)."""
    s = start_server("server::synch_mode=true")
    players = Players(s.port)
    try:
        mate = players.start(stall_after=0)
        assert unum(mate.stdout.readline()) == 1
        victim = players.start(stall_after=20)
        victim_unum = unum(victim.stdout.readline())
        newcomer = players.start(stall_after=-1)  # started now: no start-up time in the race
        assert victim.stdout.readline().strip() == "stalling"
        os.kill(victim.pid, victim_signal)
        t0 = time.monotonic()
        newcomer.stdin.write("go\n")
        newcomer.stdin.flush()
        number = unum(newcomer.stdout.readline())
        waited = time.monotonic() - t0
        assert said(s.lines, f"A new (v19) player (keepers {number}) connected.")
        return victim_unum, number, waited, list(s.lines)  # before the kills at the end
    finally:
        players.kill_all()


@pytest.mark.timeout(30)
def test_killed_player_restarted_at_once_gets_its_number_back(start_server):
    victim, newcomer, waited, lines = restart_race(start_server, signal.SIGKILL)
    assert victim == 2
    assert newcomer == 2, lines
    assert waited < 5.0  # answered after at most two missed-cycle timeouts (1.25 s each)
    assert "A player disconnected : (keepers 2)" in lines


@pytest.mark.timeout(30)
def test_stopped_player_keeps_its_number(start_server):
    victim, newcomer, waited, lines = restart_race(start_server, signal.SIGSTOP)
    assert victim == 2
    assert newcomer == 3, lines
    assert waited < 5.0
    assert not any("disconnected" in line for line in lines)


def test_held_inits_wait_one_whole_think_phase():
    from server.roster import HeldInits
    held = HeldInits()
    a, b = ("127.0.0.1", 5001), ("127.0.0.1", 5002)
    owing = [("127.0.0.1", "keepers")]
    assert not held.hold(a, "takers", 19.0, False, 10, owing)       # no team-mate owing
    assert not held.hold(("10.0.0.2", 9), "keepers", 19.0, False, 10, owing)  # other host
    assert not held
    assert held.hold(a, "keepers", 19.0, False, 10, owing)
    assert held.hold(a, "keepers", 19.0, False, 11, [])  # a retry stays held, from step 10
    assert held.hold(b, "keepers", 15.0, True, 11, owing)
    assert held.due(10) == []                             # the think phase it arrived in
    assert held.due(11) == [(a, "keepers", 19.0, False)]  # the next one ended
    assert held.due(12) == [(b, "keepers", 15.0, True)] and not held
