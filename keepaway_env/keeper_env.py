"""``keepaway/Keeper-v0``: a Gymnasium environment whose agent makes one keeper's SMDP decisions.

A step is one decision of keeper 1 (the first keeper started; it is the one whose decisions the
agent makes): the agent sees that keeper's state variables when it has the ball, answers Hold (0)
or pass to K2..Kn (1..n-1), and gets back the time until the keeper's next decision or the
episode's end (paper section 4: r_i = t_i - t_{i-1}; ``reward_unit`` cycles or seconds). Between
two of its decisions the game goes on: the keeper passes, receives and gets open on its own, and
its teammates and the takers play their own policies in their own processes.

``terminated`` comes with the referee's end of the episode. The game's next episode then starts
by itself; ``reset()`` returns the keeper's first decision in it. ``reset(seed=S)`` starts a new
game seeded with S (a seeded synchronous game is a replay, so the same seed and actions give the
same observations and rewards). A ``reset()`` in the middle of an episode lets the keeper hold
the ball until that episode ends: the game's episodes cannot be cut short.
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np

from keepaway_env.spaces import REWARD_UNITS, action_space, observation_space
from keepaway_env.stack import Game, StackConfig
from player.policies.base import HOLD
from player.policies.remote import Decision

AGENT_KEEPER = 1


class KeeperEnv(gym.Env):
    """One keeper's decisions; the other keepers (``teammates``) and the takers play on their own.

    Game options (``**game``) are :class:`keepaway_env.stack.StackConfig` fields: ``synch``,
    ``think_timeout``, ``run_dir``, ``port``, ``game_log``, ``launch_args``, ``decision_timeout``.
    """

    metadata = {"render_modes": []}

    def __init__(self, keepers: int = 3, takers: int = 2, field: float = 20.0,
                 state_vars: str = "full", teammates: str = "handcoded",
                 taker_policy: str = "handcoded", reward_unit: str = "cycles",
                 render_mode: str | None = None, **game: Any) -> None:
        if reward_unit not in REWARD_UNITS:
            raise ValueError(f"reward_unit must be one of {', '.join(REWARD_UNITS)}")
        config = StackConfig(keepers, takers, field, remote=(AGENT_KEEPER,),
                             keeper_policy=teammates, taker_policy=taker_policy, **game)
        self.game = Game(config, state_vars)
        self.reward_scale = REWARD_UNITS[reward_unit]
        self.observation_space = observation_space(keepers, takers, state_vars)
        self.action_space = action_space(keepers)
        self.render_mode = render_mode
        self._deciding = False  # keeper 1 waits for an action
        self._obs = np.zeros(self.observation_space.shape, np.float32)

    @property
    def run_dir(self):
        """The running game's directory (config.toml, keepaway.kwy, logs; game.rcg with game_log)."""
        return self.game.stack.run_dir if self.game.running else None

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        if seed is not None or not self.game.running:
            self._deciding = False
            self.game.start(int(self.np_random.integers(2**31)) if seed is None else seed)
        elif self._deciding:
            self._hold_to_episode_end()
        d = self._next()
        while d.end or d.reward is not None:  # only an episode's first decision starts one
            if not d.end:
                self.game.stack.answer(AGENT_KEEPER, HOLD)
            d = self._next()
        return self._decided(d), _info(d)

    def step(self, action):
        if not self._deciding:
            raise RuntimeError("keepaway: step() before reset() or after the episode ended")
        self.game.stack.answer(AGENT_KEEPER, int(action))
        self._deciding = False
        d = self._next()
        if d.reward is None:  # a new episode began with no end message: give it back to reset
            self.game.stack.queue.appendleft((AGENT_KEEPER, d))
            return self._obs.copy(), 0.0, True, False, {}
        reward = d.reward * self.reward_scale
        if d.end:
            return self._obs.copy(), reward, True, False, _info(d)
        return self._decided(d), reward, False, False, _info(d)

    def close(self) -> None:
        self.game.stop()
        self._deciding = False

    # -- helpers ------------------------------------------------------------------------------

    def _next(self) -> Decision:
        return self.game.stack.next_decision()[1]

    def _decided(self, d: Decision) -> np.ndarray:
        self._deciding = True
        self._obs = self.game.observe(d.state)
        return self._obs.copy()

    def _hold_to_episode_end(self) -> None:
        self.game.stack.answer(AGENT_KEEPER, HOLD)
        while not self._next().end:
            self.game.stack.answer(AGENT_KEEPER, HOLD)
        self._deciding = False


def _info(d: Decision) -> dict:
    """Where the game is: the keeper's cycle and its count of episodes (info of reset/step)."""
    return {"cycle": d.cycle, "episode": d.episode}
