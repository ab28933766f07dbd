"""Reading rcssserver's ``.kwy`` episode log, also while the coach is still appending to it.

The launcher never talks to the coach: everything it reports (episodes, simulated hours, mean
episode length) is read back from this file, so it shows what a user's own tools would see.
"""

from __future__ import annotations

from array import array
from pathlib import Path

CYCLE_SECONDS = 0.1
"""One simulator step is 100 ms of simulated time."""


class KwyLog:
    """The episodes of one ``.kwy`` file, read incrementally by :meth:`poll`.

    Only complete lines are consumed (the coach may be half-way through writing one); the
    file may not exist yet. Malformed data lines are counted in ``bad_lines`` and skipped.
    """

    __slots__ = ("path", "numbers", "starts", "ends", "durations", "codes", "bad_lines",
                 "header", "cycles", "_pos", "_partial")

    def __init__(self, path: str | Path) -> None:
        self.path = Path(path)
        self.numbers = array("q")
        self.starts = array("q")
        self.ends = array("q")
        self.durations = array("q")
        self.codes: list[str] = []
        self.bad_lines = 0
        self.header: dict[str, str] = {}
        self.cycles = 0
        """Sum of the durations: simulated cycles spent in finished episodes."""
        self._pos = 0
        self._partial = b""

    def poll(self) -> int:
        """Read what was appended since the last call; return the number of new episodes."""
        try:
            with open(self.path, "rb") as f:
                f.seek(self._pos)
                data = f.read()
        except OSError:
            return 0
        if not data:
            return 0
        self._pos += len(data)
        data = self._partial + data
        lines = data.split(b"\n")
        self._partial = lines.pop()
        before = len(self.durations)
        for line in lines:
            self._line(line)
        return len(self.durations) - before

    def _line(self, raw: bytes) -> None:
        line = raw.decode("latin-1").strip()
        if not line:
            return
        if line.startswith("#"):
            key, sep, value = line[1:].partition(":")
            if sep and key.strip() in ("Keepers", "Takers", "Region"):
                self.header[key.strip()] = value.strip()
            return
        f = line.split()
        try:
            num, start, end, dur = int(f[0]), int(f[1]), int(f[2]), int(f[3])
            code = f[4]
        except (IndexError, ValueError):
            self.bad_lines += 1
            return
        self.numbers.append(num)
        self.starts.append(start)
        self.ends.append(end)
        self.durations.append(dur)
        self.codes.append(code)
        self.cycles += dur

    @property
    def episodes(self) -> int:
        return len(self.durations)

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
    """The whole file at once."""
    log = KwyLog(path)
    log.poll()
    return log
