"""``sense_body`` in each protocol version's format (rcssserver ``src/bodysender.cpp``).

``sense_body_message(world, p)`` builds the datagram (with NUL): the values are computed here,
the layout of each version is ``protocol.sense_body``'s table.  Collision bits are cleared by
the caller after the periodic sense_body, as rcssserver does in ``doSendSenseBody``.
"""

from __future__ import annotations

from math import cos, sin, sqrt
from operator import itemgetter

from protocol.angles import normalize_angle
from protocol.sense_body import sense_body_format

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


_COLLISION = {0: "none"}
for _c in range(1, 8):
    _COLLISION[_c] = " ".join(name for bit, name in ((COLLIDE_BALL, "(ball)"),
                                                     (COLLIDE_PLAYER, "(player)"),
                                                     (COLLIDE_POST, "(post)")) if _c & bit)


def _layouts() -> dict[int, tuple[str, itemgetter, str, itemgetter]]:
    """Per version: the head's format and field getter, the tail's (from ``say`` on)."""
    out = {}
    for v in range(1, 20):
        (head, head_names), (tail, tail_names) = sense_body_format(v, "say")
        out[v] = (head, itemgetter(*head_names), tail, itemgetter(*tail_names))
    return out


_LAYOUTS = _layouts()


def sense_body_message(world: World, p: Player) -> bytes:
    """The sense_body datagram for player ``p`` at the current time."""
    vx = p.vx
    vy = p.vy
    arm_dist = 0.0
    arm_dir = 0
    if p.arm_expires > 0:  # the pointing target relative to the head, rounded to 0.1
        o = p.angle_body + p.angle_neck
        dx = p.arm_tx - p.x
        dy = p.arm_ty - p.y
        c = cos(-o)
        s = sin(-o)
        rx = dx * c - dy * s
        ry = dx * s + dy * c
        arm_dist = round(sqrt(rx * rx + ry * ry) * 10.0) * 0.1
        arm_dir = int(round(th(rx, ry) * _RAD2DEG * 10.0) * 0.1)
    side = p.attention_side
    v = int(p.version)
    head_fmt, head_of, tail_fmt, tail_of = _LAYOUTS[v]
    values = {
        "time": world.time, "view_quality": p.view_quality, "view_width": p.view_width,
        "stamina": p.stamina, "effort": p.effort, "capacity": p.capacity,
        "speed": round(sqrt(vx * vx + vy * vy) / 0.01) * 0.01,
        "speed_dir": speed_dir(p), "head_angle": head_angle(p),
        "kick": p.kick_count, "dash": p.dash_count, "turn": p.turn_count, "say": p.say_count,
        "turn_neck": p.turn_neck_count, "catch": p.catch_count, "move": p.move_count,
        "change_view": p.change_view_count, "change_focus": p.change_focus_count,
        "arm_movable": p.arm_movable, "arm_expires": p.arm_expires, "arm_dist": arm_dist,
        "arm_dir": arm_dir, "arm_count": p.pointto_count,
        "focus_target": "none" if side is None else "%s %d" % (side, p.attention_unum),
        "focus_count": p.attentionto_count, "tackle_expires": p.tackle_expires,
        "tackle_count": p.tackle_count, "collision": _COLLISION[p.collided & 7],
        "foul_charged": p.foul_expires, "card": p.card, "focus_dist": p.focus_dist,
        "focus_dir": p.focus_dir,
    }
    key = (v, tail_of(values))
    if key == p.body_key:  # the tail's counters and timers rarely change: reuse its text
        tail = p.body_tail
    else:
        tail = p.body_tail = tail_fmt % key[1]
        p.body_key = key
    return (head_fmt % head_of(values) + tail).encode("latin-1")
