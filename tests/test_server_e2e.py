"""End-to-end tests of ``python -m server`` with raw UDP clients (no project client code)."""

from __future__ import annotations

import re
import socket
import time

import pytest

pytestmark = pytest.mark.timeout(60)

NOISE_OFF = ("server::player_rand=0", "server::ball_rand=0", "server::kick_rand=0")


def _join(c, team: str, version: int = 15, goalie: bool = False) -> list[str]:
    c.send_init(f"(init {team} (version {version}){' (goalie)' if goalie else ''})")
    msgs = [c.recv()]
    n_params = 20 if version >= 7 else 0
    for _ in range(n_params):
        msgs.append(c.recv())
    return [m for m, _p in msgs]


def _think(c, *cmds: str) -> str:
    """Wait for (think), answer with commands and (done); return the last sense_body seen."""
    body = ""
    while True:
        m, _ = c.recv()
        if m.startswith("(sense_body"):
            body = m
        if m == "(think)":
            for cmd in cmds:
                c.send(cmd)
            c.send("(done)")
            return body


def _trainer(c) -> None:
    c.send_init("(init (version 15))")
    assert c.recv()[0] == "(init ok)"
    c.until("(player_type (id 17)")


def synch_game(start_server, client_factory, teams: tuple[str, ...], *args: str, **client_kw):
    """A synchronous server (``args`` added to its command line) with a trainer and one raw
    player per entry of ``teams``, joined in that order: (server, trainer, players)."""
    s = start_server("server::synch_mode=true", "server::coach=true", *args)
    t = client_factory(s.coach_port)
    _trainer(t)
    players = [client_factory(s.port, **client_kw) for _ in teams]
    for c, team in zip(players, teams):
        _join(c, team)
    return s, t, players


def test_init_params_and_private_port(start_server, client_factory):
    s = start_server("server::synch_mode=true")
    c = client_factory(s.port)
    msgs = _join(c, "Keepers")
    assert msgs[0] == "(init l 1 before_kick_off)"
    assert c.addr is not None and c.addr[1] != s.port
    assert msgs[1].startswith("(server_param (audio_cut_dist 50)(auto_mode 0)(back_dash_rate 0.7)")
    assert "(port %d)" % s.port in msgs[1]
    assert msgs[2].startswith("(player_param (allow_mult_default_type 0)")
    assert [re.match(r"\(player_type \(id (\d+)\)", m).group(1) for m in msgs[3:21]] == \
        [str(i) for i in range(18)]
    v19 = client_factory(s.port)
    m19 = _join(v19, "Takers", 19)
    assert m19[0] == "(init r 1 before_kick_off)"
    assert v19.recv()[0] == "(ok synch_see)"
    body = v19.until("(sense_body")
    assert body.endswith("(foul (charged 0) (card none)) (focus_point 0 0))")
    v7 = client_factory(s.port)
    m7 = _join(v7, "Takers", 7)
    assert m7[0] == "(init r 2 before_kick_off)"
    assert m7[1].startswith("(server_param 14.02 5 0.3 0.4 0.1 60 1.05 1 8000 45 ")
    assert m7[3] == "(player_type 0 1.05 45 0.4 5 0.006 0.3 0.7 0.1 50 1 0.6)"
    assert v7.until("(sense_body").endswith("(move 0) (change_view 0))")


def _ok(t, prefix: str) -> None:
    """The trainer's commands run at the end of the current think phase: wait for the reply."""
    assert t.until("(ok") .startswith(prefix)


def test_dash_turn_kick_through_sense_body(start_server, client_factory):
    s, t, (p,) = synch_game(start_server, client_factory, ("Keepers",), *NOISE_OFF)
    _think(p)
    t.send("(move (player Keepers 1) -10 0 0)")
    t.send("(move (ball) -9.5 0)")
    t.send("(change_mode play_on)")
    _think(p)
    _ok(t, "(ok move")
    _ok(t, "(ok move")
    _ok(t, "(ok change_mode")
    body = _think(p, "(kick 100 0)")
    assert "(kick 0)" in body
    body = _think(p, "(dash 100)")
    assert "(kick 1)" in body
    body = _think(p, "(turn 60)")
    assert "(stamina 7945 1 130555) (speed 0.24 0)" in body and "(dash 1)" in body
    body = _think(p)
    # turn 60 at speed 0.24 (inertia 5): the body turns 60 / (1 + 5 * 0.24) = 27.3 deg, the
    # velocity (0.24 * 0.4 = 0.096 along x) is now 27 deg to the right of the head
    assert "(turn 1)" in body and "(speed 0.1 -27)" in body


