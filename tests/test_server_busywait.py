"""The synchronous server's busy wait for the last (done)s: its policy, ``Session.poll``, and
that a game is the same to the bit with it on or off (server.busywait)."""

from __future__ import annotations

import re
import socket
import time

import pytest

from server.busywait import BusyWait
from server.network import Session

from .test_server_e2e import _ok, seeded_game, synch_game

pytestmark = pytest.mark.timeout(60)


def test_policy_polls_only_while_answers_come_fast():
    b = BusyWait(200.0, cores=2)
    assert b.budget == pytest.approx(200e-6)
    assert not b.wanted()  # starts by sleeping and measuring
    for _ in range(40):
        b.record(30e-6)
    assert b.wanted()
    for _ in range(40):  # clients that need the CPU themselves (the launcher's stack)
        b.record(450e-6)
    assert not b.wanted()
    for _ in range(40):
        b.record(30e-6)
    assert b.wanted()


def test_one_long_pause_does_not_switch_polling_off():
    """A wait counts as at most the budget: a client stopped for a second (a debugger, a
    loaded machine) leaves the policy polling, as a run of slow answers does not."""
    b = BusyWait(200.0, cores=2)
    for _ in range(40):
        b.record(30e-6)
    b.record(1.0)
    assert b.wanted()
    for _ in range(10):
        b.record(1.0)
    assert not b.wanted()


def test_policy_never_polls_on_one_core_or_with_no_budget():
    for b in (BusyWait(200.0, cores=1), BusyWait(0.0, cores=2)):
        for _ in range(100):
            b.record(0.0)
        assert b.budget == 0.0 and not b.wanted()
    with pytest.raises(ValueError):
        BusyWait(-1.0)


def _pair():
    client = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    client.bind(("127.0.0.1", 0))
    srv = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    srv.bind(("127.0.0.1", 0))
    srv.connect(client.getsockname())
    srv.setblocking(False)
    return client, srv


def test_poll_hands_on_datagrams_in_order_then_reports_errors():
    client, srv = _pair()
    got, errors = [], []
    s = Session("player", None, client.getsockname(), 15.0,
                lambda sess, data, addr: got.append((sess, data, addr)),
                lambda sess, exc: errors.append(exc))
    s.sock = srv
    assert not s.poll()  # nothing waiting
    for d in (b"(dash 50)\0", b"(done)\0"):
        client.sendto(d, srv.getsockname())
    deadline = time.monotonic() + 2.0
    while len(got) < 2 and time.monotonic() < deadline:
        s.poll()
    assert [g[1] for g in got] == [b"(dash 50)\0", b"(done)\0"]
    assert all(g[0] is s and g[2] == client.getsockname() for g in got)
    client.close()  # the client vanishes: a send to it comes back as ECONNREFUSED
    srv.send(b"(think)\0")
    deadline = time.monotonic() + 2.0
    while not errors and time.monotonic() < deadline:
        s.poll()
    assert errors and isinstance(errors[0], ConnectionRefusedError)
    s.close()
    assert s.sock is None and not s.poll()
    srv.close()


def _game(start_server, client_factory, busy_us: str) -> tuple[list[str], int]:
    seen, s = seeded_game(start_server, client_factory, "--busy-wait-us", busy_us, cycles=60)
    return seen, _busy_cycles(s)


def test_busy_wait_changes_the_speed_not_the_game(start_server, client_factory):
    """The same seed and clients give the same game whether the server sleeps between a
    cycle's (think) and its (done)s or polls for them (a 100 ms budget: these test clients,
    a Python process answering two players in turn, take about a millisecond)."""
    slept, n_slept = _game(start_server, client_factory, "0")
    polled, n_polled = _game(start_server, client_factory, "100000")
    assert n_slept == 0 and n_polled > 20
    assert slept == polled
    assert len(set(slept)) > 40  # noise on: bodies differ from cycle to cycle


