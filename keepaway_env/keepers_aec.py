"""``keepaway_env.keepers_aec.env()``: all keepers' decisions as a PettingZoo AEC environment.

Why AEC and not the parallel API: in keepaway only the keeper with the ball decides (paper
section 3: the others Receive, which is not a choice), and its decisions come at SMDP decision
points of its own, one keeper at a time; a parallel step would have to invent actions for the
keepers who have none to make. In the AEC cycle the agent selected is the keeper whose
decision is due; its reward (``last()``) is the time since its own previous decision, as the
paper's per-keeper SMDP has it (section 4). At the episode's end every keeper is terminated,
those with a decision outstanding with their last reward; ``reset()`` returns the next episode.

Agents are ``keeper_1`` .. ``keeper_n`` (uniform numbers). An agent's observation is its state
vector at its latest decision (zeros before its first one in the episode). Every keeper is its
own process deciding remotely (keepaway_env/stack.py); the takers play ``taker_policy``.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from pettingzoo import AECEnv

from keepaway_env.spaces import REWARD_UNITS, action_space, observation_space
from keepaway_env.stack import Game, StackConfig
from player.policies.base import HOLD
from player.policies.remote import Decision


def env(**kwargs: Any) -> "KeepersAEC":
    """The environment (PettingZoo's usual constructor name)."""
    return KeepersAEC(**kwargs)


class KeepersAEC(AECEnv):
    metadata = {"name": "keepaway_keepers_v0", "render_modes": [], "is_parallelizable": False}

    def __init__(self, keepers: int = 3, takers: int = 2, field: float = 20.0,
                 state_vars: str = "full", taker_policy: str = "handcoded",
                 reward_unit: str = "cycles", render_mode: str | None = None, **game: Any) -> None:
        super().__init__()
        if reward_unit not in REWARD_UNITS:
            raise ValueError(f"reward_unit must be one of {', '.join(REWARD_UNITS)}")
        config = StackConfig(keepers, takers, field, remote=tuple(range(1, keepers + 1)),
                             taker_policy=taker_policy, **game)
        self.game = Game(config, state_vars)
        self.reward_scale = REWARD_UNITS[reward_unit]
        self.render_mode = render_mode
        self.possible_agents = [f"keeper_{i}" for i in range(1, keepers + 1)]
        self._obs_space = observation_space(keepers, takers, state_vars)
        self._act_space = action_space(keepers)
        self.agents: list[str] = []
        self._episode = -1
        self._deciding: int | None = None  # the keeper waiting for an action
        self._pending: set[int] = set()    # keepers answered in this episode (an end will come)
        self._obs: dict[str, np.ndarray] = {}
        self._over = True  # the current episode has ended (or none began)

    def observation_space(self, agent: str):
        return self._obs_space

    def action_space(self, agent: str):
        return self._act_space

    def observe(self, agent: str) -> np.ndarray:
        return self._obs[agent].copy()

    def reset(self, seed: int | None = None, options: dict | None = None) -> None:
        if seed is not None or not self.game.running:
            self._episode, self._deciding = -1, None
            self.game.start(seed if seed is not None else int(np.random.SeedSequence().entropy % 2**31))
        elif self._episode >= 0 and not self._over:
            self._hold_to_episode_end()
        zero = np.zeros(self._obs_space.shape, np.float32)
        self._obs = {a: zero.copy() for a in self.possible_agents}
        self.agents = self.possible_agents[:]
        self.rewards = {a: 0.0 for a in self.agents}
        self._cumulative_rewards = {a: 0.0 for a in self.agents}
        self.terminations = {a: False for a in self.agents}
        self.truncations = {a: False for a in self.agents}
        self.infos = {a: {} for a in self.agents}
        self._pending = set()
        self._over = False
        k, d = self._next(self._episode + 1)
        while d.end:  # an end of the episode just held out
            k, d = self._next(self._episode + 1)
        self._episode = d.episode
        self._select(k, d)

    def step(self, action) -> None:
        agent = self.agent_selection
        if self.terminations[agent] or self.truncations[agent]:
            self._was_dead_step(action)
            return
        self.game.stack.answer(self._deciding, int(action))
        self._pending.add(self._deciding)
        self._deciding = None
        self._cumulative_rewards[agent] = 0.0
        self._clear_rewards()
        k, d = self._next(self._episode)
        if d.episode == self._episode and not d.end:
            self.rewards[self._name(k)] = (d.reward or 0.0) * self.reward_scale
            self._select(k, d)
        else:
            self._end_episode(k, d)
        self._accumulate_rewards()

    def close(self) -> None:
        self.game.stop()
        self._episode = -1
        self._over = True

    # -- helpers ------------------------------------------------------------------------------

    @staticmethod
    def _name(k: int) -> str:
        return f"keeper_{k}"

    def _next(self, episode: int) -> tuple[int, Decision]:
        """The next message of episode ``episode`` or later (older ones are an ended episode's
        leftovers: its decisions are held, its ends dropped)."""
        while True:
            k, d = self.game.stack.next_decision()
            if self._episode_of(d) >= episode:
                return k, d
            if not d.end:
                self.game.stack.answer(k, HOLD)

    @staticmethod
    def _episode_of(d: Decision) -> int:
        # the keeper counts the reset before it reports the end of the episode it closes
        return d.episode - 1 if d.end else d.episode

    def _select(self, k: int, d: Decision) -> None:
        self._deciding = k
        self.agent_selection = self._name(k)
        self._obs[self.agent_selection] = self.game.observe(d.state)
        self.infos[self.agent_selection] = {"cycle": d.cycle, "episode": d.episode}

    def _end_episode(self, k: int, d: Decision) -> None:
        """Terminal rewards of every keeper with a decision outstanding, then all terminated;
        the next episode's decisions read meanwhile wait in the queue for reset()."""
        later: list[tuple[int, Decision]] = []
        while True:
            if d.end and self._episode_of(d) == self._episode and k in self._pending:
                self._pending.discard(k)
                self.rewards[self._name(k)] = d.reward * self.reward_scale
            elif self._episode_of(d) > self._episode:
                later.append((k, d))
            if not self._pending:
                break
            k, d = self._next(self._episode)
        self.game.stack.queue.extendleft(reversed(later))
        self._over = True
        self.terminations = {a: True for a in self.agents}
        if self.agents:
            self.agent_selection = self.agents[0]

    def _hold_to_episode_end(self) -> None:
        """reset() mid-episode: the keepers hold the ball until the game's episode ends."""
        if self._deciding is not None:
            self.game.stack.answer(self._deciding, HOLD)
            self._pending.add(self._deciding)
            self._deciding = None
        k, d = self._next(self._episode)
        while self._episode_of(d) == self._episode and not d.end:
            self.game.stack.answer(k, HOLD)
            self._pending.add(k)
            k, d = self._next(self._episode)
        self._end_episode(k, d)
