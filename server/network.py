"""UDP endpoints and client sessions (rcssserver ``Stadium::init``, ``src/remoteclient.cpp``): the
three well-known ports and one connected socket per accepted client, on uvloop datagram endpoints.

Every outgoing datagram already carries rcssserver's trailing NUL.  Replies to a session come
from its own socket; init-time errors from the well-known port.  The shell (server.app) decides
what happens to a datagram, the core (server.core) composes what is sent; this module only
moves bytes.
"""

from __future__ import annotations

import asyncio
import functools
import socket
from typing import Any, Callable

from protocol.sexp import MAX_DATAGRAM

from .clients import Client, Kind
from .limits import UNLIMITED


class Endpoint(asyncio.DatagramProtocol):
    """A well-known port: forwards ``(data, addr)`` to its handler; ``sessions`` are the
    sessions accepted on it, by client address."""

    def __init__(self, on_datagram: Callable[[bytes, Any], None]) -> None:
        self.transport: asyncio.DatagramTransport | None = None
        self.on_datagram = on_datagram
        self.sessions: dict[Any, "Session"] = {}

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


class Session(Client, asyncio.DatagramProtocol):
    """An accepted client (``server.clients.Client``) on its own socket, connected to it.

    ``flush()`` sends the outbox in order, from the socket's own ``sendto`` once it is open
    (what was queued before goes out then).  ``home`` is its well-known port's table of
    sessions by address, which it leaves when closed.  ``count`` / ``allow`` / ``flooding`` /
    ``last_drop`` / ``dropped``: its datagram budget (server.limits).
    """

    def __init__(self, kind: Kind, obj: Any, addr, version: float,
                 on_datagram: Callable[["Session", bytes, Any], None],
                 on_error: Callable[["Session", Exception], None],
                 allow: int = UNLIMITED, home: dict | None = None) -> None:
        super().__init__(kind, obj, addr, version)
        self.count = 0
        self.allow = allow
        self.flooding = False
        self.last_drop = 0.0
        self.dropped = 0
        self.home = home if home is not None else {}
        self.home[addr] = self
        self.transport: asyncio.DatagramTransport | None = None
        self._sendto: Callable[[bytes], None] | None = None
        # uvloop calls datagram_received(data, addr): bound here to on_datagram(self, data,
        # addr) in C (a partial), not through a method that calls it (a frame per datagram)
        self.datagram_received = functools.partial(on_datagram, self)
        self._on_error = on_error

    def connection_made(self, transport) -> None:  # type: ignore[override]
        self.transport = transport
        if self.closed:
            transport.close()
            return
        self._sendto = transport.sendto
        self.flush()

    def error_received(self, exc: Exception) -> None:  # type: ignore[override]
        self._on_error(self, exc)

    def flush(self) -> None:
        """Send what is queued, in order.  A send can end the session at once (uvloop reports
        ECONNREFUSED from inside ``sendto``: error_received -> close -> flush), so the queue is
        emptied first and the rest dropped once closed."""
        out = self.outbox
        sendto = self._sendto
        if not out or sendto is None:
            return
        batch = out[:]
        out.clear()
        for data in batch:
            if self.closed:
                return
            sendto(data)

    def close(self) -> None:
        super().close()
        if self.home.get(self.addr) is self:
            del self.home[self.addr]
        if self.transport is not None:
            self.transport.close()


async def open_wellknown(loop: asyncio.AbstractEventLoop, host: str, port: int,
                         ep: Endpoint) -> None:
    """Bind one of the well-known ports to ``ep``."""
    await loop.create_datagram_endpoint(lambda: ep, local_addr=(host, port))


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
