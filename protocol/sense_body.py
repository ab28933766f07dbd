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


_GROUP = {
    "focus_target": r"(none|[lr] \d+)",
    "collision": r"(none|\([a-z]+\)(?: \([a-z]+\))*)",
}
_FIELD = re.compile(r"\{(\w+)\}")


def _templates(version: int) -> tuple[str, ...]:
    return tuple(t for lo, hi, t in ITEMS if lo <= version <= hi)


@lru_cache(maxsize=None)
def _layout(version: int) -> tuple[re.Pattern, str, tuple[str, ...]]:
    """Compiled parse pattern, %-format string and field names for one version."""
    names: list[str] = []
    regex = [r"\(sense_body (-?\d+)"]
    fmt = ["(sense_body %d"]
    for tmpl in _templates(version):
        pos = 0
        for m in _FIELD.finditer(tmpl):
            lit = tmpl[pos:m.start()]
            regex.append(re.escape(lit))
            fmt.append(lit.replace("%", "%%") + "%s")
            name = m.group(1)
            names.append(name)
            regex.append(_GROUP.get(name, r"([^ ()]+)"))
            pos = m.end()
        regex.append(re.escape(tmpl[pos:]))
        fmt.append(tmpl[pos:])
    regex.append(r"\)\x00?\Z")
    fmt.append(")")
    return re.compile("".join(regex)), "".join(fmt), ("time", *names)


_LAYOUT_VERSIONS = (19, 18, 14, 13, 12, 8, 7, 6, 5, 1)
"""One version per distinct layout, newest first (for detection)."""


def parse_sense_body(data: bytes, version: int | None = None) -> SenseBody:
    """Parse a sense_body as sent to a client of ``version`` (None: detect the layout);
    :class:`ProtocolError` if malformed."""
    try:
        text = data.decode("ascii")
    except UnicodeDecodeError:
        raise ProtocolError("non-ASCII sense_body", 0) from None
    for v in (version,) if version is not None else _LAYOUT_VERSIONS:
        pattern, _fmt, names = _layout(v)
        m = pattern.match(text)
        if m is not None:
            break
    else:
        raise ProtocolError(f"not a {'v%d ' % version if version else ''}sense_body", 0)
    try:  # msgspec converts the number texts to the field types in C
        return msgspec.convert(dict(zip(names, m.groups())), SenseBody, strict=False)
    except msgspec.ValidationError as e:
        raise ProtocolError(f"bad sense_body value: {e}", 0) from None


def format_sense_body(sb: SenseBody, version: int = 19, nul: bool = True) -> bytes:
    """Encode ``sb`` as rcssserver sends it to a client of ``version``."""
    _pattern, fmt, names = _layout(version)
    values = [sb.time]
    for name in names[1:]:
        v = getattr(sb, name)
        if v is None:
            raise ValueError(f"v{version} sense_body needs {name}")
        values.append(v if v.__class__ is str else fmt_num(v))
    return (fmt % tuple(values)).encode("ascii") + (b"\0" if nul else b"")
