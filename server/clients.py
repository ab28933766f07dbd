"""The server's clients as the core sees them: what kind each is, what it sent this cycle and
what it is to be sent, with no socket in sight.

``Kind`` is the client's kind (a player, the trainer, an online coach, a monitor); ``Client``
holds its world object (``obj``: the ``world.Player``, or the ``trainer.Trainer`` /
``trainer.OnlineCoach`` / ``monitor.Monitor``), the datagrams it sent during the current think
phase (``pending``, in arrival order) and those to send it (``outbox``, in order).  The network
shell (``server.network.Session``) is a ``Client`` with a socket: its ``flush`` sends the
outbox; the core calls ``flush`` where a client's datagrams of a cycle are complete, so that
they leave in one burst.  A bare ``Client`` (tests, benchmarks) keeps them.

``Clients`` is the registry the core keeps: the players by slot, the trainer, the online
coaches and the monitors, in the orders the protocol fixes.
"""

from __future__ import annotations

from enum import Enum
from typing import Any, Callable


class Kind(Enum):
    """A client's kind; the value is how log lines name it."""

    PLAYER = "player"
    TRAINER = "trainer"
    COACH = "coach"
    MONITOR = "monitor"


def _drop(_data: bytes) -> None:
    """``Client.send`` of a closed client."""


class Client:
    """One accepted client.  ``send(data)`` queues a datagram (NUL-terminated) in ``outbox``;
    ``flush()`` hands the outbox on (here: keeps it); ``close()`` ends the client (what it was
    sent before still leaves; later sends are dropped)."""

    def __init__(self, kind: Kind, obj: Any, addr: Any, version: float) -> None:
        self.kind = kind
        self.obj = obj
        self.addr = addr
        self.version = version
        self.pending: list[bytes] = []
        self.outbox: list[bytes] = []
        self.send: Callable[[bytes], None] = self.outbox.append
        self.closed = False

    def label(self) -> str:
        """How log lines name it: ``player TEAM UNUM``, ``trainer``, ``coach``, ``monitor``."""
        if self.kind is Kind.PLAYER:
            return f"player {self.obj.team} {self.obj.unum}"
        return self.kind.value

    def flush(self) -> None:
        """The datagrams queued so far are complete: the network shell sends them."""

    def close(self) -> None:
        if not self.closed:
            self.flush()
            self.closed = True
            self.send = _drop


class Clients:
    """Who is connected, in the orders the protocol fixes: ``players`` by slot (l1..r11, None
    where none is), ``active`` (the connected players' clients, in slot order) and
    ``active_players`` (their players), the ``coaches`` (online coaches, in connection order),
    the ``trainer`` (or None), the ``monitors``; ``all`` in connection order."""

    def __init__(self) -> None:
        self.players: list[Client | None] = [None] * 22
        self.active: list[Client] = []
        self.active_players: list[Any] = []
        self.coaches: list[Client] = []
        self.trainer: Client | None = None
        self.monitors: list[Client] = []
        self.all: list[Client] = []

    def add(self, c: Client) -> None:
        self.all.append(c)
        kind = c.kind
        if kind is Kind.PLAYER:
            self.players[c.obj.index] = c
            self._rebuild_active()
        elif kind is Kind.MONITOR:
            self.monitors.append(c)
        elif kind is Kind.TRAINER:
            self.trainer = c
        else:
            self.coaches.append(c)

    def remove(self, c: Client) -> None:
        if c in self.all:
            self.all.remove(c)
        kind = c.kind
        if kind is Kind.PLAYER:
            if self.players[c.obj.index] is c:
                self.players[c.obj.index] = None
                self._rebuild_active()
        elif kind is Kind.MONITOR:
            if c in self.monitors:
                self.monitors.remove(c)
        elif kind is Kind.TRAINER:
            if self.trainer is c:
                self.trainer = None
        elif c in self.coaches:
            self.coaches.remove(c)

    def _rebuild_active(self) -> None:
        self.active = [c for c in self.players if c is not None]
        self.active_players = [c.obj for c in self.active]

    def coaches_and_trainer(self) -> list[Client]:
        """The online coaches, then the trainer: the order their datagrams are executed in and
        they hear in."""
        return self.coaches + ([self.trainer] if self.trainer is not None else [])

    def eyes_on(self) -> list[Client]:
        """The online coaches, then the trainer, with eye on: they get see_global, and in
        synchronous mode (think), and are waited for."""
        eyes = [c for c in self.coaches if c.obj.eye]
        t = self.trainer
        if t is not None and t.obj.eye:
            eyes.append(t)
        return eyes
