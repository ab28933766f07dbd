"""``fullstate_message(world, player) -> bytes`` (rcssserver ``src/fullstatesender.cpp``).

Sent right after sense_body to players of the sides with ``server::fullstate_l`` /
``fullstate_r`` on (the core decides who gets one; clients before v5 get nothing: ``None``).
Raw world coordinates for both teams (no mirroring), angles in degrees (``Rad2Deg`` of the
players' radians).

v8+ layout::

    (fullstate T (pmode PM) (vmode Q W) (count kick dash turn catch move turn_neck change_view say
     [change_focus]) (arm (movable M) (expires X) (target DIST DIR) (count N)) (score OUR THEIR)
     ((b) X Y VX VY) ((p l|r UNUM [g] TYPE) X Y VX VY BODY NECK [PDIST PDIR] [(focus_point D A)]
     (stamina S E R [C]) [t|k|f] [r|y]) ...)

v8-v13 print ``g`` *instead of* the type for a goalie, v14+ ``g TYPE``; v13+ add the stamina
capacity and ``t``/``k`` (tackling / kicked), v14+ also ``f`` (foul charged) and ``r``/``y``
(cards), v18+ ``change_focus`` and each player's focus point.  ``pmode`` reads
``goalie_catch_ball_l/r`` while a goalie holds the ball in a free kick.  v5-v7 use the old form
``(ball X Y VX VY)`` and ``(l_1 X Y VX VY BODY NECK STAMINA EFFORT RECOVERY)`` with values rounded
to 0.001 (and rcssserver's bug of reporting the right team's score as the left's).  Both forms
are written by ``protocol.fullstate``'s :class:`~protocol.fullstate.FullState`.
"""

from __future__ import annotations

import math
from typing import Any

from protocol.fullstate import FullState, FullStatePlayer
from server.see_math import RAD2DEG, quantize, rad2ideg_round

_Q3 = float.fromhex("0x1.0624de0000000p-10")  # the C++ float constant .001f, as a double


def _pmode(world: Any) -> str:
    holder = world.ball_holder
    if holder is not None and world.play_mode in ("free_kick_l", "free_kick_r"):
        return "goalie_catch_ball_" + world.play_mode[-1]
    return world.play_mode


def _arm_target(p: Any) -> tuple[float, float]:
    """Pointing target relative to the player's position and head: (distance, radians)."""
    if p.arm_expires <= 0:
        return 0.0, 0.0
    dx = p.arm_tx - p.x
    dy = p.arm_ty - p.y
    a = -(p.angle_body + p.angle_neck)
    rx = dx * math.cos(a) - dy * math.sin(a)
    ry = dx * math.sin(a) + dy * math.cos(a)
    return math.sqrt(rx * rx + ry * ry), (math.atan2(ry, rx) if (rx or ry) else 0.0)


def _flags(v: float, q: Any) -> tuple[str, ...]:
    """``t`` tackling, ``k`` kicked, ``f`` foul charged (v14+), then the card (v14+)."""
    out: tuple[str, ...] = ()
    if q.tackle_expires > 0:
        out = ("t",)
    elif q.kicked:
        out = ("k",)
    elif v >= 14.0 and q.foul_expires > 0:
        out = ("f",)
    if v >= 14.0:
        if q.card == "red":
            out += ("r",)
        elif q.card == "yellow":
            out += ("y",)
    return out


def _player_v8(v: float, q: Any) -> FullStatePlayer:
    return FullStatePlayer(
        q.side, q.unum, None if q.goalie and v < 14.0 else q.type_id, q.goalie, q.x, q.y, q.vx,
        q.vy, q.angle_body * RAD2DEG, q.angle_neck * RAD2DEG,
        (q.stamina, q.effort, q.recovery, q.capacity), _arm_target(q) if q.arm_expires > 0 else None,
        (q.focus_dist, q.focus_dir), _flags(v, q) if v >= 13.0 else ())


def _player_v5(q: Any) -> FullStatePlayer:
    """The v5-v7 player: no goalie or type; values rounded as ``FullStateSenderPlayerV5``."""
    return FullStatePlayer(
        q.side, q.unum, None, False, quantize(q.x, _Q3), quantize(q.y, _Q3), quantize(q.vx, _Q3),
        quantize(q.vy, _Q3), quantize(q.angle_body * RAD2DEG, _Q3),
        quantize(q.angle_neck * RAD2DEG, _Q3),
        (float(int(q.stamina)), quantize(q.effort, 0.0001), quantize(q.recovery, 0.0001)))


def fullstate_message(world: Any, player: Any) -> bytes | None:
    """The fullstate datagram (NUL-terminated) for ``player``, or None before v5."""
    v = player.version
    if v < 5.0:
        return None
    b = world.ball
    if v >= 8.0:
        p = player
        dist, head = _arm_target(p)
        ours, theirs = world.score_l, world.score_r
        if p.side == "r":
            ours, theirs = theirs, ours
        return FullState(
            world.time, _pmode(world), p.view_quality, p.view_width,
            (p.kick_count, p.dash_count, p.turn_count, p.catch_count, p.move_count,
             p.turn_neck_count, p.change_view_count, p.say_count, p.change_focus_count),
            (p.arm_movable, p.arm_expires, dist, rad2ideg_round(head), p.pointto_count),
            (ours, theirs), (b.x, b.y, b.vx, b.vy),
            [_player_v8(v, q) for q in world.players if q.enabled]).format(v)
    # FullStateSenderPlayerV5::sendScore reports the right team's score as the left's
    return FullState(
        world.time, _pmode(world), player.view_quality, player.view_width, (), None,
        (world.score_r if world.team_l else 0, 0),
        (quantize(b.x, _Q3), quantize(b.y, _Q3), quantize(b.vx, _Q3), quantize(b.vy, _Q3)),
        [_player_v5(q) for q in world.players if q.enabled]).format(v)
