"""Trainer and online-coach command handling on a constructed world, checked against the
replies captured from rcssserver 19 (conformance/trainer_v15.txt, bad_input_trainer.txt)."""

import math

import pytest

from server.trainer import OnlineCoach, accept_online_coach, accept_trainer
from server.world import World
from tests.test_monitor_show import capture_world


def make_world(**sp_over) -> World:
    """One player, Keepers 1, at (-5, -5), as in trainer_v15.txt."""
    w = capture_world(**sp_over)
    for p in w.players:
        p.enabled, p.version, p.team = False, 0.0, ""
    p = w.player("l", 1)
    p.team, p.version, p.enabled, p.goalie = "Keepers", 15.0, True, False
    p.x, p.y = -5.0, -5.0
    w.team_l, w.team_r = "Keepers", ""
    w.refresh_on_pitch()
    return w


def b(s: str) -> bytes:
    return s.encode() + b"\0"


def run(t, w, cmd: str) -> list[str]:
    return [r.rstrip(b"\0").decode() for r in t.handle(w, b(cmd))]


@pytest.fixture
def trainer_world():
    w = make_world(coach=True)
    t, replies = accept_trainer(w, b("(init (version 15))"), False)
    assert t is not None
    assert replies[0] == b"(init ok)\0"
    assert replies[1].startswith(b"(server_param (audio_cut_dist 50)")
    assert replies[2].startswith(b"(player_param ")
    assert len(replies) == 3 + 18
    return t, w


def test_trainer_session_as_captured(trainer_world):
    t, w = trainer_world
    assert run(t, w, "(eye on)") == ["(ok eye on)"]
    look = "((g r) 52.5 0) ((g l) -52.5 0) ((b) 0 0 0 0) ((p \"Keepers\" 1) -5 -5 0 0 0 0)"
    assert t.see_global(w) == b(f"(see_global 0 {look})")
    assert run(t, w, "(look)") == [f"(ok look 0 {look})"]
    assert run(t, w, "(move (ball) 0 0)") == ["(ok move)"]
    assert run(t, w, "(ear on)") == ["(ok ear on)"]
    assert run(t, w, "(team_names)") == ["(ok team_names (team l Keepers))\n"]
    assert run(t, w, "(check_ball)") == ["(ok check_ball 0 in_field)"]
    assert run(t, w, "(change_mode play_on)") == ["(ok change_mode)"]
    assert w.play_mode == "play_on" and w.referee_out[-1] == "play_on"
    assert t.hear_referee(w, "play_on") == b("(hear referee 0 play_on)")
    assert run(t, w, "(move (ball) 5 5 0 1 -1)") == ["(ok move)"]
    assert (w.ball.x, w.ball.y, w.ball.vx, w.ball.vy) == (5, 5, 1, -1)
    assert run(t, w, "(move (player Keepers 1) -3 3 90 0 0)") == ["(ok move)"]
    p = w.player("l", 1)
    assert (p.x, p.y, p.angle_body) == (-3, 3, math.radians(90))
    assert b"((p \"Keepers\" 1) -3 3 0 0 90 0)" in t.see_global(w)
    assert run(t, w, "(recover)") == ["(ok recover)\n"]
    assert run(t, w, "(say hello_from_trainer)") == ["(ok say)"]
    assert w.coach_says[-1] == ("referee", "hello_from_trainer")
    assert t.hear_coach(w, "referee", "hello_from_trainer") == b('(hear 0 referee "hello_from_trainer")')
    assert run(t, w, "(change_player_type Keepers 1 3)") == ["(ok change_player_type Keepers 1 3)"]
    assert p.type_id == 3
    assert run(t, w, "(change_mode drop_ball)") == ["(ok change_mode)"]
    assert run(t, w, "(eye off)") == ["(ok eye off)"]
    assert not t.eye
    assert run(t, w, "(start)") == ["(ok start)"]
    assert run(t, w, "(bye)") == ["(error unknown_command)"]
    assert run(t, w, "(done)") == [] and t.done


