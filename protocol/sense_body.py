"""Typed ``sense_body`` messages for every client version (v1 to v19).

The per-version layout is one table, :data:`ITEMS`: each row is an item template with the
first and last version that receive it.  Formatting fills the templates; parsing matches a
regular expression compiled from the same templates (one per distinct layout, cached), so the
two can never disagree.  The per-cycle paths use the same layouts without a struct: the server
fills :func:`sense_body_format`, a player reads the fields it needs from
:class:`SenseBodyMatcher`.

Fields a version does not send stay None in :class:`SenseBody`.  ``focus_target`` is
``"none"`` or ``"l 3"``/``"r 5"``; ``collision`` is ``"none"`` or e.g. ``"(ball) (player)"``;
``card`` is ``none``/``yellow``/``red``.
"""

from __future__ import annotations

import re
from functools import lru_cache

import msgspec

from protocol.sexp import ProtocolError

__all__ = ["SenseBody", "ITEMS", "parse_sense_body", "SenseBodyMatcher", "format_sense_body",
           "sense_body_format"]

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
    "focus_target": r"none|[lr] \d+",
    "collision": r"none|\([a-z]+\)(?: \([a-z]+\))*",
}
_FIELD = re.compile(r"\{(\w+)\}")


def _templates(version: int) -> tuple[str, ...]:
    return tuple(t for lo, hi, t in ITEMS if lo <= version <= hi)


_SPEC = {"int": "d", "float": "g", "str": "s"}
"""The %-conversion of a field by its type: %d and %g print as rcssserver's ``ostream <<``."""


@lru_cache(maxsize=None)
def _layout(version: int) -> tuple[re.Pattern, str, tuple[str, ...]]:
    """Compiled parse pattern, %-format (over a mapping of field names, NUL-terminated) and
    field names for one version."""
    fmt = ["(sense_body %(time)d"]
    for tmpl in _templates(version):
        pos = 0
        for m in _FIELD.finditer(tmpl):
            name = m.group(1)
            kind = SenseBody.__annotations__[name].split(" ", 1)[0]
            fmt.append(tmpl[pos:m.start()].replace("%", "%%") + "%%(%s)%s" % (name, _SPEC[kind]))
            pos = m.end()
        fmt.append(tmpl[pos:].replace("%", "%%"))
    fmt.append(")\0")
    pattern, names = _pattern(version, None)
    return pattern, "".join(fmt), names


def _regex(templates, fields: tuple[str, ...] | None, names: list[str]) -> str:
    """The regular expression of ``templates`` capturing ``fields`` (None: all), whose names it
    appends to ``names`` in order; other fields are matched without capture."""
    out = []
    for tmpl in templates:
        pos = 0
        for m in _FIELD.finditer(tmpl):
            out.append(re.escape(tmpl[pos:m.start()]))
            name = m.group(1)
            group = _GROUP.get(name, r"[^ ()]+")
            if fields is None or name in fields:
                names.append(name)
                out.append("(%s)" % group)
            else:
                out.append("(?:%s)" % group)
            pos = m.end()
        out.append(re.escape(tmpl[pos:]))
    return "".join(out)


@lru_cache(maxsize=None)
def _pattern(version: int, fields: tuple[str, ...] | None) -> tuple[re.Pattern, tuple[str, ...]]:
    """The parse pattern of one version capturing the time and ``fields`` (None: all), and the
    names it captures in order.  Fewer groups match faster."""
    names: list[str] = []
    regex = r"\(sense_body (-?\d+)" + _regex(_templates(version), fields, names) + r"\)\x00?\Z"
    return re.compile(regex), ("time", *names)


def sense_body_format(version: int, tail_from: str | None = None
                      ) -> tuple[tuple[str, tuple[str, ...]], ...]:
    """The layout of a ``version`` client's sense_body as positional %-formats (``%d``, ``%g``,
    ``%s`` by the field's type) with the :class:`SenseBody` field names they take, the last one
    with the NUL: ``((format, names),)``, or with ``tail_from`` two parts, the second starting
    at that field.  The server fills these every cycle without building a struct, and keeps a
    tail whose values rarely change."""
    return _positional(version, tail_from)


@lru_cache(maxsize=None)
def _positional(version: int, tail_from: str | None) -> tuple[tuple[str, tuple[str, ...]], ...]:
    _pattern, fmt, names = _layout(version)
    parts = [fmt]
    if tail_from is not None:
        cut = fmt.rindex(" (", 0, fmt.index("%%(%s)" % tail_from))  # where its item opens
        parts = [fmt[:cut], fmt[cut:]]
    return tuple((_NAMED.sub("%", part), tuple(_NAMED.findall(part))) for part in parts)


