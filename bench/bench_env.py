"""Decisions per second through the environments against the same keepers deciding in their own
processes: the cost of the interface.

Every side plays the same seeded synchronous 3v2 game with Always Hold keepers (a decision on
every cycle in possession, the most the interface is asked): with ``python -m launch
--keeper-policy hold`` (HoldPolicy in each keeper's process); through the Gymnasium
``KeeperEnv`` with the agent answering 0 (keeper 1 asks over its socket, keepers 2 and 3 hold
in their processes); through the PettingZoo ``KeepersAEC`` (all three keepers ask). The games
are the same, episode for episode (checked), so they hold the same decisions; a side's rate is
the decisions made over the environment between the ends of the first and the last episode,
over the wall time between them (read from keepaway.kwy as it grows). Rounds alternate the
sides; the figures are medians. On a loaded machine the game's own speed dominates these; the
first figure printed isolates the interface: one decision's round trip between a RemotePolicy
in a child process and the environment's end of the socket, nothing else running.

    .venv/bin/python bench/bench_env.py [--episodes 30] [--rounds 3]
"""

from __future__ import annotations

import argparse
import multiprocessing as mp
import os
import socket
import shutil
import statistics
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from keepaway_env.keeper_env import KeeperEnv  # noqa: E402
from keepaway_env.keepers_aec import KeepersAEC  # noqa: E402
from launch.ports import free_base_port  # noqa: E402
from player.policies.remote import Answer, LineSocket, RemotePolicy, decode_decision  # noqa: E402

STATE = [float(i) for i in range(13)]


def _asking_keeper(path: str, n: int) -> None:
    import numpy as np
    policy = RemotePolicy(argparse.Namespace(remote=path))
    state = np.array(STATE)
    policy.start_episode(state, 3)
    for _ in range(n):
        policy.step(1.0, state, 3)
    policy.close()


def round_trip(n: int = 20000) -> float:
    """Decisions per second of the bare exchange (one line each way over AF_UNIX)."""
    tmp = tempfile.mkdtemp(prefix="bench-env-")
    path = os.path.join(tmp, "k.sock")
    lst = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
    lst.bind(path)
    lst.listen(1)
    child = mp.get_context("spawn").Process(target=_asking_keeper, args=(path, n))
    child.start()
    conn = LineSocket(lst.accept()[0])
    answer = Answer(0)
    decode_decision(conn.read_line())  # start_episode
    conn.send(answer)
    t0 = time.perf_counter()
    for _ in range(n):
        decode_decision(conn.read_line())
        conn.send(answer)
    elapsed = time.perf_counter() - t0
    child.join(10)
    conn.close()
    lst.close()
    shutil.rmtree(tmp, ignore_errors=True)
    return n / elapsed


def in_process(n: int = 200000) -> float:
    """Decisions per second of HoldPolicy called in the keeper's process."""
    import numpy as np
    from player.policies.simple import HoldPolicy
    policy, state = HoldPolicy(), np.array(STATE)
    t0 = time.perf_counter()
    for _ in range(n):
        policy.step(1.0, state, 3)
    return n / (time.perf_counter() - t0)


class EpisodeClock:
    """Watches a run's keepaway.kwy from a thread: when each episode's line appeared."""

    def __init__(self, kwy: Path) -> None:
        self.kwy = kwy
        self.seen: list[float] = []
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._watch, daemon=True)
        self._thread.start()

    def _watch(self) -> None:
        while not self._stop.is_set():
            try:
                n = sum(1 for line in self.kwy.read_text().splitlines()
                        if line and not line.startswith("#"))
            except OSError:
                n = 0
            now = time.perf_counter()
            self.seen += [now] * (n - len(self.seen))
            time.sleep(0.002)

    def stop(self) -> None:
        self._stop.set()
        self._thread.join()

    def episodes(self) -> list[str]:
        return [line for line in self.kwy.read_text().splitlines() if not line.startswith("#")]