def test_synchronous_steps_wait_for_every_done(start_server, client_factory):
    s, t, (a, b) = synch_game(start_server, client_factory, ("A", "A"))
    t.send("(change_mode play_on)")
    t.send("(eye off)")
    start = time.monotonic()
    times = []
    for _ in range(40):
        body = _think(a)
        _think(b)
        times.append(int(body.split()[1]) if body else -1)
    fast = time.monotonic() - start
    assert times[-1] - times[5] == 34  # one step per think round
    assert fast < 10.0  # event-driven: no 1.25 s waits while everyone answers
    # b stays silent: the server steps anyway after 1.25 s and says so
    body_a = _think(a)
    t0 = time.monotonic()
    nxt = a.until("(sense_body")
    waited = time.monotonic() - t0
    assert 1.0 < waited < 3.5
    assert int(nxt.split()[1]) == int(body_a.split()[1]) + 1


def test_think_timeout_sets_the_wait_for_the_dones(start_server, client_factory):
    """--think-timeout: with 3 s, a (done) 1.6 s late is waited for (rcssserver's 1.25 s would
    have missed the cycle and gone on without it); with 0.3 s a silent player holds a cycle
    for about 0.3 s only."""
    for timeout, late in (("3", 1.6), ("0.3", None)):
        s, t, (a, b) = synch_game(start_server, client_factory, ("A", "A"),
                                  "--think-timeout", timeout, timeout=5.0)
        t.send("(change_mode play_on)")
        t.send("(eye off)")
        for _ in range(5):
            _think(a)
            _think(b)
        body_a = _think(a)
        b.until("(think)")
        t0 = time.monotonic()
        if late is not None:
            time.sleep(late)
            b.send("(done)")
        nxt = a.until("(sense_body")
        waited = time.monotonic() - t0
        assert int(nxt.split()[1]) == int(body_a.split()[1]) + 1
        if late is not None:
            assert waited >= late
            time.sleep(0.2)
            assert not [ln for ln in s.lines if "missed a cycle" in ln]
        else:
            assert 0.2 < waited < 1.0
            assert _wait_line(s, "missed a cycle")


def _wait_line(s, text: str, timeout: float = 3.0) -> bool:
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        if any(text in ln for ln in s.lines):
            return True
        time.sleep(0.05)
    return False


def test_bye_reconnect_and_disconnect(start_server, client_factory):
    s = start_server("server::synch_mode=false")
    a = client_factory(s.port)
    _join(a, "Keepers")
    a.until("(sense_body")
    a.send("(bye)")
    time.sleep(0.3)
    a.sock.settimeout(0.5)
    with pytest.raises(socket.timeout):
        while True:  # drain what was sent before the bye, then silence
            a.recv()
    r = client_factory(s.port)
    r.send_init("(reconnect Keepers 1)")
    msg, port = r.recv()
    assert msg == "(reconnect l before_kick_off)" and port != s.port
    assert r.recv()[0].startswith("(server_param ")
    assert r.until("(sense_body").startswith("(sense_body 0 ")
    bad = client_factory(s.port)
    bad.send_init("(reconnect Nobody 3)")
    assert bad.recv() == ("(error no_such_team_or_player)", s.port)


