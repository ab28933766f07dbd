"""The server's core: what happens to the world and what every client is sent, one cycle at a
time, with no socket, timer or event loop (the network shell, ``server.app``, provides those).

Inputs are the datagrams each client sent (``Core.receive``: in synchronous mode buffered in
``Client.pending`` until the cycle, in arrival order); outputs are the datagrams queued in each
client's ``outbox`` (``Client.flush`` marks where one client's burst is complete).  Given the
same seed and the same inputs, the outputs are the same to the bit: nothing here reads a clock.

One synchronous cycle (``Core.synch_cycle``; rcssserver's SyncTimer and Stadium::step):

    buffered commands (players l1..r11, online coaches, trainer; each client's in arrival
    order: commands.execute, trainer / monitor .handle) -> the visual ticks that fell after
    the last think (see.see_message) -> the step (physics.step) -> monitors' show, game log,
    state bits reset -> referee messages -> each player's sense_body (+ fullstate), what it
    hears, its sees of the ticks before the think and (think), flushed player by player ->
    the coaches' hears, see_globals and (think).

The cycle then waits for every awaited ``(done)`` (``start_think``; ``receive`` and ``drop`` say
when the last one is in); the shell runs the next cycle then, or when the wait times out.  In
real-time mode the shell calls ``step`` every 100 ms and ``event`` at each visual tick, and
``receive`` executes commands as they arrive.
"""

from __future__ import annotations

import sys
from typing import Any

from protocol import replies
from protocol.messages import Think
from protocol.params import PlayerParam, ServerParam, generate_player_types

from . import commands, hear, physics, see, see_timing
from .body import sense_body_message
from .clients import Client, Clients, Kind
from .fullstate import fullstate_message
from .referees import standard_referees
from .rules import DEFAULT as DEFAULT_RULES
from .rules import ServerRules
from .world import World

THINK = Think().format()
TOO_LONG = replies.ILLEGAL_COMMAND_FORM.format()
MAX_COMMAND = 8192
"""Longest command datagram executed (rcssserver's receive buffer); longer ones get TOO_LONG."""


def log(msg: str) -> None:
    """A line on stderr (errors the server survives, missed cycles)."""
    print(msg, file=sys.stderr, flush=True)


def make_world(sp: ServerParam, pp: PlayerParam, seed: int,
               rules: ServerRules = DEFAULT_RULES) -> World:
    """The world a server starts with: the player types (from ``player::random_seed``, else
    from ``seed``), the rules profile and the standard referees."""
    hetero_seed = pp.random_seed if pp.random_seed >= 0 else seed
    world = World(sp, pp, generate_player_types(sp, pp, hetero_seed), seed, rules)
    world.referees.extend(standard_referees(world))
    return world


def _log_text(data: bytes) -> str:
    """A received datagram as the text log prints it (up to the NUL)."""
    return data.split(b"\0", 1)[0].decode("latin-1")


