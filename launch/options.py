"""The command line of ``python -m launch`` and the run's config.toml.

Defaults are the paper's main limited-vision setting (section 5.3.1): 3 learning keepers against
2 Hand-coded-T takers in a 20 m x 20 m region, synchronous mode, the server's default 90-degree
noisy vision, with the server overrides of the original keepaway launcher (keepaway.sh /
keepaway.py: half_time -1, use_offside off, stamina_inc_max 3500, synch_offset 80).
"""

from __future__ import annotations

import argparse
import secrets
import tomllib
from pathlib import Path
from typing import Any

from coach.rules import rules_name
from protocol.params import THINK_TIMEOUT, valid_think_timeout

KEEPER_POLICIES = ("learned", "handcoded", "handcoded-untuned", "hold", "random")
"""The keeper's built-in policies (player/policies/factory.py); ``module:Class`` is passed through."""
TAKER_POLICIES = ("handcoded", "all-to-ball", "random")

# Where the paper and today's server disagree the launcher plays as the paper did: rcssserver
# 9.4.5's rules give every benchmark closer to the paper's figures (docs/rules-2005.md). The
# server and the coach on their own default to rcssserver 19, which real clients expect.
LAUNCH_PROFILE = "2005"

LAUNCHER_SERVER_PARAMS = {
    "half_time": "-1",
    "use_offside": "false",
    "forbid_kick_off_offside": "false",
    "stamina_inc_max": "3500",
    "synch_offset": "80",
}
"""What keepaway.sh passes to rcssserver besides ports, logging and the referee choice
(keepaway 0.6 ``keepaway.sh``)."""


def keeper_policy(name: str) -> str:
    """A built-in keeper policy name or a user's ``module:Class``."""
    if name in KEEPER_POLICIES or (":" in name and all(name.split(":", 1))):
        return name
    raise argparse.ArgumentTypeError(
        f"unknown keeper policy {name!r}: choose {', '.join(KEEPER_POLICIES)} or module:Class")


def keeper_list(text: str) -> tuple[int, ...]:
    """``1,3`` -> (1, 3)."""
    try:
        out = tuple(sorted({int(t) for t in text.split(",") if t.strip()}))
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected keeper numbers like 1,3, got {text!r}") from None
    if any(i < 1 for i in out):
        raise argparse.ArgumentTypeError("keeper numbers start at 1")
    return out


def add_run_arguments(p: argparse.ArgumentParser) -> None:
    """The options of one run."""
    g = p.add_argument_group("experiment")
    g.add_argument("--keepers", type=int, default=3, help="number of keepers (default 3)")
    g.add_argument("--takers", type=int, default=2, help="number of takers (default 2)")
    g.add_argument("--field", type=float, default=20.0,
                   help="side of the square keepaway region in metres (default 20)")
    g.add_argument("--keeper-policy", type=keeper_policy, default="learned",
                   help=f"{', '.join(KEEPER_POLICIES)} or module:Class (default learned)")
    g.add_argument("--taker-policy", choices=TAKER_POLICIES, default="handcoded",
                   help="the takers' policy (default handcoded: the paper's Hand-coded-T)")
    g.add_argument("--learner", choices=("sarsa", "qlearning"), default="sarsa",
                   help="the keepers' update: SMDP Sarsa(lambda) as in the paper (default) "
                        "or Q-learning")
    g.add_argument("--no-learn", dest="learn", action="store_false",
                   help="evaluate: keepers do not update their weights")
    g.add_argument("--freeze-keepers", type=keeper_list, default=(), metavar="I,J",
                   help="these keepers (1..n, in start order) play their loaded weights without "
                        "learning while the others learn (paper section 5.3.7)")
    g.add_argument("--load-weights", metavar="DIR", type=Path,
                   help="start from DIR/keeper-<i>.w (copied into the run directory)")
    b = g.add_mutually_exclusive_group()
    b.add_argument("--episodes", type=int,
                   help="stop after N finished episodes (default: run until stopped)")
    b.add_argument("--sim-hours", type=float, help="stop after H simulated hours")
    m = g.add_mutually_exclusive_group()
    m.add_argument("--synch", dest="synch", action="store_true", default=True,
                   help="synchronous mode, as fast as the processes go (default)")
    m.add_argument("--realtime", dest="synch", action="store_false",
                   help="real-time mode: 100 ms per cycle")
    g.add_argument("--seed", type=int, help="base seed (default: drawn and recorded)")
    g.add_argument("--rules", type=rules_name, default=LAUNCH_PROFILE, metavar="RULES",
                   help="rules profile of the server and the referee: 2005 (default), "
                        "rcssserver 9.4.5, the keepaway players' release server, closer to the "
                        "paper's figures; rcssserver19; or some of 2005's parts, e.g. "
                        "2005:referee,noise (docs/rules-2005.md)")
    g.add_argument("--say", choices=("on", "off"), default="off",
                   help="keepers and takers say the ball and the nearest opponent to their "
                        "team-mates every cycle and use what they hear, as keepaway 0.6's "
                        "players do (docs/players.md; default off)")
    g.add_argument("--referee", choices=("coach", "server"), default="coach",
                   help="who runs the episodes: our coach process over the trainer port "
                        "(default), or the server's built-in keepaway referee")

    r = p.add_argument_group("run")
    r.add_argument("--run-dir", type=Path, help="run directory (default runs/<date>-<KvT>-<L>m)")
    r.add_argument("--port", type=int, default=6000,
                   help="base port: players P, trainer P+1, online coach P+2 (default 6000)")
    r.add_argument("--host", default="127.0.0.1", help="address the server binds (default 127.0.0.1)")
    r.add_argument("--external-keepers", type=int, default=0, metavar="K",
                   help="leave K keeper slots for players started elsewhere")
    r.add_argument("--external-takers", type=int, default=0, metavar="K",
                   help="leave K taker slots for players started elsewhere")
    r.add_argument("--think-timeout", type=float, default=THINK_TIMEOUT, metavar="SECONDS",
                   help="synchronous mode: how long the server waits for every player's (done) "
                        "before it counts the cycle as missed (default 1.25, rcssserver's); "
                        "longer keeps a seeded run reproducible on a busy machine")
    r.add_argument("--max-restarts", type=int, default=5,
                   help="restarts allowed per process before the run stops (default 5)")
    r.add_argument("--game-log", action="store_true", help="write game.rcg in the run directory")
    r.add_argument("--server-arg", action="append", default=[], metavar="NAME=VALUE",
                   help="extra server::NAME=VALUE (or NAME=VALUE) override, or a "
                        "player::NAME=VALUE one (repeatable)")
    r.add_argument("--keeper-arg", action="append", default=[], metavar="ARG",
                   help="extra argument for every keeper, e.g. --keeper-arg=--alpha=0.1")
    r.add_argument("--taker-arg", action="append", default=[], metavar="ARG",
                   help="extra argument for every taker, e.g. --taker-arg=--version=9")
    r.add_argument("--quiet", action="store_true", help="no progress lines, only errors")
    r.add_argument("--progress-every", type=float, default=2.0, metavar="SECONDS")