BAD = [
    ("(foo)", "(error unknown_command)"),
    ("(move)", "(error illegal_object_form)"),
    ("(move (ball))", "(error illegal_object_form)"),
    ("(move (ball) a b)", "(error illegal_object_form)"),
    ("(move (ball) 1 2 3 4)", "(error illegal_command_form)"),
    ("(move (player Nobody 1) 0 0)", "(ok move)"),
    ("(move (player Keepers 99) 0 0)", "(error illegal_object_form)"),
    ("(change_mode nonsense)", "(error illegal_mode)"),
    ("(change_mode)", "(error illegal_command_form)"),
    ("(change_player_type Keepers 1 99)", "(error out_of_range_player_type)"),
    ("(change_player_type Nobody 1 1)", "(warning no_team_found)"),
    ("(change_player_type Keepers 5 1)", "(warning no_such_player)"),
    ("(eye maybe)", "(error illegal_command_form)"),
    ("(ear maybe)", "(error illegal_command_form)"),
    ("(say)", "(error illegal_command_form)"),
    ('(say "quoted")', "(error illegal_command_form)"),
    ("(init (version 15))", "(error unknown_command)"),
    ("(dash 10)", "(error unknown_command)"),
    ("garbage", "(error illegal_command_form)"),
    ("", "(error illegal_command_form)"),
]


@pytest.mark.parametrize("cmd,reply", BAD)
def test_trainer_bad_input(trainer_world, cmd, reply):
    t, w = trainer_world
    assert run(t, w, cmd) == [reply]


def test_trainer_unbalanced_look_still_answers(trainer_world):
    t, w = trainer_world
    assert run(t, w, "(look")[0].startswith("(ok look 0 ((g r) 52.5 0)")
    assert run(t, w, "(look))")[0].startswith("(ok look 0 ")


def test_trainer_missing_nul_warns(trainer_world):
    t, w = trainer_world
    assert t.handle(w, b"(check_ball)") == [b"(warning message_not_null_terminated)\0",
                                            b"(ok check_ball 0 in_field)\0"]


def test_trainer_binary_garbage_is_refused_and_changes_nothing(trainer_world):
    t, w = trainer_world
    before = [(p.x, p.y) for p in w.players]
    unterminated = b"(warning message_not_null_terminated)\0"
    for data, error in ((b"\xff\xfe(\x00", b"(error illegal_command_form)\0"),
                        (b"(" * 9000, b"(error illegal_command_form)\0"),
                        (b"(move (ball) 1e999 nan)", b"(error illegal_object_form)\0")):
        replies = t.handle(w, data)
        assert replies[-1] == error and replies[:-1] in ([], [unterminated]), (data[:20], replies)
    # a player of a team nobody has: nothing to move (a single answer, no exception)
    assert len(t.handle(w, b"(move (player \xff 1) 1 1)")) == 2
    assert (w.ball.x, w.ball.y) == (0.0, 0.0)
    assert [(p.x, p.y) for p in w.players] == before
    assert run(t, w, "(move (ball) 1 2)") == ["(ok move)"]  # the session still works
    assert (w.ball.x, w.ball.y) == (1.0, 2.0)


def test_trainer_refusals():
    w = make_world()
    assert accept_trainer(w, b("(init (version 15))"), False) == (
        None, [b("(error connected_offline_coach_without_coach_mode)")])
    w = make_world(coach=True)
    assert accept_trainer(w, b("(init (version 15))"), True) == (
        None, [b("(error already_have_offline_coach)")])
    assert accept_trainer(w, b("(init (version 0.5))"), False)[1] == [b("(error illegal_command_form)")]
    t, r = accept_trainer(w, b("(init)"), False)
    assert t.version == 3.0 and r == [b("(init ok)")]


def test_ball_velocity_needs_five_numbers(trainer_world):
    t, w = trainer_world
    assert run(t, w, "(move (ball) 1 2 3 4)") == ["(error illegal_command_form)"]
    assert run(t, w, "(move (ball) 1 2 0 3 4)") == ["(ok move)"]
    assert (w.ball.vx, w.ball.vy) == (3, 4)


