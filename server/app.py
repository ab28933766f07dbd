"""The network shell around the core: sockets, admission, limits and time.

``Server(sp, pp, seed, host)``; ``await server.start()`` binds the three well-known ports and
prints the ready line; ``await server.run()`` runs until stopped.  The shell accepts clients
(players' init and reconnect, monitors' dispinit, trainer and online coach inits: the rules are
in server.roster, server.monitor and server.trainer), counts their datagrams against the limits
(server.limits), hands the rest to the core (server.core), and decides when the core runs:

* synchronous mode: the next cycle runs the moment the last awaited ``(done)`` arrives
  (players, plus the trainer / online coaches whose eye is on), or after the think timeout
  (1.25 s; "Someone missed a cycle"); no polling sleeps;
* real-time mode: rcssserver's StandardTimer, a step every 100 ms and the visual ticks at their
  offsets; commands run as they arrive.

After each call into the core, what it queued for the clients leaves (``Session.flush``).
"""

from __future__ import annotations

import asyncio
import sys
from typing import Any

from protocol import replies
from protocol.inits import InitRefused, parse_player_init, parse_reconnect
from protocol.monitor import is_dispinit
from protocol.params import THINK_TIMEOUT, PlayerParam, ServerParam

from . import monitor, roster, trainer
from .clients import Kind
from .core import Core, log, make_world
from .limits import REFUSED, LimitParams, Limits
from .network import Endpoint, Session, clip, open_session_socket, open_wellknown
from .rules import DEFAULT as DEFAULT_RULES
from .rules import ServerRules

ONLY_INIT = replies.ONLY_INIT_ALLOWED.format()
UNKNOWN = replies.UNKNOWN_COMMAND.format()


