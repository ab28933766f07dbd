"""Security defaults (server.limits): loopback binding, sessions per address, datagram budgets.

End-to-end with raw UDP clients against ``python -m server`` on free ports (tests/conftest.py),
plus unit tests of the limiter's bookkeeping with a controlled clock.
"""

from __future__ import annotations

import select
import time

import pytest

from protocol.params import ParamError, ServerParam
from server import limits as limits_mod
from server.__main__ import _args
from server.clients import Kind
from server.limits import MAX_STRANGERS, LimitParams, Limits, split_overrides
from server.network import Session

pytestmark = pytest.mark.timeout(90)

REFUSED = "(error too_many_clients_per_address)"
OURS = ("max_clients_per_address", "max_datagrams_per_cycle", "max_datagrams_per_second")


def _join(c, team: str) -> list[str]:
    """init v15: the init reply and the 20 parameter messages."""
    c.send_init(f"(init {team} (version 15))")
    return [c.recv()[0] for _ in range(21)]


def _warnings(server, text: str) -> list[str]:
    return [ln for ln in list(server.lines) if text in ln]


def _warned(server, text: str, timeout: float = 5.0) -> list[str]:
    """The server's lines containing ``text`` once there is one (its stderr is read by a
    thread, which may lag behind the datagram the server sent after the line)."""
    deadline = time.monotonic() + timeout
    while not _warnings(server, text) and time.monotonic() < deadline:
        time.sleep(0.01)
    return _warnings(server, text)


# ------------------------------------------------------------------ binding


def test_binds_loopback_unless_host_says_otherwise(start_server):
    assert _args([]).host == "127.0.0.1"
    assert _args(["--host", "0.0.0.0"]).host == "0.0.0.0"
    s = start_server()
    assert any("ready" in ln and "on 127.0.0.1" in ln for ln in s.lines)
    local = set()
    for line in open("/proc/net/udp").read().splitlines()[1:]:
        addr, port = line.split()[1].split(":")
        if int(port, 16) in (s.port, s.coach_port, s.olcoach_port):
            local.add((addr, int(port, 16)))
    assert local == {("0100007F", p) for p in (s.port, s.coach_port, s.olcoach_port)}


# ------------------------------------------------------------------ our options


def test_options_are_ours_and_never_rcssserver_parameters():
    rcss = {name for name, *_ in ServerParam.TABLE}
    assert not rcss & set(OURS)
    rest, lp = split_overrides(["server::synch_mode=true", "server::max_clients_per_address=5",
                                "server::max_datagrams_per_cycle=0", "player::player_types=1"])
    assert rest == ["server::synch_mode=true", "player::player_types=1"]
    assert (lp.max_clients_per_address, lp.max_datagrams_per_cycle,
            lp.max_datagrams_per_second) == (5, 0, 1000)
    assert split_overrides([])[1] == LimitParams(32, 64, 1000)
    for bad in ("server::max_clients_per_address=x", "server::max_datagrams_per_second=-1"):
        with pytest.raises(ParamError):
            split_overrides([bad])


# ------------------------------------------------------------------ sessions per address


def test_per_address_limit_refuses_the_next_client(start_server, client_factory):
    s = start_server("server::synch_mode=false", "server::max_clients_per_address=3")
    p1, p2, m = client_factory(s.port), client_factory(s.port), client_factory(s.port)
    params = _join(p1, "A")
    assert params[0].startswith("(init l 1 ")
    server_param = next(x for x in params if x.startswith("(server_param "))
    assert "(slow_down_factor 1)" in server_param and not any(n in server_param for n in OURS)
    assert _join(p2, "A")[0].startswith("(init l 2 ")
    m.send_init("(dispinit version 4)")
    assert m.recv()[0].startswith("(server_param ")
    # the 4th session from 127.0.0.1, as a player or an online coach, is refused
    p3 = client_factory(s.port)
    p3.send_init("(init A (version 15))")
    assert p3.recv() == (REFUSED, s.port)
    oc = client_factory(s.olcoach_port)
    oc.send_init("(init A (version 15))")
    assert oc.recv() == (REFUSED, s.olcoach_port)
    # rcssserver's own answers still come first for what it would refuse anyway
    p3.send_init("(init A! (version 15))")
    assert p3.recv()[0] == "(error illegal_teamname_or_too_long_teamname)"
    assert len(_warned(s, "refusing new clients from 127.0.0.1")) == 1  # once per episode
    # a client leaves: its place is free again
    p1.send("(bye)")
    deadline = time.monotonic() + 5
    while True:
        p3.send_init("(init A (version 15))")
        reply = p3.recv()[0]
        if reply.startswith("(init l "):
            break
        assert reply == REFUSED and time.monotonic() < deadline
        time.sleep(0.05)


