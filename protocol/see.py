"""Typed ``see`` messages: fast parsing for players, formatting for the server.

A see is ``(see TIME ((NAME) V V ...) ...)``.  :func:`parse_see` returns a :class:`See` whose
``objects`` are :class:`SeenObject` in message order (flags and goals, ball, players, lines).

Speed: a see arrives every cycle or two for every player, so :func:`parse_see` turns the
S-expression into JSON with C-level byte operations only (one ``bytes.translate`` and a few
``bytes.replace``) and lets ``msgspec.json`` build the objects.  Anything the fast path does not
recognise (other white space, unusual atoms, malformed input) goes through the exact parser
:func:`protocol.sexp.parse`, which also reports the error offset.  Both paths give equal results
on what rcssserver can send: canonical spacing, and team names without spaces, parentheses or
quotes (rcssserver refuses such names at init).  On other input the fast path may read names
differently (``"p,"`` for ``(p )``, or split a quoted name holding ``)``), but it never raises
anything but :class:`~protocol.sexp.ProtocolError` and the properties never raise.

Numbers are ints or floats as printed; the fast path reads ``-0`` as 0 (``exact=True`` keeps
the sign, for byte-exact re-encoding).

Objects keep their wire name in ``key``: the name's atoms joined by ``,`` with the quotes of
team names written as ``'`` (``"f,c,t"``, ``"p,'Keepers',2,goalie"``, ``"B"``).  Properties
decode it (``kind``, ``team``, ``unum``, ``goalie``, ``close``) and the values
(``dist``, ``dir``, ``dist_chg``, ``dir_chg``, ``body``, ``head``, ``point_dir``, ``flag``), so the
per-message cost is only paid for what a client reads.  Low-quality sees carry only a direction:
then ``dist`` is None.

Names per client version: :func:`landmark_name` and :func:`player_name` (short names
``(f c)``/``(p "T" 2 goalie)`` from v6, long names ``(flag c)``/``(player T 2)`` before).
"""

from __future__ import annotations

import re
from typing import Annotated, Iterable

import msgspec

from protocol.landmarks import PITCH_LENGTH, Landmark, Line
from protocol.sexp import ProtocolError, Quoted, fmt_num, parse

__all__ = ["See", "SeenObject", "parse_see", "format_see", "landmark_name", "player_name", "close_name",
           "ball_name", "GlobalObject", "SeeGlobal", "GlobalWriter", "parse_see_global"]

_Num = int | float | str | None


_PLAYER_OF: dict[str, tuple[str | None, int]] = {}
"""(team, unum) by seen-player key, as :meth:`SeenObject.player` decodes them."""
_PLAYER_OF_MAX = 4096
"""Keys remembered at most (a game has a few dozen; odd input cannot grow it without end)."""