def test_online_coach_init_and_commands():
    w = make_world()
    assert accept_online_coach(w, b("(foo)"), []) == (None, [b("(error illegal_command_form)")])
    assert accept_online_coach(w, b("(init)"), []) == (None, [b("(error illegal_command_form)")])
    assert accept_online_coach(w, b("(init Nobody (version 15))"), []) == (None, [b("(error no_such_team)")])
    c, r = accept_online_coach(w, b("(init Keepers (version 15))"), [])
    assert isinstance(c, OnlineCoach) and r[0] == b("(init l ok)") and len(r) == 3 + 18
    assert accept_online_coach(w, b("(init Keepers (version 15))"), [c]) == (
        None, [b("(error already_have_coach)")])
    assert accept_online_coach(w, b("(init Keepers (version 4))"), [])[1] == [b("(error illegal_client_version)")]
    assert run(c, w, "(eye on)") == ["(ok eye on)"]
    assert run(c, w, '(say (freeform "hello"))') == ["(ok say)"]
    assert w.coach_says[-1] == ("online_coach_left", '(freeform "hello")')
    assert run(c, w, "(say (nonsense))") == ["(error could_not_parse_say)"]
    assert run(c, w, "(foo)") == ["(error unknown_command)"]
    assert run(c, w, "(look)")[0].startswith("(ok look 0 ((g r)")
    assert c.hear_referee(w, "play_on") == b("(hear 0 referee play_on)")
    w.change_play_mode("play_on")
    w.time = 30
    assert run(c, w, '(say (freeform "late"))') == ["(error cannot_say_freeform_while_playon)"]


def test_stranger_on_trainer_port_gets_rcssserver_answers():
    """bad_input_trainer.txt / bad_input_player_monitor.txt: a non-init datagram from an
    address without a session."""
    w = make_world(coach=True)
    for cmd in ("(look)", "(change_mode play_on)"):
        assert accept_trainer(w, b(cmd), True) == (None, [b("(error already_have_offline_coach)")])
    assert accept_trainer(make_world(), b("(look)"), False) == (
        None, [b("(error connected_offline_coach_without_coach_mode)")])


def _core_with_clients(tmp_path):
    """The server's core (no sockets) with one player, a trainer and an online coach."""
    from protocol.params import ServerParam
    from server import roster
    from server.clients import Client, Kind
    from server.gamelog import Logs

    from .core_kit import make_core

    sp = ServerParam()
    for k, v in dict(coach=True, text_log_dir=str(tmp_path), text_log_fixed=True,
                     text_log_fixed_name="t", game_logging=False).items():
        sp.set(k, v)
    core = make_core(sp, seed=1)
    w = core.world
    core.logs = Logs(w)
    p = roster.add_player(w, "Keepers", 15.0, False)
    t, _ = accept_trainer(w, b("(init (version 15))"), False)
    c, _ = accept_online_coach(w, b("(init Keepers (version 15))"), [])
    clients = [Client(kind, obj, ("127.0.0.1", 9), obj.version)
               for kind, obj in ((Kind.PLAYER, p), (Kind.TRAINER, t), (Kind.COACH, c))]
    for x in clients:
        core.add(x)
    return (core, *clients)


def test_change_mode_announced_before_ok(tmp_path):
    """rcssserver: the referee's (hear T referee MODE) reaches everyone (trainer with ear on
    included) before the trainer's (ok change_mode)."""
    core, ps, ts, _cs = _core_with_clients(tmp_path)
    core.execute(ts, b("(ear on)"))
    ts.outbox.clear()
    order = []
    ps.send = lambda d: order.append(("player", d))
    ts.send = lambda d: order.append(("trainer", d))
    core.execute(ts, b("(change_mode play_on)"))
    assert order == [("player", b("(hear 0 referee play_on)")),
                     ("trainer", b("(hear referee 0 play_on)")),  # the trainer form
                     ("trainer", b("(ok change_mode)"))]
    core.close()


def test_text_log_records_player_trainer_and_coach_commands(tmp_path):
    core, ps, ts, cs = _core_with_clients(tmp_path)
    core.execute(ps, b("(dash 10)"))
    core.execute(ts, b("(change_mode play_on)"))
    core.execute(cs, b("(look)"))
    core.close()
    assert (tmp_path / "t.rcl").read_text() == (
        "0,0\tRecv Keepers_1: (dash 10)\n"
        "0,0\tRecv Coach: (change_mode play_on)\n"
        "0,0\t(referee play_on)\n"
        "0,0\tRecv Keepers_Coach: (look)\n")


def test_trainer_move_separates_overlapping_players(trainer_world):
    """Stadium::movePlayer runs collisions(): a player moved onto another is pushed apart."""
    t, w = trainer_world
    q = w.player("r", 1)
    q.team, q.version, q.enabled = "Takers", 15.0, True
    w.refresh_on_pitch()
    w.team_r = "Takers"
    q.x, q.y = 10.0, 10.0
    assert run(t, w, "(move (player Keepers 1) 10.1 10)") == ["(ok move)"]
    p = w.player("l", 1)
    assert p.x > 10.1 and q.x < 10.0  # both moved, along the line between them
    assert math.hypot(p.x - q.x, p.y - q.y) > 0.1 + 0.4


