"""The `learned` keeper policy: SMDP Sarsa(lambda) or Q-learning with its own weights file.

The keeper hands every policy the full state vector (player.learning.state order); this policy
derives its chosen variant (five, plus-angles, plus-random) from it. Each keeper process owns one
learner and one weights file: loaded at start if it exists, saved atomically every --save-every
episodes and on close() (the keeper calls it on exit; an atexit hook and, when nobody else handles
it, a SIGTERM handler make sure it runs). A keeper started with --no-learn plays its loaded policy
greedily and never writes: that is how some keepers are frozen while others learn (paper 5.3.7).
"""

from __future__ import annotations

import argparse
import atexit
import os
import signal
import sys

import numpy as np

from player.learning.sarsa import LEARNERS, LearnerConfig, SmdpAgent
from player.learning.state import TILE_WIDTH_SCHEMES, VARIANTS, tile_widths, variant_from_full
from player.learning.tiles import DEFAULT_MEMORY, DEFAULT_TILINGS
from player.learning.weights import WeightsError, load_weights, save_weights

DEFAULT_SAVE_EVERY = 100


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Add the learner's options to the keeper's command line."""
    g = parser.add_argument_group("learned policy")
    g.add_argument("--learner", choices=LEARNERS, default="sarsa",
                   help="SMDP Sarsa(lambda) (paper) or Q-learning (section 5.3.5)")
    g.add_argument("--alpha", type=float, default=0.125,
                   help="step size in Q units, shared among the active tiles (default 0.125)")
    g.add_argument("--epsilon", type=float, default=0.01, help="exploration rate (default 0.01)")
    g.add_argument("--lambda", dest="lam", type=float, default=0.0,
                   help="trace decay per SMDP step (default 0)")
    g.add_argument("--tile-widths", choices=TILE_WIDTH_SCHEMES, default="paper",
                   help="paper: 3 m / 10 degrees; code: the original code's per-variable widths")
    g.add_argument("--tilings", type=int, default=DEFAULT_TILINGS,
                   help="tilings per state variable (default 32)")
    g.add_argument("--memory-size", type=int, default=DEFAULT_MEMORY,
                   help="hashed weight memory, a power of two (default 2^20)")
    g.add_argument("--state-vars", choices=VARIANTS, default="full",
                   help="state variables: full (13 in 3v2), five, plus-angles, plus-random")
    g.add_argument("--save-every", type=int, default=DEFAULT_SAVE_EVERY, metavar="N",
                   help="save the weights every N episodes (and on exit) while learning")


class LearnedPolicy:
    """KeeperPolicy wrapping one SmdpAgent and its weights file."""

    def __init__(self, agent: SmdpAgent, keepers: int, takers: int, variant: str = "full",
                 weights_path: str | None = None, save_every: int = DEFAULT_SAVE_EVERY,
                 meta: dict | None = None, rng: np.random.Generator | None = None):
        self.agent = agent
        self.keepers = keepers
        self.takers = takers
        self.variant = variant
        self.weights_path = weights_path
        self.save_every = max(1, save_every)
        self.meta = meta or {}
        self.rng = rng if rng is not None else np.random.default_rng()
        self._closed = False

    @classmethod
    def from_args(cls, args: argparse.Namespace, exit_hooks: bool = True) -> "LearnedPolicy":
        """Build from the keeper's parsed arguments; load args.weights if it exists.

        Exits with a clear message when the weights file belongs to another configuration.
        exit_hooks: save at interpreter exit and on SIGTERM (off for in-process tests).
        """
        n = getattr(args, "keepers", 3)
        m = getattr(args, "takers", 2)
        variant = getattr(args, "state_vars", "full")
        scheme = getattr(args, "tile_widths", "paper")
        learning = bool(getattr(args, "learn", True))
        seed = getattr(args, "seed", None)
        path = getattr(args, "weights", None) or None
        try:
            config = LearnerConfig(getattr(args, "learner", "sarsa"), getattr(args, "alpha", 0.125),
                                   getattr(args, "epsilon", 0.01), getattr(args, "lam", 0.0))
            widths = tile_widths(n, m, variant, scheme)
            agent = SmdpAgent(widths, n, config, getattr(args, "tilings", DEFAULT_TILINGS),
                              getattr(args, "memory_size", DEFAULT_MEMORY), learning, seed)
        except ValueError as e:
            raise SystemExit(f"keeper: {e}") from None
        meta = {"keepers": n, "takers": m, "state_vars": variant, "tile_widths_scheme": scheme,
                "field": getattr(args, "field", None)}
        rng = np.random.default_rng(None if seed is None else seed + 7919)
        policy = cls(agent, n, m, variant, path, getattr(args, "save_every", DEFAULT_SAVE_EVERY),
                     meta, rng)
        if path and os.path.exists(path):
            try:
                load_weights(path, agent, meta)
            except WeightsError as e:
                raise SystemExit(f"keeper: {e}") from None
            print(f"keeper: loaded {path} ({agent.episodes} episodes learnt)", file=sys.stderr)
        if path and not learning and agent.coder.table.stored == 0:
            print(f"keeper: --no-learn with no usable weights in {path}: playing an "
                  f"untrained (uniformly random) policy", file=sys.stderr)
        if exit_hooks:
            policy.install_exit_hooks()
        return policy

    # -- KeeperPolicy -------------------------------------------------------------------------

    def start_episode(self, state: np.ndarray, n_actions: int) -> int:
        return self.agent.start_episode(self._state(state), n_actions)

    def step(self, reward: float, state: np.ndarray, n_actions: int) -> int:
        return self.agent.step(reward, self._state(state), n_actions)

    def end_episode(self, reward: float) -> None:
        pending = self.agent.last_action >= 0
        self.agent.end_episode(reward)
        if pending and self.agent.episodes % self.save_every == 0:
            self.save()

    def close(self) -> None:
        """Save on exit (once; later calls do nothing)."""
        if not self._closed:
            self._closed = True
            atexit.unregister(self.close)
            self.save()

    # -- helpers ------------------------------------------------------------------------------

    def _state(self, state) -> np.ndarray:
        if self.variant == "full":
            return state
        return variant_from_full(state, self.keepers, self.takers, self.variant, self.rng)

    def save(self) -> None:
        """Write the weights file now (only when learning and a file was given); never raises."""
        if not (self.agent.learning and self.weights_path):
            return
        try:
            save_weights(self.weights_path, self.agent, self.meta)
        except OSError as e:
            print(f"keeper: could not save weights to {self.weights_path}: {e}", file=sys.stderr)

    def install_exit_hooks(self) -> None:
        """Save on interpreter exit; turn SIGTERM into a clean exit if nobody else handles it."""
        atexit.register(self.close)
        try:
            if signal.getsignal(signal.SIGTERM) is signal.SIG_DFL:
                signal.signal(signal.SIGTERM, _exit_on_sigterm)
        except ValueError:              # not the main thread: the caller handles signals
            pass


def _exit_on_sigterm(signum, frame) -> None:
    raise SystemExit(128 + signum)