class SeenObject(msgspec.Struct, array_like=True, gc=False):
    """One object of a see message: wire name ``key`` and up to eight raw values ``v0..v7``.

    Values are numbers, or the trailing ``"t"`` (tackling) / ``"k"`` (kicked) mark of players.
    """

    key: Annotated[str, msgspec.Meta(min_length=1)]
    v0: _Num = None
    v1: _Num = None
    v2: _Num = None
    v3: _Num = None
    v4: _Num = None
    v5: _Num = None
    v6: _Num = None
    v7: _Num = None

    @classmethod
    def make(cls, name: str, *values: float | str) -> "SeenObject":
        """Build from a wire name (``"f c t"``, ``'p "Keepers" 2'``) and its values."""
        if len(values) > 8:
            raise ValueError("a seen object has at most 8 values")
        return cls(name.replace(" ", ",").replace('"', "'"), *values)

    # -- name
    @property
    def name(self) -> str:
        """The wire name without parentheses, e.g. ``f c t`` or ``p "Keepers" 2 goalie``."""
        return self.key.replace(",", " ").replace("'", '"')

    @property
    def kind(self) -> str:
        """``f`` flag, ``g`` goal, ``b`` ball, ``p`` player, ``l`` line; capitals for close objects."""
        return self.key[0]

    @property
    def close(self) -> bool:
        """Outside the view cone but within visible_distance (``(F)``, ``(B)``, ``(P)``, ``(G)``)."""
        return self.key[0].isupper()

    def _player_parts(self) -> tuple[str | None, str]:
        """(team, what follows the team) of a player key; quote-aware, team names may hold commas."""
        key = self.key
        if key[0] != "p":
            return None, ""
        if key.count("'") >= 2:
            _, team, rest = key.split("'", 2)
            return team, rest
        parts = key.split(",", 2)
        return (parts[1] if len(parts) > 1 else None), ("," + parts[2] if len(parts) > 2 else "")

    @property
    def team(self) -> str | None:
        return self._player_parts()[0]

    @property
    def unum(self) -> int:
        """Uniform number, 0 when not seen."""
        return self.player()[1]

    def player(self) -> tuple[str | None, int]:
        """(team, unum) of a player, decoding each name once (a game holds few; per-cycle readers
        want both)."""
        hit = _PLAYER_OF.get(self.key)
        if hit is None:
            team, rest = self._player_parts()
            num = rest[1:].split(",", 1)[0]
            hit = team, int(num) if num.isdigit() else 0
            if len(_PLAYER_OF) < _PLAYER_OF_MAX:
                _PLAYER_OF[self.key] = hit
        return hit

    @property
    def goalie(self) -> bool:
        return self.key.endswith(",goalie")

    # -- values
    @property
    def values(self) -> list[float | str]:
        """All raw values in wire order."""
        return [v for v in (self.v0, self.v1, self.v2, self.v3, self.v4, self.v5, self.v6, self.v7)
                if v is not None]

    @property
    def dist(self) -> float | None:
        """Distance, or None in a low-quality see (direction only)."""
        return self.v0 if isinstance(self.v1, (int, float)) else None

    @property
    def dir(self) -> float:
        """Direction relative to the observer's head (degrees)."""
        return self.v1 if isinstance(self.v1, (int, float)) else self.v0

    def _identified(self) -> bool:
        return self.key[0] != "p" or self.unum > 0

    @property
    def dist_chg(self) -> float | None:
        v = self.v2
        return v if isinstance(v, (int, float)) and self._identified() else None

    @property
    def dir_chg(self) -> float | None:
        v = self.v3
        return v if isinstance(v, (int, float)) and self._identified() else None

    @property
    def body(self) -> float | None:
        """Seen player's body direction relative to the observer's head (v4+)."""
        v = self.v4
        return v if isinstance(v, (int, float)) else None

    @property
    def head(self) -> float | None:
        """Seen player's head direction relative to the observer's head (v5+)."""
        v = self.v5
        return v if isinstance(v, (int, float)) else None

    @property
    def point_dir(self) -> float | None:
        """Pointing direction of a seen player (v8+, only while it points)."""
        if self.key[0] != "p":
            return None
        v = self.v6 if self._identified() else self.v2
        return v if isinstance(v, (int, float)) else None

    @property
    def flag(self) -> str | None:
        """``"t"`` tackling or ``"k"`` kicked last cycle (players), else None."""
        for v in (self.v2, self.v3, self.v6, self.v7):
            if isinstance(v, str):
                return v
        return None

    def wire(self) -> str:
        """``((NAME) V ...)`` as rcssserver prints it."""
        vals = [v if v.__class__ is str else str(v) if v.__class__ is int else "%g" % v
                for v in (self.v0, self.v1, self.v2, self.v3, self.v4, self.v5, self.v6, self.v7)
                if v is not None]
        return "((%s) %s)" % (self.key.replace(",", " ").replace("'", '"'), " ".join(vals))


class GlobalObject(SeenObject, array_like=True, gc=False):
    """One object of a coach's ``see_global`` / ``(ok look ...)``: raw world coordinates.

    Goals ``X Y``; ball ``X Y VX VY``; players ``X Y VX VY BODY NECK [POINT_DIR] [t|k]``.
    """

    @property
    def x(self) -> float:
        return self.v0

    @property
    def y(self) -> float:
        return self.v1

    @property
    def vx(self) -> float | None:
        return self.v2 if isinstance(self.v2, (int, float)) else None

    @property
    def vy(self) -> float | None:
        return self.v3 if isinstance(self.v3, (int, float)) else None

    @property
    def neck(self) -> float | None:
        """Neck angle relative to the body (players)."""
        return self.head

    @property
    def point_dir(self) -> float | None:
        v = self.v6
        return v if isinstance(v, (int, float)) else None


