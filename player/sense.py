"""Readers for the per-cycle server messages (see, sense_body): only what the player uses.

These two arrive every cycle, so each takes protocol's fast path and converts only the fields
the world model reads: the flags (position, distance, direction), the ball and the players
from a see (``protocol.see.parse_see``, signs of zero kept); time, speed, head angle, kick
count, effort and the ball collision from a sense_body (``protocol.sense_body``'s layouts,
matched capturing only those).  Lines and the other counters are not read.  A message the
protocol refuses is read leniently with the general parser (``protocol.sexp``): a malformed
value drops its object (see) or the message (sense_body).
"""

from __future__ import annotations

from typing import NamedTuple

from player.landmarks import FLAGS
from protocol.see import SeenObject
from protocol.see import parse_see as _see
from protocol.sense_body import SenseBodyMatcher
from protocol.sexp import ProtocolError, Quoted, fmt_num, parse, parse1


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


_FLAG_KEYS = {name.replace(" ", ","): pos for name, pos in FLAGS.items()}
"""Flag and goal positions by the key of a seen object (``"f,c,t"``, ``"flag,c,t"``)."""


def parse_see(msg: str) -> See | None:
    """Read a ``(see ...)`` message (short v6+ names; long v1-v5 names for flags, ball, players).

    Objects with fewer than two values (low view quality) say too little and are skipped, and
    so is an object with a malformed value.
    """
    data = msg.encode("latin-1")
    try:
        s = _see(data, signed_zero=True)
        time, objects = s.time, s.objects
    except ProtocolError:
        read = _read_objects(data)
        if read is None:
            return None
        time, objects = read
    flags: list = []
    add_flag = flags.append
    players: list = []
    ball = None
    flag_at = _FLAG_KEYS.get
    for o in objects:
        v1 = o.v1
        if v1 is None:
            continue
        pos = flag_at(o.key)
        try:
            if pos is not None:  # most objects are flags and goals
                add_flag((pos, float(o.v0), float(v1)))
                continue
            c = o.key[0]
            if c == "p":
                team, unum = o.player()
                v = _numbers(o) if unum else ()
                full = len(v) >= 2
                players.append(SeenPlayer(team, unum, float(o.v0), float(v1),
                                          v[0] if full else None, v[1] if full else None,
                                          v[2] if len(v) >= 3 else None, False))
            elif c == "P":
                players.append(SeenPlayer(None, 0, float(o.v0), float(v1), None, None, None,
                                          True))
            elif c == "b" or c == "B":
                v = _numbers(o)
                full = len(v) >= 2
                ball = (float(o.v0), float(v1), v[0] if full else None, v[1] if full else None,
                        c == "B")
        except ValueError:  # a malformed value: the object is dropped
            continue
    return See(time, flags, ball, players)


def _numbers(o: SeenObject) -> list[float]:
    """The numbers after distance and direction (marks and malformed values left out)."""
    out = []
    for x in (o.v2, o.v3, o.v4, o.v5, o.v6, o.v7):
        if x is not None:
            try:
                out.append(float(x))
            except ValueError:
                pass
    return out


def _read_objects(data: bytes) -> tuple[int, list[SeenObject]] | None:
    """A see the protocol parser refuses (a malformed value), read with the general parser:
    its time and objects, each value kept as written."""
    try:
        exprs = parse(data)
    except ProtocolError:
        return None
    if len(exprs) != 1:
        return None
    e = exprs[0]
    if len(e) < 2 or e[0] != "see" or not isinstance(e[1], int):
        return None
    objects = []
    for item in e[2:]:
        if isinstance(item, list) and item and isinstance(item[0], list) and item[0] \
                and not any(isinstance(x, list) for x in item[0] + item[1:]):
            key = ",".join(f"'{a}'" if isinstance(a, Quoted) else a if isinstance(a, str)
                           else fmt_num(a) for a in item[0])
            objects.append(SeenObject(key, *item[1:9]))
    return e[1], objects


class SenseBody(NamedTuple):
    time: int
    speed: float
    speed_dir: float      # relative to the head
    head_angle: float
    kick: int             # kick count (-1: not reported)
    effort: float
    ball_collision: bool  # (collision (ball)) since the previous sense_body (v12+)


_READ = ("effort", "speed", "speed_dir", "head_angle", "kick", "collision")
"""The sense_body fields the player reads, in message order (the matcher's cheapest)."""
_MATCH = SenseBodyMatcher(_READ).match


def parse_sense_body(msg: str) -> SenseBody | None:
    """Read a ``(sense_body ...)`` message of any version (missing items get neutral values)."""
    hit = _MATCH(msg)
    if hit is None:
        return _read_items(msg)
    t, effort, speed, sdir, head, kick, coll = hit
    try:
        return SenseBody(int(t), float(speed), 0.0 if sdir is None else float(sdir),
                         0.0 if head is None else float(head), int(kick), float(effort),
                         coll is not None and coll.startswith("(ball)"))
    except ValueError:
        return None


def _read_items(msg: str) -> SenseBody | None:
    """A sense_body in no version's layout, read item by item with the general parser."""
    try:
        e = parse1(msg)
    except ProtocolError:
        return None
    if len(e) < 2 or e[0] != "sense_body" or not isinstance(e[1], int):
        return None
    items = {x[0]: x[1:] for x in e[2:] if isinstance(x, list) and x and isinstance(x[0], str)}
    sp = items.get("speed", [0, 0])
    st = items.get("stamina", [8000, 1])
    try:
        return SenseBody(e[1], float(sp[0]), float(sp[1]) if len(sp) > 1 else 0.0,
                         float(items.get("head_angle", [0])[0]), int(items.get("kick", [-1])[0]),
                         float(st[1]) if len(st) > 1 else 1.0,
                         ["ball"] in items.get("collision", []))
    except (ValueError, TypeError, IndexError):
        return None
