"""Benchmark keeper policies without learning: Random and Always Hold (paper section 3.1)."""

from __future__ import annotations

import random

import numpy as np

from player.policies.base import HOLD


class RandomPolicy:
    """Random: each of the n options with probability 1/n at every decision (holding cycles too)."""

    def __init__(self, seed: int | None = None) -> None:
        self.rng = random.Random(seed)

    def start_episode(self, state: np.ndarray, n_actions: int) -> int:
        return self.rng.randrange(n_actions)

    def step(self, reward: float, state: np.ndarray, n_actions: int) -> int:
        return self.rng.randrange(n_actions)

    def end_episode(self, reward: float) -> None:
        pass

    def close(self) -> None:
        pass


class HoldPolicy:
    """Always Hold: HoldBall at every decision."""

    def start_episode(self, state: np.ndarray, n_actions: int) -> int:
        return HOLD

    def step(self, reward: float, state: np.ndarray, n_actions: int) -> int:
        return HOLD

    def end_episode(self, reward: float) -> None:
        pass

    def close(self) -> None:
        pass