def env_round(seed: int, episodes: int, run: Path) -> tuple[float, int, list[str]]:
    """(seconds between the ends of episode 1 and ``episodes``, keeper 1's decisions between
    them, the episodes) through the environment."""
    env = KeeperEnv(teammates="hold", run_dir=run)
    clock = EpisodeClock(run / "keepaway.kwy")
    decisions = 0
    try:
        _, info = env.reset(seed=seed)
        while info["episode"] <= episodes:
            decisions += info["episode"] > 1  # a decision of episodes 2..episodes, answered now
            _, _, terminated, _, info = env.step(0)
            if terminated:
                _, info = env.reset()
    finally:
        env.close()
        clock.stop()
    return clock.seen[episodes - 1] - clock.seen[0], decisions, clock.episodes()[:episodes]


def aec_round(seed: int, episodes: int, run: Path) -> tuple[float, int, list[str]]:
    """As env_round, through the PettingZoo environment: every keeper's decisions."""
    env = KeepersAEC(run_dir=run)
    clock = EpisodeClock(run / "keepaway.kwy")
    decisions = 0
    try:
        env.reset(seed=seed)
        while env.infos[env.agent_selection]["episode"] <= episodes:
            while env.agents:
                agent = env.agent_selection
                if env.terminations[agent]:
                    env.step(None)
                    continue
                decisions += env.infos[agent]["episode"] > 1
                env.step(0)
            env.reset()
    finally:
        env.close()
        clock.stop()
    return clock.seen[episodes - 1] - clock.seen[0], decisions, clock.episodes()[:episodes]


def launch_round(seed: int, episodes: int, run: Path) -> tuple[float, list[str]]:
    """(seconds between the ends of episode 1 and ``episodes``, the episodes) with keeper 1's
    policy in its own process."""
    clock = EpisodeClock(run / "keepaway.kwy")
    try:
        subprocess.run([sys.executable, "-m", "launch", "--keeper-policy", "hold", "--seed",
                        str(seed), "--episodes", str(episodes), "--run-dir", str(run), "--port",
                        str(free_base_port()), "--think-timeout", "60", "--quiet"],
                       cwd=ROOT, check=True, timeout=600)
    finally:
        clock.stop()
    return clock.seen[episodes - 1] - clock.seen[0], clock.episodes()[:episodes]


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--episodes", type=int, default=30)
    p.add_argument("--rounds", type=int, default=3)
    p.add_argument("--seed", type=int, default=11)
    a = p.parse_args(argv)
    rt, local = round_trip(), in_process()
    print(f"bench_env: the bare exchange: {rt:.0f} decisions/s ({1e6 / rt:.0f} us a round trip); "
          f"HoldPolicy called in the keeper's process: {local:.0f}/s ({1e6 / local:.2f} us)",
          flush=True)
    tmp = Path(tempfile.mkdtemp(prefix="bench-env-"))
    rates: dict[str, list[float]] = {"gym": [], "aec": [], "in-process gym": [], "in-process aec": []}
    try:
        for r in range(a.rounds):
            t_gym, n_gym, games_gym = env_round(a.seed, a.episodes, tmp / f"gym-{r}")
            t_in, games_in = launch_round(a.seed, a.episodes, tmp / f"launch-{r}")
            t_aec, n_aec, games_aec = aec_round(a.seed, a.episodes, tmp / f"aec-{r}")
            if not games_gym == games_in == games_aec:
                print("bench_env: the games differ (a missed cycle on a busy machine?); the rates "
                      "are not comparable", file=sys.stderr)
                return 1
            rates["gym"].append(n_gym / t_gym)
            rates["in-process gym"].append(n_gym / t_in)
            rates["aec"].append(n_aec / t_aec)
            rates["in-process aec"].append(n_aec / t_in)
            print(f"round {r + 1}, episodes 2..{a.episodes} ({t_in:.2f} s in process): "
                  f"Gymnasium {n_gym} decisions of keeper 1 in {t_gym:.2f} s, "
                  f"PettingZoo {n_aec} decisions of all keepers in {t_aec:.2f} s", flush=True)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    m = {k: statistics.median(v) for k, v in rates.items()}
    for kind, label in (("gym", "Gymnasium KeeperEnv (keeper 1)"),
                        ("aec", "PettingZoo KeepersAEC (all keepers)")):
        print(f"bench_env: {label}: {m[kind]:.0f} decisions/s through the environment, "
              f"{m['in-process ' + kind]:.0f}/s deciding in the keepers' processes "
              f"({m[kind] / m['in-process ' + kind]:.2f} of it; medians of {a.rounds} rounds)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
