"""``python -m player.taker``: one keepaway taker (paper section 3.2)."""

from __future__ import annotations

import sys

from player.cli import base_parser, make_talk
from player.client import Client, log, make_world
from player.confidence import RULES
from player.taker_agent import TAKER_POLICIES, TakerAgent


def main(argv: list[str] | None = None) -> int:
    ap = base_parser("player.taker", "takers", "A keepaway taker: goes to the ball or blocks passes.")
    ap.add_argument("--policy", default="handcoded", choices=TAKER_POLICIES,
                    help="taker policy (default handcoded = Hand-coded-T)")
    args = ap.parse_args(argv)
    wm = make_world(args.team, args.takers, args.keepers, RULES[args.confidence])
    agent = TakerAgent(wm, args.policy, args.seed)
    agent.sk.hold_mode = args.hold
    client = Client(args.host, args.port, args.team, args.version, wm, agent,
                    rt_wait=args.rt_wait, idle_timeout=args.idle_timeout, give_up=args.give_up,
                    trace=args.trace, record=args.record, talk=make_talk(args, wm))
    status = client.run()
    if client.cycles:
        log(f"taker {wm.unum}: {client.cycles} cycles, {client.summary()}")
    return status


if __name__ == "__main__":
    sys.exit(main())
