"""What the launcher reports from rcssserver's ``.kwy`` episode log, also while the coach is
still appending to it.

The launcher never talks to the coach: everything it reports (episodes, simulated hours, mean
episode length) is read back from this file, so it shows what a user's own tools would see.
The file is parsed by :class:`coach.rules.KwyReader`, next to the rules and the writer of the
format (the coach and the server's built-in referee write it; launch, above them, only reads).
"""

from __future__ import annotations

from pathlib import Path

from coach.rules import CYCLE_SECONDS, KwyReader

__all__ = ["CYCLE_SECONDS", "KwyLog", "read_kwy"]


class KwyLog(KwyReader):
    """The episodes of one ``.kwy`` file (read incrementally by :meth:`poll`), with the
    figures the launcher prints and plots."""

    __slots__ = ()

    @property
    def sim_hours(self) -> float:
        return self.cycles * CYCLE_SECONDS / 3600.0

    def mean_seconds(self, last: int | None = None, first: int | None = None) -> float | None:
        """Mean episode length in simulated seconds over the last (or first) N episodes."""
        d = self.durations
        if not d:
            return None
        if last is not None:
            d = d[-last:]
        elif first is not None:
            d = d[:first]
        return sum(d) / len(d) * CYCLE_SECONDS


def read_kwy(path: str | Path) -> KwyLog:
    """The whole file as it is now (a line still being written is left out)."""
    log = KwyLog(path)
    log.poll()
    return log
