"""The client runtime: one UDP socket, init, parameter messages, the per-cycle loop, exits.

Synchronous mode: the server sends ``(think)`` once per cycle; the agent decides then and answers
with its commands and ``(done)``.  Real-time mode: the agent acts once per cycle, as soon as the
cycle's see has arrived or ``rt_wait`` seconds after the sense_body, whichever comes first.  A
silent server is taken for a restarted one: the client sends ``(init ...)`` again (its world model
is reset) until the server answers or ``give_up`` seconds pass; a server that was only stalled
answers that our session still exists (only_init_allowed_on_init_port), and the client goes on in it.
"""

from __future__ import annotations

import select
import signal
import socket
import struct
import sys
import time
from typing import Callable, Protocol

from protocol.commands import Bye, Done, Init
from protocol.params import PlayerType, ServerParam
from protocol.sexp import ProtocolError, parse1
from player.actions import Actions
from player.params import Params
from player.sense import parse_see, parse_sense_body
from player.talk import Talk
from player.worldmodel import WorldModel

_BYE = Bye().wire()
_DONE = Done().wire()


class Agent(Protocol):
    """What the client drives; an agent that sets ``finished`` (the referee ended the game)
    makes the client say (bye) and return."""

    def decide(self) -> Actions: ...


class _Stop(Exception):
    """Raised by the signal handlers to leave the loop."""


def _raise_stop(signum, frame) -> None:
    signal.signal(signal.SIGTERM, signal.SIG_IGN)
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    raise _Stop


def log(msg: str) -> None:
    print(msg, file=sys.stderr, flush=True)


