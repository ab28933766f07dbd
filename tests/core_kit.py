"""Driving the server's core (server.core) directly, as the network shell does, without
sockets or an event loop: the clients are bare ``server.clients.Client`` objects whose
``outbox`` keeps everything they were sent."""

from __future__ import annotations

from protocol.params import PlayerParam, ServerParam
from server import roster
from server.clients import Client, Kind
from server.core import Core, make_world


def make_core(sp: ServerParam | None = None, seed: int = 7) -> Core:
    sp = sp if sp is not None else ServerParam(synch_mode=True)
    return Core(make_world(sp, PlayerParam(), seed), bool(sp.synch_mode))


def join(core: Core, team: str, version: float = 15.0) -> Client:
    """A player accepted as the shell accepts one (its init reply queued first)."""
    p = roster.add_player(core.world, team, version, False)
    c = Client(Kind.PLAYER, p, ("127.0.0.1", 40000 + p.index), version)
    for data in roster.init_reply(core.world, p):
        c.send(data)
    core.add(c)
    return c


def cycle(core: Core) -> None:
    """One synchronous cycle as the shell runs it, its (think)s sent without a pause."""
    if core.synch_cycle() is not None:
        core.send_think()
    core.start_think()
