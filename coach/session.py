"""A trainer (offline coach) client over UDP: the init handshake and the message stream.

Works against our server and against rcssserver started with ``server::coach=1``.  The
handshake goes to the trainer port; every later datagram goes to the address the ``(init ok)``
came from (rcssserver answers from a new per-client socket).
"""

from __future__ import annotations

import select
import socket
import time
from dataclasses import dataclass, field

from protocol.commands import Init
from protocol.params import ServerParam
from protocol.see import parse_see_global as _parse_see_global
from protocol.sexp import ProtocolError, parse1

VERSION = 15
"""Trainer protocol version we speak: named parameters, see_global with v13+ player flags."""
_INIT = Init(None, VERSION).wire().encode() + b"\0"


class SessionError(RuntimeError):
    """The server refused the trainer or never answered."""


@dataclass
class Seen:
    """One ``see_global``: cycle, ball position and enabled players by team name."""

    time: int
    ball: tuple[float, float]
    players: dict[str, list[tuple[int, float, float, float]]] = field(default_factory=dict)
    """team name -> [(unum, x, y, body degrees)]"""


def parse_see_global(data: bytes) -> Seen | None:
    """``(see_global T ((g r) ..) ((b) X Y VX VY) ((p "TEAM" UNUM [goalie]) X Y ...) ...)`` (or
    a ``(ok look ...)``) -> the fields the coach uses; None if it is neither.

    It arrives every cycle, so it takes the protocol package's fast path (signs of zero kept,
    a body of -0 moved back as 0)."""
    try:
        sg = _parse_see_global(data, signed_zero=True)
    except (ProtocolError, ValueError):
        return None
    seen = Seen(sg.time, (0.0, 0.0))
    players = seen.players
    for o in sg.objects:
        kind = o.key[0]
        if kind == "b":
            seen.ball = (float(o.v0), float(o.v1))
        elif kind == "p":
            body = o.v4  # X Y VX VY BODY NECK ...
            team, unum = o.player()
            if unum and body is not None and body.__class__ is not str:
                players.setdefault(team or "", []).append(
                    (unum, float(o.v0), float(o.v1), float(body) + 0.0))
    return seen


def parse_team_names(data: bytes) -> dict[str, str] | None:
    """``(ok team_names (team l NAME) (team r NAME))`` -> {name: side}."""
    try:
        e = parse1(data)
    except ProtocolError:
        return None
    if e[:2] != ["ok", "team_names"]:
        return None
    return {str(t[2]): t[1] for t in e[2:] if isinstance(t, list) and len(t) == 3 and t[0] == "team"}


class TrainerSession:
    """A connected trainer.  ``recv`` returns one datagram (NUL stripped) or None on timeout.

    The socket is non-blocking: a datagram already queued costs one read, and only an empty
    queue waits (one poll), so the per-cycle see_global and (think) cost no timeout changes.
    """

    def __init__(self, host: str, port: int) -> None:
        self.sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.sock.bind(("127.0.0.1" if host in ("127.0.0.1", "localhost") else "", 0))
        self.sock.setblocking(False)
        self._poll = select.poll()
        self._poll.register(self.sock, select.POLLIN)
        self.server = (host, port)
        self.peer: tuple[str, int] | None = None
        self.sp = ServerParam()
        self.pending: list[bytes] = []

    def _recvfrom(self, timeout: float) -> tuple[bytes, tuple] | None:
        """One datagram and its sender, waiting up to ``timeout`` seconds; None if none came."""
        try:
            return self.sock.recvfrom(65536)
        except BlockingIOError:
            pass
        except OSError:  # an ICMP error reported for an earlier send
            return None
        if not self._poll.poll(1000.0 * timeout):
            return None
        try:
            return self.sock.recvfrom(65536)
        except OSError:
            return None

    def connect(self, timeout: float = 60.0, log=None) -> None:
        """Send ``(init (version 15))`` until ``(init ok)`` arrives; read the parameters."""
        deadline = time.monotonic() + timeout
        last_error = ""
        while time.monotonic() < deadline:
            try:
                self.sock.sendto(_INIT, self.server)
            except OSError as e:
                last_error = str(e)
            got = self._recvfrom(0.5)
            if got is None:
                continue
            data, addr = got
            text = data.rstrip(b"\0")
            if text == b"(init ok)":
                self.peer = addr
                break
            last_error = text.decode("latin-1", "replace")
            if log:
                log(f"trainer init refused: {last_error}; retrying")
            time.sleep(0.5)
        else:
            raise SessionError(f"no trainer session at {self.server}: {last_error or 'no answer'}")
        # the parameter messages follow the init reply; server_param gives kickable_area
        while True:
            data = self.recv(0.5)
            if data is None:
                break
            if data.startswith(b"(server_param"):
                try:
                    self.sp = ServerParam.from_message(data)
                except (ProtocolError, ValueError):
                    pass
            elif not data.startswith((b"(player_param", b"(player_type", b"(change_player_type")):
                self.pending.append(data)
                break

    def send(self, text: str) -> None:
        if self.peer is not None:
            try:
                self.sock.sendto(text.encode("latin-1") + b"\0", self.peer)
            except OSError:
                pass

    def recv(self, timeout: float = 0.5) -> bytes | None:
        if self.pending:
            return self.pending.pop(0)
        got = self._recvfrom(timeout)
        if got is None:
            return None
        data, addr = got
        if self.peer is not None and addr != self.peer:
            return None
        end = data.find(b"\0")
        return data if end < 0 else data[:end]

    def close(self) -> None:
        self.sock.close()