class SeeGlobal(msgspec.Struct, array_like=True, gc=False):
    """``(see_global TIME ...)`` (``look`` False) or the ``(ok look TIME ...)`` reply (``look`` True)."""

    time: int
    objects: list[GlobalObject]
    look: bool = False

    def format(self, nul: bool = True) -> bytes:
        head = "(ok look " if self.look else "(see_global "
        body = " ".join([o.wire() for o in self.objects])
        text = f"{head}{self.time} {body})" if body else f"{head}{self.time})"
        return text.encode("latin-1") + (b"\0" if nul else b"")


_GLOBAL_EXTRAS = {False: (8.0, 13.0), True: (13.0, None)}
"""Coach visuals by kind (``look``): the first version with each player's pointing direction and
``t`` (tackling), and the first with ``k`` (kicked; never in a look reply)."""


class GlobalWriter:
    """Writes a coach's ``see_global`` (``look`` False) or ``(ok look ...)`` reply for one client
    version, as rcssserver's ``VisualSenderCoach`` serializers print them
    (``src/visualsendercoach.cpp``, ``src/serializercoachstdv1.cpp`` .. ``v13.cpp``).

    v7+: ``(see_global T ((g r) 52.5 0) ((g l) -52.5 0) ((b) X Y VX VY) ((p "TEAM" UNUM [goalie])
    X Y VX VY BODY NECK [POINT_DIR] [t|k]) ...)``; before v7 the head is ``see``, the names long
    (``(goal r)``, ``(ball)``, ``(player TEAM UNUM [goalie])``) and a player's angles come before
    his velocity.  Which extras a client gets is :attr:`extras` / :attr:`kicks`
    (:data:`_GLOBAL_EXTRAS`); angles are whole degrees as the caller rounds them.  The output
    parses back (:func:`parse_see_global`) to a :class:`SeeGlobal` that formats to the same bytes.
    """

    __slots__ = ("head", "goals_ball", "short", "extras", "kicks", "_names")

    def __init__(self, version: float, look: bool = False) -> None:
        self.short = short = version >= 7.0
        self.head = "(ok look %d " if look else "(see_global %d " if short else "(see %d "
        right, left = fmt_num(PITCH_LENGTH / 2), fmt_num(-PITCH_LENGTH / 2)
        goal, ball = ("g", "b") if short else ("goal", "ball")
        self.goals_ball = f"(({goal} r) {right} 0) (({goal} l) {left} 0) (({ball}) %g %g %g %g)"
        point_from, kick_from = _GLOBAL_EXTRAS[look]
        self.extras = version >= point_from
        """Pointing directions and ``t`` are printed (the caller passes them only then)."""
        self.kicks = kick_from is not None and version >= kick_from
        """``k`` is printed for a player who kicked."""
        self._names: dict[tuple[str, int, bool], str] = {}

    def _name(self, team: str, unum: int, goalie: bool) -> str:
        key = (team, unum, goalie)
        name = self._names.get(key)
        if name is None:
            if len(self._names) >= _PLAYER_OF_MAX:
                self._names.clear()
            g = " goalie" if goalie else ""
            name = self._names[key] = (f'((p "{team}" {unum}{g})' if self.short
                                       else f"((player {team} {unum}{g})")
        return name

    def player(self, team: str, unum: int, goalie: bool, x: float, y: float, vx: float,
               vy: float, body: int, neck: int, point: int | None = None,
               flag: str | None = None) -> str:
        """One player: ``point`` his pointing direction in degrees, ``flag`` ``t`` or ``k``
        (give them only as :attr:`extras` / :attr:`kicks` say)."""
        name = self._name(team, unum, goalie)
        if not self.short:
            return "%s %g %g %d %d %g %g)" % (name, x, y, body, neck, vx, vy)
        s = "%s %g %g %g %g %d %d" % (name, x, y, vx, vy, body, neck)
        if point is not None:
            s += " %d" % point
        if flag:
            s += " " + flag
        return s + ")"

    def message(self, time: int, ball: tuple[float, float, float, float],
                players: list[str]) -> bytes:
        """The NUL-terminated datagram from the ball ``(x, y, vx, vy)`` and :meth:`player` texts."""
        text = self.head % time + self.goals_ball % ball
        if players:
            text += " " + " ".join(players)
        return (text + ")\0").encode("latin-1")


