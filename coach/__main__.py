"""``python -m coach``: the keepaway coach, run as the server's trainer (offline coach).

    python -m coach --keepers 3 --takers 2 --field 20 --log run/keepaway.kwy \\
        [--host 127.0.0.1] [--port 6001] [--seed S] [--wait-players N] [--verbose]
        [--episodes N | --sim-hours H] [--rules rcssserver19|2005]

Connects to the trainer port (the server must run with ``server::coach=1``), turns its eye on,
waits until ``--wait-players`` players (default keepers + takers) are on the pitch, then runs
episodes: start layout by ``move``, ``play_on``, end detection on every ``see_global``, reset
with ``training Keepaway 1``.  With a bound (``--episodes``, ``--sim-hours``) the episode that
reaches it is announced with ``training Keepaway end`` instead, and no other starts; without
one, episodes go on until the coach is stopped.  Episodes are appended to ``--log`` (a
restarted coach continues the numbering) and flushed one by one.  In synchronous mode every
``(think)`` is answered with ``(done)``.  ``--rules`` picks the keepaway referee of a rules
profile (coach.rules.KEEPAWAY_RULES: rcssserver 19's by default, or 9.4.5's); run the server
with the same profile.  SIGTERM / SIGINT end it cleanly.
"""

from __future__ import annotations

import argparse
import random
import signal
import sys

from protocol.coach import CoachCommand

from coach.rules import DEFAULT_PROFILE, KwyWriter, Region, RunBound, keepaway_rules, rules_name
from coach.runner import OPENING, KeepawayCoach
from coach.session import SessionError, TrainerSession


def parse_args(argv: list[str] | None) -> argparse.Namespace:
    ap = argparse.ArgumentParser(prog="python -m coach", description=__doc__.split("\n\n")[0])
    ap.add_argument("--keepers", type=int, default=3)
    ap.add_argument("--takers", type=int, default=2)
    ap.add_argument("--field", type=float, default=20.0, help="side of the square region (m)")
    ap.add_argument("--length", type=float, default=None, help="region length, if not square")
    ap.add_argument("--width", type=float, default=None, help="region width, if not square")
    ap.add_argument("--log", required=True, help=".kwy file (appended to)")
    ap.add_argument("--host", default="127.0.0.1")
    ap.add_argument("--port", type=int, default=6001, help="the server's trainer port")
    ap.add_argument("--seed", type=int, default=None)
    ap.add_argument("--wait-players", type=int, default=None,
                    help="players on the pitch before the first episode (default keepers+takers)")
    ap.add_argument("--episodes", type=int, default=None,
                    help="end the game after the log holds N episodes")
    ap.add_argument("--sim-hours", type=float, default=None,
                    help="end the game after the episode that completes H simulated hours")
    ap.add_argument("--connect-timeout", type=float, default=60.0)
    ap.add_argument("--verbose", action="store_true", help="episode lines on stderr")
    ap.add_argument("--rules", type=rules_name, default=DEFAULT_PROFILE, metavar="RULES",
                    help="the keepaway referee of this rules profile (default rcssserver19; "
                         "2005 or 2005:referee,...: rcssserver 9.4.5's)")
    return ap.parse_args(argv)


def _say(msg: str) -> None:
    print(f"coach: {msg}", file=sys.stderr, flush=True)


def main(argv: list[str] | None = None) -> int:
    args = parse_args(argv)
    stop = []
    for sig in (signal.SIGTERM, signal.SIGINT):
        signal.signal(sig, lambda *_: stop.append(True))
    session = TrainerSession(args.host, args.port)
    try:
        session.connect(args.connect_timeout, _say if args.verbose else None)
    except SessionError as e:
        _say(str(e))
        session.close()
        return 1
    log = KwyWriter(args.log)
    region = Region(args.length or args.field, args.width or args.field)
    coach = KeepawayCoach(region, log, random.Random(args.seed),
                          args.wait_players if args.wait_players is not None
                          else args.keepers + args.takers,
                          session.sp, _say if args.verbose else None,
                          RunBound(args.episodes, args.sim_hours), keepaway_rules(args.rules))
    for cmd in OPENING:
        session.send(cmd)
    if args.verbose:
        _say(f"connected to {session.peer}; next episode {log.next_episode}")
    try:
        while not stop:
            data = session.recv(0.5)
            if data is not None:
                for cmd in coach.on_message(data):
                    session.send(cmd)
    finally:
        session.send(CoachCommand("eye", "off").wire())
        log.close()
        session.close()
        if args.verbose:
            _say(f"stopped after {coach.episodes_done} episodes")
    return 0


if __name__ == "__main__":
    sys.exit(main())
