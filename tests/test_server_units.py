"""Unit tests of the server core without sockets: sense_body per version, connection rules,
command semantics (clamping, one main action per cycle, say limits, freezes)."""

from __future__ import annotations

import math

import pytest

from protocol.inits import InitRefused

from protocol.params import PlayerParam, ServerParam, generate_player_types
from server import commands, physics, roster
from server.body import sense_body_message
from server.world import World


def _world(**params) -> World:
    sp = ServerParam(**params)
    pp = PlayerParam()
    return World(sp, pp, generate_player_types(sp, pp, 1), seed=3)


# The default-state sense_body of each format, as captured from rcssserver 19
# (``src/bodysender.cpp``).
SENSE_BODY_0 = {
    3: "(sense_body 0 (view_mode high normal) (stamina 8000 1) (speed 0) (kick 0) (dash 0) "
       "(turn 0) (say 0))",
    5: "(sense_body 0 (view_mode high normal) (stamina 8000 1) (speed 0) (head_angle 0) "
       "(kick 0) (dash 0) (turn 0) (say 0) (turn_neck 0))",
    7: "(sense_body 0 (view_mode high normal) (stamina 8000 1) (speed 0 0) (head_angle 0) "
       "(kick 0) (dash 0) (turn 0) (say 0) (turn_neck 0) (catch 0) (move 0) (change_view 0))",
    9: "(sense_body 0 (view_mode high normal) (stamina 8000 1) (speed 0 0) (head_angle 0) "
       "(kick 0) (dash 0) (turn 0) (say 0) (turn_neck 0) (catch 0) (move 0) (change_view 0) "
       "(arm (movable 0) (expires 0) (target 0 0) (count 0)) (focus (target none) (count 0)) "
       "(tackle (expires 0) (count 0)))",
    13: "(sense_body 0 (view_mode high normal) (stamina 8000 1 130600) (speed 0 0) "
        "(head_angle 0) (kick 0) (dash 0) (turn 0) (say 0) (turn_neck 0) (catch 0) (move 0) "
        "(change_view 0) (arm (movable 0) (expires 0) (target 0 0) (count 0)) "
        "(focus (target none) (count 0)) (tackle (expires 0) (count 0)) (collision none))",
    19: "(sense_body 0 (view_mode high normal) (stamina 8000 1 130600) (speed 0 0) "
        "(head_angle 0) (kick 0) (dash 0) (turn 0) (say 0) (turn_neck 0) (catch 0) (move 0) "
        "(change_view 0) (change_focus 0) (arm (movable 0) (expires 0) (target 0 0) (count 0)) "
        "(focus (target none) (count 0)) (tackle (expires 0) (count 0)) (collision none) "
        "(foul (charged 0) (card none)) (focus_point 0 0))",
}


@pytest.mark.parametrize("version", sorted(SENSE_BODY_0))
def test_sense_body_formats(version):
    w = _world()
    p = roster.add_player(w, "A", float(version), False)
    assert sense_body_message(w, p) == SENSE_BODY_0[version].encode() + b"\0"


def test_sense_body_after_pointto_attentionto_and_collision():
    w = _world(player_rand=0.0)
    a = roster.add_player(w, "A", 15.0, False)
    b = roster.add_player(w, "A", 15.0, False)
    commands.execute(w, a, b"(pointto 10 30)(attentionto our 2)\0")
    a.collided = 3
    text = sense_body_message(w, a).decode()
    assert "(arm (movable 5) (expires 20) (target 10 30) (count 1))" in text
    assert "(focus (target l 2) (count 1))" in text
    assert "(collision (ball) (player))" in text
    assert b.unum == 2


def test_connection_rules():
    w = _world()
    assert roster.add_player(w, "A", 15.0, True).side == "l"
    assert roster.add_player(w, "B", 15.0, False).side == "r"
    with pytest.raises(InitRefused, match="no_more_team"):
        roster.add_player(w, "C", 15.0, False)
    with pytest.raises(InitRefused, match="no_more_player_or_goalie"):
        roster.add_player(w, "A", 15.0, True)
    with pytest.raises(InitRefused, match="no_more_player_or_goalie"):
        roster.add_player(w, "A", 20.0, False)
    for _ in range(10):
        roster.add_player(w, "A", 15.0, False)
    with pytest.raises(InitRefused, match="no_more_player_or_goalie"):
        roster.add_player(w, "A", 15.0, False)
    w.play_mode = "play_on"
    with pytest.raises(InitRefused, match="cannot_reconnect_while_playon"):
        roster.reconnect_player(w, "A", 1)


