"""Is a base port free? Checked before the server starts, so a clash gets a plain message.
And a base port leased host-wide, so that an experiment's trials never share one."""

from __future__ import annotations

import errno
import fcntl
import os
import random
import socket
import tempfile
from pathlib import Path

LOCK_DIR = Path(tempfile.gettempdir()) / "keepaway-ports"


def busy_ports(host: str, ports: list[int]) -> list[int]:
    """The UDP ports among ``ports`` that cannot be bound on ``host`` right now."""
    busy = []
    for p in ports:
        s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        try:
            s.bind((host, p))
        except OSError as e:
            if e.errno in (errno.EADDRINUSE, errno.EACCES):
                busy.append(p)
            else:
                raise
        finally:
            s.close()
    return busy


def free_base_port(host: str = "127.0.0.1", span: int = 3) -> int:
    """A base port P with P .. P+span-1 all free (a hint for the clash message and for tests).

    It is drawn outside the kernel's ephemeral range, from which the server's per-client
    sockets and every client's socket take their ports: a base drawn inside it could be taken
    by one of them between this check and the server's bind."""
    start, stop = _outside_ephemeral()
    rng = random.Random()
    for _ in range(200):
        p = rng.randrange(start, stop - span)
        if not busy_ports(host, list(range(p, p + span))):
            return p
    raise OSError("no free port range found")


def _outside_ephemeral() -> tuple[int, int]:
    """[start, stop) of ports for runs: below the ephemeral range (Linux's default is
    32768-60999), or above it when it starts too low; 20000-32768 where it is unknown."""
    try:
        with open("/proc/sys/net/ipv4/ip_local_port_range") as f:
            low, high = (int(x) for x in f.read().split()[:2])
    except (OSError, ValueError):
        return 20000, 32768
    if low > 21000:
        return 20000, low
    if high < 64000:
        return high + 1, 65536
    return 20000, 32768  # the whole range is ephemeral: the old default, a clash stays possible


class PortLease:
    """A base port P (P, P+1, P+2 free) that no other trial on this host holds.

    Host-wide: blocks of three ports outside the kernel's ephemeral range, one lock file each
    under the system's temporary directory, held (flock) for the whole trial.  A lock dies with
    its process, so a killed trial never keeps its block."""

    def __init__(self, host: str = "127.0.0.1", avoid: set[int] | None = None) -> None:
        self.host = host
        self.avoid = avoid or set()
        self.port: int | None = None
        self._fd: int | None = None

    def __enter__(self) -> "PortLease":
        LOCK_DIR.mkdir(parents=True, exist_ok=True)
        start, stop = _outside_ephemeral()
        blocks = list(range(start, stop - 3, 3))
        random.shuffle(blocks)
        for p in blocks:
            if p in self.avoid:
                continue
            fd = os.open(LOCK_DIR / f"{p}.lock", os.O_CREAT | os.O_RDWR, 0o666)
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except OSError as e:
                os.close(fd)
                if e.errno in (errno.EAGAIN, errno.EACCES):
                    continue
                raise
            if busy_ports(self.host, [p, p + 1, p + 2]):
                os.close(fd)
                continue
            self.port, self._fd = p, fd
            return self
        raise OSError("no free block of three ports")

    def __exit__(self, *exc) -> None:
        if self._fd is not None:
            os.close(self._fd)
            self._fd = None