class See(msgspec.Struct, array_like=True, gc=False):
    """A see message: cycle ``time`` and the seen objects in message order."""

    time: int
    objects: list[SeenObject]

    def format(self, nul: bool = True) -> bytes:
        return format_see(self.time, self.objects, nul)


def format_see(time: int, objects: Iterable[SeenObject], nul: bool = True) -> bytes:
    """Encode a see message exactly as rcssserver prints it."""
    body = " ".join([o.wire() for o in objects])
    text = f"(see {time} {body})" if body else f"(see {time})"
    return text.encode("latin-1") + (b"\0" if nul else b"")


# ---------------------------------------------------------------- names per version

_LONG = {"f": "flag", "g": "goal", "b": "ball", "p": "player", "l": "line",
         "F": "Flag", "G": "Goal", "B": "Ball", "P": "Player"}


def landmark_name(lm: Landmark | Line, version: int) -> str:
    """A flag, goal or line name for a client of ``version``."""
    return lm.name if version >= 6 else lm.long_name


def player_name(version: int, team: str | None = None, unum: int = 0, goalie: bool = False) -> str:
    """A seen player's name: ``p "T" 2 goalie`` (v6+), ``player T 2`` (v1-v5, no goalie mark)."""
    if version < 6:
        return " ".join(["player"] + ([team] if team else []) + ([str(unum)] if team and unum else []))
    out = "p"
    if team:
        out += f' "{team}"'
        if unum:
            out += f" {unum}"
            if goalie:
                out += " goalie"
    return out


def close_name(kind: str, version: int) -> str:
    """Name of an object outside the view cone: ``F G B P`` (v6+) or ``Flag Goal Ball Player``."""
    return kind if version >= 6 else _LONG[kind]


def ball_name(version: int) -> str:
    return "b" if version >= 6 else "ball"


# ---------------------------------------------------------------- parsing

def _json_table() -> bytes:
    table = bytearray(range(256))
    for c in b"[]{}\\',\t\n\r\x0b\x0c\x00\x01":
        table[c] = 1  # JSON-significant or other white space: force the exact parser
    table[ord(" ")] = ord(",")
    table[ord(")")] = ord('"')  # closes the name string; object ends are rewritten before
    table[ord('"')] = ord("'")
    return bytes(table)


_TO_JSON = _json_table()
_NEGATIVE_ZERO = re.compile(rb",-0(?=[,\]]|\Z)")
"""A ``-0`` value in the JSON body (JSON reads ``-0`` as the integer 0, ``-0.0`` keeps the sign)."""
_DECODE_SEE = msgspec.json.Decoder(See).decode
_DECODE_GLOBAL = msgspec.json.Decoder(SeeGlobal).decode


