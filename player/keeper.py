"""``python -m player.keeper``: one keepaway keeper (paper section 3.1)."""

from __future__ import annotations

import sys

from player.cli import base_parser, make_talk
from player.client import Client, log, make_world
from player.confidence import RULES
from player.keeper_agent import KeeperAgent
from player.policies.factory import KEEPER_POLICIES, add_policy_arguments, make_keeper_policy


def build_parser():
    ap = base_parser("player.keeper", "keepers", "A keepaway keeper: holds or passes the ball "
                     "through a policy, receives, gets open.")
    ap.add_argument("--policy", default="learned",
                    help=f"keeper policy: {', '.join(KEEPER_POLICIES)} or module:Class (default learned)")
    ap.add_argument("--learn", action="store_true", default=True, dest="learn",
                    help="learn while playing (learned policy; default)")
    ap.add_argument("--no-learn", action="store_false", dest="learn", help="do not learn")
    ap.add_argument("--weights", default=None, help="weights file of the learned policy")
    add_policy_arguments(ap)
    return ap


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    policy = make_keeper_policy(args.policy, args)
    wm = make_world(args.team, args.keepers, args.takers, RULES[args.confidence])
    agent = KeeperAgent(wm, policy, args.keepers, args.takers, (args.field, args.field))
    agent.sk.hold_mode = args.hold
    if hasattr(policy, "attach"):  # a policy that reports where the game is (policies/remote.py)
        policy.attach(agent)
    client = Client(args.host, args.port, args.team, args.version, wm, agent,
                    rt_wait=args.rt_wait, idle_timeout=args.idle_timeout, give_up=args.give_up,
                    trace=args.trace, record=args.record, talk=make_talk(args, wm))
    client.on_connect = lambda: wm.side == "r" and log(
        "keeper: connected on the right side: the keepaway referee will treat this team as "
        "takers (start the keepers before the takers)")
    try:
        status = client.run()
    finally:
        policy.close()
        if client.cycles:
            log(f"keeper {wm.unum}: {client.cycles} cycles, {agent.decisions} ball decisions, "
                f"{client.summary()}")
    return status


if __name__ == "__main__":
    sys.exit(main())