def finish(args: argparse.Namespace) -> argparse.Namespace:
    """Validate and fill in derived values (seed, run directory)."""
    if args.keepers < 2 or args.takers < 1:
        raise SystemExit("launch: keepaway needs at least 2 keepers and 1 taker")
    if not (0 <= args.external_keepers <= args.keepers and 0 <= args.external_takers <= args.takers):
        raise SystemExit("launch: --external-keepers/--external-takers exceed the team sizes")
    if not 1 <= args.port <= 65533:
        raise SystemExit("launch: --port must be between 1 and 65533 (it uses P, P+1, P+2)")
    if any(i > args.keepers for i in args.freeze_keepers):
        raise SystemExit(f"launch: --freeze-keepers names a keeper beyond --keepers {args.keepers}")
    if args.freeze_keepers and args.load_weights is None:
        raise SystemExit("launch: --freeze-keepers needs --load-weights DIR (frozen keepers play "
                         "learned weights)")
    if not valid_think_timeout(args.think_timeout):
        raise SystemExit("launch: --think-timeout must be a positive number of seconds")
    for a in args.server_arg:
        if "=" not in a:
            raise SystemExit(f"launch: --server-arg {a!r} is not NAME=VALUE")
    if args.seed is None:
        args.seed = secrets.randbelow(2**31)
    if args.run_dir is None:
        import time
        stamp = time.strftime("%Y%m%d-%H%M%S")
        args.run_dir = Path("runs") / f"{stamp}-{args.keepers}v{args.takers}-{args.field:g}m"
    return args


def config_dict(args: argparse.Namespace, commands: dict[str, list[str]]) -> dict[str, Any]:
    """Everything that defines the run, as written to config.toml."""
    run = {
        "keepers": args.keepers, "takers": args.takers, "field": args.field,
        "keeper_policy": args.keeper_policy, "taker_policy": args.taker_policy,
        "learner": args.learner, "learn": args.learn, "synch": args.synch, "seed": args.seed,
        "episodes": args.episodes if args.episodes is not None else -1,
        "sim_hours": args.sim_hours if args.sim_hours is not None else -1.0,
        "port": args.port, "host": args.host,
        "external_keepers": args.external_keepers, "external_takers": args.external_takers,
        "max_restarts": args.max_restarts, "referee": args.referee, "rules": args.rules,
        "say": args.say,
        "load_weights": str(args.load_weights or ""),
        "freeze_keepers": list(args.freeze_keepers),
        "server_arg": list(args.server_arg), "keeper_arg": list(args.keeper_arg),
        "taker_arg": list(args.taker_arg),
        "think_timeout": args.think_timeout,
    }
    return {"run": run, "commands": {k: v for k, v in commands.items()}}


def read_run_config(run_dir: Path) -> dict[str, Any] | None:
    """The [run] table of a run directory's config.toml; None if it has no readable one."""
    try:
        return tomllib.loads((run_dir / "config.toml").read_text())["run"]
    except (OSError, KeyError, tomllib.TOMLDecodeError):
        return None


def _toml_value(v: Any) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, (int, float)):
        return repr(v)
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_toml_value(x) for x in v) + "]"
    s = str(v).replace("\\", "\\\\").replace('"', '\\"')
    return f'"{s}"'


def to_toml(cfg: dict[str, dict[str, Any]]) -> str:
    """A two-level dict as TOML (tomllib reads it back; no writer in the standard library)."""
    out = []
    for section, table in cfg.items():
        out.append(f"[{section}]")
        for k, v in table.items():
            key = k if k.replace("-", "").replace("_", "").isalnum() else _toml_value(k)
            out.append(f"{key} = {_toml_value(v)}")
        out.append("")
    return "\n".join(out)
