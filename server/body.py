"""``sense_body`` in each protocol version's format (rcssserver ``src/bodysender.cpp``).

``sense_body_message(world, p)`` builds the datagram (with NUL).  Collision bits are cleared by
the caller after the periodic sense_body, as rcssserver does in ``doSendSenseBody``.
"""

from __future__ import annotations

from math import cos, sin, sqrt

from protocol.angles import normalize_angle

from .physics import th

from .world import COLLIDE_BALL, COLLIDE_PLAYER, COLLIDE_POST, Player, World


_RAD2DEG = 180.0 / 3.141592653589793
"""rcssserver's RAD2DEG: ``Rad2IDeg(a)`` is ``(int)(a * RAD2DEG)``, truncation toward zero."""


def head_angle(p: Player) -> int:
    """sense_body's ``head_angle``: ``Rad2IDeg(angleNeckCommitted())`` (bodysender.cpp)."""
    return int(p.angle_neck * _RAD2DEG)


def speed_dir(p: Player) -> int:
    """sense_body's direction of the velocity relative to the head: ``Rad2IDeg(normalize_angle(
    vel.th() - angleBodyCommitted() - angleNeckCommitted()))`` (bodysender.cpp)."""
    a = th(p.vx, p.vy) - p.angle_body - p.angle_neck
    if a < -3.141592653589793 or a > 3.141592653589793:
        a = normalize_angle(a)
    return int(a * _RAD2DEG)


_COLLISION = {0: " (collision none)"}
for _c in range(1, 8):
    _COLLISION[_c] = (" (collision" + (" (ball)" if _c & COLLIDE_BALL else "")
                      + (" (player)" if _c & COLLIDE_PLAYER else "")
                      + (" (post)" if _c & COLLIDE_POST else "") + ")")


def sense_body_message(world: World, p: Player) -> bytes:
    """The sense_body datagram for player ``p`` at the current time."""
    v = int(p.version)
    if v >= 14 and p.arm_expires == 0 and p.attention_side is None:
        return _v14(world, p, v)
    return _generic(world, p, v)


def _v14(world: World, p: Player, v: int) -> bytes:
    """The common case (v14+, not pointing, no attentionto target): the head in one format
    operation; the tail (counters that rarely change, timers, collisions) reused from the last
    message while its values are the same."""
    vx = p.vx
    vy = p.vy
    key = (p.say_count, p.turn_neck_count, p.catch_count, p.move_count, p.change_view_count,
           p.arm_movable, p.pointto_count, p.attentionto_count, p.tackle_expires,
           p.tackle_count, p.collided & 7, p.foul_expires, p.card, v, p.change_focus_count,
           p.focus_dist, p.focus_dir)
    if key == p.body_key:
        tail = p.body_tail
    else:
        tail = (" (say %d) (turn_neck %d) (catch %d) (move %d) (change_view %d)%s"
                " (arm (movable %d) (expires 0) (target 0 0) (count %d))"
                " (focus (target none) (count %d)) (tackle (expires %d) (count %d))%s"
                " (foul (charged %d) (card %s))%s)\0") % (
            key[0], key[1], key[2], key[3], key[4],
            (" (change_focus %d)" % p.change_focus_count) if v >= 18 else "",
            key[5], key[6], key[7], key[8], key[9], _COLLISION[key[10]], key[11], key[12],
            (" (focus_point %g %g)" % (p.focus_dist, p.focus_dir)) if v >= 18 else "")
        p.body_key = key
        p.body_tail = tail
    text = ("(sense_body %d (view_mode %s %s) (stamina %g %g %g) (speed %g %d) (head_angle %d)"
            " (kick %d) (dash %d) (turn %d)%s") % (
        world.time, p.view_quality, p.view_width, p.stamina, p.effort, p.capacity,
        round(sqrt(vx * vx + vy * vy) / 0.01) * 0.01, speed_dir(p),
        head_angle(p), p.kick_count, p.dash_count, p.turn_count, tail)
    return text.encode("latin-1")


def _generic(world: World, p: Player, v: int) -> bytes:
    speed = sqrt(p.vx * p.vx + p.vy * p.vy)
    q_speed = round(speed / 0.01) * 0.01
    out = [f"(sense_body {world.time} (view_mode {p.view_quality} {p.view_width})"]
    if v >= 13:
        out.append(" (stamina %g %g %g)" % (p.stamina, p.effort, p.capacity))
    else:
        out.append(" (stamina %g %g)" % (p.stamina, p.effort))
    if v >= 6:
        out.append(" (speed %g %d)" % (q_speed, speed_dir(p)))
    else:
        out.append(" (speed %g)" % q_speed)
    if v >= 5:
        out.append(f" (head_angle {head_angle(p)})")
    out.append(f" (kick {p.kick_count}) (dash {p.dash_count}) (turn {p.turn_count})"
               f" (say {p.say_count})")
    if v >= 5:
        out.append(f" (turn_neck {p.turn_neck_count})")
    if v >= 7:
        out.append(f" (catch {p.catch_count}) (move {p.move_count})"
                   f" (change_view {p.change_view_count})")
    if v >= 18:
        out.append(f" (change_focus {p.change_focus_count})")
    if v >= 8:
        dist = 0.0
        head_i = 0
        if p.arm_expires > 0:
            o = p.angle_body + p.angle_neck
            dx = p.arm_tx - p.x
            dy = p.arm_ty - p.y
            c = cos(-o)
            s = sin(-o)
            rx = dx * c - dy * s
            ry = dx * s + dy * c
            dist = round(sqrt(rx * rx + ry * ry) * 10.0) * 0.1
            head_i = int(round(th(rx, ry) * _RAD2DEG * 10.0) * 0.1)
        out.append(f" (arm (movable {p.arm_movable}) (expires {p.arm_expires})"
                   f" (target %g {head_i}) (count {p.pointto_count}))" % dist)
        if p.attention_side is None:
            out.append(f" (focus (target none) (count {p.attentionto_count}))")
        else:
            out.append(f" (focus (target {p.attention_side} {p.attention_unum})"
                       f" (count {p.attentionto_count}))")
        out.append(f" (tackle (expires {p.tackle_expires}) (count {p.tackle_count}))")
    if v >= 12:
        out.append(_COLLISION[p.collided & 7])
    if v >= 14:
        out.append(f" (foul (charged {p.foul_expires}) (card {p.card}))")
    if v >= 18:
        out.append(" (focus_point %g %g)" % (p.focus_dist, p.focus_dir))
    out.append(")\0")
    return "".join(out).encode("latin-1")
