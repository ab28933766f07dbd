"""How much a player trusts what it saw some cycles ago.

Paper (section 5.3.1): confidence 1.0 when seen, x0.99 per unseen cycle, unreliable below 0.5.
Original code (keepaway 0.6 ``Objects.cc``, ``PlayerSettings.cc``): 1 - age/100, players usable from
0.88, ball from 0.90. The paper's rule is the default; ``--confidence code`` selects the code's.
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class ConfidenceRule:
    name: str
    decay: float | None      # multiplicative decay per cycle (paper) or None (linear)
    player_thr: float
    ball_thr: float

    def value(self, age: float) -> float:
        """Confidence of an object last seen ``age`` cycles ago."""
        if age < 0:
            return 0.0
        if self.decay is not None:
            return self.decay ** age
        return max(0.0, 1.0 - age / 100.0)

    def max_age(self, thr: float) -> float:
        """Largest age at which the confidence is still at least ``thr`` (precomputed per cycle)."""
        age = 0
        while self.value(age + 1) >= thr and age < 10_000:
            age += 1
        return age


RULES = {
    "paper": ConfidenceRule("paper", 0.99, 0.5, 0.5),
    "code": ConfidenceRule("code", None, 0.88, 0.90),
}