def test_drop_ball_brings_players_back_into_the_field():
    """Stadium::placePlayersInField on a drop ball; the referee's drop (awardDropBall) also
    takes the ball out of a penalty area, a monitor's (Stadium::dropBall) does not."""
    from server.game_control import drop_ball

    w = make_world()
    spots = {("l", 1): (80.0, 10.0), ("l", 2): (0.0, -50.0), ("l", 3): (60.0, 45.0),
             ("l", 4): (-57.0, 38.0)}
    for (side, unum), (x, y) in spots.items():
        p = w.player(side, unum)
        p.enabled, p.version, p.team = True, 15.0, "Keepers"
        p.x, p.y = x, y
        p.vx = 0.5
    w.refresh_on_pitch()
    w.change_play_mode("play_on")
    drop_ball(w, 50.0, 0.0)
    assert (w.ball.x, w.ball.y) == (50.0, 0.0) and w.play_mode == "play_on"
    assert [(w.player(s, u).x, w.player(s, u).y) for s, u in spots] == [
        (57.5, 10.0), (0.0, -39.0), (57.5, 39.0), (-57.0, 38.0)]
    assert w.player("l", 1).vx == 0.5
    drop_ball(w, 50.0, 0.0, referee=True)
    assert (w.ball.x, w.ball.y) == (36.0 - 1e-10, -20.16 - 1e-10)
    drop_ball(w, -70.0, 5.0, referee=True)
    assert (w.ball.x, w.ball.y) == (-36.0 + 1e-10, 20.16 + 1e-10)


@pytest.mark.parametrize("depth, where", [(0.0, "goal"), (2.2, "goal"), (2.44, "goal"),
                                          (2.45, "out_of_field"), (-0.01, "in_field")])
def test_check_ball_goal_is_the_drawn_goal_deep(trainer_world, depth, where):
    """rcssserver's ballPosInfo measures a goal with ServerParam::GOAL_DEPTH (2.44 m) from one
    ball size behind the goal line, on both sides, edges included."""
    t, w = trainer_world
    for sign, side in ((1.0, "r"), (-1.0, "l")):
        w.ball.x, w.ball.y = sign * (52.5 + w.sp.ball_size + depth), 7.0
        want = f"goal_{side}" if where == "goal" else where
        assert run(t, w, "(check_ball)") == [f"(ok check_ball 0 {want})"]


@pytest.mark.parametrize("version, trainer_hears, coach_hears", [
    (15.0, '(hear 0 (p "Keepers" 1 goalie) "hi (x)")', '(hear 0 (p "Keepers" 1 goalie) "hi (x)")'),
    (7.0, '(hear 0 (p "Keepers" 1 goalie) "hi (x)")', '(hear 0 (p "Keepers" 1 goalie) "hi (x)")'),
    (6.0, "(hear (player Keepers 1) 0 hi (x))", "(hear 0 (player Keepers 1) hi (x))"),
    (5.0, "(hear (player Keepers 1) 0 hi (x))", "(hear 0 (player Keepers 1) hi (x))"),
])
def test_coaches_hear_players_as_rcssserver_names_them(version, trainer_hears, coach_hears):
    """Player::name / shortName (rcssserver src/player.cpp) in the coaches' serializers
    (src/serializercoachstdv1.cpp, v7; src/serializeronlinecoachstdv1.cpp, v7): the short name
    with its goalie mark from v7, the long name before; the trainer's v1-v6 hears put it first."""
    w = make_world(coach=True)
    p = w.player("l", 1)
    p.goalie = True
    t, _ = accept_trainer(w, b(f"(init (version {version}))"), False)
    t.ear = True
    assert t.hear_player(w, p, "hi (x)") == b(trainer_hears)
    c = OnlineCoach(version, "l", "")
    assert c.hear_player(w, p, "hi (x)") == b(coach_hears)
    assert t.hear_coach(w, "online_coach_left", "go") == b(
        '(hear 0 online_coach_left "go")' if version >= 7 else "(hear online_coach_left 0 go)")
