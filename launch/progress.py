"""Progress lines while a run goes: episodes, simulated hours, mean lengths, speed, time left."""

from __future__ import annotations

import time
from collections import deque

from coach.rules import RunBound
from launch.kwy import CYCLE_SECONDS, KwyLog


class Progress:
    """Turns a growing :class:`KwyLog` into one status line per call of :meth:`line`."""

    def __init__(self, log: KwyLog, episodes: int | None = None, sim_hours: float | None = None,
                 rate_window: float = 20.0) -> None:
        self.log = log
        self.episodes_goal = episodes
        self.bound = RunBound(episodes, sim_hours)
        self.cycles_goal = None if sim_hours is None else sim_hours * 3600.0 / CYCLE_SECONDS
        self.t0 = time.monotonic()
        self.rate_window = rate_window
        self._samples: deque[tuple[float, int, int]] = deque()

    def sample(self) -> None:
        """Record (time, cycles, episodes) for the speed estimate; call every tick."""
        now = time.monotonic()
        s = self._samples
        s.append((now, self.log.cycles, self.log.episodes))
        while len(s) > 2 and now - s[1][0] > self.rate_window:
            s.popleft()

    def rates(self) -> tuple[float, float]:
        """(cycles per second, episodes per second) over the recent window."""
        s = self._samples
        if len(s) < 2 or s[-1][0] - s[0][0] <= 0:
            return 0.0, 0.0
        dt = s[-1][0] - s[0][0]
        return (s[-1][1] - s[0][1]) / dt, (s[-1][2] - s[0][2]) / dt

    def done(self) -> bool:
        """The log holds the run's last episode (the coach's test, :class:`RunBound`)."""
        return self.bound.reached(self.log.episodes, self.log.cycles)

    def eta(self) -> float | None:
        cps, eps = self.rates()
        if self.episodes_goal is not None and eps > 0:
            return max(0.0, (self.episodes_goal - self.log.episodes) / eps)
        if self.cycles_goal is not None and cps > 0:
            return max(0.0, (self.cycles_goal - self.log.cycles) / cps)
        return None

    def line(self) -> str:
        log = self.log
        el = time.monotonic() - self.t0
        parts = [f"[{_hms(el)}] episodes {log.episodes}"]
        if self.episodes_goal is not None:
            parts[0] += f"/{self.episodes_goal}"
        parts.append(f"sim {log.sim_hours:.2f} h")
        m100, m1000 = log.mean_seconds(last=100), log.mean_seconds(last=1000)
        if m100 is not None:
            parts.append(f"mean last 100 {m100:.2f} s")
            parts.append(f"last 1000 {m1000:.2f} s")
            if log.episodes > 200:
                parts.append(f"(first 100 {log.mean_seconds(first=100):.2f} s)")
        cps, _ = self.rates()
        parts.append(f"{cps:.0f} cycles/s")
        eta = self.eta()
        if eta is not None:
            parts.append(f"ETA {_hms(eta)}")
        return "  ".join(parts)


def _hms(seconds: float) -> str:
    s = int(seconds)
    return f"{s // 3600}:{s // 60 % 60:02d}:{s % 60:02d}"