BAD_PLAYER_INPUT = [
    ("(move 1000 1000)", ["(warning moving_to_opponent_field)"]),  # first: one main action a cycle
    ("(foo)", ["(error illegal_command_form)"]),
    ("(dash abc)", ["(error illegal_command_form)"]),
    ("(dash)", ["(error illegal_command_form)"]),
    ("(dash 10 20 30 40)", ["(error illegal_command_form)"]),
    ("(dash 10", ["(error illegal_command_form)"]),
    ("dash 10", ["(error illegal_command_form)"]),
    ("()", ["(error illegal_command_form)"]),
    ("(dash 10))", ["(error illegal_command_form)"]),
    ("(DASH 10)", ["(error illegal_command_form)"]),
    ("(dash 10,5)", ["(error illegal_command_form)"]),
    ("(kick 10)", ["(error illegal_command_form)"]),
    ("(move a b)", ["(error illegal_command_form)"]),
    ("(change_view foo)", ["(error illegal_command_form)"]),
    ("(say)", ["(error illegal_command_form)"]),
    ("(pointto a b)", ["(error illegal_command_form)"]),
    ("(change_mode play_on)", ["(error illegal_command_form)"]),
    ("(look)", ["(error illegal_command_form)"]),
    ("(move (ball) 0 0)", ["(error illegal_command_form)"]),
    ("(init Keepers (version 15))", ["(error illegal_command_form)"]),
    (b"(turn 1)", ["(warning message_not_null_terminated)"]),
    (b"(foo)", ["(warning message_not_null_terminated)", "(error illegal_command_form)"]),
    ("(score)", [re.compile(r"\(score \d+ 0 0\)")]),
    ("(ear (on Nobody))", ["(error no team with name Nobody)"]),
    ("(compression 1)", ["(warning compression_unsupported)"]),
    ("(say " + "a" * 9000 + ")", ["(error illegal_command_form)"]),
]


def test_bad_input_answers(start_server, client_factory):
    s = start_server("server::synch_mode=false", "server::simulator_step=1000",
                     "server::sense_body_step=1000")
    p = client_factory(s.port)
    _join(p, "Keepers")
    for sent, expected in BAD_PLAYER_INPUT:
        p.send(sent)
        got = []
        while len(got) < len(expected):
            m, port = p.recv()
            if not m.startswith(("(sense_body", "(see ")):
                assert port == p.addr[1]
                got.append(m)
        for e, g in zip(expected, got):
            assert (e.fullmatch(g) if isinstance(e, re.Pattern) else e == g), (sent, got)
    # a known v8+ client talking to the init port
    p.sock.sendto(b"(turn 10)\0", (p.init_addr))
    assert p.until("(error") == "(error only_init_allowed_on_init_port)"
    # unregistered addresses and bad inits: answered from the init port
    u = client_factory(s.port)
    for sent, answer in [
        ("(dash 10)", "(error unknown_command)"),
        ("hello", "(error unknown_command)"),
        ("(init  )", "(error illegal_teamname)"),
        ("(init Keepers (version abc))", "(error illegal_command_form)"),
        ("(init Keepers (version 15)", "(error illegal_command_form)"),
        ("(init Keepers (version 99))", "(error no_more_player_or_goalie_or_illegal_client_version)"),
        ("(init ThisTeamNameIsTooLong (version 15))", "(error illegal_teamname_or_too_long_teamname)"),
        ("(init Keepers (version 15) (foo))", "(error illegal_command_form)"),
        ("(reconnect Nobody 1)", "(error no_such_team_or_player)"),
    ]:
        u.send_init(sent)
        assert u.recv() == (answer, s.port), sent
    g1 = client_factory(s.port)
    assert _join(g1, "Takers", goalie=True)[0] == "(init r 1 before_kick_off)"
    g2 = client_factory(s.port)
    g2.send_init("(init Takers (version 15) (goalie))")
    assert g2.recv() == ("(error no_more_player_or_goalie_or_illegal_client_version)", s.port)
    t3 = client_factory(s.port)
    t3.send_init("(init Third (version 15))")
    assert t3.recv() == ("(error no_more_team)", s.port)
    tr = client_factory(s.coach_port)
    tr.send_init("(init (version 15))")
    assert tr.recv() == ("(error connected_offline_coach_without_coach_mode)", s.coach_port)
    huge = client_factory(s.port)
    huge.sock.sendto(b"(init Keepers (version 15))" + b" " * 9000 + b"\0", huge.init_addr)
    assert huge.recv()[0] == "(init l 2 before_kick_off)"  # init port keeps the first 8192 bytes
    assert s.alive()


