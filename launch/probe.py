"""Readiness checks over the wire: a monitor connection that counts the connected players.

The launcher learns that a player has joined (and on which side) the way keepaway.py did it:
it connects as a monitor (``(dispinit version 4)``) and reads the ``show`` messages, whose 22
player slots carry the "enabled" bit. This works the same for our players and for external ones.
"""

from __future__ import annotations

import re
import socket
import time

_PLAYER = re.compile(rb"\(\(([lr]) (\d+)\) -?\d+ (0x[0-9a-fA-F]+|\d+) ")
_SHOW = re.compile(rb"\(show (\d+) ")


class Unreachable(Exception):
    """The server did not answer the monitor probe."""


class MonitorProbe:
    """A short-lived monitor client; use as a context manager."""

    def __init__(self, host: str, port: int) -> None:
        self.addr = (host, port)
        self.sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.sock.bind(("127.0.0.1" if host in ("127.0.0.1", "localhost") else "", 0))
        self.peer: tuple[str, int] | None = None
        self.time = -1

    def __enter__(self) -> "MonitorProbe":
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def close(self) -> None:
        if self.peer is not None:
            try:
                self.sock.sendto(b"(dispbye)\0", self.peer)
            except OSError:
                pass
        self.sock.close()

    def kick_off(self) -> None:
        """``(dispstart)``: in keepaway mode the server goes straight to play_on."""
        if self.peer is not None:
            try:
                self.sock.sendto(b"(dispstart)\0", self.peer)
            except OSError:
                pass

    def counts(self, timeout: float = 2.0) -> tuple[int, int]:
        """Enabled players (left, right) in the next show message."""
        deadline = time.monotonic() + timeout
        next_init = 0.0
        while True:
            now = time.monotonic()
            if now >= deadline:
                raise Unreachable(f"no show message from {self.addr[0]}:{self.addr[1]}")
            if self.peer is None and now >= next_init:
                try:
                    self.sock.sendto(b"(dispinit version 4)\0", self.addr)
                except OSError:
                    pass
                next_init = now + 0.5
            self.sock.settimeout(min(0.5, max(0.01, deadline - now)))
            try:
                data, src = self.sock.recvfrom(65536)
            except (socket.timeout, ConnectionRefusedError):
                continue
            except OSError:
                continue
            m = _SHOW.match(data)
            if not m:
                continue
            self.peer = src
            self.time = int(m.group(1))
            return count_enabled(data)

    def wait_for(self, left: int, right: int, timeout: float, alive=lambda: True) -> tuple[int, int]:
        """Block until at least ``left``/``right`` players are enabled; ``alive()`` False aborts."""
        deadline = time.monotonic() + timeout
        c = (-1, -1)
        while time.monotonic() < deadline and alive():
            try:
                c = self.counts(timeout=min(2.0, max(0.05, deadline - time.monotonic())))
            except Unreachable:
                continue
            if c[0] >= left and c[1] >= right:
                return c
        raise Unreachable(f"expected {left} left / {right} right players, saw {c[0]} / {c[1]}")


def count_enabled(show: bytes) -> tuple[int, int]:
    """(left, right) players whose state has the enabled bit, from one show message."""
    left = right = 0
    for side, _unum, state in _PLAYER.findall(show):
        if int(state, 0) & 1:
            if side == b"l":
                left += 1
            else:
                right += 1
    return left, right
