"""UDP endpoints and client sessions (spec 1.1-1.4): the three well-known ports and one
connected socket per accepted client, on uvloop datagram endpoints.

Calls into other modules (the contract, kept here in one place):

* players: ``server.roster.parse_init / add_player / parse_reconnect / reconnect_player``
  (errors as ``InitError.reply``), ``server.commands.execute(world, player, data) -> replies``;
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
import socket
from typing import Any, Callable

from protocol.sexp import MAX_DATAGRAM


class Endpoint(asyncio.DatagramProtocol):
    """A datagram endpoint forwarding to ``on_datagram(data, addr)`` / ``on_error(exc)``."""

    __slots__ = ("transport", "on_datagram", "on_error", "_out")

    def __init__(self, on_datagram: Callable[[bytes, Any], None],
                 on_error: Callable[[Exception], None] | None = None) -> None:
        self.transport: asyncio.DatagramTransport | None = None
        self.on_datagram = on_datagram
        self.on_error = on_error
        self._out: list[bytes] = []

    def connection_made(self, transport) -> None:  # type: ignore[override]
        self.transport = transport
        for data in self._out:
            transport.sendto(data)
        self._out.clear()

    def datagram_received(self, data: bytes, addr) -> None:  # type: ignore[override]
        self.on_datagram(data, addr)

    def error_received(self, exc: Exception) -> None:  # type: ignore[override]
        if self.on_error is not None:
            self.on_error(exc)

    def send(self, data: bytes) -> None:
        """Send on a connected endpoint (queued until the transport exists)."""
        t = self.transport
        if t is None:
            self._out.append(data)
        elif not t.is_closing():
            t.sendto(data)

    def close(self) -> None:
        if self.transport is not None:
            self.transport.close()


class Session:
    """One accepted client (player, monitor, trainer or online coach) and its own socket.

    ``kind`` is 'player', 'monitor', 'trainer' or 'coach'; ``obj`` is the world Player or the
    Monitor / Trainer / OnlineCoach object; ``addr`` the client's address; ``pending`` holds
    datagrams buffered for the next step in synchronous mode.
    """

    __slots__ = ("kind", "obj", "addr", "endpoint", "pending", "version", "closed")

    def __init__(self, kind: str, obj: Any, addr, version: float) -> None:
        self.kind = kind
        self.obj = obj
        self.addr = addr
        self.version = version
        self.endpoint: Endpoint | None = None
        self.pending: list[bytes] = []
        self.closed = False

    def send(self, data: bytes) -> None:
        if self.endpoint is not None and not self.closed:
            self.endpoint.send(data)

    def close(self) -> None:
        self.closed = True
        if self.endpoint is not None:
            self.endpoint.close()


async def open_wellknown(loop: asyncio.AbstractEventLoop, host: str, port: int,
                         handler: Callable[[bytes, Any], None]) -> Endpoint:
    """Bind one of the well-known ports."""
    _t, ep = await loop.create_datagram_endpoint(lambda: Endpoint(handler),
                                                 local_addr=(host, port))
    return ep


def open_session_socket(loop: asyncio.AbstractEventLoop, host: str, session: Session,
                        on_datagram: Callable[[Session, bytes], None],
                        on_error: Callable[[Session, Exception], None]) -> None:
    """Give a session its own socket (ephemeral port, connected to the client); replies queued
    before the endpoint is up are flushed when it is."""
    sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    sock.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 1 << 20)
    sock.bind((host, 0))
    sock.connect(session.addr)
    sock.setblocking(False)
    ep = Endpoint(lambda data, _addr: on_datagram(session, data),
                  lambda exc: on_error(session, exc))
    session.endpoint = ep
    loop.create_task(loop.create_datagram_endpoint(lambda: ep, sock=sock))


def clip(data: bytes) -> bytes:
    """What rcssserver's receive buffer keeps of an init-port datagram (MaxMesg bytes)."""
    return data[:MAX_DATAGRAM] if len(data) > MAX_DATAGRAM else data
