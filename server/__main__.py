"""``python -m server [server::NAME=VALUE | player::NAME=VALUE ...] [--host H] [--seed S]
[--rules rcssserver19|2005] [--episodes N | --sim-hours H]``

``--rules`` picks the rules profile (server.rules; docs/rules-2005.md): rcssserver 19 by
default, or ``2005``, rcssserver 9.4.5's defaults, keepaway referee and noise; the command
line's parameters are applied after the profile's.

Besides rcssserver's parameters, ``server::max_clients_per_address``,
``server::max_datagrams_per_cycle`` and ``server::max_datagrams_per_second`` set our own
limits (server.limits).  Prints the seed as rcssserver does, then one line containing ``ready`` and the three ports once
they are bound.  SIGTERM / SIGINT end it cleanly (logs completed and renamed).
"""

from __future__ import annotations

import argparse
import asyncio
import os
import signal
import sys

from protocol.params import ParamError, apply_overrides

from .limits import split_overrides
from coach.rules import RunBound, rules_name

from .rules import DEFAULT, server_rules


def _args(argv: list[str] | None) -> argparse.Namespace:
    ap = argparse.ArgumentParser(
        prog="python -m server",
        description="A Python rcssserver 19 for keepaway: rcssserver's UDP protocol, parameters "
                    "and physics.")
    ap.add_argument("params", nargs="*", metavar="module::NAME=VALUE",
                    help="rcssserver-style parameter overrides, e.g. server::synch_mode=true; "
                         "also our limits server::max_clients_per_address=N (default 32), "
                         "server::max_datagrams_per_cycle=N (64), "
                         "server::max_datagrams_per_second=N (1000); 0 = unlimited")
    ap.add_argument("--host", default="127.0.0.1", help="address to bind (default 127.0.0.1)")
    ap.add_argument("--rules", type=rules_name, default=DEFAULT.name, metavar="RULES",
                    help="rules profile: rcssserver19 (default) or 2005, rcssserver 9.4.5, "
                         "the keepaway players' release server: its defaults, keepaway referee, "
                         "negative dashes, no ball-stuck referee, square noise; or some of "
                         "these, e.g. 2005:referee,noise (docs/rules-2005.md)")
    ap.add_argument("--seed", type=int, default=None, help="random seed (default: a fresh one)")
    bound = ap.add_mutually_exclusive_group()
    bound.add_argument("--episodes", type=int, default=None, metavar="N",
                       help="with the built-in keepaway referee (server::keepaway=true): end the "
                            "game after its N-th episode (ours; the coach has the same option)")
    bound.add_argument("--sim-hours", type=float, default=None, metavar="H",
                       help="... or after the episode that completes H simulated hours")
    ap.add_argument("--max-missed", type=int, default=20, metavar="N",
                    help="synchronous mode: shut down after more than N consecutive missed "
                         "cycles, as rcssserver does (0 = never)")
    from protocol.params import THINK_TIMEOUT, valid_think_timeout

    ap.add_argument("--think-timeout", type=float, default=THINK_TIMEOUT, metavar="SECONDS",
                    help="synchronous mode: how long a cycle waits for every (done) before it "
                         "counts as missed and goes on (default 1.25, rcssserver's). A missed "
                         "cycle makes the game depend on machine load; a longer wait keeps a "
                         "seeded run reproducible on a busy machine")
    a = ap.parse_args(argv)
    if not valid_think_timeout(a.think_timeout):
        ap.error("--think-timeout must be a positive number of seconds")
    return a


def main(argv: list[str] | None = None) -> int:
    a = _args(argv)
    rules = server_rules(a.rules)
    try:
        params, limits = split_overrides(rules.overrides() + a.params)
        sp, pp = apply_overrides(params)
    except ParamError as e:
        print(f"server: {e}", file=sys.stderr)
        return 2
    seed = a.seed if a.seed is not None else int.from_bytes(os.urandom(4), "little") & 0x7FFFFFFF
    print(f"Simulator Random Seed: {seed}", flush=True)
    if pp.random_seed < 0:
        print(f"Using simulator's random seed as Hetero Player Seed: {seed}", flush=True)

    import uvloop

    from .app import Server
    from .gamelog import Logs
    from .keepaway import KeepawayReferee

    async def run() -> None:
        server = Server(sp, pp, seed, a.host, a.max_missed, limits=limits,
                        think_timeout=a.think_timeout, rules=rules)
        server.core.logs = Logs(server.world)
        for ref in server.world.referees:
            if isinstance(ref, KeepawayReferee):
                ref.bound = RunBound(a.episodes, a.sim_hours)
        loop = asyncio.get_running_loop()
        for sig in (signal.SIGTERM, signal.SIGINT):
            loop.add_signal_handler(sig, server.stop)
        try:
            await server.start()
        except OSError as e:
            print(f"server: cannot bind {a.host}: {e}", file=sys.stderr)
            server.close()
            raise SystemExit(1) from None
        try:
            await server.run()
        finally:
            server.close()

    with asyncio.Runner(loop_factory=uvloop.new_event_loop) as runner:
        runner.run(run())
    return 0


if __name__ == "__main__":
    sys.exit(main())