class Client:
    def __init__(self, host: str, port: int, team: str, version: float, wm: WorldModel,
                 agent: Agent, on_reconnect: Callable[[], None] | None = None,
                 rt_wait: float = 0.03, idle_timeout: float = 5.0, give_up: float = 120.0,
                 trace: str | None = None, record: str | None = None,
                 talk: Talk | None = None) -> None:
        self.addr = (host, port)
        self.team = team
        self.version = version
        self.wm = wm
        self.agent = agent
        self.on_reconnect = on_reconnect
        self.rt_wait = rt_wait
        self.idle_timeout = idle_timeout
        self.give_up = give_up
        self.sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.server: tuple[str, int] | None = None
        self.synch = False
        self.think_pending = False
        self.acted = -1
        self.deadline: float | None = None
        self.over = False
        self.cycles = 0
        self.on_connect: Callable[[], object] | None = None
        self.trace = open(trace, "w", buffering=1 << 16) if trace else None
        self.record = open(record, "w", buffering=1 << 16) if record else None
        self.talk = talk
        """Say and hear among team-mates (``--say on``); None: neither."""

    # ------------------------------------------------------------------ connection
    def _send(self, text: str) -> None:
        try:
            self.sock.sendto(text.encode("latin-1") + b"\0", self.server or self.addr)
        except OSError as e:
            log(f"{self.team}: send failed: {e}")

    def connect(self) -> bool:
        """Send init until the server replies; False if it never does within ``give_up``."""
        init = Init(self.team, self.version).wire()
        start = time.monotonic()
        held, self.server = self.server, None
        while time.monotonic() - start < self.give_up:
            self.sock.sendto(init.encode("latin-1") + b"\0", self.addr)
            self.sock.settimeout(1.0)
            t_end = time.monotonic() + 1.0
            while time.monotonic() < t_end:
                try:
                    data, src = self.sock.recvfrom(8192)
                except socket.timeout:
                    break
                except OSError:
                    time.sleep(0.2)
                    break
                text = data.rstrip(b"\0").decode("latin-1", "replace")
                if text.startswith("(init "):
                    parts = text.strip("()").split()
                    try:
                        self.wm.side, self.wm.unum = parts[1], int(parts[2])
                    except (IndexError, ValueError):
                        continue
                    self.wm.play_on = len(parts) > 3 and parts[3] == "play_on"
                    self.server = src
                    log(f"{self.team}: connected as {parts[1]} {parts[2]} (server port {src[1]})")
                    if self.on_connect:
                        self.on_connect()
                    return True
                if held is not None and text.startswith("(error only_init_allowed_on_init_port"):
                    # The server was only stalled and still holds our session: carry on in it.
                    self.server = held
                    log(f"{self.team}: server back; still connected as {self.wm.side} {self.wm.unum}")
                    return True
                if text.startswith("(error"):
                    raise SystemExit(f"{self.team}: server refused init: {text}")
        return False

    # ------------------------------------------------------------------ loop
    def run(self) -> int:
        """Play until (bye), a signal or a server that stays away; returns the exit status."""
        old = (signal.signal(signal.SIGTERM, _raise_stop), signal.signal(signal.SIGINT, _raise_stop))
        try:
            if not self.connect():
                log(f"{self.team}: no server at {self.addr[0]}:{self.addr[1]}")
                return 0
            while True:
                if self._loop():
                    if self.over:
                        log(f"{self.team} {self.wm.unum}: the referee ended the game at "
                            f"{self.wm.time}; leaving")
                        self._send(_BYE)
                    return 0
                log(f"{self.team}: server silent for {self.idle_timeout:g} s; reconnecting")
                self.wm.reset_episode()
                self.wm.time = 0
                self.acted = -1
                if self.on_reconnect:
                    self.on_reconnect()
                if not self.connect():
                    log(f"{self.team}: server gone; exiting")
                    return 0
        except _Stop:
            if self.server is not None:
                self._send(_BYE)
            return 0
        finally:
            signal.signal(signal.SIGTERM, old[0])
            signal.signal(signal.SIGINT, old[1])

    def _loop(self) -> bool:
        """Handle messages; True on (bye), False when the server fell silent.

        The socket blocks, with the idle timeout as its kernel receive timeout (SO_RCVTIMEO), so
        waiting for the next cycle is the read itself.  While a (think) is pending or a real-time
        deadline runs, reads do not wait (MSG_DONTWAIT): a read that finds the queue empty is
        what answers the (think), and only the deadline's wait is a poll.  A burst of datagrams
        costs one read each.
        """
        sock = self.sock
        sock.setblocking(True)
        idle = max(self.idle_timeout, 0.001)
        sock.setsockopt(socket.SOL_SOCKET, socket.SO_RCVTIMEO,
                        struct.pack("ll", int(idle), int(1e6 * (idle - int(idle)))))
        poll = select.poll()
        poll.register(sock, select.POLLIN)
        wait = poll.poll
        recv = sock.recvfrom
        dontwait = socket.MSG_DONTWAIT
        monotonic = time.monotonic
        server = self.server
        last = monotonic()
        while True:
            if self.over:
                return True
            try:
                if self.think_pending or self.deadline is not None:
                    data, src = recv(8192, dontwait)
                else:
                    data, src = recv(8192)
            except BlockingIOError:
                if self.think_pending:  # the queue is drained: answer the latest think
                    self.think_pending = False
                    self._act(done=True)
                    continue
                if self.deadline is None:  # the blocking read timed out
                    if monotonic() - last >= self.idle_timeout:
                        return False
                    continue
                left = self.deadline - monotonic()
                if left <= 0.0 or not wait(1000.0 * left):
                    if monotonic() >= self.deadline:
                        self._act()
                    elif monotonic() - last >= self.idle_timeout:
                        return False
                continue
            except OSError:
                if monotonic() - last >= self.idle_timeout:
                    return False
                time.sleep(0.01)
                continue
            if src != server:  # anyone else's datagrams are dropped unread
                if monotonic() - last >= self.idle_timeout:
                    return False
                continue
            last = monotonic()
            text = data.rstrip(b"\0").decode("latin-1")
            if self.record is not None:
                self.record.write(text.replace("\n", " ") + "\n")
            if self._handle(text):
                return True

    def _handle(self, text: str) -> bool:
        wm = self.wm
        if text.startswith("(sense_body"):
            sb = parse_sense_body(text)
            if sb is not None:
                wm.on_sense_body(sb)
                if not self.synch and self.acted < wm.time:
                    self.deadline = time.monotonic() + self.rt_wait
        elif text.startswith("(see "):
            s = parse_see(text)
            if s is not None:
                wm.on_see(s)
                if not self.synch and self.acted < wm.time and self.deadline is not None:
                    self._act()
        elif text.startswith("(think"):
            # Answer once the queue is empty: a client that fell a cycle behind (its (done)
            # came after the server's timeout) drains the backlog and answers only the latest
            # think, which puts it back in step with the server.
            self.synch = True
            self.deadline = None
            self.think_pending = True
        elif text.startswith("(hear "):
            parts = text[6:].rstrip(")").split(None, 2)
            if len(parts) == 3:
                if parts[1] == "referee":
                    wm.on_referee(parts[2])
                elif parts[1] == "coach":
                    wm.on_trainer(parts[2])  # the trainer's say: our coach's reset or end
                elif self.talk is not None and parts[2].startswith("our "):
                    self.talk.on_hear(text)  # a team-mate's say
        elif text.startswith("(server_param"):
            try:
                wm.p.set_server(ServerParam.from_message(text.encode("latin-1")))
            except (ProtocolError, ValueError) as e:
                log(f"{self.team}: bad server_param ({e}); keeping defaults")
        elif text.startswith("(player_type"):
            try:
                pt = PlayerType.from_message(text.encode("latin-1"), wm.p.server)
                if pt.id == 0:
                    wm.p.set_type(pt)
            except (ProtocolError, ValueError) as e:
                log(f"{self.team}: bad player_type ({e})")
        elif text.startswith("(bye"):
            return True
        elif text.startswith("(error"):
            log(f"{self.team} {wm.unum}: server says {text}")
        return False

    def _act(self, done: bool = False) -> None:
        wm = self.wm
        self.deadline = None
        if self.acted >= wm.time and not done:
            return
        cmd = ""
        if self.acted < wm.time:
            talk = self.talk
            try:
                if talk is not None:
                    talk.before_decide()
                act = self.agent.decide()
                if talk is not None:
                    talk.after_decide(act)
            except _Stop:
                raise
            except Exception as e:  # a bug in one decision must not end the game
                log(f"{self.team} {wm.unum}: decision failed at {wm.time}: {e!r}")
                act = Actions()
            self.over = getattr(self.agent, "finished", False)
            self.cycles += 1
            wm.note_commands(act.dash, act.turn, act.neck, act.kick_acc)
            cmd = act.encode()
            self.acted = wm.time
            if self.trace is not None:
                self._write_trace(cmd)
        if done:
            cmd += _DONE
        if cmd:
            self._send(cmd)

    def summary(self) -> str:
        """The end of the exit line: the process's CPU time a cycle, says heard (``--say on``)."""
        out = f"{1e6 * time.process_time() / max(self.cycles, 1):.0f} us of CPU a cycle"
        if self.talk is not None:
            out += f", {self.talk.heard} team-mates' says heard, {self.talk.taken} items taken"
        return out

    def _write_trace(self, cmd: str) -> None:
        """One line per cycle: time, my belief (self, ball, others with age) and the commands."""
        wm = self.wm
        f = lambda z: f"{z.real:.2f},{z.imag:.2f}"
        others = " ".join(f"{k}{o.unum}={f(o.pos)}/{wm.time - o.seen}"
                          for k, d in (("m", wm.mates), ("o", wm.opps)) for o in d.values()
                          if o.unum != wm.unum or k == "o")
        self.trace.write(f"{wm.time} me={f(wm.pos)} body={wm.body:.1f} neck={wm.neck:.0f} "
                         f"ball={f(wm.ball.pos)}/{wm.time - wm.ball.seen} bv={f(wm.ball.vel)} "
                         f"{others} cmd={cmd}\n")


def make_world(team: str, n_mates: int, n_opps: int, rule) -> WorldModel:
    """A fresh world model with default parameters (the server's messages update them)."""
    return WorldModel(Params(), team, n_mates, n_opps, rule)


__all__ = ["Client", "make_world", "parse1"]
