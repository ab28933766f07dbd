"""The command line of every process of a run, built from the run's options.

One place decides what each child is told; config.toml records the result verbatim.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from launch.options import LAUNCHER_SERVER_PARAMS


def server_argv(args: argparse.Namespace, run_dir: Path) -> list[str]:
    p = args.port
    params = dict(LAUNCHER_SERVER_PARAMS)
    params.update({
        "synch_mode": "true" if args.synch else "false",
        "port": str(p), "coach_port": str(p + 1), "olcoach_port": str(p + 2),
        # players read the region from server_param even though our coach referees it
        "keepaway_length": f"{args.field:g}", "keepaway_width": f"{args.field:g}",
        "game_logging": "true" if args.game_log else "false",
        "text_logging": "false",
    })
    if args.referee == "server":
        # rcssserver's KeepawayRef; play starts with the launcher's (dispstart), as keepaway.py did
        params.update({"coach": "false", "keepaway": "true", "keepaway_start": "-1",
                       "keepaway_logging": "true", "keepaway_log_dir": str(run_dir),
                       "keepaway_log_fixed": "true", "keepaway_log_fixed_name": "keepaway"})
    else:
        params.update({"coach": "true", "keepaway": "false"})  # our coach is the trainer
    if args.game_log:
        params.update({"game_log_dir": str(run_dir), "game_log_fixed": "true",
                       "game_log_fixed_name": "game", "game_log_compression": "0"})
    params = {f"server::{k}": v for k, v in params.items()}
    for a in args.server_arg:
        k, _, v = a.partition("=")
        # NAME and server::NAME are server parameters; player::NAME passes as it is
        params[k if k.startswith("player::") else "server::" + k.removeprefix("server::")] = v
    argv = [sys.executable, "-m", "server", *(f"{k}={v}" for k, v in params.items()),
            "--rules", args.rules, "--host", args.host, "--seed", str(args.seed),
            "--think-timeout", f"{args.think_timeout:g}"]
    if args.referee == "server":  # its built-in referee ends the game at the bound
        argv += _bound(args)
    return argv


def _bound(args: argparse.Namespace) -> list[str]:
    """The run's bound as the referee's options (the coach's, or the server's built-in one)."""
    if args.episodes is not None:
        return ["--episodes", str(args.episodes)]
    if args.sim_hours is not None:
        return ["--sim-hours", repr(args.sim_hours)]
    return []


def coach_argv(args: argparse.Namespace, run_dir: Path) -> list[str]:
    """The coach ends the game at the run's bound, so that it falls on the same episode in the
    log and in every keeper whenever the processes are stopped."""
    argv = [sys.executable, "-m", "coach", "--keepers", str(args.keepers),
            "--takers", str(args.takers), "--field", f"{args.field:g}",
            "--log", str(run_dir / "keepaway.kwy"), "--host", client_host(args),
            "--port", str(args.port + 1), "--seed", str(process_seed(args.seed, 1)),
            "--rules", args.rules]
    return argv + _bound(args)


def process_seed(base: int, role: int) -> int:
    """The seed of one process of a run: runs with adjacent base seeds (41, 42, ...) share no
    process seed (base + role did: run 41's keeper 2 drew run 42's keeper 1's numbers)."""
    return (base * 1_000_003 + role) % 2**31


def weights_path(run_dir: Path, unum: int) -> Path:
    return run_dir / "weights" / f"keeper-{unum}.w"


def keeper_argv(args: argparse.Namespace, run_dir: Path, unum: int) -> list[str]:
    argv = [sys.executable, "-m", "player.keeper", "--host", client_host(args),
            "--port", str(args.port), "--keepers", str(args.keepers),
            "--takers", str(args.takers), "--field", f"{args.field:g}",
            "--policy", args.keeper_policy, "--seed", str(process_seed(args.seed, 100 + unum))]
    if args.keeper_policy == "learned":
        argv += ["--weights", str(weights_path(run_dir, unum)),
                 "--learn" if args.learn and unum not in args.freeze_keepers else "--no-learn",
                 "--learner", args.learner]
    return argv + say_argv(args) + list(args.keeper_arg)


def taker_argv(args: argparse.Namespace, unum: int) -> list[str]:
    return [sys.executable, "-m", "player.taker", "--host", client_host(args),
            "--port", str(args.port), "--keepers", str(args.keepers),
            "--takers", str(args.takers), "--field", f"{args.field:g}",
            "--policy", args.taker_policy, "--seed", str(process_seed(args.seed, 200 + unum)),
            *say_argv(args), *args.taker_arg]


def say_argv(args: argparse.Namespace) -> list[str]:
    """A player's ``--say``, given only when on (a run without it plays as before it existed)."""
    return ["--say", "on"] if args.say == "on" else []


def client_host(args: argparse.Namespace) -> str:
    """Where our own clients reach the server (a wildcard bind is reached on loopback)."""
    return "127.0.0.1" if args.host in ("0.0.0.0", "", "::") else args.host