class Server:
    """The running server: the core, its sessions' sockets and the clock."""

    def __init__(self, sp: ServerParam, pp: PlayerParam, seed: int, host: str = "127.0.0.1",
                 max_missed: int = 20, logs: Any = None,
                 limits: LimitParams | None = None,
                 think_timeout: float = THINK_TIMEOUT,
                 rules: ServerRules = DEFAULT_RULES) -> None:
        self.sp = sp
        self.host = host
        self.max_missed = max_missed
        self.think_timeout = think_timeout
        self.limits = Limits(limits if limits is not None else LimitParams())
        self.world = make_world(sp, pp, seed, rules)
        self.synch = bool(sp.synch_mode)
        self.core = Core(self.world, self.synch, logs)
        self.loop: asyncio.AbstractEventLoop | None = None
        self.ports: tuple[int, int, int] = (0, 0, 0)
        self._player_ep = Endpoint(self._on_player_port)
        self._trainer_ep = Endpoint(self._on_trainer_port)
        self._coach_ep = Endpoint(self._on_coach_port)
        self._timeout: asyncio.TimerHandle | None = None
        self._deadline = 0.0
        self.missed_in_row = 0
        self.held = roster.HeldInits()
        self.stopped: asyncio.Event | None = None  # created in start()

    # ------------------------------------------------------------------ start / stop

    async def start(self) -> None:
        self.loop = asyncio.get_running_loop()
        self.stopped = asyncio.Event()
        sp = self.sp
        for ep, port in ((self._player_ep, sp.port), (self._trainer_ep, sp.coach_port),
                         (self._coach_ep, sp.olcoach_port)):
            await open_wellknown(self.loop, self.host, port, ep)
        self.ports = tuple(ep.transport.get_extra_info("sockname")[1]  # type: ignore[union-attr]
                           for ep in (self._player_ep, self._trainer_ep, self._coach_ep))
        print(f"server ready: player port {self.ports[0]}, trainer port {self.ports[1]}, "
              f"online coach port {self.ports[2]} on {self.host} "
              f"({'synchronous' if self.synch else 'real-time'} mode)", flush=True)

    def stop(self) -> None:
        """The SIGTERM / SIGINT handler: close, and end run() even if closing fails, so that a
        server whose launcher died (PR_SET_PDEATHSIG sends SIGTERM) cannot outlive it."""
        try:
            if self.synch:
                print(f"server: stopped after {self.core.steps} steps", flush=True)
            self.close()
        finally:
            if self.stopped is not None:
                self.stopped.set()

    def close(self) -> None:
        """Close every socket and the logs (idempotent)."""
        if self._timeout is not None:
            self._timeout.cancel()
            self._timeout = None
        self.core.close()
        for ep in (self._player_ep, self._trainer_ep, self._coach_ep):
            ep.close()
        if self.stopped is not None:
            self.stopped.set()

    def _running(self) -> bool:
        return self.stopped is None or not self.stopped.is_set()

    # ------------------------------------------------------------------ admission

    def _open(self, ep: Endpoint, kind: Kind, obj: Any, addr, welcome: list[bytes]) -> Session:
        """Accept a client on ``ep``: its own socket, its welcome datagrams, the core's
        registry."""
        s = Session(kind, obj, addr, obj.version, self._on_session, self._on_session_error,
                    self.limits.initial, ep.sessions)
        open_session_socket(self.loop, self.host, s)
        for data in welcome:
            s.send(data)
        self.core.add(s)
        s.flush()
        return s

    def _may_open(self, ep: Endpoint, addr) -> bool:
        """The per-address session limit; a refused client gets REFUSED from ``ep``."""
        if self.limits.may_open(addr[0], self.core.clients.all):
            return True
        ep.sendto(REFUSED, addr)
        return False

    def _known(self, ep: Endpoint, data: bytes, addr) -> bool:
        """A datagram to a well-known port from an accepted client (rcssserver
        ``src/remoteclient.cpp``): a client of the dedicated-socket protocol is told to use
        its own; True if ``addr`` was known."""
        s = ep.sessions.get(addr)
        if s is None:
            return False
        dedicated = s.version >= (2 if s.kind is Kind.MONITOR else 8.0)
        if not dedicated:
            self._on_session(s, data)
            return True
        s.count += 1
        if s.count <= s.allow or self._admit(s, data):
            s.send(ONLY_INIT)
            s.flush()
        return True

    def _on_player_port(self, data: bytes, addr) -> None:
        ep = self._player_ep
        try:
            if self._known(ep, data, addr) or not self.limits.admit_stranger(addr):
                return
            data = clip(data)
            if is_dispinit(data):
                mon, replies = monitor.accept_monitor(self.world, data,
                                                      len(self.core.clients.monitors))
                if mon is None:
                    for r in replies:
                        ep.sendto(r, addr)
                elif self._may_open(ep, addr):
                    self._open(ep, Kind.MONITOR, mon, addr, replies)
                return
            text = data.split(b"\0", 1)[0].decode("latin-1")
            if text.endswith("\n"):
                text = text[:-1]
            if text.startswith("(init "):
                team, version, goalie = parse_player_init(text)
                if not (self.synch and self.held.hold(addr, team, version, goalie,
                                                      self.core.steps, self.core.owing())):
                    self._init_player(addr, team, version, goalie)
            elif text.startswith("(reconnect "):
                self._reconnect_player(addr, text)
            else:
                ep.sendto(UNKNOWN, addr)
        except InitRefused as e:
            ep.sendto(e.reply.format(), addr)
        except Exception as e:  # bad input must never take the server down
            log(f"server: error handling an init datagram from {addr}: {e!r}")

    def _init_player(self, addr, team: str, version: float, goalie: bool) -> None:
        """Register a player for an accepted init (at once, or when server.roster.HeldInits
        lets it go) and open its session."""
        ep = self._player_ep
        try:
            if not self._may_open(ep, addr):
                return
            p = roster.add_player(self.world, team, version, goalie)
        except InitRefused as e:
            ep.sendto(e.reply.format(), addr)
            return
        self._open_player(p, addr, roster.init_reply(self.world, p))

    def _reconnect_player(self, addr, text: str) -> None:
        team, unum = parse_reconnect(text)
        if not self._may_open(self._player_ep, addr):
            return
        p = roster.reconnect_player(self.world, team, unum)
        old = self.core.clients.players[p.index]
        if old is not None:
            self._drop(old)
        self._open_player(p, addr, roster.reconnect_reply(self.world, p))

    def _open_player(self, p, addr, welcome: list[bytes]) -> None:
        self._open(self._player_ep, Kind.PLAYER, p, addr, welcome)
        print(f"A new (v{int(p.version)}) player ({p.team} {p.unum}) connected.", flush=True)

    def _on_trainer_port(self, data: bytes, addr) -> None:
        ep = self._trainer_ep
        try:
            if self._known(ep, data, addr) or not self.limits.admit_stranger(addr):
                return
            t, replies = trainer.accept_trainer(self.world, clip(data),
                                                self.core.clients.trainer is not None)
            if t is None:
                for r in replies:
                    ep.sendto(r, addr)
            elif self._may_open(ep, addr):
                self._open(ep, Kind.TRAINER, t, addr, replies)
        except Exception as e:
            log(f"server: error handling a trainer datagram from {addr}: {e!r}")

    def _on_coach_port(self, data: bytes, addr) -> None:
        ep = self._coach_ep
        try:
            if self._known(ep, data, addr) or not self.limits.admit_stranger(addr):
                return
            c, replies = trainer.accept_online_coach(
                self.world, clip(data), [x.obj for x in self.core.clients.coaches])
            if c is None:
                for r in replies:
                    ep.sendto(r, addr)
            elif self._may_open(ep, addr):
                self._open(ep, Kind.COACH, c, addr, replies)
        except Exception as e:
            log(f"server: error handling an online coach datagram from {addr}: {e!r}")

    # ------------------------------------------------------------------ session sockets

    def _on_session(self, s: Session, data: bytes, _addr: Any = None) -> None:
        """A datagram on a session's own socket (from its client: the socket is connected),
        within its budget."""
        if s.closed:
            return
        s.count += 1
        if s.count > s.allow and not self._admit(s, data):
            return
        if self.core.receive(s, data):
            self._all_done()
        elif not self.synch or s.kind is Kind.MONITOR or s.outbox:
            self._flush_all()

    def _admit(self, s: Session, data: bytes) -> bool:
        """A session over its per-cycle budget (server.limits): False drops the datagram, but
        a dropped ``(done)`` still ends the client's think phase, so that a flooding client
        cannot stall a synchronous game."""
        if self.limits.admit(s):
            return True
        if self.synch and s.kind is not Kind.MONITOR and b"(done" in data:
            if self.core.mark_done(s):
                self._all_done()
        return False

    def _on_session_error(self, s: Session, exc: Exception) -> None:
        """A socket error (e.g. ECONNREFUSED: the client's port is closed): end the session."""
        if s.closed:
            return
        if s.kind is Kind.PLAYER:
            print(f"A player disconnected : ({s.obj.team} {s.obj.unum})", flush=True)
        if self.core.disconnect(s):
            self._all_done()

    def _drop(self, s: Session) -> None:
        if self.core.drop(s):
            self._all_done()

    def _flush_all(self) -> None:
        for c in self.core.clients.all:
            c.flush()

    # ------------------------------------------------------------------ synchronous mode

    def _all_done(self) -> None:
        """The last awaited (done) is in."""
        self.missed_in_row = 0
        self._cycle()

    def _cycle(self) -> None:
        """Run the next synchronous cycle (the held inits first), send what it composed, then
        (think) at once or after the core's pause."""
        if not self._running():
            return
        try:
            if self.held:
                for addr, team, version, goalie in self.held.due(self.core.steps):
                    if addr not in self._player_ep.sessions:
                        self._init_player(addr, team, version, goalie)
        except Exception as e:
            log(f"server: error answering a held init: {e!r}")
        pause = self.core.synch_cycle()
        self.limits.new_cycle(self.core.clients.all)
        self._flush_all()
        if pause is None:
            self._await_thinkers()
        elif pause > 0:
            self.loop.call_later(pause, self.send_think)
        else:
            self.send_think()

    def send_think(self) -> None:
        if not self._running():
            return
        self.core.send_think()
        self._flush_all()
        self._await_thinkers()

    def _await_thinkers(self) -> None:
        """(think) has gone out: wait for every (done), with the missed-cycle timeout."""
        if not self._running():
            return
        if not self.core.start_think():
            # Nobody to wait for: go on, but at most 100 cycles/s so that an empty server does
            # not spin a core (rcssserver busy-loops here).
            self.loop.call_later(0.01, self._cycle)
            return
        self._deadline = self.loop.time() + self.think_timeout
        if self._timeout is None:
            self._timeout = self.loop.call_at(self._deadline, self._watchdog)

    def _watchdog(self) -> None:
        """One timer for all cycles: it re-arms itself to the current think deadline instead of
        a timer being made and cancelled every cycle."""
        self._timeout = None
        if not self.core.thinking:
            return
        if self.loop.time() < self._deadline - 0.001:
            self._timeout = self.loop.call_at(self._deadline, self._watchdog)
            return
        self._missed()

    def _missed(self) -> None:
        self.missed_in_row += 1
        late = self.core.missed()
        names = ", ".join(f"{c.obj.team} {c.obj.unum}" if c.kind is Kind.PLAYER
                          else c.kind.value for c in late)
        log(f"Someone missed a cycle ({names}) at time {self.world.time}")
        if 0 < self.max_missed < self.missed_in_row:
            log(f"server: {self.missed_in_row} missed cycles in a row, shutting down")
            self.close()
            return
        self._cycle()

    # ------------------------------------------------------------------ real-time mode

    async def realtime(self) -> None:
        """rcssserver's StandardTimer: a step every simulator_step * slow_down_factor ms, the
        visual ticks at their offsets, commands executed as they arrive."""
        loop = self.loop
        scale = self.sp.slow_down_factor / 1000.0
        period = self.sp.simulator_step * scale
        t0 = loop.time()
        n = 0
        while self._running():
            n += 1
            target = t0 + n * period
            now = loop.time()
            if now - target > period:  # overrun: skip ahead, no catch-up burst
                t0 = now - n * period
                target = now
            if target > now:
                await asyncio.sleep(target - now)
            if not self._running():
                return
            try:
                events = self.core.step()
                self.limits.new_cycle(self.core.clients.all)
                self._flush_all()
                for ms, ev in events:
                    if ev == "think":
                        continue
                    if ms <= 0:
                        self._timed_event(ev)
                    else:
                        loop.call_at(target + ms * scale, self._timed_event, ev)
            except Exception as e:
                log(f"server: error in step {self.world.time}: {e!r}")

    def _timed_event(self, ev: str) -> None:
        if self._running():
            try:
                self.core.event(ev)
                self._flush_all()
            except Exception as e:
                log(f"server: error sending visuals: {e!r}")

    async def run(self) -> None:
        """Run until stopped (signal, missed-cycle limit)."""
        if self.synch:
            self._cycle()
            await self.stopped.wait()
        else:
            await self.realtime()