class Core:
    """The world, its clients and the per-cycle sequence.  ``logs`` (server.gamelog.Logs or
    None) records the game; ``steps`` counts the steps done."""

    def __init__(self, world: World, synch: bool, logs: Any = None) -> None:
        self.world = world
        self.synch = synch
        self.logs = logs
        self.clients = Clients()
        self.steps = 0
        self.schedule = see_timing.cycle_schedule(world.sp)
        self._timer_base = 0
        """Steps before the visual timer's (re)start: the schedule counts from it."""
        self._timer_restarted = False
        self._post_think: list[str] = []
        """The visual events of the last cycle that fall after its think."""
        self.thinking = False
        """Synchronous mode: (think) has gone out and ``awaiting`` is being waited for."""
        self.awaiting: set[Client] = set()
        self.done: set[Client] = set()
        """Clients whose (done) came since the last step."""

    # ------------------------------------------------------------------ clients

    def add(self, c: Client) -> None:
        """A client accepted (its welcome datagrams already queued)."""
        self.clients.add(c)

    def drop(self, c: Client) -> bool:
        """End a client: closed, out of the registry and of the awaited ones.  True when that
        ends the think phase (the shell then runs the next cycle)."""
        c.close()
        self.clients.remove(c)
        if c in self.awaiting:
            self.awaiting.discard(c)
            return self._all_done()
        return False

    def disconnect(self, c: Client) -> bool:
        """A client whose socket failed (its port closed): its player leaves the pitch, and it
        is dropped; True when that ends the think phase."""
        if c.kind is Kind.PLAYER:
            commands.disable(self.world, c.obj)
        return self.drop(c)

    # ------------------------------------------------------------------ input

    def receive(self, c: Client, data: bytes) -> bool:
        """A datagram from client ``c``: buffered for the next cycle in synchronous mode (a
        monitor's is run at once), else run now.  True when its ``(done)`` ends the think
        phase."""
        if self.synch and c.kind is not Kind.MONITOR:
            if len(data) > MAX_COMMAND:
                c.send(TOO_LONG)
                return False
            c.pending.append(data)
            if b"(done" in data:
                return self.mark_done(c)
            return False
        self.execute(c, data)
        self.flush_referee()
        return False

    def mark_done(self, c: Client) -> bool:
        """``c`` has answered (done) (or would have: a dropped datagram still counts); True
        when it was the last one awaited."""
        self.done.add(c)
        if self.thinking and c in self.awaiting:
            self.awaiting.discard(c)
            return self._all_done()
        return False

    def _all_done(self) -> bool:
        if self.thinking and not self.awaiting:
            self.thinking = False
            return True
        return False

    def execute(self, c: Client, data: bytes) -> None:
        """Run one datagram of a client now; errors become log lines, never exceptions."""
        world = self.world
        try:
            if len(data) > MAX_COMMAND:
                c.send(TOO_LONG)
                return
            logs = self.logs
            if logs is not None and logs.rcl is None:
                logs = None
            if c.kind is Kind.PLAYER:
                self._execute_player(c, data, logs)
                return
            obj = c.obj
            if logs is not None:
                team = None if c.kind is Kind.TRAINER else world.team_name(obj.side)
                logs.recv_coach(world, _log_text(data), team)
            replies = obj.handle(world, data)
            # rcssserver announces a play-mode change to everyone (the trainer included)
            # before the command's (ok ...) goes out.
            self.flush_referee()
            for r in replies:
                c.send(r)
            if obj.closed:
                self.drop(c)
        except Exception as e:
            log(f"server: error executing {data[:80]!r} from {c.kind.value} {c.addr}: {e!r}")

    def _execute_player(self, c: Client, data: bytes, logs: Any) -> None:
        p = c.obj
        if logs is not None:  # rcssserver logs a command before executing it
            logs.recv_player(self.world, p, _log_text(data))
        for r in commands.execute(self.world, p, data):
            c.send(r)
        if not p.enabled:  # (bye), or a monitor's dispdiscard: its next datagram closes it
            self.drop(c)

    def run_buffered(self) -> None:
        """Execute the datagrams buffered during a think phase, in the fixed order: players
        l1..r11, online coaches, trainer, each client's in arrival order."""
        logs = self.logs
        if logs is not None and logs.rcl is None:
            logs = None
        for c in self.clients.active:
            if c.pending:
                batch, c.pending = c.pending, []
                for data in batch:  # (<= MAX_COMMAND bytes: longer ones were refused)
                    try:
                        self._execute_player(c, data, logs)
                    except Exception as e:
                        log(f"server: error executing {data[:80]!r} from {c.kind.value} "
                            f"{c.addr}: {e!r}")
        for c in self.clients.coaches_and_trainer():
            if c.pending:
                batch, c.pending = c.pending, []
                for data in batch:
                    self.execute(c, data)
        self.flush_referee()

    # ------------------------------------------------------------------ referee / hear

    def flush_referee(self) -> None:
        """Send the referee messages queued in ``world.referee_out`` to every client."""
        world = self.world
        out = world.referee_out
        if not out:
            return
        msgs = list(out)
        out.clear()
        players = self.clients.players
        for msg in msgs:
            for p, data in hear.referee(world, msg):
                c = players[p.index]
                if c is not None:
                    c.send(data)
            for c in self.clients.coaches_and_trainer():
                r = c.obj.hear_referee(world, msg)
                if r:
                    c.send(r)
            if self.logs is not None:
                self.logs.referee(world, msg)

    def _player_hears(self) -> dict[int, list[bytes]]:
        """What each player hears this cycle, by slot (``hear.deliver`` empties the says)."""
        out: dict[int, list[bytes]] = {}
        for p, data in hear.deliver(self.world):
            out.setdefault(p.index, []).append(data)
        return out

    def _coach_hears(self, says: list, coach_says: list) -> None:
        world = self.world
        for c in self.clients.coaches_and_trainer():
            for speaker, text in says:
                r = c.obj.hear_player(world, speaker, text)
                if r:
                    c.send(r)
            for name, text in coach_says:
                r = c.obj.hear_coach(world, name, text)
                if r:
                    c.send(r)

    # ------------------------------------------------------------------ the cycle

    def synch_cycle(self) -> float | None:
        """One synchronous cycle (the module docstring): returns None when the (think)s went
        out with it, else the pause in seconds before the shell is to call ``send_think``
        (rcssserver's 50 ms while time <= 0, 20 ms on a monitor's every 32nd cycle; 0 after
        an error)."""
        self.thinking = False
        post: list[str] = []
        pause = 0.0
        sent = False
        try:
            self.run_buffered()
            self._restart_visual_timer()
            for ev in self._post_think:  # the visual ticks after the last think
                self.event(ev)
            pre: list[str] = []
            after = pre
            for _ms, ev in self._advance():
                if ev == "think":
                    after = post
                else:
                    after.append(ev)
            world = self.world
            if world.time <= 0:
                pause = 0.05
            elif self.clients.monitors and self.steps % 32 == 0:
                pause = 0.02
            sent = pause == 0.0
            self._send_cycle(pre, think=sent)
        except Exception as e:  # keep the cycle going whatever a module raised
            log(f"server: error in step {self.world.time}: {e!r}")
        self._post_think = post
        return None if sent else pause

    def step(self) -> list[tuple[int, str]]:
        """Real-time mode: the step and everything sent right after it; returns this cycle's
        remaining timed events (visual ticks, synch see, think) as (ms after the step, event)."""
        events = self._advance()
        self._send_cycle([], think=False)
        return events

    def _send_cycle(self, pre: list[str], think: bool) -> None:
        """The cycle's messages client by client: each player's sense_body (and fullstate),
        what it hears, its sees of the visual events ``pre`` (those before the think) and, if
        ``think``, (think), flushed at once, so that it thinks while the next players' sees
        are composed; then the coaches'.  The see noise is drawn player by player in slot
        order, whatever else the cycle sends."""
        world = self.world
        clients = self.clients
        says, coach_says = list(world.says), list(world.coach_says)
        hears = self._player_hears() if says or coach_says else None
        try:
            counts = self._see_counts(pre)
        except Exception as e:
            log(f"server: error counting the sees of step {world.time}: {e!r}")
            counts = [0] * len(clients.active)
        for c, n in zip(clients.active, counts):
            p = c.obj
            if p.enabled:
                try:
                    self._send_body(c)
                    if hears:
                        for data in hears.get(p.index, ()):
                            c.send(data)
                    if n:
                        rng = world.rng_see
                        for _ in range(n):
                            c.send(see.see_message(world, p, rng))
                except Exception as e:  # its (think) still goes: one per cycle, whatever failed
                    log(f"server: error composing the cycle of {c.kind.value} {c.addr}: {e!r}")
                if think:
                    c.send(THINK)
            c.flush()
        for p in world.players:
            p.collided = 0
        try:
            if says or coach_says:
                self._coach_hears(says, coach_says)
            for ev in pre:
                if ev == "synch_see":
                    self.send_see_global()
        except Exception as e:
            log(f"server: error composing the coaches' messages of step {world.time}: {e!r}")
        if think:
            for c in clients.eyes_on():
                c.send(THINK)

    def _send_body(self, c: Client) -> None:
        """A player's sense_body (and fullstate when that side gets one) after the step."""
        world = self.world
        p = c.obj
        c.send(sense_body_message(world, p))
        if world.sp.fullstate_l if p.side == "l" else world.sp.fullstate_r:
            fs = fullstate_message(world, p)
            if fs:
                c.send(fs)

    def _see_counts(self, events: list[str]) -> list[int]:
        """How many sees each active player gets from this cycle's visual events before the
        think (``see_timing.sees_due``: their counters move on), in ``active`` order."""
        synch = events.count("synch_see")
        return see_timing.sees_due(self.clients.active_players, len(events) - synch, synch)

    def _advance(self) -> list[tuple[int, str]]:
        """The step itself, the monitors' show and the referee's messages; returns the
        cycle's timed events."""
        world = self.world
        self._restart_visual_timer()
        physics.step(world)
        self._restart_visual_timer()  # a referee kicked off in the step: it is schedule[0]
        self.steps += 1
        self.done.clear()
        for c in self.clients.coaches_and_trainer():
            c.obj.done = False
        for m in self.clients.monitors:
            m.send(m.obj.show(world))
        if self.logs is not None:
            self.logs.record(world)
        physics.end_step(world)
        self.flush_referee()
        return self.schedule[(self.steps - self._timer_base - 1) % len(self.schedule)]

    def _restart_visual_timer(self) -> None:
        """At the first kick-off the visual timer starts again: its schedule counts steps from
        here, the ticks still due from before are dropped, and each player's tick counter (its
        see phase: in which cycles of the schedule its sees come, before or after the think)
        is drawn from the see generator, re-seeded at this moment: the cycle of the lcm period
        the player's init landed in, as rcssserver's counter would stand after it
        (``see_timing.connection_counters``).  rcssserver takes the phases from how many steps
        passed while the clients connected, i.e. from process start-up timing; they last the
        whole run and move the benchmark figures by more than a second, so here they vary with
        the seed and nothing else (docs/determinism.md).
        Called wherever a kick-off may just have happened; does nothing otherwise."""
        if self._timer_restarted or not self.world.kicked_off:
            return
        self._timer_base = self.steps
        self._timer_restarted = True
        self._post_think = []
        rng = self.world.rng_see
        for p in self.world.players:
            if p.enabled:
                interval = see_timing.see_interval(p)
                counters = see_timing.connection_counters(self.schedule, interval)
                p.see_count = (counters[rng.randrange(len(counters))] if counters
                               else rng.randrange(interval))

    def event(self, ev: str) -> None:
        """One timed event of a cycle: a visual tick or the synch-see moment."""
        world = self.world
        rng = world.rng_see
        clients = self.clients
        for c, is_see in see_timing.sees_of_event(ev, clients.active, clients.active_players,
                                                  clients.eyes_on()):
            c.send(see.see_message(world, c.obj, rng) if is_see else c.obj.see_global(world))

    def send_see_global(self) -> None:
        world = self.world
        for c in self.clients.eyes_on():
            c.send(c.obj.see_global(world))

    # ------------------------------------------------------------------ the think phase

    def send_think(self) -> None:
        """(think) to every thinker that has not answered yet (after ``synch_cycle``'s pause)."""
        for c in self._thinkers():
            c.send(THINK)

    def _thinkers(self) -> list[Client]:
        """Who gets (think) and must answer (done): enabled players, then the coaches with
        eye on; those done already left out."""
        done = self.done
        out = [c for c in self.clients.active if c.obj.enabled and c not in done]
        out += [c for c in self.clients.eyes_on() if c not in done]
        return out

    def start_think(self) -> bool:
        """(think) has gone out: wait for every (done).  False when nobody is awaited."""
        self.awaiting = set(self._thinkers())
        self.thinking = bool(self.awaiting)
        return self.thinking

    def missed(self) -> list[Client]:
        """The think phase timed out: who had not answered (the wait is over)."""
        late = list(self.awaiting)
        self.awaiting.clear()
        self.thinking = False
        return late

    def owing(self) -> list[tuple[str, str]]:
        """(host, team) of the players owing their (done) for the current think."""
        return [(c.addr[0], c.obj.team) for c in self.awaiting if c.kind is Kind.PLAYER]

    def close(self) -> None:
        """Close every client, the referees' and the game's logs (idempotent)."""
        self.thinking = False
        for c in list(self.clients.all):
            c.close()
        self.clients = Clients()
        for ref in self.world.referees:
            closer = getattr(ref, "close", None)
            if closer is not None:
                closer(self.world)
        if self.logs is not None:
            self.logs.close(self.world)
            self.logs = None
