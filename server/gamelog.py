"""Game logs: the ``.rcg`` (text ULG4/5/6) that rcssmonitor and soccerwindow2 replay, and the
``.rcl`` text log, as rcssserver 19 writes them (``src/logger.cpp``).

Both are plain buffered files (no per-cycle flush or fsync).  ``close(world)`` completes and
renames them; the server calls it on a clean exit and from its SIGTERM/SIGINT handler, so a
log is complete after either.  How ``server`` uses it:

* ``logs = Logs(world)`` at start-up (honours game_logging / text_logging and the
  ``*_log_dir``, ``*_log_fixed``, ``*_log_fixed_name``, ``*_log_dated`` parameters);
* ``logs.record(world)`` once per step, after the referees have run;
* ``logs.text(world, line)`` for each received command / referee message (``.rcl``), with
  helpers ``recv_player``, ``recv_coach``, ``referee``;
* ``logs.close(world)`` at shutdown.
"""

from __future__ import annotations

import gzip
import io
import os
import time as _time
from typing import TYPE_CHECKING, TextIO

from protocol.params import MONITOR_VERSION
from protocol.monitor import BoardMessage
from server.monitor import show, team_fields

if TYPE_CHECKING:  # pragma: no cover
    from server.world import Player, World

_ULG_MONITOR_LAYOUT = {4: 3, 5: 4, 6: 5}
"""Game log version -> monitor player layout (ULG4 = v3, ULG5 = v4, ULG6 = v5)."""


def result_name(world: "World") -> str:
    """``LEFT_LSCORE-vs-RIGHT_RSCORE`` (``null`` for a missing team), rcssserver's log name."""
    return (f"{world.team_l or 'null'}_{world.score_l}-vs-"
            f"{world.team_r or 'null'}_{world.score_r}")


def rename_to_result(path: str, ext: str, world: "World", dated: bool, date_format: str,
                     started: _time.struct_time) -> str:
    """Rename a finished ``incomplete`` log to ``[DATE]LEFT_L-vs-RIGHT_R<ext>`` in the same
    directory, as rcssserver does at shutdown; return the new path (the old one on failure)."""
    prefix = _time.strftime(date_format, started) if dated else ""
    final = os.path.join(os.path.dirname(path), prefix + result_name(world) + ext)
    try:
        os.replace(path, final)
    except OSError:
        return path
    return final


class _NamedLog:
    """A log file written as ``incomplete.EXT`` (or the fixed name) and renamed at close."""

    def __init__(self, directory: str, ext: str, fixed: bool, fixed_name: str, dated: bool,
                 date_format: str, compress: bool) -> None:
        os.makedirs(directory or ".", exist_ok=True)
        self.dir = directory or "."
        self.ext = ext + (".gz" if compress else "")
        self.fixed = fixed
        self.dated = dated
        self.date_format = date_format
        self.started = _time.localtime()
        base = fixed_name if fixed else "incomplete"
        self.path = os.path.join(self.dir, base + self.ext)
        raw = gzip.open(self.path, "wt", encoding="latin-1") if compress else \
            open(self.path, "w", encoding="latin-1", newline="\n", buffering=1 << 16)
        self.f: TextIO = raw  # type: ignore[assignment]

    def finish(self, world: "World") -> str:
        """Close and, unless fixed, rename to the result name; return the final path."""
        if not self.f.closed:
            self.f.close()
        if not self.fixed:
            self.path = rename_to_result(self.path, self.ext, world, self.dated,
                                         self.date_format, self.started)
        return self.path