def _fast(data: bytes, head: bytes, decode, tail: bytes, signed_zero: bool = False):
    """The JSON fast path for ``(HEAD TIME ((NAME) V...) ...)``; None when it does not apply.
    ``signed_zero`` reads ``-0`` values as ``-0.0`` (JSON's ``-0`` is the integer 0)."""
    end = len(data)
    if end and data[end - 1] == 0:
        end -= 1
    start = len(head)
    sp = data.find(b" ", start, end)
    if not (data.startswith(head) and sp > start and data.startswith(b" ((", sp) and end - sp > 6
            and data[end - 2:end] == b"))"):
        return None
    if data.count(b'"') & 1:
        return None  # an unterminated string: the exact parser reports it
    # players' t/k marks are bare words in JSON and must be quoted: "k" (kicked last cycle) is
    # common in keepaway (holding keepers kick every cycle), "t" (tackling) rare, so its fix is
    # only applied when the first decoding fails
    body = data[sp + 3:end - 2].translate(_TO_JSON).replace(b'",((', b'],["')
    if b"(" in body:
        return None  # a parenthesis inside a name, or nesting: not a see rcssserver writes
    if signed_zero and b",-0" in body:
        body = _NEGATIVE_ZERO.sub(b",-0.0", body)
    body = body.replace(b",k]", b',"k"]')
    if body[-2:] == b",k":
        body = body[:-1] + b'"k"'
    head = b"[" + data[start:sp] + b',[["'
    try:
        return decode(head + body + b"]]" + tail)
    except (msgspec.DecodeError, msgspec.ValidationError):
        pass
    body = body.replace(b",t]", b',"t"]')
    if body[-2:] == b",t":
        body = body[:-1] + b'"t"'
    try:
        return decode(head + body + b"]]" + tail)
    except (msgspec.DecodeError, msgspec.ValidationError):
        return None


def parse_see(data: bytes, exact: bool = False, signed_zero: bool = False) -> See:
    """Parse a see message into a :class:`See`; :class:`ProtocolError` if it is not one.

    ``exact`` skips the fast path, keeping the sign of ``-0`` values (the fast path reads them
    as 0), for tools that must re-encode byte for byte; ``signed_zero`` keeps it on the fast
    path too (``-0.0``), for clients whose arithmetic must see what the exact parse gives.
    """
    return ((not exact and _fast(data, b"(see ", _DECODE_SEE, b"]", signed_zero))
            or _parse_exact(data, See, False))


def parse_see_global(data: bytes, exact: bool = False, signed_zero: bool = False) -> SeeGlobal:
    """Parse a coach's ``(see_global ...)`` or ``(ok look ...)``; :class:`ProtocolError` if neither.
    ``exact`` and ``signed_zero`` as for :func:`parse_see`."""
    look = data.startswith(b"(ok look ")
    if not exact:
        fast = (_fast(data, b"(ok look ", _DECODE_GLOBAL, b",true]", signed_zero) if look
                else _fast(data, b"(see_global ", _DECODE_GLOBAL, b"]", signed_zero))
        if fast is not None:
            return fast
    return _parse_exact(data, SeeGlobal, look)


def _parse_exact(data: bytes, cls, look: bool):
    """The exact path: the S-expression parser, then the same objects as the fast path."""
    exprs = parse(data)
    if len(exprs) != 1:
        raise ProtocolError("a see datagram holds one expression", 0)
    e = exprs[0]
    if look:
        if e[:2] != ["ok", "look"]:
            raise ProtocolError("expected (ok look TIME ...)", 0)
        e = e[1:]
    head = "see" if cls is See else "look" if look else "see_global"
    if len(e) < 2 or e[0] != head or not isinstance(e[1], int) or isinstance(e[1], bool):
        raise ProtocolError(f"expected ({head} TIME ...)", 0)
    obj_cls = SeenObject if cls is See else GlobalObject
    objects = []
    for item in e[2:]:
        if not (isinstance(item, list) and item and isinstance(item[0], list) and item[0]):
            raise ProtocolError("malformed see object", 0)
        name, values = item[0], item[1:]
        if len(values) > 8:
            raise ProtocolError("too many values in a see object", 0)
        for v in values:
            if isinstance(v, list) or (isinstance(v, str) and v not in ("t", "k")):
                raise ProtocolError(f"bad see value {v!r}", 0)
        parts = []
        for atom in name:
            if isinstance(atom, list):
                raise ProtocolError("nested see object name", 0)
            parts.append(f"'{atom}'" if isinstance(atom, Quoted) else
                         atom if isinstance(atom, str) else fmt_num(atom))
        objects.append(obj_cls(",".join(parts), *values))
    return See(e[1], objects) if cls is See else SeeGlobal(e[1], objects, look)
