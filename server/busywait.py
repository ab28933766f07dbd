"""When the synchronous server busy-waits for a cycle's last ``(done)``, and for how long.

Why: between a cycle's ``(think)`` and its last ``(done)`` the server has nothing to do.  If it
sleeps in the event loop, its core halts, and the next cycle starts on a core that wakes up
slowly and with cold caches: against clients that answer within tens of microseconds (one
light client process on a spare core, the server benchmark) the server then runs 5-10 % slower
than if it had polled the clients' sockets for those microseconds.  Against clients that need
the CPU themselves (the launcher's 3v2 stack: seven processes on two cores, answers after
~0.4 ms) polling only takes CPU from them, so the server polls only while recent answers came
fast: the mean wait of recent cycles must be under half the budget.  A single-core machine
never polls.
"""

from __future__ import annotations

import math
import os

BUDGET_US = 200.0
"""Default longest busy wait per cycle, in microseconds (``python -m server --busy-wait-us``)."""


def valid_budget(us: float) -> bool:
    """A usable ``--busy-wait-us``: a finite number of microseconds >= 0."""
    return 0.0 <= us < math.inf


_GAIN = 1.0 / 16.0  # weight of the newest cycle in the running mean of waits


class BusyWait:
    """The policy: ``wanted()`` before a wait, ``record(seconds)`` once it is over.

    ``budget`` is the longest busy wait in seconds (0: never).  The running mean of waits
    starts at the budget, so the server first sleeps and measures; it polls once the mean has
    fallen under ``budget / 2``, and stops when answers get slow again.  A wait counts as at
    most the budget: one long pause (a client stopped in a debugger, the machine busy for a
    moment) would otherwise switch polling off for dozens of fast cycles."""

    def __init__(self, budget_us: float = BUDGET_US, cores: int | None = None) -> None:
        if not valid_budget(budget_us):
            raise ValueError("busy-wait budget must be a finite number of microseconds >= 0")
        cores = cores if cores is not None else (os.cpu_count() or 1)
        self.budget = budget_us * 1e-6 if cores > 1 else 0.0
        self.mean = self.budget
        self.cycles = 0
        """Cycles whose last (done) was read by a busy wait (for tests and diagnostics)."""

    def wanted(self) -> bool:
        return self.mean < 0.5 * self.budget

    def record(self, wait: float) -> None:
        self.mean += ((wait if wait < self.budget else self.budget) - self.mean) * _GAIN
