"""Observation and action spaces of the keepers' decisions, shared by both environments."""

from __future__ import annotations

import math

import numpy as np
from gymnasium import spaces

from player.learning.state import RANDOM_RANGE, VARIANTS, state_names, variant_from_full

PITCH_LENGTH, PITCH_WIDTH, PITCH_MARGIN = 105.0, 68.0, 5.0
MAX_DISTANCE = math.hypot(PITCH_LENGTH + 2 * PITCH_MARGIN, PITCH_WIDTH + 2 * PITCH_MARGIN)
"""No two points a keeper can believe in are farther apart: the pitch and its margin."""
REWARD_UNITS = {"cycles": 1.0, "seconds": 0.1}
"""Reward per simulator cycle: the paper's r_i = t_i - t_{i-1} counts cycles (section 4); a
cycle is 100 ms of simulated time."""


def observation_space(n: int, m: int, variant: str) -> spaces.Box:
    """Distances in metres [0, MAX_DISTANCE], angles in degrees [0, 180], the plus-random
    variables in [-90, 90] (player/learning/state.py lists them)."""
    if variant not in VARIANTS:
        raise ValueError(f"unknown state_vars {variant!r}; choose one of {', '.join(VARIANTS)}")
    low, high = [], []
    for name in state_names(n, m, variant):
        if name.startswith("random"):
            low.append(-RANDOM_RANGE), high.append(RANDOM_RANGE)
        elif "ang" in name:
            low.append(0.0), high.append(180.0)
        else:
            low.append(0.0), high.append(MAX_DISTANCE)
    return spaces.Box(np.array(low, np.float32), np.array(high, np.float32), dtype=np.float32)


def action_space(n: int) -> spaces.Discrete:
    """0 = HoldBall, a >= 1 = pass to K_{a+1} (teammates by distance)."""
    return spaces.Discrete(n)


class Observer:
    """Turns the keeper's full state vector into the chosen variant's observation, clipped to
    the space's bounds (a belief can only exceed them by estimation noise)."""

    def __init__(self, n: int, m: int, variant: str, seed: int | None) -> None:
        self.n, self.m, self.variant = n, m, variant
        self.space = observation_space(n, m, variant)
        self.rng = np.random.default_rng(seed)

    def __call__(self, full: list[float] | None) -> np.ndarray:
        if full is None:
            return np.zeros(self.space.shape, np.float32)
        obs = variant_from_full(np.asarray(full), self.n, self.m, self.variant, self.rng)
        return np.clip(obs, self.space.low, self.space.high).astype(np.float32)

