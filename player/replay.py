"""Offline replay of a recorded message stream (``--record``) through a keeper or a taker.

No network: each message goes through the client's own handling and the commands it would send
are collected instead.  The benchmark times players this way, and the equivalence test compares
the commands with those the code produced before a change (same messages in, same bytes out).
"""

from __future__ import annotations

from player.client import Client, make_world
from player.confidence import RULES
from player.keeper_agent import KeeperAgent
from player.policies.handcoded import HandCodedPolicy
from player.policies.simple import HoldPolicy, RandomPolicy
from player.taker_agent import TakerAgent

KEEPER_REPLAY_POLICIES = ("handcoded", "random", "hold")


class ReplayClient(Client):
    """A client fed message by message; what it sends is kept in ``sent``."""

    def __init__(self, wm, agent) -> None:
        super().__init__("127.0.0.1", 9, wm.team, 15.0, wm, agent)
        self.sock.close()  # never used: nothing goes out
        self.server = self.addr
        self.sent: list[str] = []

    def _send(self, text: str) -> None:
        self.sent.append(text)

    def feed(self, text: str) -> None:
        """One received message, as the loop handles it; a think is answered at once (the
        recorded queue never holds a second one behind it)."""
        self._handle(text)
        if self.think_pending:
            self.think_pending = False
            self._act(done=True)


def keeper(policy: str = "handcoded", seed: int | None = None, unum: int = 1, keepers: int = 3,
           takers: int = 2, field: float = 20.0, hold: str = "code") -> ReplayClient:
    """Keeper ``unum`` (left side) with a built-in policy that needs no files."""
    wm = make_world("keepers", keepers, takers, RULES["paper"])
    wm.unum, wm.side = unum, "l"
    if policy == "handcoded":
        pol = HandCodedPolicy(keepers, takers)
    elif policy == "random":
        pol = RandomPolicy(seed)
    elif policy == "hold":
        pol = HoldPolicy()
    else:
        raise ValueError(f"replay: keeper policy {policy!r}; choose one of {KEEPER_REPLAY_POLICIES}")
    agent = KeeperAgent(wm, pol, keepers, takers, (field, field))
    agent.sk.hold_mode = hold
    return ReplayClient(wm, agent)


def taker(policy: str = "handcoded", seed: int | None = None, unum: int = 1, keepers: int = 3,
          takers: int = 2, hold: str = "code") -> ReplayClient:
    """Taker ``unum`` (right side)."""
    wm = make_world("takers", takers, keepers, RULES["paper"])
    wm.unum, wm.side = unum, "r"
    agent = TakerAgent(wm, policy, seed)
    agent.sk.hold_mode = hold
    return ReplayClient(wm, agent)


def commands(client: ReplayClient, lines: list[str]) -> list[str]:
    """Everything the client sends while it is fed ``lines``, one entry per datagram."""
    for text in lines:
        client.feed(text)
    return client.sent
