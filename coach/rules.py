"""The keepaway rules, in one place, for the coach process and the server's built-in referee.

Everything here follows rcssserver's ``KeepawayRef`` (19: src/referee.cpp; 9.4.5:
src/referee.cc) and its ``.kwy`` logger: the region centred on (0, 0), the randomised start
layout, the two end conditions and the log format (written by :class:`KwyWriter`, read by
:class:`KwyReader`).  The two referees differ only in the possession test and what a reset
restores; :data:`KEEPAWAY_RULES` holds both, by rules profile (docs/rules-2005.md).  No I/O
but the log, no networking: callers feed positions in.
"""

from __future__ import annotations

import os
import random
from array import array
from dataclasses import dataclass
from pathlib import Path
from typing import Iterable

from protocol.params import ServerParam

RESET_MESSAGE = "training Keepaway 1"
"""Referee audio sent to every player at each episode reset (not at the first one)."""


@dataclass(frozen=True, slots=True)
class KeepawayRules:
    """What one rcssserver version's ``KeepawayRef`` decides: after how many counted taker
    cycles the ball is taken, the possession radius (player centre to ball centre: the
    ``kickable_area`` or only the ``kickable_margin`` server parameter), and whether a reset
    restores every player's stamina, effort and recovery."""

    turnover_time: int
    possession: str
    """``"kickable_area"`` (player_size + ball_size + kickable_margin) or ``"kickable_margin"``."""
    recover_at_reset: bool

    def possession_radius(self, sp: ServerParam) -> float:
        """The radius for the server parameters ``sp`` (1.085 m / 0.7 m by default)."""
        return sp.kickable_area if self.possession == "kickable_area" else sp.kickable_margin


RULES_19 = KeepawayRules(turnover_time=4, possession="kickable_area", recover_at_reset=True)
"""rcssserver 19 (src/referee.cpp): ``TURNOVER_TIME = 4``, ``distance² < kickable_area²``,
``resetField`` ends with ``recoveryPlayers``."""

RULES_2005 = KeepawayRules(turnover_time=5, possession="kickable_margin", recover_at_reset=False)
"""rcssserver 9.4.5 (src/referee.cc): ``TURNOVER_TIME = 5``, ``distance < kickable_margin``, no
recovery at the reset (changed in 10.0.4, NEWS: defect #1222134)."""

DEFAULT_PROFILE = "rcssserver19"
KEEPAWAY_RULES = {"rcssserver19": RULES_19, "2005": RULES_2005}
"""The keepaway referee of each rules profile (``--rules`` of the server, coach and launcher)."""
PROFILES = tuple(KEEPAWAY_RULES)

PARTS_2005 = ("referee", "dash", "defaults", "ballstuck", "noise")
"""The 2005 profile's differences from rcssserver 19, each selectable alone to measure it:
``--rules 2005:referee`` (9.4.5's keepaway referee: possession and turnover), ``dash``
(negative dashes), ``defaults`` (9.4.5's parameter values and stamina model: no capacity, so no
recovery at the reset either), ``ballstuck`` (no ball-stuck referee), ``noise`` (square noise);
several as ``2005:dash,noise``.  ``2005`` is all of them (server.rules holds what each sets)."""


def rules_parts(name: str) -> frozenset[str]:
    """The 2005 parts a rules name selects: none for rcssserver19, all for 2005, the listed
    ones for ``2005:PART,...``; ValueError for anything else."""
    if name == DEFAULT_PROFILE:
        return frozenset()
    base, sep, tail = name.partition(":")
    parts = frozenset(tail.split(",")) if sep else frozenset(PARTS_2005)
    if base != "2005" or not parts <= set(PARTS_2005):
        raise ValueError(f"unknown rules {name!r}: rcssserver19, 2005 or "
                         f"2005:{','.join(PARTS_2005)} (any of them)")
    return parts


def rules_name(name: str) -> str:
    """``name`` if it names rules (argparse's ``type`` for ``--rules``)."""
    rules_parts(name)
    return name


def keepaway_rules(name: str) -> KeepawayRules:
    """The keepaway referee of a rules name: 9.4.5's possession test and turnover time with the
    ``referee`` part; no recovery at the reset with the ``defaults`` part, which takes away
    rcssserver 19's stamina capacity (only the reset refills it: without it, a game under 19's
    values would run its players out of stamina)."""
    parts = rules_parts(name)
    base = RULES_2005 if "referee" in parts else RULES_19
    recover = "defaults" not in parts
    if recover == base.recover_at_reset:
        return base
    return KeepawayRules(base.turnover_time, base.possession, recover)

TURNOVER_TIME = RULES_19.turnover_time
"""rcssserver 19's count of taker cycles after which the episode ends ``t``."""

KICKABLE_AREA = RULES_19.possession_radius(ServerParam())
"""rcssserver 19's possession radius with the default parameters (``kickable_area``, 1.085 m)."""