def test_departed_players_slot_goes_to_the_next_init_of_its_team():
    w = _world()
    a, b, c = (roster.add_player(w, "K", 15.0, False) for _ in range(3))
    b.dash_count = 7
    commands.execute(w, b, b"(bye)\0")
    assert not b.enabled and b.x == 6.0 * -1 / 1 and b.y == -37.0
    w.play_mode = "play_on"  # reconnect is refused now, a new init still gets unum 2 back
    n = roster.add_player(w, "K", 12.0, False)
    assert n is b and n.unum == 2 and n.enabled and n.dash_count == 0 and n.version == 12.0
    assert roster.add_player(w, "K", 15.0, False).unum == 4


def test_one_main_action_and_clamping():
    w = _world(player_rand=0.0)
    w.play_mode = "play_on"
    p = roster.add_player(w, "A", 15.0, False)
    p.x, p.y = 0.0, 10.0
    assert commands.execute(w, p, b"(turn 30)(dash 100)(turn_neck 500)(turn_neck 10)\0") == []
    physics.step(w)
    # turn_neck clamped, the second ignored
    assert p.angle_body == math.radians(30.0) and p.angle_neck == math.radians(90.0)
    assert p.dash_count == 0 and p.turn_count == 1 and p.turn_neck_count == 1
    commands.execute(w, p, b"(dash 1000 44.6)\0")
    physics.step(w)
    assert p.dash_count == 1 and p.stamina == 8000 - 100 + 45  # power clamped to 100
    commands.execute(w, p, b"(dash -50)\0")  # min_dash_power 0: no effect, but counted
    physics.step(w)
    assert p.dash_count == 2 and p.stamina == 7945 + 45  # recovery only


def test_say_limits_and_unquoted_say_swallows_the_rest():
    w = _world()
    p = roster.add_player(w, "A", 15.0, False)
    commands.execute(w, p, b'(say "abcdefghijk")\0')  # 11 characters: dropped silently
    assert p.say_count == 0 and not w.says
    commands.execute(w, p, b"(say hi)(turn 10)\0")  # the say runs to the last ')': too long
    assert p.say_count == 0 and p.turn_count == 0
    commands.execute(w, p, b"(turn 10)(say hi)\0")
    assert p.turn_count == 1 and w.says == [(p, "hi")]


def test_tackle_freezes_main_actions_for_tackle_cycles():
    w = _world(player_rand=0.0)
    w.play_mode = "play_on"
    p = roster.add_player(w, "A", 15.0, False)
    p.x, p.y = 0.0, 0.0
    w.ball.x, w.ball.y = 30.0, 0.0  # out of reach: the tackle fails, the freeze still holds
    commands.execute(w, p, b"(tackle 0)\0")
    for _ in range(9):
        physics.step(w)
        commands.execute(w, p, b"(dash 100)\0")
    physics.step(w)
    assert p.dash_count == 0 and p.tackle_expires == 0
    commands.execute(w, p, b"(dash 100)\0")
    physics.step(w)
    assert p.tackle_count == 1 and p.dash_count == 1


def test_bad_datagrams_never_raise():
    w = _world()
    p = roster.add_player(w, "A", 15.0, False)
    for junk in [b"", b"\0", b"\xff\xfe(((", b"(dash nan)\0", b"(dash inf 10)\0",
                 b"(turn 1e400)\0", b"(say \x01)\0", b")" * 100, b"(" * 5000 + b"\0",
                 b"(dash (l 1 2) (l 3 4))\0", b"(ear (on our x y z))\0", b"(attentionto opp 99)\0"]:
        replies = commands.execute(w, p, junk)
        assert all(r.endswith(b"\0") for r in replies)
    assert p.enabled


def test_non_finite_arguments_are_ignored():
    """inf / nan (the full lexer reads them, as rcssserver's atof does) leave a command out;
    the fast path's plain numbers are never checked and always run."""
    w = _world()
    p = roster.add_player(w, "A", 15.0, False)
    body = p.angle_body_next
    for junk in [b"(turn 1e400)\0", b"(turn nan)\0", b"(dash inf)\0", b"(dash nan 10)\0"]:
        commands.execute(w, p, junk)
    assert p.angle_body_next == body and not p.dash_pending and p.turn_count == 0
    commands.execute(w, p, b"(turn 30)\0")
    assert p.turn_count == 1 and p.angle_body_next != body


def test_long_junk_is_not_memoised():
    """Hostile 8 KB datagrams must not pile up in the command cache (soak memory check)."""
    w = _world()
    p = roster.add_player(w, "A", 15.0, False)
    commands._CACHE.clear()
    for i in range(50):
        commands.execute(w, p, b"(dash %d)" % i + b" " * 4000 + b"\0")
    assert not any(len(k) > commands._CACHE_MAX_LEN for k in commands._CACHE)
    commands.execute(w, p, b"(turn 10)\0")
    assert b"(turn 10)\0" in commands._CACHE


