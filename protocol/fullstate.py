"""Typed ``fullstate`` (players of v5+ with ``fullstate_l``/``fullstate_r`` on; rcssserver
``src/fullstatesender.cpp``, ``src/serializerplayerstdv1.cpp`` .. ``v18.cpp``).

v8+: ``(fullstate T (pmode M) (vmode Q W) (count ...) (arm ...) (score OUR THEIR) ((b) X Y VX VY)
((p SIDE UNUM [g] TYPE) X Y VX VY BODY NECK [PDIST PDIR] [(focus_point D DIR)] (stamina S E R [C])
[t|k|f] [r|y]) ...)`` in raw world coordinates.  v5-v7: ``(fullstate T (pmode M) (vmode Q W)
(score L R) (ball X Y VX VY) (SIDE_UNUM X Y VX VY BODY NECK STAMINA EFFORT RECOVERY) ...)``, no
counts, arm, goalie, type or flags (the values as the sender rounds them).  The per-version
differences are the table :data:`FULLSTATE_VERSIONS`.
"""

from __future__ import annotations

import re

import msgspec

from protocol.sexp import ProtocolError, as_int as _int, as_number as _num, fmt_num, parse1

__all__ = ["FullState", "FullStatePlayer", "parse_fullstate", "FULLSTATE_VERSIONS"]

FULLSTATE_VERSIONS: dict[int, dict[str, bool]] = {
    5: {"items": False, "goalie_type": False, "capacity": False, "flags": False, "cards": False,
        "focus": False},
    8: {"items": True, "goalie_type": False, "capacity": False, "flags": False, "cards": False,
        "focus": False},
    13: {"items": True, "goalie_type": False, "capacity": True, "flags": True, "cards": False,
         "focus": False},
    14: {"items": True, "goalie_type": True, "capacity": True, "flags": True, "cards": True,
         "focus": False},
    18: {"items": True, "goalie_type": True, "capacity": True, "flags": True, "cards": True,
         "focus": True},
}
"""Layout switches from the first version that has them: v5 the old form; v8 the itemised one
(``(count ...)``, ``(arm ...)``, ``((b) ...)``, ``(p SIDE UNUM ...)`` names, ``(stamina ...)``)
with ``g`` instead of the goalie's type, v13 adds stamina capacity and ``t``/``k``, v14
``g TYPE``, ``f`` and the ``r``/``y`` cards, v18 the change_focus count and each player's
``(focus_point ...)``."""


def _layout(version: int) -> dict[str, bool]:
    return FULLSTATE_VERSIONS[max(v for v in FULLSTATE_VERSIONS if v <= version)]


class FullStatePlayer(msgspec.Struct, gc=False):
    side: str
    unum: int
    type_id: int | None
    """None when a v8-v13 goalie is shown as ``g`` without its type."""
    goalie: bool
    x: float
    y: float
    vx: float
    vy: float
    body: float
    neck: float
    stamina: tuple[float, ...]
    """(stamina, effort, recovery[, capacity])."""
    point: tuple[float, float] | None = None
    focus_point: tuple[float, float] | None = None
    flags: tuple[str, ...] = ()
    """``t`` tackling, ``k`` kicked, ``f`` foul-charged; ``r``/``y`` card."""

    def wire(self, version: int) -> str:
        lay = _layout(version)
        f = fmt_num
        if not lay["items"]:
            return (f"({self.side}_{self.unum} {f(self.x)} {f(self.y)} {f(self.vx)} {f(self.vy)} "
                    f"{f(self.body)} {f(self.neck)} " + " ".join(f(v) for v in self.stamina[:3]) + ")")
        head = f"(p {self.side} {self.unum}"
        if self.goalie:
            head += " g"
        if not self.goalie or lay["goalie_type"]:
            head += f" {self.type_id}"
        out = [f"({head}) {f(self.x)} {f(self.y)} {f(self.vx)} {f(self.vy)} {f(self.body)} {f(self.neck)}"]
        if self.point is not None:
            out.append(f" {f(self.point[0])} {f(self.point[1])}")
        if lay["focus"]:
            fd, fdir = self.focus_point or (0.0, 0.0)
            out.append(f" (focus_point {f(fd)} {f(fdir)})")
        n = 4 if lay["capacity"] else 3
        out.append(" (stamina " + " ".join(f(v) for v in self.stamina[:n]) + ")")
        out.extend(" " + flag for flag in self.flags)
        out.append(")")
        return "".join(out)


