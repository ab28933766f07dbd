"""The sees due after a think, composed while the clients think (synchronous mode).

rcssserver sends the sees of the visual ticks that fall after a cycle's think when the next
cycle starts, before its step.  They show the world as the step left it, and until they are
sent only the think phase's own datagrams can change it.  So the server composes them as soon
as the (think)s have left, while the clients think (off the next cycle's critical path), and
sends them when the next cycle starts unless something happened since that a see could show
(``World.see_changed``, or a player came or went).

Sees given up are composed again at their moment, drawing what they would have drawn: their
noise comes from a generator of its own (``World.rng_see_late``), and a ``Twin`` of it stays
one think phase behind, so that it can take the generator's place when sees are given up, and
makes the same draws when they are sent (whether composed ahead or at their moment).  So
composing ahead, and giving up, never change a draw: the game is the one the clients'
commands and the seed make, whatever the timing.
"""

from __future__ import annotations

import random
from typing import Any

from . import see, see_timing


class _Recorder:
    """The late-see generator as the see code uses it (``random``, ``gauss``), noting each
    call so that the twin can make the same ones."""

    __slots__ = ("rng", "calls")

    def __init__(self, rng: random.Random) -> None:
        self.rng = rng
        self.calls: list[bool] = []  # True: gauss

    def random(self) -> float:
        self.calls.append(False)
        return self.rng.random()

    def gauss(self, mu: float = 0.0, sigma: float = 1.0) -> float:
        self.calls.append(True)
        return self.rng.gauss(mu, sigma)


class Twin:
    """A copy of ``World.rng_see_late`` in the state it had before the sees composed ahead."""

    __slots__ = ("of", "rng")

    def __init__(self) -> None:
        self.of: random.Random | None = None
        self.rng = random.Random(0)  # its state is always copied in before use

    def ready(self, rng: random.Random) -> None:
        """Be ``rng``'s copy (after a start, a re-seed or a take-over, by copying it)."""
        if self.of is not rng:
            self.rng.setstate(rng.getstate())
            self.of = rng

    @staticmethod
    def recorder(world: Any) -> _Recorder:
        """What every see after a think draws from: the late-see generator, its calls noted."""
        return _Recorder(world.rng_see_late)

    def follow(self, rec: _Recorder) -> None:
        """Make the calls that ``rec`` noted (sees sent), so that both are in the same state
        again; nothing if this is not a copy of its generator."""
        if self.of is not rec.rng:
            return
        r = self.rng
        for is_gauss in rec.calls:
            if is_gauss:
                r.gauss(0.0, 1.0)
            else:
                r.random()

    def take_over(self, world: Any) -> None:
        """Sees were given up: the world draws from this copy from now on; a new copy is
        made at the next ``ready``."""
        world.rng_see_late = self.rng
        self.of = None
        self.rng = random.Random(0)  # its state is always copied in before use


class SeesAhead:
    """The sees of one think phase's post-think ``events`` for ``sessions`` (the active player
    sessions, whose players are ``players``) and the eye-on ``coaches``, in the order
    ``Server.event`` sends them (``see_timing.sees_of_event``).

    ``compose()`` composes them; ``due()`` returns them as (session, datagram) pairs when they
    are to be sent (the see counters then move on); ``drop()`` gives them up."""

    __slots__ = ("world", "events", "players", "items", "counts", "out", "twin", "rec")

    def __init__(self, world: Any, events: list[str], sessions: list, players: list,
                 coaches: list, twin: Twin) -> None:
        self.world = world
        self.events = events
        self.players = players
        before = [p.see_count for p in players]
        items: list[tuple[Any, bool]] = []  # (session, a see: True / a see_global: False)
        try:
            for ev in events:  # the counters move as Server.event moves them, then go back
                items += see_timing.sees_of_event(ev, sessions, players, coaches)
            self.counts = [p.see_count for p in players]
        finally:
            for p, c in zip(players, before):
                p.see_count = c
        self.items = items
        self.out: list[tuple[Any, bytes]] = []
        twin.ready(world.rng_see_late)
        self.twin = twin
        self.rec = twin.recorder(world)

    def compose(self) -> None:
        world = self.world
        rec = self.rec
        self.out = [(s, see.see_message(world, s.obj, rec) if is_see else s.obj.see_global(world))
                    for s, is_see in self.items]

    def due(self) -> list[tuple[Any, bytes]] | None:
        """The sees, now due; None if the generator was re-seeded since (a kick-off)."""
        if self.world.rng_see_late is not self.rec.rng:
            return None
        for p, c in zip(self.players, self.counts):
            p.see_count = c
        self.twin.follow(self.rec)
        return self.out

    def drop(self) -> None:
        """Give them up: if they drew, the twin takes the generator's place (unless it was
        re-seeded since), so that the sees composed at their moment draw the same."""
        if self.rec.calls and self.world.rng_see_late is self.rec.rng:
            self.twin.take_over(self.world)
        self.rec.calls = []
        self.out = []
