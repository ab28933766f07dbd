"""Train one keeper through the Gymnasium API alone, then compare it with Always Hold.

The agent knows nothing of keepaway but what Gymnasium tells it: a Box observation, a Discrete
action, a reward, ``terminated``. It learns with SMDP Sarsa(0) on a linear function of
one-dimensional tile codings of each observation variable (the approach of Stone, Sutton and
Kuhlmann, written here in numpy in a few lines): tile widths of 3 for the variables bounded by
more than 180 (distances, metres) and 10 for the others (angles, degrees), every value starting
optimistic (5 s).

After training, the greedy agent and Always Hold (action 0 at every decision) each play the same
evaluation seeds, so they meet the same game conditions; the figure is the mean time from the
keeper's first decision to the episode's end (the Gymnasium return in seconds).

    python examples/gym_keeper_sarsa.py --episodes 300 --eval-seeds 4 --eval-episodes 25
"""

from __future__ import annotations

import argparse
import math
import statistics

import gymnasium as gym
import numpy as np


class TileSarsa:
    """Linear SMDP Sarsa(0) over per-variable tilings of a Box observation."""

    def __init__(self, obs_space: gym.spaces.Box, n_actions: int, tilings: int = 8,
                 alpha: float = 0.125, epsilon: float = 0.01, q0: float = 5.0,
                 seed: int = 0) -> None:
        high = obs_space.high.astype(np.float64)
        self.low = obs_space.low.astype(np.float64)
        self.width = np.where(high > 180.0, 3.0, 10.0)
        bins = int(np.ceil(((high - self.low) / self.width).max())) + 2
        self.offsets = np.arange(tilings) / tilings
        # every Q starts at q0: optimistic (episodes last a few seconds), so each action is
        # tried where it has not been yet, instead of repeating whichever was tried first
        self.w = np.full((n_actions, len(high), tilings, bins), q0 / (len(high) * tilings))
        self.rows = np.arange(len(high))[:, None]
        self.cols = np.arange(tilings)[None, :]
        self.alpha = alpha / (len(high) * tilings)
        self.epsilon = epsilon
        self.rng = np.random.default_rng(seed)

    def tiles(self, obs: np.ndarray) -> np.ndarray:
        return np.floor((obs - self.low)[:, None] / self.width[:, None] + self.offsets).astype(int)

    def q(self, tiles: np.ndarray) -> np.ndarray:
        return self.w[:, self.rows, self.cols, tiles].sum(axis=(1, 2))

    def act(self, tiles: np.ndarray, greedy: bool = False) -> int:
        if not greedy and self.rng.random() < self.epsilon:
            return int(self.rng.integers(self.w.shape[0]))
        q = self.q(tiles)
        return int(self.rng.choice(np.flatnonzero(q == q.max())))  # ties broken at random

    def update(self, tiles: np.ndarray, action: int, target: float) -> None:
        delta = target - self.q(tiles)[action]
        self.w[action, self.rows, self.cols, tiles] += self.alpha * delta


def train(env: gym.Env, agent: TileSarsa, episodes: int, seed: int) -> list[float]:
    returns = []
    obs, _ = env.reset(seed=seed)
    for _ in range(episodes):
        tiles = agent.tiles(obs)
        action, total = agent.act(tiles), 0.0
        while True:
            obs, reward, terminated, truncated, _ = env.step(action)
            total += reward
            if terminated or truncated:
                agent.update(tiles, action, reward)
                break
            nxt = agent.tiles(obs)
            nxt_action = agent.act(nxt)
            agent.update(tiles, action, reward + agent.q(nxt)[nxt_action])
            tiles, action = nxt, nxt_action
        returns.append(total)
        obs, _ = env.reset()
    return returns


def evaluate(env: gym.Env, choose, seeds: list[int], episodes: int) -> list[float]:
    """Mean return per seed of the policy ``choose(obs) -> action``."""
    means = []
    for seed in seeds:
        obs, _ = env.reset(seed=seed)
        returns = []
        for _ in range(episodes):
            total, done = 0.0, False
            while not done:
                obs, reward, terminated, truncated, _ = env.step(choose(obs))
                total += reward
                done = terminated or truncated
            returns.append(total)
            obs, _ = env.reset()
        means.append(statistics.fmean(returns))
    return means


def interval(values: list[float]) -> float:
    """Half-width of a 95 % interval of the mean (normal approximation)."""
    return 1.96 * statistics.stdev(values) / math.sqrt(len(values)) if len(values) > 1 else math.nan


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--episodes", type=int, default=300, help="training episodes")
    p.add_argument("--eval-seeds", type=int, default=4, help="evaluation seeds (games)")
    p.add_argument("--eval-episodes", type=int, default=25, help="episodes per evaluation seed")
    p.add_argument("--seed", type=int, default=1)
    p.add_argument("--env", default="keepaway_env:keepaway/Keeper-v0")
    a = p.parse_args(argv)
    env = gym.make(a.env, reward_unit="seconds")
    try:
        agent = TileSarsa(env.observation_space, env.action_space.n, seed=a.seed)
        returns = train(env, agent, a.episodes, a.seed)
        tail = returns[-max(1, len(returns) // 4):]
        print(f"trained {a.episodes} episodes: mean return {statistics.fmean(returns[:len(tail)]):.2f} s "
              f"in the first {len(tail)}, {statistics.fmean(tail):.2f} s in the last {len(tail)}")
        seeds = [1000 + a.seed * 100 + i for i in range(a.eval_seeds)]
        learned = evaluate(env, lambda o: agent.act(agent.tiles(o), greedy=True), seeds,
                           a.eval_episodes)
        hold = evaluate(env, lambda o: 0, seeds, a.eval_episodes)
    finally:
        env.close()
    diff = [x - y for x, y in zip(learned, hold)]
    print(f"learned (greedy): {statistics.fmean(learned):.2f} s ± {interval(learned):.2f}")
    print(f"Always Hold:      {statistics.fmean(hold):.2f} s ± {interval(hold):.2f}")
    print(f"learned - Always Hold, seed by seed: {statistics.fmean(diff):+.2f} s "
          f"± {interval(diff):.2f} ({len(seeds)} seeds x {a.eval_episodes} episodes)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