def test_ball_bounces_off_a_goal_post():
    """A ball rolling along y = post centre into the post at (52.44, 7.07) stops at the post's
    edge (post radius 0.06 + ball size 0.085), comes back by the rest of its move and keeps its
    speed, reversed and decayed; far from the goal lines the plain move applies."""
    w = _world(ball_rand=0.0)
    b = w.ball
    b.x, b.y, b.vx, b.vy = 52.0, 7.07, 1.0, 0.0
    physics._inc(w, b)
    edge = 52.44 - 0.145
    assert b.x == pytest.approx(edge - (52.0 + 1.0 - edge), abs=1e-6)
    assert b.y == pytest.approx(7.07, abs=1e-6)
    assert (b.vx, b.vy) == (pytest.approx(-0.94), pytest.approx(0.0, abs=1e-9))
    b.x, b.y, b.vx, b.vy = 10.0, 3.0, 1.0, 0.5
    physics._inc(w, b)
    assert (b.x, b.y, b.vx, b.vy) == (11.0, 3.5, 0.94, 0.47)


def test_player_running_into_a_post_is_flagged():
    w = _world(player_rand=0.0)
    p = roster.add_player(w, "A", 15.0, False)
    p.x, p.y, p.vx, p.vy = -52.0, -7.07, -0.8, 0.0
    physics._inc(w, p)
    assert p.collided & physics.COLLIDE_POST
    assert ((p.x + 52.44) ** 2 + (p.y + 7.07) ** 2) ** 0.5 >= 0.06 + p.ptype.player_size - 1e-9


def test_sense_body_tail_follows_the_counters():
    """sense_body reuses its tail while the values in it stay the same, and only then."""
    w = _world()
    p = roster.add_player(w, "A", 15.0, False)
    first = sense_body_message(w, p)
    assert sense_body_message(w, p) == first
    commands.execute(w, p, b"(turn_neck 10)(say hi)\0")
    p.collided = physics.COLLIDE_BALL
    text = sense_body_message(w, p).decode()
    assert "(say 1) (turn_neck 1)" in text and "(collision (ball))" in text
    p.collided = 0
    p.tackle_expires = 3
    assert "(tackle (expires 3) (count 0)) (collision none)" in sense_body_message(w, p).decode()


def test_held_datagrams_to_a_dead_client_end_its_session_once():
    """A cycle's datagrams to a client are queued and sent in one burst; when the first send
    fails at once (uvloop calls error_received from inside sendto for ECONNREFUSED), the
    session ends once and the rest is dropped: no recursion through close -> flush."""
    from server.clients import Kind
    from server.network import Session

    errors = []

    def on_error(s, exc):
        errors.append(exc)
        s.close()

    class DeadTransport:
        sent = 0

        def sendto(self, data):
            self.sent += 1
            s.error_received(ConnectionRefusedError())

        def close(self):
            pass

    s = Session(Kind.PLAYER, None, ("127.0.0.1", 9), 15.0, lambda *_: None, on_error)
    t = DeadTransport()
    s.connection_made(t)
    for i in range(50):
        s.send(b"(see %d)\0" % i)
    assert t.sent == 0 and len(s.outbox) == 50
    s.flush()
    assert t.sent == 1 and len(errors) == 1 and s.closed and not s.outbox
    s.send(b"(think)\0")  # a closed session drops what it is given
    assert t.sent == 1


def test_a_failing_close_still_stops_the_server():
    """SIGTERM runs Server.stop: even if closing a session raises, run() is told to end, so a
    server whose launcher died cannot live on as an orphan (one did, while a close bug existed)."""
    import asyncio

    from server.app import Server

    class Broken:
        def close(self):
            raise RecursionError("close -> release -> send -> close")

    async def main():
        server = Server(ServerParam(), PlayerParam(), seed=1)
        server.stopped = asyncio.Event()
        server.core.clients.all.append(Broken())
        with pytest.raises(RecursionError):
            server.stop()
        return server.stopped.is_set()

    assert asyncio.run(main())


def test_a_discarded_players_done_closes_its_session():
    """A monitor's dispdiscard disables a player but keeps its socket; the next datagram it
    sends, even a bare (done), closes the session (as every executed datagram of a disabled
    player does)."""
    from server.clients import Client, Kind

    from .core_kit import make_core

    core = make_core(seed=1)
    clients = []
    for i, team in enumerate(("keepers", "takers")):
        p = roster.add_player(core.world, team, 15.0, False)
        c = Client(Kind.PLAYER, p, ("127.0.0.1", 9000 + i), 15.0)
        core.add(c)
        clients.append(c)
    gone, kept = clients
    gone.obj.enabled = False  # what monitor.handle does on (dispdiscard 1 1)
    core.world.refresh_on_pitch()
    for c in clients:
        core.receive(c, b"(done)\0")
    core.run_buffered()
    assert gone.closed and gone not in core.clients.all
    assert core.clients.players[gone.obj.index] is None and core.clients.active == [kept]
    assert not kept.closed and kept.obj.done
