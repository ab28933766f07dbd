"""The Gymnasium and PettingZoo environments on the real stack: the libraries' own checkers, the
game through the environment equal to the game of an in-process policy choosing the same
actions (and its game log watched), and a process that dies mid-episode."""

from __future__ import annotations

import json
import os
import random
import signal
import subprocess
import sys
import time

import gymnasium
import pytest
from gymnasium.utils.env_checker import check_env
from pettingzoo.test import api_test

from keepaway_env.keeper_env import KeeperEnv
from keepaway_env.keepers_aec import KeepersAEC
from keepaway_env.stack import StackError
from launch.commands import process_seed
from launch.ports import free_base_port
from tests.soak import alive

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def _started_pids(run_dir) -> list[int]:
    started = json.loads((run_dir / "pids.json").read_text())["started"]
    return [p for pids in started.values() for p in pids]


def _all_gone(pids: list[int], timeout: float = 5.0) -> bool:
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        if not any(alive(p) for p in pids):
            return True
        time.sleep(0.05)
    return False


@pytest.mark.timeout(150)
def test_gymnasium_check_env_through_make(tmp_path):
    """``gymnasium.make`` finds the environment by the module-qualified id, and Gymnasium's
    checker (seeded determinism of reset and step included) passes; close leaves nothing."""
    env = gymnasium.make("keepaway_env:keepaway/Keeper-v0", run_dir=tmp_path / "run")
    try:
        check_env(env.unwrapped)
        obs, info = env.reset()
        assert obs.shape == (13,) and env.action_space.n == 3
        assert info["episode"] >= 1
        pids = _started_pids(tmp_path / "run")
    finally:
        env.close()
    assert _all_gone(pids), "the environment's processes outlived close()"


@pytest.mark.timeout(120)
def test_pettingzoo_api_test(tmp_path):
    env = KeepersAEC(state_vars="five", run_dir=tmp_path / "run")
    try:
        api_test(env, num_cycles=1000)
        env.reset(seed=3)
        decided = set()
        for agent in env.agent_iter(5000):
            obs, reward, term, trunc, info = env.last()
            if not (term or trunc):
                decided.add(agent)
                assert obs.shape == (5,) and reward >= 0
            env.step(None if term or trunc else 0)
        assert not env.agents and decided  # one whole episode, every agent retired
        pids = _started_pids(tmp_path / "run")
    finally:
        env.close()
    assert _all_gone(pids)


@pytest.mark.timeout(150)
def test_env_game_is_the_in_process_game(tmp_path):
    """Seed S, every keeper Random: the launcher's run (keeper 1's RandomPolicy in its process)
    and the environment's (keeper 1's same draws made by the agent) log the same episodes, even
    with the agent pausing longer than the players' default idle timeout (5 s) once."""
    seed, episodes = 77, 6
    launched = tmp_path / "launch"
    subprocess.run([sys.executable, "-m", "launch", "--keeper-policy", "random", "--seed",
                    str(seed), "--episodes", str(episodes), "--run-dir", str(launched),
                    "--port", str(free_base_port()), "--think-timeout", "60", "--quiet"],
                   cwd=ROOT, check=True, timeout=120, start_new_session=True)
    env = KeeperEnv(teammates="random", run_dir=tmp_path / "env", game_log=True)
    draws = random.Random(process_seed(seed, 101))  # what keeper 1's RandomPolicy draws
    steps = 0
    try:
        env.reset(seed=seed)
        while True:
            if steps == 3:
                time.sleep(6.0)  # the server waits; no player may take it for a restarted one
            _, reward, term, _, _ = env.step(draws.randrange(3))
            steps += 1
            assert reward > 0
            if term and env.reset()[1]["episode"] > episodes:
                break
    finally:
        env.close()

    def kwy(run):
        return [l for l in (run / "keepaway.kwy").read_text().splitlines()
                if not l.startswith("#")][:episodes]
    assert steps > episodes
    assert len(kwy(launched)) == episodes and kwy(tmp_path / "env") == kwy(launched)
    watched = subprocess.run([sys.executable, "-m", "launch", "watch", str(tmp_path / "env"),
                              "--episode", "2"], cwd=ROOT, capture_output=True, text=True, timeout=60)
    duration = kwy(launched)[1].split("\t")[3]
    assert f"{int(duration) + 1} frames, episode 2" in watched.stdout, watched.stderr


@pytest.mark.timeout(90)
def test_a_dead_process_is_a_clear_error(tmp_path):
    env = KeeperEnv(run_dir=tmp_path / "run")
    try:
        env.reset(seed=5)
        children = json.loads((tmp_path / "run" / "pids.json").read_text())["children"]
        os.kill(children["taker-1"], signal.SIGKILL)
        with pytest.raises(StackError, match="taker-1 killed by SIGKILL"):
            for _ in range(10_000):
                if env.step(0)[2]:
                    env.reset()
        pids = _started_pids(tmp_path / "run")
        assert _all_gone(pids), "a failed game left processes behind"
        with pytest.raises(RuntimeError, match="before reset"):
            env.step(0)
    finally:
        env.close()
        env.close()  # twice is allowed