def test_defaults_allow_a_full_game_from_one_address(start_server, client_factory):
    s = start_server("server::synch_mode=false", "server::coach=true")
    for team, side in (("A", "l"), ("B", "r")):
        for unum in range(1, 12):
            c = client_factory(s.port)
            c.send_init(f"(init {team} (version 15))")
            assert c.recv()[0] == f"(init {side} {unum} before_kick_off)"
    t = client_factory(s.coach_port)
    t.send_init("(init (version 15))")
    assert t.recv()[0] == "(init ok)"
    for team, side in (("A", "l"), ("B", "r")):
        oc = client_factory(s.olcoach_port)
        oc.send_init(f"(init {team} (version 15))")
        assert oc.recv()[0] == f"(init {side} ok)"
    for _ in range(4):
        m = client_factory(s.port)
        m.send_init("(dispinit version 4)")
        assert m.recv()[0].startswith("(server_param ")
    assert not _warnings(s, "refusing")


# ------------------------------------------------------------------ datagram budgets


def _drive(clients: dict, plan, until) -> None:
    """Answer every (think) of ``clients`` (name -> Client) with ``plan(name)`` and (done),
    counting (think)s and (score) replies in ``clients.thinks`` / ``clients.scores``."""
    socks = {c.sock: name for name, c in clients.items() if name not in ("thinks", "scores")}
    while not until():
        ready, _, _ = select.select(list(socks), [], [], 3.0)
        assert ready, "the server went silent"
        for sock in ready:
            name = socks[sock]
            msg = sock.recv(65536).rstrip(b"\0")
            if msg.startswith(b"(score "):
                clients["scores"][name] += 1
            elif msg == b"(think)":
                clients["thinks"][name] += 1
                for cmd in plan(name):
                    clients[name].send(cmd)
                clients[name].send("(done)")


def test_a_flood_is_throttled_and_the_game_goes_on(start_server, client_factory):
    """Synchronous mode at full speed with the default budgets: two players send 5 (score)
    requests per cycle and get every answer; a third sends 400 and a (done) per cycle, gets at
    most its budget (64 per cycle + 1000 per second) and one warning; no cycle is missed."""
    s = start_server("server::synch_mode=true", "server::coach=true")
    t = client_factory(s.coach_port)
    t.send_init("(init (version 15))")
    assert t.recv()[0] == "(init ok)"
    a, b, f = client_factory(s.port), client_factory(s.port), client_factory(s.port)
    _join(a, "A")
    _join(b, "A")
    _join(f, "B")
    t.send("(change_mode play_on)")
    t.send("(eye off)")
    names = ("a", "b", "f", "t")
    cl = {"a": a, "b": b, "f": f, "t": t, "thinks": dict.fromkeys(names, 0),
          "scores": dict.fromkeys(names, 0)}
    thinks, scores = cl["thinks"], cl["scores"]
    _drive(cl, lambda n: (), lambda: thinks["a"] >= 10)  # warm-up, past kick-off
    missed = len(_warnings(s, "Someone missed a cycle"))
    sent = dict.fromkeys(names, 0)
    burst = {"a": 5, "b": 5, "f": 400, "t": 0}

    def requests(name: str) -> list[str]:
        if sent[name] >= 40 * burst[name]:
            return []
        sent[name] += burst[name]
        return ["(score)"] * burst[name]

    t0 = time.monotonic()
    _drive(cl, requests, lambda: min(sent[n] for n in "abf") >= 40 * 5 and sent["f"] >= 16000)
    start = dict(thinks)
    _drive(cl, lambda n: (), lambda: min(thinks[n] - start[n] for n in "abf") >= 3)  # drain
    elapsed = time.monotonic() - t0
    assert scores["a"] == scores["b"] == 200  # legitimate play is never throttled
    assert 64 * 40 <= scores["f"] <= 64 * 40 + 1000 * elapsed
    assert scores["f"] < 16000 / 2
    assert len(_warnings(s, "Someone missed a cycle")) == missed  # the game went on
    warned = _warnings(s, "dropping the excess")
    # one line per episode, not per datagram (a second one only after a 1 s stall of the test)
    assert 1 <= len(warned) <= 2 and all("player B 1 " in w for w in warned)
    assert s.alive()