def seeded_game(start_server, client_factory, *args: str, cycles: int = 25):
    """Two raw players and a trainer, seed 42, from play_on: ``cycles`` cycles of scripted
    commands; returns (the sense_bodies they saw, the running server)."""
    s, t, (a, b) = synch_game(start_server, client_factory, ("A", "B"), "--seed", "42", *args)
    a.until("(think)")
    a.send("(done)")
    b.until("(think)")  # both now wait in the same think phase
    a.until("(think)")
    t.send("(change_mode play_on)")
    time.sleep(0.3)  # let the server read it before the (done)s end this think phase
    a.send("(done)")
    b.send("(done)")
    _ok(t, "(ok change_mode")
    seen = []
    for i in range(cycles):
        seen.append(_think(a, "(dash 100 30)" if i % 3 else "(turn 40)"))
        seen.append(_think(b, "(dash 80)"))
    return seen, s


def test_same_seed_same_game(start_server, client_factory):
    first = seeded_game(start_server, client_factory)[0]
    second = seeded_game(start_server, client_factory)[0]
    assert first == second
    assert len(set(first)) > 20  # noise on: bodies differ from cycle to cycle


def test_sigterm_exits_cleanly(start_server):
    s = start_server("server::synch_mode=true")
    assert "Simulator Random Seed:" in s.lines[0]
    assert s.terminate() == 0


def test_monitor_and_online_coach_sessions(start_server, client_factory):
    s = start_server("server::synch_mode=false")
    p = client_factory(s.port)
    _join(p, "Keepers")
    m = client_factory(s.port)
    m.send_init("(dispinit version 4)")
    first, port = m.recv()
    assert first.startswith("(server_param ") and port != s.port
    show = m.until("(show ")
    assert show.startswith("(show 0 (pm 1) (tm Keepers null 0 0) ((b) 0 0 0 0) ((l 1) 0 0x1 -3 -37")
    m.send("(dispstart)")
    assert p.until("(hear") == "(hear 0 referee kick_off_l)"
    m.send("(dispfoo)")
    assert m.until("(msg") == '(msg 0 1 "(error illegal_command_form)")'
    oc = client_factory(s.olcoach_port)
    oc.send_init("(init Nobody (version 15))")
    assert oc.recv() == ("(error no_such_team)", s.olcoach_port)
    oc2 = client_factory(s.olcoach_port)
    oc2.send_init("(init Keepers (version 15))")
    msg, port = oc2.recv()
    assert msg == "(init l ok)" and port != s.olcoach_port


def test_synchronous_cycle_order_per_client(start_server, client_factory):
    """Whichever path sends a cycle (each player's burst as soon as it is composed, or all at
    the cycle's end), every client gets, per cycle: the sees of the visual ticks after the
    last (think), its sense_body, the sees of the ticks before this (think) (two sees in three
    cycles at normal view), then (think), and that sense_body already shows the command
    answered to the previous (think); the trainer gets its see_global, then (think)."""
    s, t, players = synch_game(start_server, client_factory, ("A", "A", "B"), *NOISE_OFF)
    t.send("(change_mode play_on)")
    t.send("(eye on)")
    sees = {id(c): 0 for c in players}
    turns = {id(c): 0 for c in players}
    globals_ = 0
    for _ in range(30):
        for c in players:
            kinds = []
            body = ""
            while True:
                m, _p = c.recv()
                if m == "(think)":
                    break
                k = re.match(r"\((sense_body|see) (\d+)", m)
                if k:
                    kinds.append((k.group(1), int(k.group(2))))
                    if k.group(1) == "sense_body":
                        body = m
            bodies = [n for k, n in kinds if k == "sense_body"]
            if bodies and bodies[0] > 1:  # after kick-off: one step per think round
                assert len(bodies) == 1, kinds
                at = kinds.index(("sense_body", bodies[0]))
                # the sees of the ticks after the last think (of the state before this step),
                # then this step's sense_body, then the sees of its ticks before the think
                assert all(k == "see" and n == bodies[0] - 1 for k, n in kinds[:at]), kinds
                assert all(k == "see" and n == bodies[0] for k, n in kinds[at + 1:]), kinds
                assert len(kinds) <= 3, kinds
                assert f"(turn {turns[id(c)]})" in body, (turns[id(c)], body)
                sees[id(c)] += len(kinds) - 1
            c.send("(turn 10)(done)")
            turns[id(c)] += 1
        while True:
            m, _p = t.recv()
            if m.startswith("(see_global"):
                globals_ += 1
            if m == "(think)":
                break
        t.send("(done)")
    assert all(15 <= n <= 22 for n in sees.values()), sees
    assert globals_ >= 28