CYCLE_SECONDS = 0.1
"""One simulator step is 100 ms of simulated time."""

OUT = "o"
TAKEN = "t"

Point = tuple[float, float]


@dataclass(frozen=True, slots=True)
class Region:
    """The keepaway rectangle: ``length`` along x, ``width`` along y, centred on the origin."""

    length: float = 20.0
    width: float = 20.0

    def contains(self, x: float, y: float) -> bool:
        """Strictly inside, as ``KeepawayRef::ballInKeepawayArea``."""
        return abs(x) < self.length * 0.5 and abs(y) < self.width * 0.5

    @property
    def ball_start(self) -> Point:
        """The ball's start spot, 4 m in from the top-left (-x, -y) corner."""
        return (-self.length * 0.5 + 4.0, -self.width * 0.5 + 4.0)


@dataclass(frozen=True, slots=True)
class Layout:
    """One episode's start positions: keepers and takers in uniform-number order, and the ball."""

    keepers: list[Point]
    takers: list[Point]
    ball: Point


def start_layout(rng: random.Random, keepers: int, takers: int, region: Region,
                 slots: int | None = None) -> Layout:
    """Draw a start layout as ``KeepawayRef::resetField`` does.

    ``keepers``/``takers`` are the enabled players to place (in uniform-number order);
    ``slots`` is the keeper count the rotation runs over (the count taken at the first
    play_on; defaults to ``keepers``).  Keepers take the corners (-,-), (+,-), (+,+) starting
    at a random slot, extra keepers go near the centre; takers all go to the (-,+) corner.
    """
    n = slots if slots else keepers
    hl, hw = region.length * 0.5, region.width * 0.5
    k = rng.randrange(n) if n > 0 else 0
    kp: list[Point] = []
    for _ in range(keepers):
        if k == 0:
            p = (-hl + rng.uniform(0, 3), -hw + rng.uniform(0, 3))
        elif k == 1:
            p = (hl - rng.uniform(0, 3), -hw + rng.uniform(0, 3))
        elif k == 2:
            p = (hl - rng.uniform(0, 3), hw - rng.uniform(0, 3))
        else:
            p = (rng.uniform(-1, 1), rng.uniform(-1, 1))
        kp.append(p)
        k = (k + 1) % n
    tp = [(-hl + rng.uniform(0, 3), hw - rng.uniform(0, 3)) for _ in range(takers)]
    return Layout(kp, tp, region.ball_start)


@dataclass(frozen=True, slots=True)
class RunBound:
    """Where a bounded run ends: at the episode that brings the log to ``episodes`` episodes, or
    the one whose end brings the logged episodes' cycles to ``sim_hours`` (whichever comes
    first).  The coach ends the game there and the launcher reads the same test off the
    ``.kwy``, so the end is decided in simulated time, never by when a process is stopped."""

    episodes: int | None = None
    sim_hours: float | None = None

    def reached(self, episodes: int, cycles: int) -> bool:
        """True once ``episodes`` finished episodes of ``cycles`` cycles in all meet the bound."""
        if self.episodes is not None and episodes >= self.episodes:
            return True
        return self.sim_hours is not None and cycles * CYCLE_SECONDS >= self.sim_hours * 3600.0


class EpisodeJudge:
    """The end-of-episode test, run once per play_on cycle after movement.

    Holds the take counter: +1 in every cycle in which some taker is within ``radius`` of the
    ball, back to 0 in a cycle in which only keepers are; cycles in which nobody is near leave
    it as it is (so the ``turnover_time`` counted cycles need not be consecutive).
    """

    __slots__ = ("region", "_ka2", "turnover_time", "take_count")

    def __init__(self, region: Region, radius: float = KICKABLE_AREA,
                 turnover_time: int = TURNOVER_TIME) -> None:
        self.region = region
        self._ka2 = radius * radius
        self.turnover_time = turnover_time
        self.take_count = 0

    @classmethod
    def of(cls, region: Region, rules: KeepawayRules, sp: ServerParam) -> "EpisodeJudge":
        """The judge of a rules profile's referee with the server parameters ``sp``."""
        return cls(region, rules.possession_radius(sp), rules.turnover_time)

    def reset(self) -> None:
        self.take_count = 0

    def judge(self, ball: Point, keepers: Iterable[Point], takers: Iterable[Point]) -> str | None:
        """Return ``"o"`` or ``"t"`` if the episode has just ended, else ``None``.

        The region test comes first; the counter test uses the count of earlier cycles, so
        ``t`` fires at the analysis after the ``turnover_time``-th counted cycle.
        """
        bx, by = ball
        if not self.region.contains(bx, by):
            return OUT
        if self.take_count >= self.turnover_time:
            return TAKEN
        ka2 = self._ka2
        for x, y in takers:
            if (x - bx) ** 2 + (y - by) ** 2 < ka2:
                self.take_count += 1
                return None
        for x, y in keepers:
            if (x - bx) ** 2 + (y - by) ** 2 < ka2:
                self.take_count = 0
                return None
        return None


