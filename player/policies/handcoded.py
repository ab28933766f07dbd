"""The paper's Hand-coded keeper policy (Figure 13).

If no taker is within ``threshold`` of K1 (dist(K1,T1) > threshold) hold; else score each
teammate V_i = min ang(Ki,K1,T) + alpha * min dist(Ki,T) and pass to the best one if its score
exceeds beta, otherwise hold.  Tuned: alpha 4, beta 90; untuned: alpha 3, beta 50; the paper's
threshold is 4 m (the original code's 5 m is ``--hand-threshold 5``).  Ties go to Hold / to the
lower index, as in the code.
"""

from __future__ import annotations

import numpy as np

from player.policies.base import HOLD

TUNED = (4.0, 90.0)
UNTUNED = (3.0, 50.0)


class HandCodedPolicy:
    def __init__(self, n_keepers: int, n_takers: int, alpha: float = TUNED[0],
                 beta: float = TUNED[1], threshold: float = 4.0) -> None:
        n, m = n_keepers, n_takers
        self.i_k1t1 = n                       # dist(K1,T1) in the full state vector
        self.i_dist = 2 * n + 2 * m - 1       # min dist(Ki,T), i = 2..n
        self.i_ang = 3 * n + 2 * m - 2        # min ang(Ki,K1,T), i = 2..n
        self.n = n
        self.alpha, self.beta, self.threshold = alpha, beta, threshold

    def choose(self, state: np.ndarray) -> int:
        if state[self.i_k1t1] > self.threshold:
            return HOLD
        best, best_v = HOLD, self.beta
        for i in range(self.n - 1):
            v = state[self.i_ang + i] + self.alpha * state[self.i_dist + i]
            if v > best_v:
                best, best_v = i + 1, v
        return best

    def start_episode(self, state: np.ndarray, n_actions: int) -> int:
        return self.choose(state)

    def step(self, reward: float, state: np.ndarray, n_actions: int) -> int:
        return self.choose(state)

    def end_episode(self, reward: float) -> None:
        pass

    def close(self) -> None:
        pass
