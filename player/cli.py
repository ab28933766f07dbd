"""Command-line options shared by the keeper and taker programs."""

from __future__ import annotations

import argparse

from player.confidence import RULES
from player.skills import HOLD_MODES
from player.talk import Talk
from player.worldmodel import WorldModel


def base_parser(prog: str, team: str, description: str) -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(prog=prog, description=description)
    ap.add_argument("--host", default="127.0.0.1", help="server host (default 127.0.0.1)")
    ap.add_argument("--port", type=int, default=6000, help="server player port (default 6000)")
    ap.add_argument("--keepers", type=int, default=3, help="number of keepers (default 3)")
    ap.add_argument("--takers", type=int, default=2, help="number of takers (default 2)")
    ap.add_argument("--field", type=float, default=20.0,
                    help="side of the square keepaway region in metres (default 20)")
    ap.add_argument("--team", default=team, help=f"team name (default {team})")
    ap.add_argument("--seed", type=int, default=None, help="random seed of the policy")
    ap.add_argument("--version", type=float, default=15.0,
                    help="protocol version (default 15: before v18 the normal view is the paper's "
                         "90 degrees every 150 ms; v18+ gets rcssserver's synchronous see, 120 "
                         "degrees every 2 cycles)")
    ap.add_argument("--hold", choices=HOLD_MODES, default="code",
                    help="HoldBall: code = the original holdBall (BasicPlayer.cc, "
                         "default); code60 = the same, the ball moved at most 60 degrees round "
                         "the body per kick; ring = the best of 18 spots round the body")
    ap.add_argument("--confidence", choices=sorted(RULES), default="paper",
                    help="object confidence rule: paper (x0.99/cycle, reliable >= 0.5) or code "
                         "(1-age/100, players >= 0.88, ball >= 0.90)")
    ap.add_argument("--say", choices=("on", "off"), default="off",
                    help="say the ball and the nearest opponent to team-mates every cycle and use "
                         "theirs, as keepaway 0.6's players do (default off)")
    ap.add_argument("--rt-wait", type=float, default=0.03,
                    help="real-time mode: seconds after sense_body to wait for a see (default 0.03)")
    ap.add_argument("--idle-timeout", type=float, default=5.0, metavar="SECONDS",
                    help="a server silent this long is taken for a restarted one: send init "
                         "again (default 5)")
    ap.add_argument("--give-up", type=float, default=120.0,
                    help="exit after this many seconds without a server (default 120)")
    ap.add_argument("--trace", default=None, metavar="FILE",
                    help="write one line per cycle with the world model and the commands (debugging)")
    ap.add_argument("--record", default=None, metavar="FILE",
                    help="write every message received from the server, one per line (for replay)")
    return ap


def make_talk(args: argparse.Namespace, wm: WorldModel) -> Talk | None:
    """The player's say and hear under ``--say``."""
    return Talk(wm, args.takers) if args.say == "on" else None

