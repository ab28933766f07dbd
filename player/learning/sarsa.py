"""Episodic SMDP Sarsa(lambda) and Q-learning over tile-coded features (paper Figure 8).

RLstartEpisode / RLstep / RLendEpisode are start_episode / step / end_episode. Rewards are the
simulator cycles since the previous decision (gamma = 1, no discounting). Traces are replacing
and decay only on SMDP steps (lambda = 1 on the cycles between them). As in the original code,
alpha is a step in Q units shared among the active tiles: each weight moves by
alpha / (tiles per action) * delta * e, so a full update moves Q by about alpha * delta.

Q-learning (paper section 5.3.5) differs only in the target: max_a Q(s', a) instead of Q(s', a');
with lambda > 0 its traces are cut after an exploratory action (Watkins's Q(lambda)).
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np

from player.learning.tiles import DEFAULT_MEMORY, DEFAULT_TILINGS, CollisionTable, TileCoder

LEARNERS = ("sarsa", "qlearning")


@dataclass(frozen=True)
class LearnerConfig:
    """Learning parameters; the defaults are the paper's (section 4.3.4)."""
    learner: str = "sarsa"
    alpha: float = 0.125
    epsilon: float = 0.01
    lam: float = 0.0
    min_trace: float = 0.01
    initial_weight: float = 0.0

    def __post_init__(self):
        if self.learner not in LEARNERS:
            raise ValueError(f"unknown learner {self.learner!r}; choose sarsa or qlearning")
        if not (self.alpha > 0 and 0 <= self.epsilon <= 1 and 0 <= self.lam <= 1):
            raise ValueError(f"need alpha > 0, 0 <= epsilon <= 1, 0 <= lambda <= 1: {self}")

    def as_dict(self) -> dict:
        return asdict(self)


class SmdpAgent:
    """One keeper's learner: weights, tile coder with its collision table, sparse traces."""

    def __init__(self, widths, n_actions: int, config: LearnerConfig = LearnerConfig(),
                 tilings: int = DEFAULT_TILINGS, memory_size: int = DEFAULT_MEMORY,
                 learning: bool = True, seed: int | None = None):
        self.config = config
        self.learning = learning
        self.n_actions = n_actions
        self.coder = TileCoder(widths, n_actions, tilings, CollisionTable(memory_size))
        self.weights = np.full(memory_size, config.initial_weight, dtype=np.float64)
        self.rng = np.random.default_rng(seed)
        self.episodes = 0
        self._step_size = config.alpha / self.coder.tiles_per_action
        self._ones = np.ones(self.coder.tiles_per_action)
        self._ones_vars = np.ones(self.coder.n_vars)
        # Column band a of a tile block belongs to action a: summing a row over this gives Q.
        self._band_sum = np.kron(np.eye(n_actions), np.ones((tilings, 1)))
        self._empty_idx = np.zeros(0, dtype=np.int64)
        self._trace_idx = self._empty_idx
        self._trace_val = np.zeros(0)
        # scratch flags over the memory, to drop traces of the available actions' tiles (lambda > 0)
        self._mark = np.zeros(memory_size, dtype=bool) if config.lam > 0 else None
        self.last_action = -1
        self._q_last = 0.0

    # -- the three routines of Figure 8 -------------------------------------------------------

    def start_episode(self, state, n_actions: int | None = None) -> int:
        """RLstartEpisode: clear traces, choose the first option, mark its tiles."""
        self.episodes += 1
        block = self.coder.tiles(state)
        q = self._q(block, n_actions)
        a = self._select(q)
        self._q_last = float(q[a])
        self.last_action = a
        self._trace_idx = self._band(block, a)
        self._trace_val = self._ones
        return a

    def step(self, reward: float, state, n_actions: int | None = None) -> int:
        """RLstep: TD update for the option just ended, choose and mark the next one."""
        if self.last_action < 0:                 # no option pending: this is a first decision
            return self.start_episode(state, n_actions)
        delta = reward - self._q_last
        block = self.coder.tiles(state)
        q = self._q(block, n_actions)
        a = self._select(q)
        self.last_action = a
        if not self.learning:
            self._q_last = float(q[a])
            return a
        greedy = float(q.max())
        delta += float(q[a]) if self.config.learner == "sarsa" else greedy
        self._update(delta)
        chosen = self._band(block, a)
        self._q_last = float(self.weights.take(chosen).sum())
        cut = self.config.learner == "qlearning" and float(q[a]) < greedy
        self._replace_traces(block, len(q), chosen, cut)
        return a

    def end_episode(self, reward: float) -> None:
        """RLendEpisode: final update (the terminal state's value is 0); no option pending after."""
        if self.learning and self.last_action >= 0:
            self._update(reward - self._q_last)
        self.last_action = -1
        self._trace_idx = self._empty_idx
        self._trace_val = np.zeros(0)

    # -- pieces -------------------------------------------------------------------------------

    def q_values(self, state, n_actions: int | None = None) -> np.ndarray:
        """Q(s, a) for the available actions (no learning, no exploration)."""
        return self._q(self.coder.tiles(state), n_actions)

    def _q(self, block: np.ndarray, n_actions: int | None) -> np.ndarray:
        q = np.dot(np.dot(self._ones_vars, self.weights.take(block)), self._band_sum)
        return q if n_actions is None or n_actions >= len(q) else q[:max(n_actions, 1)]

    def _band(self, block: np.ndarray, a: int) -> np.ndarray:
        """F_a: the active tiles of action a, flat."""
        t = self.coder.tilings
        return block[:, a * t:(a + 1) * t].ravel()

    def _select(self, q: np.ndarray) -> int:
        """Epsilon-greedy (exploring only while learning); ties broken uniformly at random."""
        rng = self.rng
        if self.learning and self.config.epsilon > 0 and rng.random() < self.config.epsilon:
            return int(rng.integers(len(q)))
        qs = q.tolist()
        best = max(qs)
        ties = [i for i, x in enumerate(qs) if x == best]
        return ties[0] if len(ties) == 1 else ties[int(rng.integers(len(ties)))]

    def _update(self, delta: float) -> None:
        """theta += alpha/|F| * delta * e over the nonzero traces only.

        np.add.at, not `w[idx] += ...`: once the memory overflows, tiles share slots and a shared
        slot must move once per tile, as the original's loop moves it (it is also the faster).
        """
        np.add.at(self.weights, self._trace_idx, (self._step_size * delta) * self._trace_val)

    def _replace_traces(self, block: np.ndarray, n_available: int, chosen: np.ndarray,
                        cut: bool) -> None:
        """e <- lambda e (dropping traces under the minimum); clear the available actions'
        tiles; set the chosen action's tiles to 1 (replacing traces)."""
        lam = self.config.lam
        if lam == 0.0 or cut or self._trace_idx.size == 0:
            self._trace_idx = chosen
            self._trace_val = self._ones
            return
        val = self._trace_val * lam
        available = block[:, :n_available * self.coder.tilings]
        mark = self._mark
        mark[available] = True
        keep = (val >= self.config.min_trace) & ~mark[self._trace_idx]
        mark[available] = False
        self._trace_idx = np.concatenate((self._trace_idx[keep], chosen))
        self._trace_val = np.concatenate((val[keep], self._ones))

    def representation(self) -> dict:
        """What the weights mean: loading weights into a different representation is refused."""
        c = self.coder
        return {"n_vars": c.n_vars, "n_actions": c.n_actions, "tilings": c.tilings,
                "tile_widths": [float(w) for w in c.widths], "memory_size": c.table.size,
                "hashing": "tiles2-unh-safe"}
