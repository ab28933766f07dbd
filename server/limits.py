"""Security defaults: how many sessions one address may open and how many datagrams a client
may send, so that a flooding or runaway client cannot starve the game or grow the server.

rcssserver has neither limit, so the defaults sit far above anything a real game sends (22
players + trainer + 2 online coaches + monitors from one address; a few datagrams per client
per cycle, at any cycle rate).  They are options of ours, given like parameters
(``server::max_clients_per_address=N``) but taken out of the argument list before rcssserver's
parameters are read, so they never reach a ``server_param`` message.

* ``max_clients_per_address`` (32): sessions (players, monitors, trainer, online coaches) from
  one IP address; the next one is refused with ``(error too_many_clients_per_address)``.
* ``max_datagrams_per_cycle`` (64) + ``max_datagrams_per_second`` (1000): a session may send,
  in each simulation cycle, the per-cycle budget plus the per-second floor times the cycle's
  length so far, so the budget follows the cycle rate (1000+ cycles/s in synchronous mode)
  and long cycles (real-time 100 ms, 1.25 s waits) still get the floor.  The excess is dropped
  with one stderr line per client and episode of flooding (it ends after 1 s without excess).
  Datagrams from unregistered addresses to the well-known ports get the per-second floor per
  IP address, counted in a table of at most ``MAX_STRANGERS`` addresses that is emptied every
  second.  0 in either rate option turns the rate limits off.

The hot path is a counter per session (``Session.count`` against ``Session.allow``) that
``new_cycle`` resets; only a client over its per-cycle budget reaches ``admit``.
"""

from __future__ import annotations

import sys
from dataclasses import dataclass, fields
from time import monotonic
from typing import Iterable

from protocol import replies
from protocol.params import ParamError

MAX_STRANGERS = 1024
"""Unregistered addresses tracked per second; beyond them all new ones share one budget."""
QUIET = 1.0
"""Seconds without excess that end an episode of flooding (the next one is warned again)."""
UNLIMITED = sys.maxsize
REFUSED = replies.TOO_MANY_CLIENTS_PER_ADDRESS.format()
_OVERFLOW = "(other addresses)"


@dataclass
class LimitParams:
    """Our own options (not rcssserver parameters); 0 = unlimited."""

    max_clients_per_address: int = 32
    max_datagrams_per_cycle: int = 64
    max_datagrams_per_second: int = 1000


_NAMES = {f.name for f in fields(LimitParams)}


def split_overrides(args: Iterable[str]) -> tuple[list[str], LimitParams]:
    """Take our ``server::NAME=VALUE`` options out of a parameter list; returns the rest (for
    rcssserver's parameters) and the limits.  Raises ParamError on a bad value."""
    lp = LimitParams()
    rest: list[str] = []
    for arg in args:
        module, sep, tail = arg.partition("::")
        name, eq, value = tail.partition("=")
        name = name.strip()
        if module.strip().lstrip("-") != "server" or not sep or not eq or name not in _NAMES:
            rest.append(arg)
            continue
        try:
            n = int(value.strip().strip("'\""))
        except ValueError:
            raise ParamError(f"server::{name} needs an integer, not {value!r}") from None
        if n < 0:
            raise ParamError(f"server::{name} must be >= 0 (0 = unlimited), not {n}")
        setattr(lp, name, n)
    return rest, lp


def _warn(msg: str) -> None:
    print(f"server: {msg}", file=sys.stderr, flush=True)


class Limits:
    """The limits of one server; sessions carry their own counters (``count``, ``allow``,
    ``flooding``, ``last_drop``, ``dropped``: see ``server.network.Session``)."""

    def __init__(self, lp: LimitParams) -> None:
        self.per_address = lp.max_clients_per_address
        self.per_cycle = lp.max_datagrams_per_cycle
        self.per_second = lp.max_datagrams_per_second
        self.rate_limited = self.per_cycle > 0 and self.per_second > 0
        self.initial = self.per_cycle if self.rate_limited else UNLIMITED
        """``Session.allow`` of a new session and after each cycle."""
        self.cycle_start = monotonic()
        self._strangers: dict[str, int] = {}
        self._strangers_since = self.cycle_start
        self._warned: dict[str, float] = {}
        """Address -> time of its last refusal, for one warning per episode."""

    # ---------------------------------------------------------------- sessions

    def may_open(self, ip: str, sessions: Iterable) -> bool:
        """Whether one more session from ``ip`` is allowed (warns once per episode if not)."""
        if self.per_address <= 0:
            return True
        n = 0
        for s in sessions:
            if s.addr[0] == ip:
                n += 1
        if n < self.per_address:
            return True
        self._refuse(ip, f"refusing new clients from {ip}: it has {n} sessions "
                         f"(server::max_clients_per_address={self.per_address})")
        return False

    def new_cycle(self, sessions: Iterable) -> None:
        """Reset every session's per-cycle count (called once per simulation step)."""
        if not self.rate_limited:
            return
        now = monotonic()
        self.cycle_start = now
        allow = self.per_cycle
        for s in sessions:
            s.count = 0
            s.allow = allow
            if s.flooding and now - s.last_drop > QUIET:
                s.flooding = False

    def admit(self, s) -> bool:
        """A session over its per-cycle budget: add the per-second floor for the time the
        cycle has lasted; False (datagram dropped, count undone) if still over."""
        now = monotonic()
        s.allow = self.per_cycle + int((now - self.cycle_start) * self.per_second)
        if s.count <= s.allow:
            return True
        s.count -= 1
        s.dropped += 1
        s.last_drop = now
        if not s.flooding:
            s.flooding = True
            _warn(f"{s.label()} at {s.addr[0]}:{s.addr[1]} sends more than "
                  f"{self.per_cycle} datagrams per cycle + {self.per_second} per second; "
                  f"dropping the excess ({s.dropped} so far)")
        return False

    # ---------------------------------------------------------------- unregistered addresses

    def admit_stranger(self, addr) -> bool:
        """A datagram to a well-known port from an address without a session: at most the
        per-second floor per IP address and second."""
        if not self.rate_limited:
            return True
        now = monotonic()
        if now - self._strangers_since >= 1.0:
            self._strangers.clear()
            self._strangers_since = now
            if self._warned:
                self._warned = {ip: t for ip, t in self._warned.items() if now - t <= QUIET}
        ip = addr[0]
        table = self._strangers
        n = table.get(ip)
        if n is None:
            if len(table) >= MAX_STRANGERS:
                ip = _OVERFLOW
                n = table.get(ip, 0)
            else:
                n = 0
        if n >= self.per_second:
            self._refuse(ip, f"unregistered datagrams from {ip} exceed "
                             f"{self.per_second} per second; dropping the excess")
            return False
        table[ip] = n + 1
        return True

    def _refuse(self, ip: str, msg: str) -> None:
        """Warn once per address and episode; the table of warned addresses stays bounded."""
        now = monotonic()
        warned = self._warned
        if ip not in warned and len(warned) >= MAX_STRANGERS:
            ip = _OVERFLOW
        last = warned.get(ip)
        if last is None or now - last > QUIET:
            _warn(msg)
        warned[ip] = now