_NAMED = re.compile(r"%\((\w+)\)")


_LAYOUT_VERSIONS = (18, 14, 13, 12, 8, 7, 6, 5, 1)
"""One version per distinct layout, newest first (for detection; v19's is v18's)."""


@lru_cache(maxsize=None)
def _reader(version: int, fields: tuple[str, ...]) -> tuple[re.Pattern, tuple[int, ...] | None]:
    """A fast reader of ``fields`` in one version's layout: one pattern that matches the items of
    the head up to its last wanted one (wanted items with at most ``_HEAD_GAP`` others between
    them) and then skips to each later wanted item (greedily, backtracking from the end, which is
    near), capturing the time and the wanted fields; and the order that puts the captured texts in
    ``("time", *fields)`` order with None for the fields this layout lacks (None: already so)."""
    templates = _templates(version)
    wanted = [i for i, t in enumerate(templates) if any(f in fields for f in _FIELD.findall(t))]
    last = -1
    for i in wanted:
        if last >= 0 and i - last > _HEAD_GAP + 1:
            break
        last = i
    names: list[str] = ["time"]
    parts = [r"\(sense_body (-?\d+)" + _regex(templates[:last + 1], fields, names)]
    parts += [_regex((templates[i],), fields, names) for i in wanted if i > last]
    pattern = re.compile(r"[^\0]*".join(parts))
    want = ("time", *fields)
    order = None if tuple(names) == want else tuple(
        names.index(f) if f in names else -1 for f in want)
    return pattern, order


_HEAD_GAP = 2
"""Unwanted items a reader's pattern matches item by item before it skips to the next wanted."""


class SenseBodyMatcher:
    """Reads the time and ``fields`` of sense_bodies of any layout: the fast path of readers that
    convert only some fields.  The head of the message is matched item by item, later wanted
    items are found by their tag, the rest is not looked at (so not validated).  The layout
    found last is tried first, as a client's sense_bodies all share one.  Fields given in
    message order cost least."""

    __slots__ = ("fields", "_last")

    def __init__(self, fields: tuple[str, ...]) -> None:
        self.fields = tuple(fields)
        self._last = _reader(_LAYOUT_VERSIONS[0], self.fields)

    def match(self, text: str) -> tuple[str | None, ...] | None:
        """The texts of the time and of ``fields`` in that order (None: a field this layout
        lacks); None if ``text`` is no version's sense_body."""
        pattern, order = self._last
        m = pattern.match(text)
        if m is None:
            for v in _LAYOUT_VERSIONS:
                pattern, order = reader = _reader(v, self.fields)
                m = pattern.match(text)
                if m is not None:
                    self._last = reader
                    break
            else:
                return None
        if order is None:
            return m.groups()
        out = m.groups()
        return tuple(None if i < 0 else out[i] for i in order)


def parse_sense_body(data: bytes, version: int | None = None) -> SenseBody:
    """Parse a sense_body as sent to a client of ``version`` (None: detect the layout);
    :class:`ProtocolError` if malformed."""
    try:
        text = data.decode("ascii")
    except UnicodeDecodeError:
        raise ProtocolError("non-ASCII sense_body", 0) from None
    hit = None
    for v in (_LAYOUT_VERSIONS if version is None else (version,)):
        pattern, names = _pattern(v, None)
        m = pattern.match(text)
        if m is not None:
            hit = names, m.groups()
            break
    if hit is None:
        raise ProtocolError(f"not a {'v%d ' % version if version else ''}sense_body", 0)
    try:  # msgspec converts the number texts to the field types in C
        return msgspec.convert(dict(zip(*hit)), SenseBody, strict=False)
    except msgspec.ValidationError as e:
        raise ProtocolError(f"bad sense_body value: {e}", 0) from None


def format_sense_body(sb: SenseBody, version: int = 19, nul: bool = True) -> bytes:
    """Encode ``sb`` as rcssserver sends it to a client of ``version``."""
    _pattern, fmt, names = _layout(version)
    values = msgspec.structs.asdict(sb)
    for name in names:
        if values[name] is None:
            raise ValueError(f"v{version} sense_body needs {name}")
    data = (fmt % values).encode("ascii")
    return data if nul else data[:-1]
