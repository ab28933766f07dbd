"""Is a base port free? Checked before the server starts, so a clash gets a plain message."""

from __future__ import annotations

import errno
import socket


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


def free_base_port(host: str = "127.0.0.1", span: int = 3, start: int = 20000,
                   stop: int | None = None) -> int:
    """A base port P with P .. P+span-1 all free (a hint for the clash message and for tests).

    By default it is drawn below the kernel's ephemeral range, from which the server's
    per-client sockets and every client's socket take their ports: a base drawn inside it
    could be taken by one of them between this check and the server's bind."""
    import random
    if stop is None:
        stop = _ephemeral_low()
    rng = random.Random()
    for _ in range(200):
        p = rng.randrange(start, stop - span)
        if not busy_ports(host, list(range(p, p + span))):
            return p
    raise OSError("no free port range found")


def _ephemeral_low(default: int = 32768) -> int:
    """The first port of the kernel's ephemeral range (Linux; 32768 elsewhere)."""
    try:
        with open("/proc/sys/net/ipv4/ip_local_port_range") as f:
            low = int(f.read().split()[0])
    except (OSError, ValueError, IndexError):
        return default
    return low if low > 21000 else default
