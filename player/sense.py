"""Fast readers for the per-cycle server messages (see, sense_body): only what the player uses.

These two arrive every cycle, so each is read with one regular-expression scan instead of a
general S-expression parse, and only the fields the world model reads are converted: the flags
(name, distance, direction), the ball and the players from a see; time, speed, head angle, kick
count, effort and the ball collision from a sense_body.  Lines and the other counters are not
read.  Everything else goes through protocol.sexp.
"""

from __future__ import annotations

import re
from typing import NamedTuple

from player.landmarks import FLAGS

_FLAG = re.compile(r"\(\(((?:f|g|flag|goal) [^()]*)\) ([^ ()]+) ([^ ()]+)")
"""A named flag or goal with at least two values: name, distance, direction."""
_MOBILE = re.compile(r"\(\(([pPbB][^()]*)\) ([^ ()]+) ([^ ()]+)([^()]*)\)")
"""A player or the ball with at least two values: name, distance, direction, the rest."""
_ITEM = re.compile(r"\((\w+) ([^()]*)\)")
_TIME = re.compile(r"\((?:see|sense_body) (-?\d+)")
_SB = re.compile(r"\(sense_body (-?\d+) \(view_mode [^()]*\) \(stamina [^ ()]+ ([^ ()]+)[^()]*\) "
                 r"\(speed ([^ ()]+) ([^ ()]+)\) \(head_angle ([^ ()]+)\) \(kick (\d+)\)")
"""The v7+ layout of a sense_body's head, the part the player reads."""


class SeenPlayer(NamedTuple):
    team: str | None      # None: team unknown
    unum: int             # 0: number unknown
    dist: float
    dir: float
    dist_chg: float | None
    dir_chg: float | None
    body: float | None    # relative to the observer's head
    close: bool           # outside the view cone, within visible_distance


class See(NamedTuple):
    time: int
    flags: list            # (position, dist, dir)
    ball: tuple | None     # (dist, dir, dist_chg|None, dir_chg|None, close)
    players: list          # SeenPlayer


def _nums(s: str) -> list[float]:
    try:
        return [float(tok) for tok in s.split()]
    except ValueError:
        pass
    out = []
    for tok in s.split():
        try:
            out.append(float(tok))
        except ValueError:  # trailing t / k marks
            pass
    return out


def _flag(item: tuple[str, str, str]) -> tuple | None:
    pos = FLAGS.get(item[0])
    try:
        return None if pos is None else (pos, float(item[1]), float(item[2]))
    except ValueError:
        return None


def parse_see(msg: str) -> See | None:
    """Read a ``(see ...)`` message (short v6+ names; long v1-v5 names for flags, ball, players).

    Objects with fewer than two values (low view quality) say too little and are skipped.
    """
    m = _TIME.match(msg)
    if m is None:
        return None
    start = m.end()
    known = FLAGS.get
    try:
        flags = [(pos, float(d), float(a)) for name, d, a in _FLAG.findall(msg, start)
                 if (pos := known(name)) is not None]
    except ValueError:  # a malformed value: drop that flag only
        flags = [f for f in map(_flag, _FLAG.findall(msg, start)) if f is not None]
    players: list = []
    ball = None
    for name, a, b, rest in _MOBILE.findall(msg, start):
        c = name[0]
        try:
            if c == "p":
                parts = name.split()
                team = parts[1].strip('"') if len(parts) > 1 else None
                unum = int(parts[2]) if len(parts) > 2 and parts[2].isdigit() else 0
                v = _nums(rest) if unum else ()
                full = len(v) >= 2
                players.append(SeenPlayer(team, unum, float(a), float(b), v[0] if full else None,
                                          v[1] if full else None, v[2] if len(v) >= 3 else None,
                                          False))
            elif c == "P":
                players.append(SeenPlayer(None, 0, float(a), float(b), None, None, None, True))
            else:
                v = _nums(rest)
                full = len(v) >= 2
                ball = (float(a), float(b), v[0] if full else None, v[1] if full else None,
                        c == "B" or name == "Ball")
        except ValueError:  # a malformed value: the object is dropped
            continue
    return See(int(m.group(1)), flags, ball, players)


class SenseBody(NamedTuple):
    time: int
    speed: float
    speed_dir: float      # relative to the head
    head_angle: float
    kick: int             # kick count (-1: not reported)
    effort: float
    ball_collision: bool  # (collision (ball)) since the previous sense_body (v12+)


def parse_sense_body(msg: str) -> SenseBody | None:
    """Read a ``(sense_body ...)`` message of any version (missing items get neutral values)."""
    m = _SB.match(msg)
    if m is not None:
        try:
            t, effort, speed, sdir, head, kick = m.groups()
            return SenseBody(int(t), float(speed), float(sdir), float(head), int(kick),
                             float(effort), "(collision (ball)" in msg)
        except ValueError:
            pass
    m = _TIME.match(msg)
    if m is None:
        return None
    items = dict(_ITEM.findall(msg, m.end()))
    sp = items.get("speed", "0 0").split()
    st = items.get("stamina", "8000 1").split()
    try:
        return SenseBody(int(m.group(1)), float(sp[0]), float(sp[1]) if len(sp) > 1 else 0.0,
                         float(items.get("head_angle", "0")), int(items.get("kick", "-1")),
                         float(st[1]) if len(st) > 1 else 1.0, "(collision (ball)" in msg)
    except (ValueError, IndexError):
        return None


def fmt(x: float) -> str:
    """A command argument: short fixed-point text the server's lexer accepts."""
    s = f"{x:.2f}".rstrip("0").rstrip(".")
    return "0" if s in ("-0", "") else s
