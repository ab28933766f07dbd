"""The keeper decision interface: what a policy sees of the SMDP and what it answers.

A keeper calls its policy only on SMDP decision cycles, i.e. when it has the ball and its state is
computable (paper section 3; ``keeperWithBall`` in keepaway 0.6 ``KeepawayPlayer.cc``).
Actions: 0 = HoldBall for one cycle, a >= 1 = PassBall to K_{a+1} (K1 is the keeper with the
ball, teammates ordered by distance to K1).  ``reward`` is the number of cycles since the
previous decision (gamma = 1, SMDP).
"""

from __future__ import annotations

from typing import Protocol, runtime_checkable

import numpy as np

HOLD = 0
"""Action 0: hold the ball for one cycle."""


@runtime_checkable
class KeeperPolicy(Protocol):
    """A keeper's choice among HoldBall and PassK2..PassKn; learners learn inside these calls."""

    def start_episode(self, state: np.ndarray, n_actions: int) -> int:
        """First decision of an episode."""
        ...

    def step(self, reward: float, state: np.ndarray, n_actions: int) -> int:
        """A later decision; ``reward`` = cycles since the previous decision."""
        ...

    def end_episode(self, reward: float) -> None:
        """The episode ended (referee's ``training Keepaway 1``); ``reward`` = cycles since the last decision."""
        ...

    def close(self) -> None:
        """The process is exiting: save whatever must survive."""
        ...
