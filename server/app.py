"""The server: sessions, routing of datagrams, and what happens around each simulation step.

``Server(sp, pp, seed, host)``; ``await server.start()`` binds the ports and prints the ready line;
``server.clock`` (server.clock) drives the cycles.  One cycle (rcssserver ``Stadium::step``,
``src/stdtimer.cpp``, ``src/synctimer.cpp``):

    buffered commands (synchronous mode, in a fixed order) -> visual ticks due before the step
    -> physics step -> monitors / game log -> state bits reset -> referee messages ->
    sense_body (+ fullstate) -> hear delivery -> visual ticks and see_global of the new cycle
    -> (think) in synchronous mode.

Synchronous mode is event-driven: the next step runs the moment the last awaited ``(done)``
arrives (players, plus the trainer / online coaches whose eye is on), or after 1250 ms; no
polling sleeps.
Datagrams received during a think phase are executed at its end in a fixed order (players
l1..r11, online coaches, trainer, each in arrival order) so that a run with a fixed seed is
reproducible to the bit.  In real-time mode commands are executed as they arrive.
"""

from __future__ import annotations

import asyncio
import sys
from typing import Any

from protocol.params import (MONITOR_VERSION, THINK_TIMEOUT, PlayerParam, ServerParam,
                             generate_player_types)

from . import commands, hear, monitor, physics, roster, see, see_timing, trainer
from .fullstate import fullstate_message
from .body import sense_body_message
from .limits import REFUSED, LimitParams, Limits
from .network import Endpoint, Session, clip, open_session_socket, open_wellknown
from .referees import standard_referees
from .rules import DEFAULT as DEFAULT_RULES
from .rules import ServerRules
from .world import World


THINK = b"(think)\0"
ONLY_INIT = b"(error only_init_allowed_on_init_port)\0"
UNKNOWN = b"(error unknown_command)\0"
TOO_LONG = b"(error illegal_command_form)\0"


def _log_text(data: bytes) -> str:
    """A received datagram as the text log prints it (up to the NUL)."""
    return data.split(b"\0", 1)[0].decode("latin-1")


def _log(msg: str) -> None:
    print(msg, file=sys.stderr, flush=True)


