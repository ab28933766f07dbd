#!/usr/bin/env python3
"""A complete keepaway player in the standard library only: one UDP socket, the protocol by hand.

It joins a team (``keepers`` by default: the left side, so start it before any taker), then
chases the ball and kicks it away from itself. In synchronous mode it answers every ``(think)``
with its command and ``(done)``; in real-time mode it acts once per ``sense_body``.

    python -m launch --external-keepers 1          # the launcher leaves one keeper slot open
    python examples/example_player.py --port 6000  # ... and this player fills it

Everything a server sends is an S-expression ending in a NUL byte; after ``(init ...)`` the server
answers from a new port, and every later command must go to that port.
"""

import argparse
import re
import signal
import socket
import sys

BALL = re.compile(rb"\(\([bB]\) ([-\d.e]+)(?: ([-\d.e]+))?")


def decide(see: bytes | None) -> bytes:
    """One main command from the last see: turn to the ball, run to it, kick it on."""
    m = BALL.search(see) if see else None
    if m is None:
        return b"(turn 40)"
    dist, direction = float(m.group(1)), float(m.group(2) or 0.0)
    if dist < 0.8:
        return b"(kick 60 %d)" % (90 if direction <= 0 else -90)
    if abs(direction) > 15:
        return b"(turn %.1f)" % direction
    return b"(dash 70)"


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--host", default="127.0.0.1")
    p.add_argument("--port", type=int, default=6000, help="the server's player port")
    p.add_argument("--team", default="keepers")
    p.add_argument("--version", default="19")
    a = p.parse_args()

    sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    sock.settimeout(5.0)
    sock.sendto(b"(init %s (version %s))\0" % (a.team.encode(), a.version.encode()), (a.host, a.port))
    reply, server = sock.recvfrom(8192)  # server = the private port of our session
    if not reply.startswith(b"(init "):
        print("refused:", reply.rstrip(b"\0").decode(errors="replace"), file=sys.stderr)
        return 1
    print("joined:", reply.rstrip(b"\0").decode(), flush=True)

    def leave(*_):
        sock.sendto(b"(bye)\0", server)
        sys.exit(0)

    signal.signal(signal.SIGTERM, leave)
    signal.signal(signal.SIGINT, leave)
    sock.settimeout(30.0)
    see, synch = None, False
    while True:
        try:
            msg, _ = sock.recvfrom(8192)
        except socket.timeout:
            print("the server went quiet; leaving", file=sys.stderr)
            return 1
        if msg.startswith(b"(see "):
            see = msg
        elif msg.startswith(b"(think)"):
            sock.sendto(decide(see) + b"\0", server)
            sock.sendto(b"(done)\0", server)
        elif msg.startswith(b"(sense_body ") and not synch:
            sock.sendto(decide(see) + b"\0", server)  # real-time mode: once per cycle
        elif msg.startswith(b"(server_param "):
            synch = b"(synch_mode 1)" in msg
        elif msg.startswith(b"(error"):
            print(msg.rstrip(b"\0").decode(errors="replace"), file=sys.stderr)


if __name__ == "__main__":
    sys.exit(main())
