"""UDP endpoints and client sessions (rcssserver ``Stadium::init``, ``src/remoteclient.cpp``): the
three well-known ports and one connected socket per accepted client, on uvloop datagram endpoints.

Calls into other modules (the contract, kept here in one place):

* players: ``server.roster.parse_init / add_player / parse_reconnect / reconnect_player``
  (errors as ``InitError.reply``), ``server.commands.execute(world, player, data) -> replies``;
* a session's datagrams: ``on_datagram(session, data, addr)`` (the server's ``_on_session``);
* monitors on the player port: ``server.monitor.is_dispinit(data)``,
  ``accept_monitor(world, data, n_monitors) -> (Monitor | None, replies)``,
  ``monitor.handle(world, data) -> replies`` then ``monitor.closed``, ``monitor.show(world)``;
* trainer / online coaches: ``server.trainer.accept_trainer(world, data, have_trainer)``,
  ``accept_online_coach(world, data, coaches)`` -> ``(session | None, replies)``,
  ``session.handle(world, data) -> replies``, ``session.eye``, ``session.done``,
  ``session.see_global(world)``, ``session.hear_referee / hear_player / hear_coach``.

Every outgoing datagram already carries rcssserver's trailing NUL.  Replies to a session come
from its own socket; init-time errors from the well-known port.  The ``Server`` (server.app)
owns the sessions and decides what happens; this module only moves bytes.
"""

from __future__ import annotations

import asyncio
import functools
import socket
from typing import Any, Callable

from protocol.sexp import MAX_DATAGRAM

from .limits import UNLIMITED


class Endpoint(asyncio.DatagramProtocol):
    """A well-known port: forwards ``(data, addr)`` to its handler."""

    def __init__(self, on_datagram: Callable[[bytes, Any], None]) -> None:
        self.transport: asyncio.DatagramTransport | None = None
        self.on_datagram = on_datagram

    def connection_made(self, transport) -> None:  # type: ignore[override]
        self.transport = transport

    def datagram_received(self, data: bytes, addr) -> None:  # type: ignore[override]
        self.on_datagram(data, addr)

    def sendto(self, data: bytes, addr) -> None:
        if self.transport is not None:
            self.transport.sendto(data, addr)

    def close(self) -> None:
        if self.transport is not None:
            self.transport.close()


def _drop(_data: bytes) -> None:
    """``Session.send`` of a closed session."""


class Session(asyncio.DatagramProtocol):
    """One accepted client (player, monitor, trainer or online coach) on its own socket.

    ``kind`` is 'player', 'monitor', 'trainer' or 'coach'; ``obj`` is the world Player or the
    Monitor / Trainer / OnlineCoach object; ``addr`` the client's address; ``pending`` holds
    datagrams buffered for the next step in synchronous mode.  ``send(data)`` is the socket's
    own ``sendto`` once it is open (replies queued before that are flushed in order).
    ``count`` / ``allow`` / ``flooding`` / ``last_drop`` / ``dropped``: its datagram budget
    (server.limits).  ``hold()`` / ``release()``: between them ``send`` only queues (in
    ``outbox``), so that a synchronous cycle's datagrams to one client leave back to back
    after the cycle's work (the client wakes once, not once per kind of message).
    """

    def __init__(self, kind: str, obj: Any, addr, version: float,
                 on_datagram: Callable[["Session", bytes, Any], None],
                 on_error: Callable[["Session", Exception], None],
                 allow: int = UNLIMITED) -> None:
        self.kind = kind
        self.obj = obj
        self.addr = addr
        self.version = version
        self.pending: list[bytes] = []
        self.count = 0
        self.allow = allow
        self.flooding = False
        self.last_drop = 0.0
        self.dropped = 0
        self.closed = False
        self.transport: asyncio.DatagramTransport | None = None
        self._queue: list[bytes] = []
        self.send: Callable[[bytes], None] = self._queue.append
        self.outbox: list[bytes] = []
        self._hold = self.outbox.append
        self._sendto: Callable[[bytes], None] | None = None
        # uvloop calls datagram_received(data, addr): bound here to on_datagram(self, data,
        # addr) in C (a partial), not through a method that calls it (a frame per datagram)
        self.datagram_received = functools.partial(on_datagram, self)
        self._on_error = on_error

    def label(self) -> str:
        """How log lines name it: ``player TEAM UNUM``, ``trainer``, ``coach``, ``monitor``."""
        return f"player {self.obj.team} {self.obj.unum}" if self.kind == "player" else self.kind

    def connection_made(self, transport) -> None:  # type: ignore[override]
        self.transport = transport
        if self.closed:
            transport.close()
            return
        for data in self._queue:
            transport.sendto(data)
        self._queue.clear()
        self.send = self._sendto = transport.sendto

    def error_received(self, exc: Exception) -> None:  # type: ignore[override]
        self._on_error(self, exc)

    def hold(self) -> None:
        """Queue what is sent from now on until ``release`` (an open, connected session)."""
        if self.send is self._sendto and self._sendto is not None:
            self.send = self._hold

    def release(self) -> None:
        """Send what ``hold`` queued, in order, and send directly again.  A send can end the
        session at once (uvloop reports ECONNREFUSED from inside ``sendto``: error_received ->
        close -> release), so the queue is emptied first and the rest dropped once closed."""
        if self.send is self._hold:
            self.send = self._sendto
        out = self.outbox
        if not out:
            return
        batch = out[:]
        out.clear()
        sendto = self._sendto
        if sendto is None:
            return
        for data in batch:
            if self.closed:
                return
            sendto(data)

    def close(self) -> None:
        if not self.closed:
            self.release()  # what was said before the close still leaves
        self.closed = True
        self.send = _drop
        if self.transport is not None:
            self.transport.close()


async def open_wellknown(loop: asyncio.AbstractEventLoop, host: str, port: int,
                         handler: Callable[[bytes, Any], None]) -> Endpoint:
    """Bind one of the well-known ports."""
    _t, ep = await loop.create_datagram_endpoint(lambda: Endpoint(handler),
                                                 local_addr=(host, port))
    return ep


def open_session_socket(loop: asyncio.AbstractEventLoop, host: str, session: Session) -> None:
    """Give a session its own socket (ephemeral port, connected to the client)."""
    sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    sock.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 1 << 20)
    sock.bind((host, 0))
    sock.connect(session.addr)
    sock.setblocking(False)
    loop.create_task(loop.create_datagram_endpoint(lambda: session, sock=sock))


def clip(data: bytes) -> bytes:
    """What rcssserver's receive buffer keeps of an init-port datagram (MaxMesg bytes)."""
    return data[:MAX_DATAGRAM] if len(data) > MAX_DATAGRAM else data
