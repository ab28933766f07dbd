"""The pitch and its landmarks as rcssserver 19 defines them (``src/landmarkreader.cpp``
``loadDefaults``, ``src/field.cpp``).

``FLAGS`` lists every flag and goal in the order they appear in ``see`` messages, with the
short name used by v6+ clients (``f c t``), the long name of v1-v5 clients (``flag c t``), the
exact coordinates (rcssserver's frame: x towards the right goal, y downwards, i.e. towards
the bottom touch line) and the first client version that sees it.  ``LINES`` gives the four
touch/goal lines.  ``BY_NAME`` looks a landmark up by either name, as a space-joined string.
"""

from __future__ import annotations

from typing import NamedTuple

PITCH_LENGTH = 105.0
PITCH_WIDTH = 68.0
PITCH_MARGIN = 5.0
CENTER_CIRCLE_R = 9.15
PENALTY_AREA_LENGTH = 16.5
PENALTY_AREA_WIDTH = 40.32
GOAL_AREA_LENGTH = 5.5
GOAL_AREA_WIDTH = 18.32
GOAL_DEPTH = 2.44
PENALTY_SPOT_DIST = 11.0
CORNER_ARC_R = 1.0
GOAL_POST_RADIUS = 0.06
DEFAULT_GOAL_WIDTH = 14.02
"""``server::goal_width``'s default; flags ``f g * *`` sit at +-goal_width/2 of the default."""

_HL = PITCH_LENGTH / 2  # 52.5
_HW = PITCH_WIDTH / 2  # 34
_OL = _HL + PITCH_MARGIN  # 57.5
_OW = _HW + PITCH_MARGIN  # 39
_PX = _HL - PENALTY_AREA_LENGTH  # 36
_PY = PENALTY_AREA_WIDTH / 2  # 20.16
_GY = DEFAULT_GOAL_WIDTH / 2  # 7.01


class Landmark(NamedTuple):
    name: str
    """Short name as in v6+ see messages, e.g. ``"f c t"``, ``"g r"``."""
    long_name: str
    """Name for v1-v5 clients, e.g. ``"flag c t"``, ``"goal r"``."""
    x: float
    y: float
    version: int
    """First client version that receives this landmark."""


class Line(NamedTuple):
    name: str
    """``"l l"``, ``"l r"``, ``"l t"``, ``"l b"``."""
    long_name: str
    axis: str
    """``"x"`` for the goal lines (x constant), ``"y"`` for the touch lines."""
    value: float


def _lm(name: str, x: float, y: float, version: int) -> Landmark:
    kind, _, rest = name.partition(" ")
    long_kind = {"f": "flag", "g": "goal"}[kind]
    return Landmark(name, f"{long_kind} {rest}", x, y, version)


def _side_flags(prefix: str, fixed: float, along: str) -> list[Landmark]:
    """The 10 m flags along one outer edge: ``t``/``b`` run along x, ``l``/``r`` along y."""
    if along == "x":
        out = [_lm(f"f {prefix} 0", 0.0, fixed, 4)]
        out += [_lm(f"f {prefix} r {d}", float(d), fixed, 4) for d in (10, 20, 30, 40, 50)]
        out += [_lm(f"f {prefix} l {d}", float(-d), fixed, 4) for d in (10, 20, 30, 40, 50)]
    else:
        out = [_lm(f"f {prefix} 0", fixed, 0.0, 4)]
        out += [_lm(f"f {prefix} t {d}", fixed, float(-d), 4) for d in (10, 20, 30)]
        out += [_lm(f"f {prefix} b {d}", fixed, float(d), 4) for d in (10, 20, 30)]
    return out


FLAGS: tuple[Landmark, ...] = tuple(
    [
        _lm("f c", 0.0, 0.0, 3),
        _lm("f c t", 0.0, -_HW, 3),
        _lm("f c b", 0.0, _HW, 3),
        _lm("f r t", _HL, -_HW, 3),
        _lm("f r b", _HL, _HW, 3),
        _lm("f l t", -_HL, -_HW, 3),
        _lm("f l b", -_HL, _HW, 3),
        _lm("f g r b", _HL, _GY, 3),
        _lm("g r", _HL, 0.0, 3),
        _lm("f g r t", _HL, -_GY, 3),
        _lm("f g l b", -_HL, _GY, 3),
        _lm("g l", -_HL, 0.0, 3),
        _lm("f g l t", -_HL, -_GY, 3),
        _lm("f p r b", _PX, _PY, 3),
        _lm("f p r c", _PX, 0.0, 3),
        _lm("f p r t", _PX, -_PY, 3),
        _lm("f p l b", -_PX, _PY, 3),
        _lm("f p l c", -_PX, 0.0, 3),
        _lm("f p l t", -_PX, -_PY, 3),
    ]
    + _side_flags("t", -_OW, "x")
    + _side_flags("b", _OW, "x")
    + _side_flags("r", _OL, "y")
    + _side_flags("l", -_OL, "y")
)
"""All 55 flags and goals, in see-message order."""

GOALS: tuple[Landmark, ...] = tuple(f for f in FLAGS if f.name.startswith("g "))
"""The two goals in the order coach ``look``/``see_global`` lists them: ``g r`` then ``g l``."""

LINES: tuple[Line, ...] = (
    Line("l l", "line l", "x", -_HL),
    Line("l r", "line r", "x", _HL),
    Line("l t", "line t", "y", -_HW),
    Line("l b", "line b", "y", _HW),
)
"""The four lines, in see-message order (after players); every client version sees them."""

BY_NAME: dict[str, Landmark | Line] = {
    **{f.name: f for f in FLAGS}, **{f.long_name: f for f in FLAGS},
    **{ln.name: ln for ln in LINES}, **{ln.long_name: ln for ln in LINES},
}
"""Landmark or line by short or long name (``"f c t"``, ``"flag c t"``, ``"l b"``)."""
