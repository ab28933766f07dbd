"""Keepaway episodes run from the trainer's view: what the coach process decides each cycle.

Pure logic: fed one datagram from the server at a time (:meth:`KeepawayCoach.on_message`), it
returns the trainer commands to send; ``python -m coach`` only moves datagrams between it and
the socket, so a test can run the whole coach on a world in-process.  The rules (layout, end
test, log format) are :mod:`coach.rules`, shared with the server's built-in referee, so the two
give the same episodes (tests/test_coach_equivalence.py runs both on one game).
"""

from __future__ import annotations

import random
from typing import Callable

from protocol.coach import KEEPAWAY_END, ChangeMode, CoachCommand, CoachSay, MoveBall, MovePlayer
from protocol.params import ServerParam

from coach.rules import (RESET_MESSAGE, RULES_19, EpisodeJudge, KeepawayRules, KwyWriter, Region,
                         RunBound, start_layout)
from coach.session import Seen, parse_see_global, parse_team_names

OPENING = (CoachCommand("eye", "on").wire(), CoachCommand("ear", "on").wire())
"""Sent once the session is open: a see_global every cycle, and the referee's messages."""
_PLAY_ON = ChangeMode("change_mode", "play_on").wire()
_DONE = CoachCommand("done").wire()
_TEAM_NAMES = CoachCommand("team_names").wire()
_RECOVER = CoachCommand("recover").wire()


class KeepawayCoach:
    """Waits for the players, starts the first episode, then judges every cycle.

    ``sides`` maps team names to 'l'/'r' (from ``(team_names)``); keepers are the left team.
    With a ``bound``, the episode that reaches it is logged and announced with
    :data:`~protocol.coach.KEEPAWAY_END` instead of the reset; the coach then starts nothing
    more (``over``), so the log and every keeper's learning end at the same episode.
    ``rules`` is the rules profile's referee, ``sp`` the server's parameters (the possession
    radius is computed from them).
    """

    def __init__(self, region: Region, log: KwyWriter, rng: random.Random, wait_players: int,
                 sp: ServerParam, say: Callable[[str], None] | None = None,
                 bound: RunBound = RunBound(), rules: KeepawayRules = RULES_19) -> None:
        self.region = region
        self.log = log
        self.rng = rng
        self.wait_players = wait_players
        self.rules = rules
        self.judge = EpisodeJudge.of(region, rules, sp)
        self.sides: dict[str, str] = {}
        self.running = False
        self.keepers = 0
        self.takers = 0
        self.start_time = 0
        self.play_on = False
        self.episodes_done = 0
        self.bound = bound
        self.over = bound.reached(log.episodes, log.cycles)  # a coach restarted after the end
        self._say = say or (lambda _m: None)

    def _by_side(self, seen: Seen, side: str) -> list[tuple[int, float, float, float]]:
        out: list[tuple[int, float, float, float]] = []
        for team, players in seen.players.items():
            if self.sides.get(team) == side:
                out.extend(players)
        out.sort()
        return out

    def needs_team_names(self, seen: Seen) -> bool:
        return any(t not in self.sides for t in seen.players)

    def on_message(self, data: bytes) -> list[str]:
        """The commands answering one datagram from the server (without its NUL)."""
        if data.startswith(b"(see_global"):
            seen = parse_see_global(data)
            if seen is None:
                return []
            cmds = self.on_see(seen)
            if self.needs_team_names(seen):
                cmds.insert(0, _TEAM_NAMES)
            return cmds
        if data == b"(think)":
            return [_DONE]
        if data.startswith(b"(ok team_names"):
            self.sides.update(parse_team_names(data) or {})
        elif data.startswith(b"(hear referee "):
            # (hear referee T MSG): play-mode changes and referee events; anything but
            # play_on means play has stopped and the next cycle restarts it
            parts = data.decode("latin-1").rstrip(")").split()
            if len(parts) == 4:
                self.play_on = parts[3] == "play_on"
        return []

    def on_see(self, seen: Seen) -> list[str]:
        """Commands for this cycle: the reset after an episode end, or the first start."""
        if self.over:
            return []
        keepers = self._by_side(seen, "l")
        takers = self._by_side(seen, "r")
        if not self.running:
            if len(keepers) + len(takers) < self.wait_players or not keepers:
                return []
            self.running = True
            self.keepers, self.takers = len(keepers), len(takers)
            self.log.header(self.keepers, self.takers, self.region)
            self.start_time = seen.time
            cmds = self._reset(keepers, takers, announce=False)
            if not self.play_on:
                cmds.append(_PLAY_ON)
            return cmds
        code = self.judge.judge(seen.ball, [(x, y) for _u, x, y, _b in keepers],
                                [(x, y) for _u, x, y, _b in takers])
        cmds: list[str] = []
        if not self.play_on:
            cmds.append(_PLAY_ON)
        if code is None:
            return cmds
        n = self.log.episode(self.start_time, seen.time, code)
        self.episodes_done += 1
        self._say(f"episode {n}\t{self.start_time}\t{seen.time}\t{seen.time - self.start_time}\t{code}")
        self.start_time = seen.time
        if self.bound.reached(self.log.episodes, self.log.cycles):
            self.over = True
            self._say(f"the run's bound is reached after episode {n}: game over")
            return cmds + [CoachSay("say", KEEPAWAY_END).wire()]
        return cmds + self._reset(keepers, takers, announce=True)

    def _reset(self, keepers, takers, announce: bool) -> list[str]:
        """Moves for the start layout (velocity zeroed, body kept: rounded to the degree the
        see_global gives), the ball, stamina recovery (if the profile's referee recovers) and
        the reset message."""
        lay = start_layout(self.rng, len(keepers), len(takers), self.region, slots=self.keepers)
        names = {v: k for k, v in self.sides.items()}
        cmds = []
        for side, players, spots in (("l", keepers, lay.keepers), ("r", takers, lay.takers)):
            for (unum, _x, _y, body), (x, y) in zip(players, spots):
                cmds.append(MovePlayer("move", team=names[side], unum=unum, x=x, y=y, body=body,
                                       vel=(0, 0)).wire(exact=True))
        bx, by = lay.ball
        cmds.append(MoveBall("move", x=bx, y=by, vel=(0, 0)).wire(exact=True))
        if self.rules.recover_at_reset:
            cmds.append(_RECOVER)
        if announce:
            cmds.append(CoachSay("say", RESET_MESSAGE).wire())
        self.judge.reset()
        return cmds