def _one_player(start_server, client_factory):
    """A trainer and one raw player in play_on, the server polling with a 100 ms budget."""
    s, t, (a,) = synch_game(start_server, client_factory, ("A",), "--busy-wait-us", "100000")
    a.until("(think)")
    t.send("(change_mode play_on)")
    time.sleep(0.3)
    a.send("(done)")
    _ok(t, "(ok change_mode")
    return s, t, a


def _play(a) -> None:
    """One cycle of the player: wait for (think), answer after 0.3 ms (the server is polling
    by then; an answer at once is often read by the event loop itself)."""
    while a.recv()[0] != "(think)":
        pass
    time.sleep(0.0003)
    a.send("(dash 50)")
    a.send("(done)")


def _busy_cycles(s) -> int:
    """Stop the server; how many cycles ended in a busy wait (its closing line)."""
    assert s.terminate() == 0
    m = re.search(r"(\d+) cycles ended in a busy wait", [ln for ln in s.lines if "busy" in ln][-1])
    return int(m.group(1))


def _cycles_until(t, a, prefix: str, limit: int = 200) -> int:
    """Cycles the player plays (``_play``) until the trainer has a ``prefix`` message."""
    t.sock.setblocking(False)
    for n in range(limit):
        _play(a)
        try:
            while not t.recv()[0].startswith(prefix):
                pass
            return n
        except BlockingIOError:
            continue
    return limit


def test_between_busy_cycles_the_loop_serves_everyone_else(start_server, client_factory):
    """While the player answers fast the server polls every cycle, yet a trainer whose eye is
    off (not awaited) gets its (look) answered within a few cycles, not when polling stops."""
    s, t, a = _one_player(start_server, client_factory)
    for _ in range(30):
        _play(a)
    t.send("(look)")
    assert _cycles_until(t, a, "(ok look") < 40
    assert _busy_cycles(s) > 10


def test_an_awaited_trainer_gets_its_think_before_the_poll(start_server, client_factory):
    """A trainer with eye on is awaited like the players; its (think) leaves before the server
    polls for its (done), so the busy wait still ends cycles (it never did while that (think)
    was held back until after the poll)."""
    s, t, a = _one_player(start_server, client_factory)
    t.send("(eye on)")
    _ok(t, "(ok eye on")
    _play(a)  # the cycle that executes (eye on)
    for _ in range(60):
        t.until("(think)")
        t.send("(done)")
        _play(a)
    assert _busy_cycles(s) > 20


def test_a_busy_wait_queued_at_shutdown_returns_at_once():
    """SIGTERM (or the missed-cycle limit) closes the server while a busy wait is queued: the
    wait must not spin its budget on closed sockets before the process can end."""
    from protocol.params import PlayerParam, ServerParam
    from server.app import Server

    class Silent:
        def poll(self) -> bool:
            return False

        def close(self) -> None:
            pass

    server = Server(ServerParam(synch_mode=True), PlayerParam(), seed=1, busy_wait_us=2e6)
    server.thinking = True
    server.awaiting = {Silent()}
    server.close()
    t0 = time.perf_counter()
    server._busy_wait()
    assert time.perf_counter() - t0 < 0.5  # the budget is 2 s


def test_a_cycle_run_from_the_poll_counts_however_long_it_takes():
    """The cycle that a polled (done) starts runs inside the poll and may outlast the budget
    (it composes the next cycle's messages): it still ended in a busy wait, and is counted.
    The count once missed those, reporting about 40 % of the cycles instead of about 85 %."""
    from protocol.params import PlayerParam, ServerParam
    from server.app import Server

    server = Server(ServerParam(synch_mode=True), PlayerParam(), seed=1, busy_wait_us=50.0)

    class Answering:
        def poll(self) -> bool:
            time.sleep(0.002)  # the cycle its (done) runs: longer than the 50 us budget
            server.steps += 1
            return True

    server.thinking = True
    server.awaiting = {Answering()}
    server._busy_wait()
    assert server.busy.cycles == 1