class Server:
    """The running server: world, sessions and the per-cycle sequence."""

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
        hetero_seed = pp.random_seed if pp.random_seed >= 0 else seed
        types = generate_player_types(sp, pp, hetero_seed)
        self.world = World(sp, pp, types, seed, rules)
        self.world.referees.extend(standard_referees(self.world))
        self.logs = logs
        self.loop: asyncio.AbstractEventLoop | None = None
        self.ports: tuple[int, int, int] = (0, 0, 0)
        self._player_ep: Endpoint | None = None
        self._trainer_ep: Endpoint | None = None
        self._coach_ep: Endpoint | None = None
        self.by_addr: dict[tuple[int, Any], Session] = {}
        self.player_sessions: list[Session | None] = [None] * 22
        self.active: list[Session] = []
        """The player sessions in index order (l1..r11), rebuilt when one opens or closes."""
        self.active_players: list = []
        """The players of ``active``, in the same order."""
        self.monitors: list[Session] = []
        self.trainer: Session | None = None
        self.coaches: list[Session] = []
        self.steps = 0
        self._timer_base = 0
        """Steps before the visual timer's (re)start: the schedule counts from it."""
        self._timer_restarted = False
        self.schedule = see_timing.cycle_schedule(sp)
        self.synch = bool(sp.synch_mode)
        self.thinking = False
        self.awaiting: set[Session] = set()
        self.done: set[Session] = set()
        self._timeout: asyncio.TimerHandle | None = None
        self._deadline = 0.0
        self._post_think: list[str] = []
        self.missed_in_row = 0
        self.held = roster.HeldInits()
        self.stopped: asyncio.Event | None = None  # created in start()
        self._monitor_count = 0

    # ------------------------------------------------------------------ start / stop

    async def start(self) -> None:
        self.loop = asyncio.get_running_loop()
        self.stopped = asyncio.Event()
        sp = self.sp
        self._player_ep = await open_wellknown(self.loop, self.host, sp.port, self._on_player_port)
        self._trainer_ep = await open_wellknown(self.loop, self.host, sp.coach_port,
                                                self._on_trainer_port)
        self._coach_ep = await open_wellknown(self.loop, self.host, sp.olcoach_port,
                                              self._on_coach_port)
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
                print(f"server: stopped after {self.steps} steps", flush=True)
            self.close()
        finally:
            if self.stopped is not None:
                self.stopped.set()

    def close(self) -> None:
        """Close every socket and the logs (idempotent)."""
        self.thinking = False
        if self._timeout is not None:
            self._timeout.cancel()
            self._timeout = None
        for s in list(self.by_addr.values()):
            s.close()
        self.by_addr.clear()
        for ep in (self._player_ep, self._trainer_ep, self._coach_ep):
            if ep is not None:
                ep.close()
        for ref in self.world.referees:
            closer = getattr(ref, "close", None)
            if closer is not None:
                closer(self.world)
        if self.logs is not None:
            self.logs.close(self.world)
            self.logs = None
        if self.stopped is not None:
            self.stopped.set()

    # ------------------------------------------------------------------ well-known ports

    def _new_session(self, kind: str, obj: Any, addr, version: float) -> Session:
        s = Session(kind, obj, addr, version, self._on_session, self._on_session_error,
                    self.limits.initial)
        open_session_socket(self.loop, self.host, s)
        self.by_addr[(self._port_key(kind), addr)] = s
        return s

    @staticmethod
    def _port_key(kind: str) -> int:
        return 0 if kind in ("player", "monitor") else 1 if kind == "trainer" else 2

    def _may_open(self, ep: Endpoint | None, addr) -> bool:
        """The per-address session limit; a refused client gets REFUSED from ``ep``."""
        if self.limits.may_open(addr[0], self.by_addr.values()):
            return True
        self._send_wellknown(ep, [REFUSED], addr)
        return False

    def _undedicated(self, s: Session, data: bytes) -> None:
        """A known client writing to the well-known port (rcssserver ``src/remoteclient.cpp``),
        within its budget."""
        dedicated = s.version >= 8.0 if s.kind != "monitor" else s.version >= 2
        if dedicated:
            s.count += 1
            if s.count > s.allow and not self._admit(s, data):
                return
            s.send(ONLY_INIT)
        else:
            self._on_session(s, data)

    def _on_player_port(self, data: bytes, addr) -> None:
        try:
            s = self.by_addr.get((0, addr))
            if s is not None:
                self._undedicated(s, data)
                return
            if not self.limits.admit_stranger(addr):
                return
            data = clip(data)
            text = data.split(b"\0", 1)[0].decode("latin-1")
            if text.endswith("\n"):
                text = text[:-1]
            world = self.world
            if monitor.is_dispinit(data):
                mon, replies = monitor.accept_monitor(world, data, len(self.monitors))
                if mon is None:
                    self._send_wellknown(self._player_ep, replies, addr)
                    return
                if not self._may_open(self._player_ep, addr):
                    return
                s = self._new_session("monitor", mon, addr, float(mon.version))
                self.monitors.append(s)
                for r in replies:
                    s.send(r)
                return
            if text.startswith("(init "):
                team, version, goalie = roster.parse_init(text)
                if self.synch and self.held.hold(addr, team, version, goalie, self.steps,
                                                 self._owing()):
                    return
                self._init_player(addr, team, version, goalie)
                return
            if text.startswith("(reconnect "):
                team, unum = roster.parse_reconnect(text)
                if not self._may_open(self._player_ep, addr):
                    return
                p = roster.reconnect_player(world, team, unum)
                old = self.player_sessions[p.index]
                if old is not None:
                    self._drop(old)
                head = f"(reconnect {p.side} {world.play_mode})\0".encode()
                tail = []
            else:
                self._send_wellknown(self._player_ep, [UNKNOWN], addr)
                return
        except roster.InitError as e:
            self._send_wellknown(self._player_ep, [e.reply.encode() + b"\0"], addr)
            return
        except Exception as e:  # bad input must never take the server down
            _log(f"server: error handling an init datagram from {addr}: {e!r}")
            return
        self._open_player(p, addr, head, tail)

    def _owing(self) -> list[tuple[str, str]]:
        """(host, team) of the players owing their (done) for the current think."""
        return [(s.addr[0], s.obj.team) for s in self.awaiting if s.kind == "player"]

    def _init_player(self, addr, team: str, version: float, goalie: bool) -> None:
        """Register a player for an accepted init (at once, or when server.roster.HeldInits
        lets it go) and open its session."""
        try:
            if not self._may_open(self._player_ep, addr):
                return
            p = roster.add_player(self.world, team, version, goalie)
        except roster.InitError as e:
            self._send_wellknown(self._player_ep, [e.reply.encode() + b"\0"], addr)
            return
        head = f"(init {p.side} {p.unum} {self.world.play_mode})\0".encode()
        self._open_player(p, addr, head, [b"(ok synch_see)\0"] if p.version >= 18 else [])

    def _open_player(self, p, addr, head: bytes, tail: list[bytes]) -> None:
        s = self._new_session("player", p, addr, p.version)
        self.player_sessions[p.index] = s
        self._rebuild_active()
        s.send(head)
        for msg in self._param_messages(p) + tail:
            s.send(msg)
        print(f"A new (v{int(p.version)}) player ({p.team} {p.unum}) connected.", flush=True)

    def _param_messages(self, p) -> list[bytes]:
        v = int(p.version)
        if v < 7:
            return []
        world = self.world
        out = [world.sp.format(v), world.pp.format(v)] + [t.format(v) for t in world.types]
        for q in world.players:
            if q.version and q.type_id != 0:
                if q.side == p.side:
                    out.append(f"(change_player_type {q.unum} {q.type_id})\0".encode())
                else:
                    out.append(f"(change_player_type {q.unum})\0".encode())
        return out

    @staticmethod
    def _send_wellknown(ep: Endpoint | None, replies: list[bytes], addr) -> None:
        if ep is not None:
            for r in replies:
                ep.sendto(r, addr)

    def _on_trainer_port(self, data: bytes, addr) -> None:
        try:
            s = self.by_addr.get((1, addr))
            if s is not None:
                self._undedicated(s, data)
                return
            if not self.limits.admit_stranger(addr):
                return
            t, replies = trainer.accept_trainer(self.world, clip(data), self.trainer is not None)
            if t is None:
                self._send_wellknown(self._trainer_ep, replies, addr)
                return
            if not self._may_open(self._trainer_ep, addr):
                return
            s = self._new_session("trainer", t, addr, t.version)
            self.trainer = s
            for r in replies:
                s.send(r)
        except Exception as e:
            _log(f"server: error handling a trainer datagram from {addr}: {e!r}")

    def _on_coach_port(self, data: bytes, addr) -> None:
        try:
            s = self.by_addr.get((2, addr))
            if s is not None:
                self._undedicated(s, data)
                return
            if not self.limits.admit_stranger(addr):
                return
            c, replies = trainer.accept_online_coach(self.world, clip(data),
                                                     [x.obj for x in self.coaches])
            if c is None:
                self._send_wellknown(self._coach_ep, replies, addr)
                return
            if not self._may_open(self._coach_ep, addr):
                return
            s = self._new_session("coach", c, addr, c.version)
            self.coaches.append(s)
            for r in replies:
                s.send(r)
        except Exception as e:
            _log(f"server: error handling an online coach datagram from {addr}: {e!r}")

    # ------------------------------------------------------------------ session sockets

    def _on_session(self, s: Session, data: bytes, _addr: Any = None) -> None:
        """A datagram on a session's own socket (from its client: the socket is connected),
        within its budget."""
        if s.closed:
            return
        s.count += 1
        if s.count > s.allow and not self._admit(s, data):
            return
        if self.synch and s.kind != "monitor":
            if len(data) > 8192:
                s.send(TOO_LONG)
                return
            s.pending.append(data)
            if b"(done" in data:
                self._mark_done(s)
            return
        self._execute(s, data)
        self._flush_referee()

    def _admit(self, s: Session, data: bytes) -> bool:
        """A session over its per-cycle budget (server.limits): False drops the datagram, but
        a dropped ``(done)`` still ends the client's think phase, so that a flooding client
        cannot stall a synchronous game."""
        if self.limits.admit(s):
            return True
        if self.synch and s.kind != "monitor" and b"(done" in data:
            self._mark_done(s)
        return False

    def _execute(self, s: Session, data: bytes) -> None:
        """Run one datagram of a session now; errors become log lines, never exceptions."""
        world = self.world
        try:
            if len(data) > 8192:
                s.send(TOO_LONG)
                return
            logs = self.logs
            if logs is not None and logs.rcl is None:
                logs = None
            if s.kind == "player":
                p = s.obj
                if logs is not None:  # rcssserver logs a command before executing it
                    logs.recv_player(world, p, _log_text(data))
                for r in commands.execute(world, p, data):
                    s.send(r)
                if not p.enabled:
                    self._drop(s)
            else:
                obj = s.obj
                if logs is not None:
                    team = None if s.kind == "trainer" else world.team_name(obj.side)
                    logs.recv_coach(world, _log_text(data), team)
                replies = obj.handle(world, data)
                # rcssserver announces a play-mode change to everyone (the trainer included)
                # before the command's (ok ...) goes out.
                self._flush_referee()
                for r in replies:
                    s.send(r)
                if obj.closed:
                    self._drop(s)
        except Exception as e:
            _log(f"server: error executing {data[:80]!r} from {s.kind} {s.addr}: {e!r}")

    def _on_session_error(self, s: Session, exc: Exception) -> None:
        """A socket error (e.g. ECONNREFUSED: the client's port is closed): end the session."""
        if s.closed:
            return
        if s.kind == "player":
            commands.disable(self.world, s.obj)
            print(f"A player disconnected : ({s.obj.team} {s.obj.unum})", flush=True)
        self._drop(s)

    def _drop(self, s: Session) -> None:
        s.close()
        self.by_addr.pop((self._port_key(s.kind), s.addr), None)
        if s.kind == "player":
            if self.player_sessions[s.obj.index] is s:
                self.player_sessions[s.obj.index] = None
                self._rebuild_active()
        elif s.kind == "monitor":
            if s in self.monitors:
                self.monitors.remove(s)
        elif s.kind == "trainer":
            if self.trainer is s:
                self.trainer = None
        elif s in self.coaches:
            self.coaches.remove(s)
        if s in self.awaiting:
            self.awaiting.discard(s)
            self._check_all_done()

    def _rebuild_active(self) -> None:
        self.active = [s for s in self.player_sessions if s is not None]
        self.active_players = [s.obj for s in self.active]

    # ------------------------------------------------------------------ referee / hear

    def _flush_referee(self) -> None:
        world = self.world
        out = world.referee_out
        if not out:
            return
        msgs = list(out)
        out.clear()
        ps = self.player_sessions
        for msg in msgs:
            for p, data in hear.referee(world, msg):
                s = ps[p.index]
                if s is not None:
                    s.send(data)
            for s in self._coach_sessions():
                r = s.obj.hear_referee(world, msg)
                if r:
                    s.send(r)
            if self.logs is not None:
                self.logs.referee(world, msg)

    def _coach_sessions(self) -> list[Session]:
        return self.coaches + ([self.trainer] if self.trainer is not None else [])

    def _deliver_hear(self) -> None:
        world = self.world
        says = list(world.says)
        coach_says = list(world.coach_says)
        ps = self.player_sessions
        if says or coach_says:
            for p, data in hear.deliver(world):
                s = ps[p.index]
                if s is not None:
                    s.send(data)
            for s in self._coach_sessions():
                for speaker, text in says:
                    r = s.obj.hear_player(world, speaker, text)
                    if r:
                        s.send(r)
                for name, text in coach_says:
                    r = s.obj.hear_coach(world, name, text)
                    if r:
                        s.send(r)

    # ------------------------------------------------------------------ the cycle

    def run_buffered(self) -> None:
        """Execute the datagrams buffered during a think phase, in the fixed order."""
        logs = self.logs
        if logs is not None and logs.rcl is None:
            logs = None
        world = self.world
        execute = commands.execute
        for s in self.active:
            if not s.pending:
                continue
            batch, s.pending = s.pending, []
            if logs is not None:
                for data in batch:
                    self._execute(s, data)
                continue
            # _execute's player branch without text logging (buffered datagrams are <= 8192
            # bytes: longer ones were refused on receipt), once per datagram of every cycle
            p = s.obj
            for data in batch:
                try:
                    for r in execute(world, p, data):
                        s.send(r)  # not cached: a send can close the session (then it drops)
                    if not p.enabled:
                        self._drop(s)
                except Exception as e:
                    _log(f"server: error executing {data[:80]!r} from {s.kind} {s.addr}: {e!r}")
        for s in self._coach_sessions():
            if s.pending:
                batch, s.pending = s.pending, []
                for data in batch:
                    self._execute(s, data)
        self._flush_referee()

    def step(self) -> list[tuple[int, str]]:
        """The simulation step and everything sent right after it; returns this cycle's
        remaining timed events (visual ticks, synch see, think) as (ms after the step, event)."""
        events = self._advance()
        self._send_bodies_and_hear()
        return events

    def _send_bodies_and_hear(self) -> None:
        """Every player's sense_body (collision bits then cleared), then what was said."""
        for s in self.active:
            if s.obj.enabled:
                self._send_body(s)
        for p in self.world.players:
            p.collided = 0
        self._deliver_hear()

    def _advance(self) -> list[tuple[int, str]]:
        """The step itself, the monitors' show and the referee's messages; returns the
        cycle's timed events."""
        world = self.world
        self._restart_visual_timer()
        physics.step(world)
        self._restart_visual_timer()  # a referee kicked off in the step: it is schedule[0]
        self.steps += 1
        self.limits.new_cycle(self.by_addr.values())
        self.done.clear()
        for s in self._coach_sessions():
            s.obj.done = False
        for m in self.monitors:
            m.send(m.obj.show(world))
        if self.logs is not None:
            self.logs.record(world)
        physics.end_step(world)
        self._flush_referee()
        return self.schedule[(self.steps - self._timer_base - 1) % len(self.schedule)]

    def _restart_visual_timer(self) -> None:
        """At the first kick-off the visual timer starts again: its schedule counts steps from
        here, the ticks still due from before are dropped, and each player's tick counter (its
        see phase: in which cycles of the schedule its sees come, before or after the think)
        is drawn from the see generator, re-seeded at this moment.  rcssserver takes the
        phases from how many steps passed while the clients connected, i.e. from process
        start-up timing; they last the whole run and move the benchmark figures by more than a
        second, so here they vary with the seed and nothing else (docs/determinism.md).
        Called wherever a kick-off may just have happened; does nothing otherwise."""
        if self._timer_restarted or not self.world.kicked_off:
            return
        self._timer_base = self.steps
        self._timer_restarted = True
        self._post_think = []
        rng = self.world.rng_see
        for p in self.world.players:
            if p.enabled:
                p.see_count = rng.randrange(see_timing.see_interval(p))

    def _send_body(self, s: Session) -> None:
        """A player's sense_body (and fullstate when that side gets one) after the step."""
        world = self.world
        p = s.obj
        s.send(sense_body_message(world, p))
        if world.sp.fullstate_l if p.side == "l" else world.sp.fullstate_r:
            fs = fullstate_message(world, p)
            if fs:
                s.send(fs)

    def event(self, ev: str) -> None:
        """One timed event of a cycle: a non-synch visual tick or the synch-see moment."""
        world = self.world
        rng = world.rng_see
        for s, is_see in see_timing.sees_of_event(ev, self.active, self.active_players,
                                                  self._thinking_coaches()):
            s.send(see.see_message(world, s.obj, rng) if is_see else s.obj.see_global(world))

    def send_see_global(self) -> None:
        world = self.world
        for s in self._thinking_coaches():
            s.send(s.obj.see_global(world))

    # ------------------------------------------------------------------ synchronous mode

    def synch_cycle(self) -> None:
        """Run buffered commands, the post-think ticks, the step and the pre-think events,
        then send (think) (after rcssserver's 50 ms pause while time <= 0).  What the cycle
        sends a client leaves in one burst (``Session.hold``): its replies, sense_body, see and
        (think) back to back, in their order, so that it wakes about once a cycle instead of
        once per kind of message.  Usually each player's burst leaves as soon as it is composed
        (``_pipelined``); otherwise, and for the coaches and monitors, at the cycle's end."""
        if self.stopped is not None and self.stopped.is_set():
            return
        burst = list(self.by_addr.values())
        for s in burst:
            s.hold()
        try:
            self._synch_cycle()
        finally:
            for s in burst:
                s.release()

    def _synch_cycle(self) -> None:
        self.thinking = False
        post: list[str] = []
        pipelined = False
        try:
            if self.held:
                for addr, team, version, goalie in self.held.due(self.steps):
                    if (0, addr) not in self.by_addr:
                        self._init_player(addr, team, version, goalie)
            self.run_buffered()
            self._restart_visual_timer()
            for ev in self._post_think:  # the visual ticks after the last think
                self.event(ev)
            events = self._advance()
            pre: list[str] = []
            after = pre
            for _ms, ev in events:
                if ev == "think":
                    after = post
                else:
                    after.append(ev)
            world = self.world
            if (world.time > 0 and not (self.monitors and self.steps % 32 == 0)
                    and not world.says and not world.coach_says):
                pipelined = True  # from here on every thinker gets its (think) there
                self._pipelined(pre)
            else:
                self._send_bodies_and_hear()
                for s, n in zip(self.active, self._see_counts(pre)):
                    self._pre_think_sees(s, n)
                self._see_globals(pre)
        except Exception as e:  # keep the cycle going whatever a module raised
            _log(f"server: error in step {self.world.time}: {e!r}")
        self._post_think = post
        if pipelined:
            self._await_thinkers()
        elif self.world.time <= 0:
            self.loop.call_later(0.05, self.send_think)
        elif self.monitors and self.steps % 32 == 0:
            self.loop.call_later(0.02, self.send_think)
        else:
            self.send_think()

    def _pipelined(self, pre: list[str]) -> None:
        """The cycle's messages client by client: each player's sense_body, its sees of the
        pre-think events and (think), then its datagrams leave at once, so that it thinks
        while the server composes the next players' sees (the second core is not left idle
        while the server works)."""
        try:
            counts = self._see_counts(pre)
        except Exception as e:
            _log(f"server: error counting the sees of step {self.world.time}: {e!r}")
            counts = [0] * len(self.active)
        for s, n in zip(self.active, counts):
            if s.obj.enabled:
                try:
                    self._send_body(s)
                    self._pre_think_sees(s, n)
                except Exception as e:  # its (think) still goes: one per cycle, whatever failed
                    _log(f"server: error composing the cycle of {s.kind} {s.addr}: {e!r}")
                s.send(THINK)
            s.release()
        for p in self.world.players:
            p.collided = 0
        try:
            self._see_globals(pre)
        except Exception as e:
            _log(f"server: error composing see_global: {e!r}")
        for s in self._thinking_coaches():
            s.send(THINK)

    def _see_counts(self, events: list[str]) -> list[int]:
        """How many sees each active player gets from this cycle's visual events before the
        think (``see_timing.sees_due``: their counters move on), in ``active`` order."""
        synch = events.count("synch_see")
        return see_timing.sees_due(self.active_players, len(events) - synch, synch)

    def _pre_think_sees(self, s: Session, n: int) -> None:
        """A player's ``n`` sees of this cycle's visual events before the think (all of the
        same state: only their noise differs).  Both synchronous paths draw the see noise
        client by client in index order, so that which path a cycle takes (a monitor makes
        every 32nd cycle take the other) cannot change the game."""
        if n:
            p = s.obj
            world = self.world
            for _ in range(n):
                s.send(see.see_message(world, p, world.rng_see))

    def _see_globals(self, events: list[str]) -> None:
        for ev in events:
            if ev == "synch_see":
                self.send_see_global()

    def send_think(self) -> None:
        if self.stopped is not None and self.stopped.is_set():
            return
        for s in self._thinkers():
            s.send(THINK)
        self._await_thinkers()

    def _thinkers(self, done: set[Session] | frozenset = frozenset()) -> set[Session]:
        """Who gets (think) and must answer (done): enabled players and coaches with eye on;
        those in ``done`` left out."""
        awaiting = {s for s in self.active if s.obj.enabled and s not in done}
        for s in self._thinking_coaches():
            if s not in done:
                awaiting.add(s)
        return awaiting

    def _thinking_coaches(self) -> list[Session]:
        """The trainer and online coaches with eye on: they get see_global, and in synchronous
        mode (think), and are waited for."""
        eyes = [s for s in self.coaches if s.obj.eye]  # in _coach_sessions' order
        t = self.trainer
        if t is not None and t.obj.eye:
            eyes.append(t)
        return eyes

    def _await_thinkers(self) -> None:
        """(think) has gone out: wait for every (done), with the missed-cycle timeout."""
        if self.stopped is not None and self.stopped.is_set():
            return
        self.awaiting = self._thinkers(self.done)
        self.thinking = True
        if not self.awaiting:
            # Nobody to wait for: go on, but at most 100 cycles/s so that an empty server does
            # not spin a core (rcssserver busy-loops here).
            self.loop.call_later(0.01, self.synch_cycle)
            return
        self._deadline = self.loop.time() + self.think_timeout
        if self._timeout is None:
            self._timeout = self.loop.call_at(self._deadline, self._watchdog)

    def _watchdog(self) -> None:
        """One timer for all cycles: it re-arms itself to the current think deadline instead of
        a timer being made and cancelled every cycle."""
        self._timeout = None
        if not self.thinking:
            return
        if self.loop.time() < self._deadline - 0.001:
            self._timeout = self.loop.call_at(self._deadline, self._watchdog)
            return
        self._missed()

    def _mark_done(self, s: Session) -> None:
        self.done.add(s)
        if self.thinking and s in self.awaiting:
            self.awaiting.discard(s)
            self._check_all_done()

    def _check_all_done(self) -> None:
        if self.thinking and not self.awaiting:
            self.thinking = False
            self.missed_in_row = 0
            self.synch_cycle()

    def _missed(self) -> None:
        self.missed_in_row += 1
        names = ", ".join(f"{s.obj.team} {s.obj.unum}" if s.kind == "player" else s.kind
                          for s in self.awaiting)
        _log(f"Someone missed a cycle ({names}) at time {self.world.time}")
        if 0 < self.max_missed < self.missed_in_row:
            _log(f"server: {self.missed_in_row} missed cycles in a row, shutting down")
            self.close()
            return
        self.awaiting.clear()
        self.thinking = False
        self.synch_cycle()

    # ------------------------------------------------------------------ real-time mode

    async def realtime(self) -> None:
        """rcssserver's StandardTimer: a step every simulator_step * slow_down_factor ms, the
        visual ticks at their offsets, commands executed as they arrive."""
        loop = self.loop
        scale = self.sp.slow_down_factor / 1000.0
        period = self.sp.simulator_step * scale
        t0 = loop.time()
        n = 0
        while not self.stopped.is_set():
            n += 1
            target = t0 + n * period
            now = loop.time()
            if now - target > period:  # overrun: skip ahead, no catch-up burst
                t0 = now - n * period
                target = now
            if target > now:
                await asyncio.sleep(target - now)
            if self.stopped.is_set():
                return
            try:
                events = self.step()
                for ms, ev in events:
                    if ev == "think":
                        continue
                    if ms <= 0:
                        self.event(ev)
                    else:
                        loop.call_at(target + ms * scale, self._timed_event, ev)
            except Exception as e:
                _log(f"server: error in step {self.world.time}: {e!r}")

    def _timed_event(self, ev: str) -> None:
        if not self.stopped.is_set():
            try:
                self.event(ev)
            except Exception as e:
                _log(f"server: error sending visuals: {e!r}")

    async def run(self) -> None:
        """Run until stopped (signal, missed-cycle limit)."""
        if self.synch:
            self.synch_cycle()
            await self.stopped.wait()
        else:
            await self.realtime()
