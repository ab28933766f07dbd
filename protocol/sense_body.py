"""Typed ``sense_body`` messages for every client version (v1 to v19).

The per-version layout is one table, :data:`ITEMS`: each row is an item template with the
first and last version that receive it.  Formatting fills the templates; parsing matches a
regular expression compiled from the same templates (one per distinct layout, cached), so the
two can never disagree.

Fields a version does not send stay None in :class:`SenseBody`.  ``focus_target`` is
``"none"`` or ``"l 3"``/``"r 5"``; ``collision`` is ``"none"`` or e.g. ``"(ball) (player)"``;
``card`` is ``none``/``yellow``/``red``.
"""

from __future__ import annotations

import re
from functools import lru_cache

import msgspec

from protocol.sexp import ProtocolError, fmt_num

__all__ = ["SenseBody", "ITEMS", "parse_sense_body", "format_sense_body"]

ITEMS: tuple[tuple[int, int, str], ...] = (
    (1, 999, " (view_mode {view_quality} {view_width})"),
    (1, 12, " (stamina {stamina} {effort})"),
    (13, 999, " (stamina {stamina} {effort} {capacity})"),
    (1, 5, " (speed {speed})"),
    (6, 999, " (speed {speed} {speed_dir})"),
    (5, 999, " (head_angle {head_angle})"),
    (1, 999, " (kick {kick}) (dash {dash}) (turn {turn}) (say {say})"),
    (5, 999, " (turn_neck {turn_neck})"),
    (7, 999, " (catch {catch}) (move {move}) (change_view {change_view})"),
    (18, 999, " (change_focus {change_focus})"),
    (8, 999, " (arm (movable {arm_movable}) (expires {arm_expires}) (target {arm_dist} {arm_dir})"
             " (count {arm_count}))"),
    (8, 999, " (focus (target {focus_target}) (count {focus_count}))"),
    (8, 999, " (tackle (expires {tackle_expires}) (count {tackle_count}))"),
    (12, 999, " (collision {collision})"),
    (14, 999, " (foul (charged {foul_charged}) (card {card}))"),
    (18, 999, " (focus_point {focus_dist} {focus_dir})"),
)
"""(first version, last version, template) of every sense_body item, in message order."""


class SenseBody(msgspec.Struct, gc=False):
    """One sense_body; None marks a field the client's version does not receive."""

    time: int
    view_quality: str
    view_width: str
    stamina: float
    effort: float
    speed: float
    kick: int
    dash: int
    turn: int
    say: int
    capacity: float | None = None
    speed_dir: float | None = None
    head_angle: float | None = None
    turn_neck: int | None = None
    catch: int | None = None
    move: int | None = None
    change_view: int | None = None
    change_focus: int | None = None
    arm_movable: int | None = None
    arm_expires: int | None = None
    arm_dist: float | None = None
    arm_dir: float | None = None
    arm_count: int | None = None
    focus_target: str | None = None
    focus_count: int | None = None
    tackle_expires: int | None = None
    tackle_count: int | None = None
    collision: str | None = None
    foul_charged: int | None = None
    card: str | None = None
    focus_dist: float | None = None
    focus_dir: float | None = None


_STR_FIELDS = {"view_quality", "view_width", "focus_target", "collision", "card"}
_FLOAT_FIELDS = {"stamina", "effort", "capacity", "speed", "speed_dir", "head_angle", "arm_dist",
                 "arm_dir", "focus_dist", "focus_dir"}
_GROUP = {
    "focus_target": r"(none|[lr] \d+)",
    "collision": r"(none|\([a-z]+\)(?: \([a-z]+\))*)",
}
_FIELD = re.compile(r"\{(\w+)\}")


def _templates(version: int) -> tuple[str, ...]:
    return tuple(t for lo, hi, t in ITEMS if lo <= version <= hi)


@lru_cache(maxsize=None)
def _layout(templates: tuple[str, ...]) -> tuple[re.Pattern, tuple[str, ...]]:
    names: list[str] = []
    parts = [r"\(sense_body (-?\d+)"]
    for tmpl in templates:
        pos = 0
        for m in _FIELD.finditer(tmpl):
            parts.append(re.escape(tmpl[pos:m.start()]))
            name = m.group(1)
            names.append(name)
            parts.append(_GROUP.get(name, r"([^ ()]+)"))
            pos = m.end()
        parts.append(re.escape(tmpl[pos:]))
    parts.append(r"\)\x00?\Z")
    return re.compile("".join(parts).encode()), tuple(names)


def _conv(name: str, text: bytes):
    if name in _STR_FIELDS:
        return text.decode("ascii")
    if name in _FLOAT_FIELDS:
        return float(text)
    return int(text)


def parse_sense_body(data: bytes, version: int = 19) -> SenseBody:
    """Parse a sense_body as sent to a client of ``version``; :class:`ProtocolError` if malformed."""
    pattern, names = _layout(_templates(version))
    m = pattern.match(data)
    if m is None:
        raise ProtocolError(f"not a v{version} sense_body", 0)
    groups = m.groups()
    try:
        fields = {name: _conv(name, g) for name, g in zip(names, groups[1:])}
        return SenseBody(time=int(groups[0]), **fields)
    except (ValueError, UnicodeDecodeError) as e:
        raise ProtocolError(f"bad sense_body value: {e}", 0) from None


def format_sense_body(sb: SenseBody, version: int = 19, nul: bool = True) -> bytes:
    """Encode ``sb`` as rcssserver sends it to a client of ``version``."""
    values = {}
    out = [f"(sense_body {sb.time}"]
    for tmpl in _templates(version):
        for name in _FIELD.findall(tmpl):
            v = getattr(sb, name)
            if v is None:
                raise ValueError(f"v{version} sense_body needs {name}")
            values[name] = v if isinstance(v, str) else fmt_num(v)
        out.append(tmpl.format_map(values))
    out.append(")")
    return "".join(out).encode("ascii") + (b"\0" if nul else b"")
