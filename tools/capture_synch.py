"""Record a scripted synchronous-mode session with a running soccer server, message by message.

    python tools/capture_synch.py SCENARIO.py OUT.txt --port 6000 --server-command "..."

The server (rcssserver 19 or ours) must already run in synchronous mode with
``server::coach=1``, players on ``--port`` and the trainer on ``--port + 1``.  A scenario file
defines ``CLIENTS`` (``[(name, init)]``; the trainer is ``"T"``, a name starting with ``M`` is a monitor on the
player port, e.g. ``("M", "(dispinit version 5)")``, which gets a show every step and no think), ``SETUP`` (the number of
think phases before kick-off that carry commands: S1, S2, ...), ``CYCLES`` and ``SCRIPT``
(``[(key, client, command)]``, key ``"S<n>"`` or a cycle number N: the think phase after
``sense_body N``, whose commands act in the step N -> N+1; cycle 0 should carry the trainer's
``(change_mode play_on)``).  ``HEADER`` (optional) is a list of lines describing the scenario.

The driver answers every ``(think)`` in lockstep: once each client has its ``(think)`` it sends
that phase's commands (one datagram each, NUL-terminated) and ``(done)``.  Every datagram in
both directions goes to OUT in the format of the shared captures:
``<t_ms> <dir> <server-port> <client>: <message>``.  It only talks UDP on 127.0.0.1 and stops
after ``--timeout`` seconds whatever happens.
"""

from __future__ import annotations

import argparse
import runpy
import select
import socket
import sys
import time
from pathlib import Path


class Client:
    def __init__(self, name: str, init: str, port: int) -> None:
        self.name, self.init = name, init
        self.sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.sock.bind(("127.0.0.1", 0))
        self.addr = ("127.0.0.1", port)
        self.thinks = 0
        self.pending = False


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("scenario", type=Path)
    ap.add_argument("out", type=Path)
    ap.add_argument("--port", type=int, default=6000)
    ap.add_argument("--server-command", default="", help="recorded in the header")
    ap.add_argument("--server-seed", default="", help="recorded in the header")
    ap.add_argument("--timeout", type=float, default=120.0)
    a = ap.parse_args(argv)
    sc = runpy.run_path(str(a.scenario))
    setup, cycles = int(sc["SETUP"]), int(sc["CYCLES"])
    script: dict[str, list[tuple[str, str]]] = {}
    for key, who, cmd in sc["SCRIPT"]:
        script.setdefault(str(key), []).append((who, cmd))
    t0 = time.monotonic()
    lines: list[str] = []

    def log(d: str, port: int | str, who: str, msg: str) -> None:
        lines.append("%.1f %s %s %s: %s" % ((time.monotonic() - t0) * 1000.0, d, port, who,
                                            msg.replace("\n", "\\n")))

    def send(c: Client, msg: str) -> None:
        c.sock.sendto(msg.encode() + b"\0", c.addr)
        log(">", c.addr[1], c.name, msg)

    clients = [Client(n, init, a.port + 1 if n == "T" else a.port) for n, init in sc["CLIENTS"]]
    by_sock = {c.sock: c for c in clients}
    connected: list[Client] = []
    queue = list(clients)
    rounds = 0  # complete think rounds with every client connected
    phase = 0  # 1.. once counting: S1..S<setup>, then cycle 0, 1, ...
    waiting_init: Client | None = None
    deadline = t0 + a.timeout
    finished = False
    while not finished:
        if time.monotonic() > deadline:
            print("capture: timeout", file=sys.stderr)
            return 1
        if waiting_init is None and queue and not any(c.pending for c in connected):
            waiting_init = queue.pop(0)
            send(waiting_init, waiting_init.init)
            if waiting_init.name == "T":
                pass
        ready, _, _ = select.select(list(by_sock), [], [], 0.05)
        for s in ready:
            data, addr = s.recvfrom(65536)
            c = by_sock[s]
            msg = data.rstrip(b"\0").decode("latin-1")
            log("<", addr[1], c.name, msg)
            c.addr = addr
            if c is waiting_init and (msg.startswith("(init") or c.name.startswith("M")):
                if not c.name.startswith("M"):
                    connected.append(c)
                waiting_init = None
                if c.name == "T":
                    send(c, "(eye on)")
                    send(c, "(ear on)")
            elif msg == "(think)":
                c.thinks += 1
                c.pending = True
        pend = [c for c in connected if c.pending]
        if not pend:
            continue
        everyone = len(pend) == len(connected) and not queue and waiting_init is None
        if not everyone:
            # a client connected in this round may not be asked: answer after a quiet moment
            r2, _, _ = select.select(list(by_sock), [], [], 0.0)
            if r2:
                continue
            time.sleep(0.02)
            r2, _, _ = select.select(list(by_sock), [], [], 0.0)
            if r2:
                continue
        if everyone:
            rounds += 1
        if rounds > 2:
            phase += 1
        key = (f"S{phase}" if phase <= setup else str(phase - setup - 1)) if phase else None
        last = phase and phase - setup - 1 > cycles
        for c in pend:
            if last:
                send(c, "(eye off)" if c.name == "T" else "(bye)")
            else:
                for who, cmd in script.get(key, []) if key is not None else []:
                    if who == c.name:
                        send(c, cmd)
            if c.name == "T" or not last:
                send(c, "(done)")
            c.pending = False
        if last:
            finished = True
    # collect what is still in flight
    end = time.monotonic() + 0.3
    while time.monotonic() < end:
        ready, _, _ = select.select(list(by_sock), [], [], 0.05)
        for s in ready:
            data, addr = s.recvfrom(65536)
            log("<", addr[1], by_sock[s].name, data.rstrip(b"\0").decode("latin-1"))
    head = [f"# server command: {a.server_command}"] if a.server_command else []
    if a.server_seed:
        head.append(f"# server stdout: {a.server_seed}")
    head.append("# clients (connection order; T is the trainer): "
                + "; ".join(f"{n} {i}" for n, i in sc["CLIENTS"]))
    head += [f"# {h}" for h in sc.get("HEADER", [])]
    head.append("# command script (KEY: client: command; S<n> = n-th think phase before kick-off,"
                " N = the think phase after sense_body N):")
    head += [f"#   {k}: {w}: {c}" for k, w, c in sc["SCRIPT"]]
    a.out.write_text("\n".join(head + lines) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
