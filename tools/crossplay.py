"""Run the same keepers and takers on our server or on another one (rcssserver 19), bounded in time.

    .venv/bin/python tools/crossplay.py RUN_DIR --policy handcoded --seed 1 --seconds 150
    .venv/bin/python tools/crossplay.py RUN_DIR --policy handcoded --seed 1 --seconds 150 \\
        --server-binary /path/to/rcssserver

Both servers get the launcher's server options with the built-in keepaway referee (what
``python -m launch --referee server`` passes, from ``launch.commands.server_argv``); the
players are started with the launcher's own command lines (``launch.commands``): the keepers
first, the takers once the keepers are on, then a monitor's ``(dispstart)``.  After
``--seconds`` of wall time every process is stopped and the episodes of RUN_DIR/keepaway.kwy
are summarised (mean length, 95 % normal interval).  rcssserver binds every address: run it in a
private network namespace (``unshare -n`` with ``ip link set lo up``) to keep it on loopback.
"""

from __future__ import annotations

import argparse
import os
import signal
import statistics
import subprocess
import sys
import time
from pathlib import Path

from launch.__main__ import run_parser
from launch.commands import keeper_argv, server_argv, taker_argv
from launch.kwy import read_kwy
from launch.options import finish
from launch.probe import MonitorProbe, Unreachable


def _wait_players(probe: MonitorProbe, left: int, right: int, timeout: float = 30.0) -> None:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        try:
            if probe.counts() == (left, right):
                return
        except Unreachable:
            pass
    raise RuntimeError(f"players did not connect ({left} + {right})")


def summary(kwy: Path) -> tuple[int, float, float]:
    """(episodes, mean length in seconds, half-width of the 95 % normal interval)."""
    lengths = [d / 10.0 for d in read_kwy(kwy).durations]
    if len(lengths) < 2:
        return len(lengths), float("nan"), float("nan")
    return (len(lengths), statistics.fmean(lengths),
            1.96 * statistics.stdev(lengths) / len(lengths) ** 0.5)


def run_args(run_dir: Path, policy: str, seed: int, port: int, server_binary: str | None,
             server_args: list[str] = ()) -> tuple[argparse.Namespace, list[str]]:
    """The launcher's options for a built-in-referee run, and the server's command line."""
    args = finish(run_parser().parse_args(
        ["--referee", "server", "--keeper-policy", policy, "--no-learn", "--seed", str(seed),
         "--port", str(port), "--run-dir", str(run_dir)]
        + [f"--server-arg={a}" for a in server_args]))
    cmd = server_argv(args, run_dir)
    if server_binary:
        cmd = [server_binary, *(c for c in cmd if c.startswith("server::"))]
    return args, cmd


def start_process(argv: list[str], run_dir: Path, name: str) -> subprocess.Popen:
    """A child in its own process group, output to RUN_DIR/NAME.log (and HOME there: rcssserver
    writes ~/.rcssserver)."""
    out = open(run_dir / f"{name}.log", "wb")
    env = dict(os.environ, HOME=str(run_dir.resolve()))
    return subprocess.Popen(argv, stdout=out, stderr=subprocess.STDOUT, cwd=run_dir, env=env,
                            start_new_session=True)


def stop(procs: list[subprocess.Popen]) -> None:
    """SIGINT each process group, SIGKILL what is still there after 5 s."""
    for p in reversed(procs):
        try:
            os.killpg(p.pid, signal.SIGINT)
        except ProcessLookupError:
            pass
    for p in reversed(procs):
        try:
            p.wait(timeout=5)
        except subprocess.TimeoutExpired:
            os.killpg(p.pid, signal.SIGKILL)
            p.wait()


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("run_dir", type=Path)
    ap.add_argument("--policy", default="handcoded")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--port", type=int, default=6000)
    ap.add_argument("--seconds", type=float, default=150.0)
    ap.add_argument("--server-binary", help="another server's executable (default: ours)")
    ap.add_argument("--server-arg", action="append", default=[], metavar="NAME=VALUE",
                    help="an extra server::NAME=VALUE for either server (repeatable)")
    a = ap.parse_args(argv)
    a.run_dir.mkdir(parents=True, exist_ok=True)
    args, cmd = run_args(a.run_dir, a.policy, a.seed, a.port, a.server_binary, a.server_arg)
    procs: list[subprocess.Popen] = []

    def start(argv: list[str], name: str) -> None:
        procs.append(start_process(argv, a.run_dir, name))

    try:
        start(cmd, "server")
        time.sleep(1.0)
        with MonitorProbe("127.0.0.1", a.port) as probe:
            for i in range(1, args.keepers + 1):
                start(keeper_argv(args, a.run_dir, i), f"keeper-{i}")
                _wait_players(probe, i, 0)
            for i in range(1, args.takers + 1):
                start(taker_argv(args, i), f"taker-{i}")
                _wait_players(probe, args.keepers, i)
            deadline = time.monotonic() + 15.0
            while probe.time <= 0:  # the show's time advances once play is on
                if time.monotonic() > deadline:
                    raise RuntimeError("the server did not start play after (dispstart)")
                probe.kick_off()
                probe.counts()
        time.sleep(a.seconds)
    finally:
        stop(procs)
    n, mean, half = summary(a.run_dir / "keepaway.kwy")
    print(f"{a.run_dir}: {n} episodes, mean {mean:.2f} s (+- {half:.2f})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
