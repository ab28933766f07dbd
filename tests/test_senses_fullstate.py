"""fullstate: rebuild the world from each fullstate rcssserver sent in
physics_norand_lowstamina_v15.txt and check ours is the same datagram; plus the version forms."""

from __future__ import annotations

import math

from pathlib import Path

from protocol.params import PlayerParam, PlayerType, ServerParam
from protocol.sexp import parse1
from server.fullstate import fullstate_message
from server.world import World
from tests.shared import CONFORMANCE

CAPTURE = CONFORMANCE / "physics_norand_lowstamina_v15.txt"
CLIENTS = {"L1": ("l", 1), "L2": ("l", 2)}


def captured():
    for line in CAPTURE.read_text().splitlines():
        parts = line.split(" ", 4)
        if len(parts) == 5 and parts[1] == "<" and parts[4].startswith("(fullstate "):
            yield parts[3].rstrip(":"), parts[4]


def world_from(client: str, msg: str):
    sp = ServerParam()
    w = World(sp, PlayerParam(), [PlayerType.default(sp)], seed=1)
    e = parse1(msg.encode())
    w.time = e[1]
    items = {x[0]: x for x in e[2:] if isinstance(x[0], str)}
    w.play_mode = items["pmode"][1]
    me = w.player(*CLIENTS[client])
    me.version = 15.0
    me.view_quality, me.view_width = items["vmode"][1], items["vmode"][2]
    (me.kick_count, me.dash_count, me.turn_count, me.catch_count, me.move_count,
     me.turn_neck_count, me.change_view_count, me.say_count) = items["count"][1:]
    arm = {a[0]: a[1:] for a in items["arm"][1:]}
    me.arm_movable, me.arm_expires, me.pointto_count = arm["movable"][0], arm["expires"][0], arm["count"][0]
    w.score_l, w.score_r = items["score"][1], items["score"][2]
    for obj in e[2:]:
        if not isinstance(obj[0], list):
            continue
        head = obj[0]
        if head == ["b"]:
            w.ball.x, w.ball.y, w.ball.vx, w.ball.vy = obj[1:5]
            continue
        side, unum = head[1], head[2]
        p = w.player(side, unum)
        p.enabled = True
        p.goalie = head[3] == "g"
        p.type_id = head[-1]
        p.x, p.y, p.vx, p.vy = obj[1:5]
        p.angle_body, p.angle_neck = math.radians(obj[5]), math.radians(obj[6])
        stamina = obj[7]
        p.stamina, p.effort, p.recovery, p.capacity = stamina[1:5]
        flags = obj[8:]
        p.tackle_expires = 1 if "t" in flags else 0
        p.kick_cycles = 0 if "k" in flags else -1
    return w, me


def test_every_captured_fullstate_is_reproduced():
    msgs = list(captured())
    assert len(msgs) > 100
    for client, msg in msgs:
        w, me = world_from(client, msg)
        assert fullstate_message(w, me) == (msg + "\0").encode(), msg


def test_version_forms():
    client, msg = next(captured())
    w, me = world_from(client, msg)
    w.player("r", 1).card = "yellow"
    me.version = 13.0
    out = fullstate_message(w, me).decode()
    assert "((p r 1 g) 3 -37 " in out and " (stamina 8000 1 1 130600))" in out
    me.version = 14.0
    assert "((p r 1 g 0) 3 -37 0 0 0 0 (stamina 8000 1 1 130600) y)" in fullstate_message(w, me).decode()
    me.version = 9.0
    out = fullstate_message(w, me).decode()
    assert out.startswith("(fullstate 0 (pmode before_kick_off) (vmode high normal) (count 0 0 0 0 0 0 0 0) (arm")
    assert " (stamina 8000 1 1)) " in out and "130600" not in out
    me.version = 18.0
    me.change_focus_count = 2
    out = fullstate_message(w, me).decode()
    assert "(count 0 0 0 0 0 0 0 0 2)" in out and "(focus_point 0 0) (stamina" in out
    me.version = 7.0
    out = fullstate_message(w, me).decode()
    assert out.startswith("(fullstate 0 (pmode before_kick_off) (vmode high normal) (score 0 0) (ball 0 0 0 0) (l_1 -3 -37 0 0 0 0 8000 1 1)")
    me.version = 4.0
    assert fullstate_message(w, me) is None
    w.play_mode, w.ball_holder, me.version = "free_kick_r", w.player("r", 1), 15.0
    assert "(pmode goalie_catch_ball_r)" in fullstate_message(w, me).decode()