def test_strangers_get_the_per_second_floor(start_server, client_factory):
    s = start_server("server::synch_mode=false", "server::max_datagrams_per_second=50")
    c = client_factory(s.port, timeout=0.5)
    t0 = time.monotonic()
    for _ in range(1000):
        c.sock.sendto(b"(junk)\0", c.init_addr)
    answers = 0
    try:
        while True:
            msg, port = c.recv()
            assert (msg, port) == ("(error unknown_command)", s.port)
            answers += 1
    except TimeoutError:
        pass
    elapsed = time.monotonic() - t0
    assert 50 <= answers <= 50 * (elapsed + 1)
    assert len(_warned(s, "unregistered datagrams from 127.0.0.1")) == 1
    # a real client from the same address still gets in once the second is over
    time.sleep(1.1)
    p = client_factory(s.port)
    assert _join(p, "A")[0].startswith("(init l 1 ")


# ------------------------------------------------------------------ the limiter itself


class _Clock:
    def __init__(self) -> None:
        self.now = 100.0

    def __call__(self) -> float:
        return self.now


@pytest.fixture
def clock(monkeypatch):
    c = _Clock()
    monkeypatch.setattr(limits_mod, "monotonic", c)
    return c


def _session(lim: Limits) -> Session:
    s = Session(Kind.PLAYER, None, ("10.0.0.1", 5000), 15.0, lambda *_: None, lambda *_: None,
                lim.initial)
    s.label = lambda: "player X 1"  # type: ignore[method-assign]
    return s


def _offer(lim: Limits, s: Session) -> bool:
    """What Server._on_session does with one datagram."""
    s.count += 1
    return s.count <= s.allow or lim.admit(s)


def test_budget_per_cycle_plus_per_second_floor(clock, capsys):
    lim = Limits(LimitParams(32, 10, 100))
    s = _session(lim)
    lim.new_cycle([s])
    assert sum(_offer(lim, s) for _ in range(50)) == 10
    clock.now += 0.2  # a long cycle: the floor adds 100/s * 0.2 s
    assert sum(_offer(lim, s) for _ in range(50)) == 20
    lim.new_cycle([s])  # a new cycle: a fresh per-cycle budget, still one episode
    assert sum(_offer(lim, s) for _ in range(50)) == 10
    assert capsys.readouterr().err.count("dropping the excess") == 1
    clock.now += 1.5
    lim.new_cycle([s])  # quiet for over a second: the episode is over
    assert not s.flooding
    assert sum(_offer(lim, s) for _ in range(50)) == 10
    assert capsys.readouterr().err.count("dropping the excess") == 1
    off = Limits(LimitParams(32, 0, 100))
    s2 = _session(off)
    off.new_cycle([s2])
    assert all(_offer(off, s2) for _ in range(10_000))


def test_stranger_table_is_capped_and_expires(clock, capsys):
    lim = Limits(LimitParams(32, 64, 5))
    for i in range(5 * MAX_STRANGERS):
        lim.admit_stranger((f"10.{i >> 16 & 255}.{i >> 8 & 255}.{i & 255}", 1))
    assert len(lim._strangers) == MAX_STRANGERS + 1  # the rest share one budget
    assert len(lim._warned) <= MAX_STRANGERS + 1
    assert capsys.readouterr().err.count("exceed") == 1  # the shared budget, warned once
    assert not lim.admit_stranger(("10.200.0.0", 1))
    clock.now += 1.0
    assert lim.admit_stranger(("10.200.0.0", 1))
    assert len(lim._strangers) == 1