class GameLog:
    """The ``.rcg`` writer: header and parameters, then playmode/team changes and one show per
    logged cycle (every cycle except before_kick_off; the first time_over cycle once)."""

    def __init__(self, world: "World", f: TextIO, version: int = 6) -> None:
        if version not in _ULG_MONITOR_LAYOUT:
            version = 6  # binary (1-3) and JSON (-1) logs are not implemented
        self.f = f
        self.layout = _ULG_MONITOR_LAYOUT[version]
        self._mode: str | None = None
        self._team: str | None = None
        self._last_time = -1
        self._last_stoppage = -1
        self._time_over_logged = False
        w = f.write
        w(f"ULG{version}\n")
        w(world.sp.format(MONITOR_VERSION, nul=False).decode("latin-1") + "\n")
        w(world.pp.format(MONITOR_VERSION, nul=False).decode("latin-1") + "\n")
        for t in world.types:
            w(t.format(MONITOR_VERSION, nul=False).decode("latin-1") + "\n")

    def record(self, world: "World") -> None:
        """Log the current cycle (call once per step, after the referees)."""
        mode = world.play_mode
        if mode == "before_kick_off":
            return
        if mode == "time_over":
            if self._time_over_logged:
                return
            self._time_over_logged = True
        if world.time == self._last_time and world.stoppage == self._last_stoppage:
            return
        self._last_time, self._last_stoppage = world.time, world.stoppage
        w = self.f.write
        t = world.time
        if mode != self._mode:
            self._mode = mode
            w(f"(playmode {t} {mode})\n")
        team = team_fields(world)
        if team != self._team:
            self._team = team
            w(_team_line(t, team))
        w(show(world, log=True).format(self.layout, nul=False).decode("latin-1") + "\n")

    def message(self, world: "World", text: str) -> None:
        """A message-board line (record_messages, or the result at shutdown)."""
        self.f.write(BoardMessage(world.time, 1, text).format(nul=False).decode("latin-1") + "\n")

    def finish(self, world: "World", started: _time.struct_time) -> None:
        stamp = _time.strftime("%Y%m%d%H%M", started)
        self.message(world, f"(result {stamp} {result_name(world)})")
        self.f.write(_team_line(world.time, team_fields(world)))


def _team_line(time: int, fields: str) -> str:
    """A game log's ``(team TIME L R SCORE_L SCORE_R)`` line, as rcssserver writes it."""
    return f"(team {time} {fields})\n"


class Logs:
    """The server's game and text logs together, opened as the parameters ask (either may be
    off)."""

    def __init__(self, world: "World") -> None:
        sp = world.sp
        self._rcg_file: _NamedLog | None = None
        self._rcl_file: _NamedLog | None = None
        self.rcg: GameLog | None = None
        self.rcl: TextIO | None = None
        if sp.game_logging:
            self._rcg_file = _NamedLog(sp.game_log_dir, ".rcg", sp.game_log_fixed,
                                       sp.game_log_fixed_name, sp.game_log_dated,
                                       sp.log_date_format, sp.game_log_compression > 0)
            self.rcg = GameLog(world, self._rcg_file.f, sp.game_log_version)
        if sp.text_logging:
            self._rcl_file = _NamedLog(sp.text_log_dir, ".rcl", sp.text_log_fixed,
                                       sp.text_log_fixed_name, sp.text_log_dated,
                                       sp.log_date_format, sp.text_log_compression > 0)
            self.rcl = self._rcl_file.f
        self.paths: list[str] = [lf.path for lf in (self._rcg_file, self._rcl_file) if lf]

    def record(self, world: "World") -> None:
        if self.rcg is not None:
            self.rcg.record(world)

    def text(self, world: "World", line: str) -> None:
        """One ``.rcl`` line ``TIME,STOPPAGE<TAB>LINE``."""
        if self.rcl is not None:
            self.rcl.write(f"{world.time},{world.stoppage}\t{line}\n")

    def recv_player(self, world: "World", p: "Player", msg: str) -> None:
        self.text(world, f"Recv {p.team}_{p.unum}: {msg}")

    def recv_coach(self, world: "World", msg: str, team: str | None = None) -> None:
        """A trainer command (``team`` None) or an online coach's (``team`` its name)."""
        self.text(world, f"Recv {team}_Coach: {msg}" if team else f"Recv Coach: {msg}")

    def referee(self, world: "World", msg: str) -> None:
        self.text(world, f"(referee {msg})")

    def close(self, world: "World") -> list[str]:
        """Complete, close and rename both logs; safe to call twice.  Returns final paths."""
        out = []
        if self.rcg is not None and self._rcg_file is not None and not self._rcg_file.f.closed:
            self.rcg.finish(world, self._rcg_file.started)
        for lf in (self._rcg_file, self._rcl_file):
            if lf is not None:
                out.append(lf.finish(world))
        self.paths = out
        return out


def read_rcg(data: str | io.TextIOBase) -> list[tuple[str, str]]:
    """Split an ``.rcg`` text into (kind, line) pairs: header, server_param, show, ...; the
    minimal reader the tests and tools use."""
    text = data if isinstance(data, str) else data.read()
    out = []
    for line in text.splitlines():
        if line.startswith("ULG"):
            out.append(("header", line))
        elif line.startswith("("):
            out.append((line[1:].split(" ", 1)[0], line))
    return out
