"""The referees the server runs (rcssserver ``src/referee.cpp``), as far as keepaway and a plain
kick-off need them.

``standard_referees(world)`` builds the list rcssserver would: none with ``coach`` on and
``coach_w_referee`` off (the trainer is the referee then); otherwise the set-play referee, the
ball-stuck referee and, with ``keepaway`` on, the keepaway referee (``server.keepaway``).  Offside,
touch lines, goals, fouls, cards, half time and penalties of a full 11v11 game are not
implemented (see docs/server.md).
"""

from __future__ import annotations

from typing import Any

from .game_control import SET_PLAYS, drop_ball, set_play_mode
from .world import Player, World


class SetPlayReferee:
    """``FreeKickRef`` in short: a kick during a set play (other than a goal kick) starts play_on."""

    def kick_taken(self, world: World, p: Player, accel: float) -> None:
        if world.play_mode in SET_PLAYS and not world.play_mode.startswith("goal_kick"):
            set_play_mode(world, "play_on")

    def analyse(self, world: World) -> None:
        return None


class BallStuckReferee:
    """``BallStuckRef``: in play_on, a ball that stays within ``ball_stuck_area`` of one point for
    ``drop_ball_time`` cycles is dropped where it is (also active in keepaway)."""

    def __init__(self) -> None:
        self.x = 0.0
        self.y = 0.0
        self.count = 0

    def analyse(self, world: World) -> None:
        sp = world.sp
        if sp.ball_stuck_area <= 0.0 or sp.drop_ball_time <= 0:
            return
        b = world.ball
        if world.play_mode != "play_on":
            self.x, self.y = b.x, b.y
            self.count = 0
            return
        dx = b.x - self.x
        dy = b.y - self.y
        if dx * dx + dy * dy <= sp.ball_stuck_area * sp.ball_stuck_area:
            self.count += 1
            if self.count >= sp.drop_ball_time:
                self.x, self.y = b.x, b.y
                self.count = 0
                drop_ball(world, b.x, b.y, referee=True)
        else:
            self.x, self.y = b.x, b.y
            self.count = 0


def standard_referees(world: World) -> list[Any]:
    sp = world.sp
    if sp.coach and not sp.coach_w_referee:
        return []
    refs: list[Any] = [SetPlayReferee(), BallStuckReferee()]
    if sp.keepaway:
        from .keepaway import KeepawayReferee
        refs.append(KeepawayReferee(world))
    return refs
