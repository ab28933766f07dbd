"""Game control: what changes the play mode or puts the ball and the players somewhere
(rcssserver's ``Stadium`` methods ``changePlayMode``, ``kickOff``, ``movePlayer``, ``dropBall``,
``callFoul``, ``ballPosInfo`` and the referees' ``awardDropBall``).

One module for the three kinds of clients and referees that control a game: the trainer's and
the monitors' commands (``server.trainer``, ``server.monitor``) and the referees
(``server.referees``, ``server.keepaway``).  Play-mode changes go through
:func:`set_play_mode`, so that every referee hears of them (``play_mode_changed`` hook).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from protocol.landmarks import (GOAL_DEPTH, GOAL_POST_RADIUS, PENALTY_AREA_LENGTH, PENALTY_AREA_WIDTH,
                                PITCH_LENGTH, PITCH_MARGIN, PITCH_WIDTH)
from server.physics import collisions
from server.see_math import DEG2RAD
from server.world import TEAM_SIZE

if TYPE_CHECKING:  # pragma: no cover
    from server.world import Player, World

SET_PLAYS = frozenset((
    "kick_off_l", "kick_off_r", "kick_in_l", "kick_in_r", "free_kick_l", "free_kick_r",
    "corner_kick_l", "corner_kick_r", "indirect_free_kick_l", "indirect_free_kick_r",
    "goal_kick_l", "goal_kick_r",
))
"""The set-play modes, which a kick other than a goal kick ends (``FreeKickRef``)."""

_HALF_L = PITCH_LENGTH * 0.5
_HALF_W = PITCH_WIDTH * 0.5


def set_play_mode(world: "World", mode: str) -> None:
    """Change the play mode (announced to everyone) and tell the referees, as
    ``Stadium::changePlayMode`` does."""
    world.change_play_mode(mode)
    for ref in world.referees:
        hook = getattr(ref, "play_mode_changed", None)
        if hook is not None:
            hook(world, mode)


def kick_off(world: "World") -> None:
    """``Stadium::kickOff``: keepaway goes straight to play_on; otherwise a kick-off at a half
    boundary, with the ball on the centre spot and stamina restored in normal time."""
    sp = world.sp
    if sp.keepaway:
        set_play_mode(world, "play_on")
        return
    half = sp.half_time_cycles
    normal = half * sp.nr_normal_halfs
    t = world.time
    extra = sp.extra_half_time_cycles
    if not (half <= 0 or (t <= normal and t % half == 0)
            or (t > normal and extra > 0 and (t - normal) % extra == 0)):
        return
    cur, length = (t - normal, extra) if t > normal else (t, half)
    if sp.nr_normal_halfs >= 0 and t < normal:
        world.recover_all()
    place_ball(world, 0.0, 0.0)
    left = length <= 0 or (cur // length) % 2 == 0
    set_play_mode(world, "kick_off_l" if left else "kick_off_r")


def place_ball(world: "World", x: float, y: float, vx: float = 0.0, vy: float = 0.0) -> None:
    """Put the ball somewhere with a given velocity and no acceleration; nobody holds it."""
    b = world.ball
    b.x, b.y, b.vx, b.vy, b.ax, b.ay = x, y, vx, vy, 0.0, 0.0
    world.ball_holder = None


def move_player(world: "World", side: str | None, unum: int, x: float, y: float,
                body: float | None = None, vel: tuple[float, float] | None = None) -> bool:
    """``Stadium::movePlayer``: place a connected player, optionally turning it (``body`` in
    degrees, taken to radians as ``Deg2Rad``) and setting its velocity (acceleration kept), then
    separate colliding objects.  False if there is
    no such player."""
    if side not in ("l", "r") or not 1 <= unum <= TEAM_SIZE:
        return False
    p = world.player(side, unum)
    if p.version <= 0:
        return False
    p.x, p.y = x, y
    if body is not None:
        p.angle_body = p.angle_body_next = body * DEG2RAD
    if vel is not None:
        p.vx, p.vy = vel
    collisions(world)
    return True


def _clamp_to_pitch(x: float, y: float) -> tuple[float, float]:
    """``Referee::truncateToPitch``."""
    return (max(-_HALF_L, min(_HALF_L, x)), max(-_HALF_W, min(_HALF_W, y)))


_FIELD_HALF_L = _HALF_L + PITCH_MARGIN
_FIELD_HALF_W = _HALF_W + PITCH_MARGIN
_PENALTY_X = _HALF_L - PENALTY_AREA_LENGTH
_PENALTY_HALF_W = PENALTY_AREA_WIDTH * 0.5
_EPS = 1.0e-10


def place_players_in_field(world: "World") -> None:
    """``Stadium::placePlayersInField``: an enabled player outside the pitch plus its margin
    goes to the nearest edge of that area (velocity kept)."""
    hl, hw = _FIELD_HALF_L, _FIELD_HALF_W
    for p in world.players:
        if not p.enabled or (-hl <= p.x <= hl and -hw <= p.y <= hw):
            continue
        x, y = p.x, p.y
        if min(abs(x + hl), abs(x - hl)) < min(abs(y + hw), abs(y - hw)):  # RArea::nearestEdge
            p.x, p.y = (-hl if abs(x + hl) < abs(x - hl) else hl), min(max(y, -hw), hw)
        else:
            p.x, p.y = min(max(x, -hl), hl), (-hw if abs(y + hw) < abs(y - hw) else hw)


def _out_of_penalty(x: float, y: float) -> tuple[float, float]:
    """``Referee::moveOutOfPenalty(NEUTRAL, pos)``."""
    if x <= -_PENALTY_X and abs(y) <= _PENALTY_HALF_W:
        x = -_PENALTY_X + _EPS
        y = _PENALTY_HALF_W + _EPS if y > 0 else -_PENALTY_HALF_W - _EPS
    if x >= _PENALTY_X and abs(y) <= _PENALTY_HALF_W:
        x = _PENALTY_X - _EPS
        y = _PENALTY_HALF_W + _EPS if y > 0 else -_PENALTY_HALF_W - _EPS
    return x, y


def drop_ball(world: "World", x: float, y: float, referee: bool = False) -> None:
    """``Stadium::dropBall`` (a monitor's drop) or, with ``referee``, ``Referee::awardDropBall``
    (also out of the penalty areas): ball placed inside the pitch, drop_ball, players brought
    back into the field, then play_on."""
    x, y = _clamp_to_pitch(x, y)
    if referee:
        x, y = _out_of_penalty(x, y)
    place_ball(world, x, y)
    set_play_mode(world, "drop_ball")
    place_players_in_field(world)
    set_play_mode(world, "play_on")


def call_foul(world: "World", side: str, x: float, y: float) -> None:
    """``Stadium::callFoul``: a free kick for ``side`` at the given spot."""
    world.announce("foul_" + ("r" if side == "l" else "l"))
    place_ball(world, *_clamp_to_pitch(x, y))
    set_play_mode(world, "free_kick_" + side)
    place_players_in_field(world)


def ball_pos_info(world: "World") -> str:
    """``Stadium::ballPosInfo`` (rcssserver ``src/stadium.cpp``): in_field, goal_l, goal_r or
    out_of_field.  A goal is the box ``ServerParam::GOAL_DEPTH`` (2.44 m) deep behind the goal
    line, one ball size out, ``goal_width + goal_post_radius`` wide, edges included
    (``RArea::inArea`` of ``src/object.h``, its bounds computed as there)."""
    sp = world.sp
    bx, by = world.ball.x, world.ball.y
    gy = (sp.goal_width + GOAL_POST_RADIUS) * 0.5
    centre = (PITCH_LENGTH + GOAL_DEPTH) * 0.5 + sp.ball_size
    if -gy <= by <= gy and centre - GOAL_DEPTH * 0.5 <= abs(bx) <= centre + GOAL_DEPTH * 0.5:
        return "goal_l" if bx < 0 else "goal_r"
    if abs(bx) > _HALF_L + sp.ball_size or abs(by) > _HALF_W + sp.ball_size:
        return "out_of_field"
    return "in_field"


def substitute(world: "World", p: "Player", type_id: int) -> None:
    """Change a player's heterogeneous type."""
    p.type_id = type_id
    p.ptype = world.types[type_id]