class FullState(msgspec.Struct, gc=False):
    time: int
    play_mode: str
    view_quality: str
    view_width: str
    counts: tuple[int, ...]
    """kick dash turn catch move turn_neck change_view say [change_focus]."""
    arm: tuple[int, int, float, float, int] | None
    """(movable, expires, target dist, target dir, count); None in the v5-v7 form."""
    score: tuple[int, int]
    ball: tuple[float, float, float, float]
    players: list[FullStatePlayer]

    def format(self, version: int = 19, nul: bool = True) -> bytes:
        f = fmt_num
        lay = _layout(version)
        parts = [f"(fullstate {self.time} (pmode {self.play_mode}) (vmode {self.view_quality} {self.view_width})"]
        if lay["items"]:
            n = 9 if lay["focus"] else 8
            mov, exp, dist, direction, count = self.arm or (0, 0, 0.0, 0.0, 0)
            parts += [" (count " + " ".join(str(c) for c in self.counts[:n]) + ")",
                      f" (arm (movable {mov}) (expires {exp}) (target {f(dist)} {f(direction)}) (count {count}))"]
        parts += [f" (score {self.score[0]} {self.score[1]})",
                  (" ((b) " if lay["items"] else " (ball ") + " ".join(f(v) for v in self.ball) + ")"]
        parts.extend(" " + p.wire(version) for p in self.players)
        parts.append(")")
        return "".join(parts).encode("latin-1") + (b"\0" if nul else b"")


def _item(items: dict, name: str, n: int | None = None) -> list:
    v = items.get(name)
    if v is None or (n is not None and len(v) != n):
        raise ProtocolError(f"fullstate lacks a well-formed ({name} ...)", 0)
    return v


def _player(e: list) -> FullStatePlayer:
    name = e[0]
    if not (isinstance(name, list) and len(name) in (4, 5) and name[0] == "p" and len(e) >= 8):
        raise ProtocolError("malformed fullstate player", 0)
    side, unum = str(name[1]), _int(name[2])
    rest = name[3:]
    goalie = bool(rest) and rest[0] == "g"
    if rest[:-1] not in ([], ["g"]):
        raise ProtocolError("malformed fullstate player name", 0)
    type_id = None if rest[-1] == "g" else _int(rest[-1])
    nums = [_num(v) for v in e[1:7]]
    point = focus = stamina = None
    flags: list[str] = []
    tail = e[7:]
    if len(tail) >= 2 and not isinstance(tail[0], (list, str)):
        point = (_num(tail[0]), _num(tail[1]))
        tail = tail[2:]
    for item in tail:
        if isinstance(item, list) and item and item[0] == "focus_point" and len(item) == 3:
            focus = (_num(item[1]), _num(item[2]))
        elif isinstance(item, list) and item and item[0] == "stamina" and len(item) in (4, 5):
            stamina = tuple(_num(v) for v in item[1:])
        elif isinstance(item, str) and item in ("t", "k", "f", "r", "y"):
            flags.append(item)
        else:
            raise ProtocolError(f"unexpected fullstate player item {item!r}", 0)
    if stamina is None:
        raise ProtocolError("fullstate player without stamina", 0)
    return FullStatePlayer(side, unum, type_id, goalie, *nums, stamina, point, focus, tuple(flags))


_OLD_NAME = re.compile(r"([lr])_(\d+)")


def _old_player(e: list) -> FullStatePlayer:
    m = _OLD_NAME.fullmatch(e[0])
    if m is None or len(e) != 10:
        raise ProtocolError("malformed v5-v7 fullstate player", 0)
    nums = [_num(v) for v in e[1:]]
    return FullStatePlayer(m.group(1), int(m.group(2)), None, False, *nums[:6], tuple(nums[6:]))


def parse_fullstate(data: bytes) -> FullState:
    """Parse a fullstate of either form (:data:`FULLSTATE_VERSIONS`); :class:`ProtocolError` if
    malformed."""
    e = parse1(data)
    if not (len(e) >= 2 and e[0] == "fullstate"):
        raise ProtocolError("expected (fullstate TIME ...)", 0)
    items: dict = {}
    ball = None
    players = []
    for item in e[2:]:
        if not (isinstance(item, list) and item):
            raise ProtocolError("malformed fullstate item", 0)
        if item[0] in (["b"], "ball") and len(item) == 5:
            ball = tuple(_num(v) for v in item[1:])
        elif isinstance(item[0], list):
            players.append(_player(item))
        elif isinstance(item[0], str) and item[0][:2] in ("l_", "r_"):
            players.append(_old_player(item))
        elif isinstance(item[0], str):
            items[item[0]] = item[1:]
        else:
            raise ProtocolError("malformed fullstate item", 0)
    if ball is None:
        raise ProtocolError("fullstate without a ball", 0)
    pmode, vmode, score = _item(items, "pmode", 1), _item(items, "vmode", 2), _item(items, "score", 2)
    if "arm" not in items and "count" not in items:  # the v5-v7 form
        return FullState(_int(e[1]), str(pmode[0]), str(vmode[0]), str(vmode[1]), (), None,
                         (_int(score[0]), _int(score[1])), ball, players)
    arm = {a[0]: a[1:] for a in _item(items, "arm", 4) if isinstance(a, list) and a and isinstance(a[0], str)}
    try:
        arm_t = (_int(arm["movable"][0]), _int(arm["expires"][0]), _num(arm["target"][0]),
                 _num(arm["target"][1]), _int(arm["count"][0]))
    except (KeyError, IndexError):
        raise ProtocolError("malformed fullstate arm", 0) from None
    return FullState(_int(e[1]), str(pmode[0]), str(vmode[0]), str(vmode[1]),
                     tuple(_int(c) for c in _item(items, "count")), arm_t, (_int(score[0]), _int(score[1])),
                     ball, players)
