"""Fast readers for the per-cycle server messages (see, sense_body).

These two arrive every cycle, so they are read with one regular-expression scan each instead of
a general S-expression parse (about 10x faster).  Everything else goes through protocol.sexp.
"""

from __future__ import annotations

import re
from typing import NamedTuple

from player.landmarks import FLAGS, LINES

_OBJ = re.compile(r"\(\(([^()]*)\)([^()]*)\)")
_ITEM = re.compile(r"\((\w+) ([^()]*)\)")
_TIME = re.compile(r"\((?:see|sense_body) (-?\d+)")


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
    lines: list            # (axis, value, dist, dir)
    ball: tuple | None     # (dist, dir, dist_chg|None, dir_chg|None, close)
    players: list          # SeenPlayer


def _nums(s: str) -> list[float]:
    out = []
    for tok in s.split():
        try:
            out.append(float(tok))
        except ValueError:  # trailing t / k marks
            pass
    return out


def parse_see(msg: str) -> See | None:
    """Read a ``(see ...)`` message (short v6+ names; long v1-v5 names for flags, ball, players)."""
    m = _TIME.match(msg)
    if m is None:
        return None
    flags, lines, players = [], [], []
    ball = None
    for name, rest in _OBJ.findall(msg, m.end()):
        v = _nums(rest)
        if not v:
            continue
        c = name[0]
        if c == "f" or c == "g":
            pos = FLAGS.get(name)
            if pos is not None and len(v) >= 2:
                flags.append((pos, v[0], v[1]))
        elif c == "p" or c == "P":
            parts = name.split()
            if c == "P" or parts[0] in ("P", "Player"):
                if len(v) >= 2:
                    players.append(SeenPlayer(None, 0, v[0], v[1], None, None, None, True))
                continue
            team = parts[1].strip('"') if len(parts) > 1 else None
            unum = int(parts[2]) if len(parts) > 2 and parts[2].isdigit() else 0
            if len(v) < 2:
                continue
            full = unum and len(v) >= 4
            players.append(SeenPlayer(team, unum, v[0], v[1], v[2] if full else None,
                                      v[3] if full else None,
                                      v[4] if unum and len(v) >= 5 else None, False))
        elif c == "b" or c == "B":
            if len(v) >= 2:
                close = c == "B" or name == "Ball"
                ball = (v[0], v[1], v[2] if len(v) >= 4 else None, v[3] if len(v) >= 4 else None,
                        close)
        elif c == "l":
            key = name if name in LINES else "l " + name.split()[-1]
            ln = LINES.get(key)
            if ln is not None and len(v) >= 2:
                lines.append((ln[0], ln[1], v[0], v[1]))
        elif c == "F" or c == "G":
            continue  # a close flag without its name says nothing about position
    return See(int(m.group(1)), flags, lines, ball, players)


class SenseBody(NamedTuple):
    time: int
    speed: float
    speed_dir: float      # relative to the head
    head_angle: float
    counts: dict          # kick, dash, turn, turn_neck ... -> int
    stamina: float
    effort: float
    view_width: str
    ball_collision: bool  # (collision (ball)) since the previous sense_body (v12+)


def parse_sense_body(msg: str) -> SenseBody | None:
    """Read a ``(sense_body ...)`` message of any version (missing items get neutral values)."""
    m = _TIME.match(msg)
    if m is None:
        return None
    items = dict(_ITEM.findall(msg, m.end()))
    sp = items.get("speed", "0 0").split()
    st = items.get("stamina", "8000 1").split()
    vm = items.get("view_mode", "high normal").split()
    counts = {}
    for k in ("kick", "dash", "turn", "turn_neck", "say", "change_view"):
        if k in items:
            try:
                counts[k] = int(items[k])
            except ValueError:
                pass
    try:
        return SenseBody(int(m.group(1)), float(sp[0]), float(sp[1]) if len(sp) > 1 else 0.0,
                         float(items.get("head_angle", "0")), counts, float(st[0]),
                         float(st[1]) if len(st) > 1 else 1.0, vm[-1] if vm else "normal",
                         "(collision (ball)" in msg)
    except (ValueError, IndexError):
        return None


def fmt(x: float) -> str:
    """A command argument: short fixed-point text the server's lexer accepts."""
    s = f"{x:.2f}".rstrip("0").rstrip(".")
    return "0" if s in ("-0", "") else s
