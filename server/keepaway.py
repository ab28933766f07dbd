"""The server's built-in keepaway referee (``server::keepaway=true``), rcssserver's
``KeepawayRef``, applying the rules of :mod:`coach.rules` (those of the world's rules profile,
``World.rules.keepaway``).

The server registers one instance: ``world.referees.append(KeepawayReferee(world))``.  The
core calls ``analyse(world)`` after every step; play-mode changes made through
``server.game_control.set_play_mode`` call ``play_mode_changed(world, mode)`` (if a change bypasses
it, ``analyse`` notices the first play_on itself).  ``close(world)`` at shutdown closes the
``.kwy`` and renames a non-fixed ``incomplete.kwy`` as rcssserver does.

``bound`` (ours, ``python -m server --episodes N | --sim-hours H``; rcssserver has none): the
episode that reaches it is logged and announced with :data:`~protocol.coach.KEEPAWAY_END`
instead of the reset message, and no other starts, as the coach referee does, so that a run
refereed by the server also ends at a seeded episode whatever the machine's speed.
"""

from __future__ import annotations

import os
import time as _time
from typing import TYPE_CHECKING

from coach.rules import RESET_MESSAGE, EpisodeJudge, KwyWriter, Region, RunBound, start_layout
from protocol.coach import KEEPAWAY_END
from server.gamelog import rename_to_result
from server.game_control import place_ball, set_play_mode

if TYPE_CHECKING:  # pragma: no cover
    from server.world import World


class KeepawayReferee:
    """Episode start, end detection, reset and ``.kwy`` logging in play_on."""

    def __init__(self, world: "World") -> None:
        sp = world.sp
        self.region = Region(sp.keepaway_length, sp.keepaway_width)
        self.rules = world.rules.keepaway
        self.judge = EpisodeJudge.of(self.region, self.rules, sp)
        self.episode = 0
        self.start_time = 0
        self.keepers = 0
        self.takers = 0
        self.bound = RunBound()
        self.over = False
        self._ended = 0
        self._cycles = 0
        self._wall_start = _time.monotonic()
        self._started = _time.localtime()
        self.log: KwyWriter | None = None
        if sp.keepaway and sp.keepaway_logging:
            name = (sp.keepaway_log_fixed_name if sp.keepaway_log_fixed else "incomplete") + ".kwy"
            os.makedirs(sp.keepaway_log_dir or ".", exist_ok=True)
            self.log = KwyWriter(os.path.join(sp.keepaway_log_dir or ".", name), append=False)

    def play_mode_changed(self, world: "World", mode: str) -> None:
        if world.sp.keepaway and mode == "play_on" and self.episode == 0:
            self._first_episode(world)

    def _first_episode(self, world: "World") -> None:
        self.episode = 1
        self.keepers = sum(1 for p in world.players if p.enabled and p.side == "l")
        self.takers = sum(1 for p in world.players if p.enabled and p.side == "r")
        self.start_time = world.time
        if self.log is not None:
            self.log.header(self.keepers, self.takers, self.region)
        self.reset_field(world)

    def analyse(self, world: "World") -> None:
        sp = world.sp
        if not sp.keepaway:
            return
        if world.play_mode != "play_on":
            if sp.keepaway_start >= 0 and _time.monotonic() - self._wall_start > sp.keepaway_start:
                set_play_mode(world, "play_on")
            return
        if self.episode == 0:
            self._first_episode(world)
            return
        if self.over:
            return
        ball = (world.ball.x, world.ball.y)
        keepers: list = []
        takers: list = []
        for p in world.on_pitch:  # one pass, every cycle
            (keepers if p.side == "l" else takers).append((p.x, p.y))
        code = self.judge.judge(ball, keepers, takers)
        if code is None:
            return
        if self.log is not None:
            self.log.episode(self.start_time, world.time, code)
        self._ended += 1
        self._cycles += world.time - self.start_time
        self.episode += 1
        self.start_time = world.time
        if self.bound.reached(self._ended, self._cycles):
            self.over = True  # the players close this episode and leave
            world.announce(KEEPAWAY_END)
            return
        world.announce(RESET_MESSAGE)
        self.reset_field(world)

    def reset_field(self, world: "World") -> None:
        """Start layout (keepers rotated over three corners, takers in the fourth), ball 4 m in
        from its corner, velocities zeroed, body directions kept, stamina recovered (if the
        profile's referee does)."""
        keepers = [p for p in world.players if p.enabled and p.side == "l"]
        takers = [p for p in world.players if p.enabled and p.side == "r"]
        lay = start_layout(world.rng_referee, len(keepers), len(takers), self.region,
                           slots=self.keepers)
        for p, (x, y) in zip(keepers + takers, lay.keepers + lay.takers):
            p.x, p.y = x, y
            p.vx = p.vy = p.ax = p.ay = 0.0
        place_ball(world, *lay.ball)
        if self.rules.recover_at_reset:
            world.recover_all()
        self.judge.reset()

    def close(self, world: "World") -> str | None:
        """Close the ``.kwy``; rename a non-fixed log to the result name.  Returns its path."""
        if self.log is None:
            return None
        self.log.close()
        sp = world.sp
        if not sp.keepaway_log_fixed:
            self.log.path = rename_to_result(self.log.path, ".kwy", world, sp.keepaway_log_dated,
                                             sp.log_date_format, self._started)
        return self.log.path