def kwy_header(keepers: int, takers: int, region: Region) -> str:
    """The ``.kwy`` header exactly as ``KeepawayRef::logHeader`` writes it."""
    return (f"# Keepers: {keepers}\n"
            f"# Takers:  {takers}\n"
            f"# Region:  {region.length:g} x {region.width:g}\n"
            "#\n"
            "# Description of Fields:\n"
            "# 1) Episode number\n"
            "# 2) Start time in simulator steps (100ms)\n"
            "# 3) End time in simulator steps (100ms)\n"
            "# 4) Duration in simulator steps (100ms)\n"
            "# 5) (o)ut of bounds / (t)aken away\n"
            "#\n")


def kwy_line(episode: int, start: int, end: int, code: str) -> str:
    """One finished episode: number, start, end, duration, end code; tab-separated."""
    return f"{episode}\t{start}\t{end}\t{end - start}\t{code}\n"


class KwyReader:
    """The episodes of one ``.kwy`` file, read incrementally by :meth:`poll`: the one parser of
    the format, for the coach continuing its numbering and for the launcher's progress, curves
    and plots (launch.kwy), so every reader sees the same episodes.

    While the file grows only complete lines are consumed (the writer may be half-way through
    one); the file may not exist yet.  Malformed data lines are counted in ``bad_lines`` and
    skipped.  ``header`` holds the ``Keepers``, ``Takers`` and ``Region`` header fields.
    """

    __slots__ = ("path", "numbers", "starts", "ends", "durations", "codes", "bad_lines",
                 "header", "cycles", "_pos", "_partial")

    def __init__(self, path: str | os.PathLike) -> None:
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

    @property
    def episodes(self) -> int:
        return len(self.durations)

    @property
    def cut_line(self) -> bool:
        """The file read so far ends inside a line (its writer is busy, or crashed there)."""
        return bool(self._partial)

    def poll(self, final: bool = False) -> int:
        """Read what was appended since the last call; return the number of new episodes.

        ``final``: nobody writes the file any more, so a last line without its newline (a
        writer stopped in the middle of it) is read as well.
        """
        try:
            with open(self.path, "rb") as f:
                f.seek(self._pos)
                data = f.read()
        except OSError:
            data = b""
        lines: list[bytes] = []
        if data:
            self._pos += len(data)
            lines = (self._partial + data).split(b"\n")
            self._partial = lines.pop()
        if final and self._partial:
            lines.append(self._partial)
            self._partial = b""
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
        if len(f) == 5:
            try:
                num, start, end, dur = int(f[0]), int(f[1]), int(f[2]), int(f[3])
            except ValueError:
                pass
            else:
                self.numbers.append(num)
                self.starts.append(start)
                self.ends.append(end)
                self.durations.append(dur)
                self.codes.append(f[4])
                self.cycles += dur
                return
        self.bad_lines += 1


class KwyWriter:
    """A ``.kwy`` writer, flushed after every line.

    ``append=True`` (the coach) keeps an existing file and continues its episode numbering,
    so a restarted coach loses nothing; ``append=False`` (the server) starts a new file.
    The header is written by :meth:`header`, once, and only into an empty file.
    """

    def __init__(self, path: str | os.PathLike, append: bool = True) -> None:
        self.path = os.fspath(path)
        self.next_episode = 1
        self.episodes = 0
        """Episodes in the file (those of an earlier writer included), as KwyReader counts them."""
        self.cycles = 0
        """Their summed durations, as KwyReader.cycles."""
        self._has_header = False
        cut = False
        if append:
            old = KwyReader(self.path)
            old.poll()
            cut = old.cut_line
            old.poll(final=True)
            if old.episodes:
                self.next_episode = old.numbers[-1] + 1
            self.episodes, self.cycles = old.episodes, old.cycles
            self._has_header = bool(old.header)
        self._f = open(self.path, "a" if append else "w", encoding="ascii", newline="\n")
        if cut:
            self._f.write("\n")  # a line cut off by a crash stays on its own line

    def header(self, keepers: int, takers: int, region: Region) -> None:
        if not self._has_header:
            self._f.write(kwy_header(keepers, takers, region))
            self._f.flush()
            self._has_header = True

    def episode(self, start: int, end: int, code: str) -> int:
        """Log one finished episode with the next number; return that number."""
        n = self.next_episode
        self._f.write(kwy_line(n, start, end, code))
        self._f.flush()
        self.next_episode = n + 1
        self.episodes += 1
        self.cycles += end - start
        return n

    def close(self) -> None:
        if not self._f.closed:
            self._f.close()

