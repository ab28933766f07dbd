"""Player commands (client -> server): typed, parsed as rcssserver 19's grammar accepts them.

:func:`parse_commands` reads one datagram the way rcssserver's flex/bison parser does: commands
are taken left to right; the first syntax error stops parsing and is reported (rcssserver then
answers ``(error illegal_command_form)``) while the commands before it stand.  Tokens follow the
lexer: integers, reals ``[+-]?[0-9]*.[0-9]+`` and exponent forms, words ``[-_a-zA-Z0-9]+``,
quoted strings over ``[0-9A-Za-z().+-*/?<>_ ]``, and the unquoted say ``(say MESSAGE)``, which
greedily runs to the *last* ``)`` of the datagram.

Every command is a small frozen Struct with a ``wire()`` method; :func:`format_commands` joins
several into one datagram.  Argument ranges (what rcssserver clamps each argument to) are the
data table :data:`ARG_RANGES`; :func:`clamp` applies it with a :class:`~protocol.params.ServerParam`.
"""

from __future__ import annotations

import math
import re
from typing import Callable, Union

import msgspec

from protocol.sexp import MAX_DATAGRAM, fmt_num, tagged_text

__all__ = [
    "Dash", "DashLegs", "Turn", "TurnNeck", "ChangeFocus", "Kick", "LongKick", "Catch", "Say",
    "SenseBodyRequest", "Score", "Move", "ChangeView", "Compression", "Bye", "Done", "PointTo",
    "AttentionTo", "Tackle", "Clang", "Ear", "SynchSee", "GaussianSee", "Init", "Reconnect", "Command",
    "ParsedCommands",
    "parse_commands", "format_commands", "short_num", "ARG_RANGES", "clamp", "dash_direction", "is_finite",
    "MAIN_ACTIONS",
]


class _Cmd(msgspec.Struct, frozen=True, gc=False):
    def wire(self, num: Callable[[float], str] = fmt_num) -> str:
        """``(TAG ARG ...)``, numbers written by ``num`` (:func:`protocol.sexp.tagged_text`);
        commands of another shape write themselves."""
        return tagged_text(self, num)


def _n(x: float) -> str:
    return fmt_num(x)


def short_num(x: float) -> str:
    """A short fixed-point argument (two decimals, trailing zeros dropped) that the server's
    lexer accepts: what clients send, e.g. ``Kick(p, d).wire(short_num)``."""
    s = f"{x:.2f}".rstrip("0").rstrip(".")
    return "0" if s in ("-0", "") else s


class Dash(_Cmd, tag="dash"):
    power: float
    dir: float | None = None


class DashLegs(_Cmd, tag="dash_legs"):
    """Server 19's bipedal dash: ``legs`` is ``(("l", power, dir), ("r", power, dir))`` in wire order."""

    legs: tuple[tuple[str, float, float], ...]

    def wire(self) -> str:
        return "(dash " + " ".join(f"({s} {_n(p)} {_n(d)})" for s, p, d in self.legs) + ")"


class Turn(_Cmd, tag="turn"):
    moment: float


class TurnNeck(_Cmd, tag="turn_neck"):
    moment: float


class ChangeFocus(_Cmd, tag="change_focus"):
    dist_moment: float
    dir_moment: float


class Kick(_Cmd, tag="kick"):
    power: float
    dir: float


class LongKick(_Cmd, tag="long_kick"):
    """Parsed by rcssserver 19 but disabled (does nothing)."""

    power: float
    dir: float


class Catch(_Cmd, tag="catch"):
    dir: float


class Say(_Cmd, tag="say"):
    """``message`` without quotes; ``quoted`` picks ``(say "m")`` or the unquoted ``(say m)``."""

    message: str
    quoted: bool = True

    def wire(self) -> str:
        return f'(say "{self.message}")' if self.quoted else f"(say {self.message})"


class SenseBodyRequest(_Cmd, tag="sense_body"):
    """``(sense_body)``: ask for a sense_body now."""


class Score(_Cmd, tag="score"):
    """``(score)``."""


class Move(_Cmd, tag="move"):
    x: float
    y: float


class ChangeView(_Cmd, tag="change_view"):
    width: str
    """``narrow``, ``normal`` or ``wide``."""
    quality: str | None = None
    """``high``, ``low`` or None (high)."""


class Compression(_Cmd, tag="compression"):
    level: int


class Bye(_Cmd, tag="bye"):
    """``(bye)``: leave the game."""


class Done(_Cmd, tag="done"):
    """``(done)``: this client's commands of the cycle are all sent (synchronous mode)."""


class PointTo(_Cmd, tag="pointto"):
    """``dist``/``dir`` None means ``(pointto off)``."""

    dist: float | None
    dir: float | None = None

    def wire(self) -> str:
        return "(pointto off)" if self.dist is None else f"(pointto {_n(self.dist)} {_n(self.dir)})"


class AttentionTo(_Cmd, tag="attentionto"):
    """``team`` is ``our``/``opp``/``l``/``r``/``left``/``right`` or a team name; None means off."""

    team: str | None
    unum: int = 0

    def wire(self) -> str:
        return "(attentionto off)" if self.team is None else f"(attentionto {self.team} {self.unum})"


class Tackle(_Cmd, tag="tackle"):
    """``power_or_dir``: a direction for v12+ clients, a power before; ``foul`` the optional flag."""

    power_or_dir: float
    foul: bool | None = None
    foul_word: str | None = None
    """The word that was sent (``on``/``off``/``true``/``false``), kept for exact re-encoding."""

    def wire(self) -> str:
        if self.foul is None:
            return f"(tackle {_n(self.power_or_dir)})"
        word = self.foul_word or ("true" if self.foul else "false")
        return f"(tackle {_n(self.power_or_dir)} {word})"


class Clang(_Cmd, tag="clang"):
    min_ver: int
    max_ver: int

    def wire(self) -> str:
        return f"(clang (ver {self.min_ver} {self.max_ver}))"


class Ear(_Cmd, tag="ear"):
    """``(ear (on|off [TEAM] [partial|complete|p|c]))``; ``team`` a side word or a team name."""

    on: bool
    team: str | None = None
    mode: str | None = None

    def wire(self) -> str:
        parts = ["on" if self.on else "off"] + [p for p in (self.team, self.mode) if p is not None]
        return f"(ear ({' '.join(parts)}))"


class SynchSee(_Cmd, tag="synch_see"):
    """``(synch_see)``."""


class GaussianSee(_Cmd, tag="gaussian_see"):
    """``(gaussian_see)``."""


class Init(_Cmd, tag="init"):
    """Connection request on the player port (or, with ``team`` None, the trainer's ``(init (version V))``).

    Not part of the in-session grammar: rcssserver answers a later ``(init ...)`` with
    ``(error illegal_command_form)``; its acceptance rules are the server's (``server/roster.py``).
    ``name`` is the online coach's optional coach name.
    """

    team: str | None
    version: float | None = None
    goalie: bool = False
    name: str | None = None

    def wire(self) -> str:
        parts = ["init"] + [p for p in (self.team, self.name) if p is not None]
        if self.version is not None:
            parts.append(f"(version {_n(self.version)})")
        if self.goalie:
            parts.append("(goalie)")
        return "(" + " ".join(parts) + ")"


class Reconnect(_Cmd, tag="reconnect"):
    team: str
    unum: int


Command = Union[Dash, DashLegs, Turn, TurnNeck, ChangeFocus, Kick, LongKick, Catch, Say,
                SenseBodyRequest, Score, Move, ChangeView, Compression, Bye, Done, PointTo,
                AttentionTo, Tackle, Clang, Ear, SynchSee, GaussianSee]

MAIN_ACTIONS = (Dash, DashLegs, Turn, Kick, Tackle, Catch, Move, Bye)
"""At most one of these takes effect per cycle (the first received); ``move`` only when allowed."""


class ParsedCommands(msgspec.Struct, frozen=True, gc=False):
    """Commands of one datagram; ``error`` is None or the reason parsing stopped."""

    commands: list
    error: str | None = None
    error_offset: int = 0
    plain: bool = False
    """Every number was written as plain decimal digits (the common fast path): none can be
    inf or nan, so :func:`is_finite` need not look."""


def format_commands(*cmds: _Cmd, nul: bool = True) -> bytes:
    """One datagram holding ``cmds`` in order (NUL-terminated, as UvA-derived clients send)."""
    data = "".join([c.wire() for c in cmds]).encode("ascii")
    return data + b"\0" if nul else data


# ---------------------------------------------------------------- lexer

_SAY_CHARS = r"[0-9A-Za-z().+\-*/?<>_ ]"
_UNQ_SAY = re.compile(rb"\(say (" + _SAY_CHARS.encode() + rb"+)\)")
_QSTR = re.compile(rb'"(' + _SAY_CHARS.encode() + rb'+)"')
_NUM = re.compile(rb"(?:[+-]?[0-9]*\.[0-9]+|[+-]?[0-9]+)(?:[eE][+-]?[0-9]+)?")
_WORD = re.compile(rb"[-_a-zA-Z0-9]+")
_WS = re.compile(rb"[ \t\n]*")
_INT = re.compile(rb"[+-]?[0-9]+\Z")

_LP, _RP, _INTT, _REAL, _STR, _WORDT, _SAYT, _ERR = range(8)


def _tokens(data: bytes):
    """Yield (kind, value, offset) like rcssserver's flex lexer (longest match, first rule on ties)."""
    pos, n = 0, len(data)
    while True:
        pos = _WS.match(data, pos).end()
        if pos >= n:
            return
        c = data[pos]
        if c == 0x28:  # (
            m = _UNQ_SAY.match(data, pos)
            if m:
                yield _SAYT, m.group(1).decode("ascii"), pos
                pos = m.end()
            else:
                yield _LP, None, pos
                pos += 1
            continue
        if c == 0x29:
            yield _RP, None, pos
            pos += 1
            continue
        if c == 0x22:
            m = _QSTR.match(data, pos)
            if m:
                yield _STR, m.group(1).decode("ascii"), pos
                pos = m.end()
                continue
            yield _ERR, None, pos
            return
        num = _NUM.match(data, pos)
        word = _WORD.match(data, pos)
        ln = num.end() - pos if num else 0
        lw = word.end() - pos if word else 0
        if ln and ln >= lw:
            text = num.group()
            if _INT.match(text):
                yield _INTT, int(text), pos
            else:
                yield _REAL, float(text), pos
            pos += ln
        elif lw:
            yield _WORDT, word.group().decode("ascii"), pos
            pos += lw
        else:
            yield _ERR, None, pos
            return


# ---------------------------------------------------------------- parser

class _Syntax(Exception):
    def __init__(self, offset: int) -> None:
        self.offset = offset


class _Stream:
    __slots__ = ("toks", "i", "end")

    def __init__(self, data: bytes) -> None:
        self.toks = list(_tokens(data))
        self.i = 0
        self.end = len(data)

    def peek(self):
        return self.toks[self.i] if self.i < len(self.toks) else (None, None, self.end)

    def take(self):
        t = self.peek()
        if t[0] is None or t[0] == _ERR:
            raise _Syntax(t[2])
        self.i += 1
        return t

    def expect(self, kind: int):
        t = self.take()
        if t[0] != kind:
            raise _Syntax(t[2])
        return t[1]

    def word(self, *allowed: str) -> str:
        t = self.take()
        if t[0] != _WORDT or t[1] not in allowed:
            raise _Syntax(t[2])
        return t[1]

    def number(self) -> float:
        t = self.take()
        if t[0] == _INTT:
            return float(t[1])
        if t[0] == _REAL:
            return t[1]
        raise _Syntax(t[2])

    def rp(self) -> None:
        self.expect(_RP)

    def at_rp(self) -> bool:
        return self.peek()[0] == _RP


_KEYWORDS = frozenset(
    "dash turn turn_neck change_focus kick long_kick catch say sense_body score move change_view "
    "compression bye done pointto attentionto tackle clang ear synch_see gaussian_see narrow normal "
    "wide low high on off our opp left right l r partial complete p c ver true false".split())
_SIDES = ("our", "opp", "left", "right", "l", "r")
_EAR_MODES = ("partial", "complete", "p", "c")


def _team_name(s: _Stream) -> str | None:
    """A team side keyword, or a plain (non-keyword) word / quoted string naming a team."""
    kind, value, off = s.peek()
    if kind == _WORDT and value in _SIDES:
        s.i += 1
        return value
    if (kind == _WORDT and value not in _KEYWORDS) or kind == _STR:
        s.i += 1
        return value if kind == _WORDT else f'"{value}"'
    return None


def _two(s: _Stream, cls):
    a = s.number()
    b = s.number()
    s.rp()
    return cls(a, b)


def _p_dash(s: _Stream):
    if s.peek()[0] == _LP:
        legs = []
        while s.peek()[0] == _LP and len(legs) < 2:
            s.take()
            side = s.word("l", "left", "r", "right")
            side = "l" if side in ("l", "left") else "r"
            if legs and legs[0][0] == side:
                raise _Syntax(s.peek()[2])
            p = s.number()
            d = s.number()
            s.rp()
            legs.append((side, p, d))
        s.rp()
        return DashLegs(tuple(legs))
    power = s.number()
    if s.at_rp():
        s.rp()
        return Dash(power)
    d = s.number()
    s.rp()
    return Dash(power, d)


def _p_one(cls):
    def parse(s: _Stream):
        v = s.number()
        s.rp()
        return cls(v)
    return parse


def _p_none(cls):
    def parse(s: _Stream):
        s.rp()
        return cls()
    return parse


def _p_say(s: _Stream):
    msg = s.expect(_STR)
    s.rp()
    return Say(msg, True)


def _p_change_view(s: _Stream):
    width = s.word("narrow", "normal", "wide")
    quality = None
    if not s.at_rp():
        quality = s.word("low", "high")
    s.rp()
    return ChangeView(width, quality)


def _p_compression(s: _Stream):
    level = s.expect(_INTT)
    s.rp()
    return Compression(level)


def _p_pointto(s: _Stream):
    if s.peek()[0] == _WORDT and s.peek()[1] == "off":
        s.take()
        s.rp()
        return PointTo(None)
    return _two(s, PointTo)


def _p_attentionto(s: _Stream):
    if s.peek()[0] == _WORDT and s.peek()[1] == "off":
        s.take()
        s.rp()
        return AttentionTo(None)
    team = _team_name(s)
    if team is None:
        raise _Syntax(s.peek()[2])
    unum = s.expect(_INTT)
    s.rp()
    return AttentionTo(team, unum)


def _p_tackle(s: _Stream):
    v = s.number()
    if s.at_rp():
        s.rp()
        return Tackle(v)
    word = s.word("on", "off", "true", "false")
    s.rp()
    return Tackle(v, word in ("on", "true"), word)


def _p_clang(s: _Stream):
    s.expect(_LP)
    s.word("ver")
    lo = s.expect(_INTT)
    hi = s.expect(_INTT)
    s.rp()
    s.rp()
    return Clang(lo, hi)


def _p_ear(s: _Stream):
    s.expect(_LP)
    on = s.word("on", "off") == "on"
    team = _team_name(s)
    mode = None
    if not s.at_rp():
        mode = s.word(*_EAR_MODES)
    s.rp()
    s.rp()
    return Ear(on, team, mode)


_PARSERS = {
    "dash": _p_dash, "turn": _p_one(Turn), "turn_neck": _p_one(TurnNeck),
    "change_focus": lambda s: _two(s, ChangeFocus), "kick": lambda s: _two(s, Kick),
    "long_kick": lambda s: _two(s, LongKick), "catch": _p_one(Catch), "say": _p_say,
    "sense_body": _p_none(SenseBodyRequest), "score": _p_none(Score), "move": lambda s: _two(s, Move),
    "change_view": _p_change_view, "compression": _p_compression, "bye": _p_none(Bye),
    "done": _p_none(Done), "pointto": _p_pointto, "attentionto": _p_attentionto, "tackle": _p_tackle,
    "clang": _p_clang, "ear": _p_ear, "synch_see": _p_none(SynchSee), "gaussian_see": _p_none(GaussianSee),
}


_FAST_CMD = re.compile(rb"\((turn_neck|turn|dash|kick|move|catch|done)((?: [-+]?[0-9]{1,12}(?:\.[0-9]{1,12})?){0,2})\)")
"""One command of the form agents send nearly every cycle: a name, single spaces, plain numbers."""
_FAST_CLASS = {(b"dash", 1): Dash, (b"dash", 2): Dash, (b"turn", 1): Turn, (b"turn_neck", 1): TurnNeck,
               (b"kick", 2): Kick, (b"move", 2): Move, (b"catch", 1): Catch, (b"done", 0): Done}


def _parse_fast(data: bytes) -> list | None:
    """The commands of a datagram made only of :data:`_FAST_CMD` commands, else None.

    Such text lexes to exactly these tokens (an integer token becomes float(int), a real
    float(text)), so the result equals :func:`_parse_full`'s; anything else returns None and
    takes the full lexer and grammar.  A player's datagram takes ~4 us here instead of ~11."""
    out = []
    pos, n = 0, len(data)
    match = _FAST_CMD.match
    while pos < n:
        m = match(data, pos)
        if m is None:
            return None
        args = m.group(2).split()
        cls = _FAST_CLASS.get((m.group(1), len(args)))
        if cls is None:
            return None
        out.append(cls(*[float(a) if b"." in a else float(int(a)) for a in args]))
        pos = m.end()
    return out or None


def parse_commands(data: bytes) -> ParsedCommands:
    """Parse a player datagram (trailing NULs ignored) into commands, stopping at the first error."""
    end = data.find(b"\0")
    if end >= 0:
        data = data[:end]
    if len(data) > MAX_DATAGRAM:
        return ParsedCommands([], "datagram too long", MAX_DATAGRAM)
    fast = _parse_fast(data)
    if fast is not None:
        return ParsedCommands(fast, plain=True)
    return _parse_full(data)


def _parse_full(data: bytes) -> ParsedCommands:
    """rcssserver's lexer and grammar over ``data`` (NUL-free, at most MAX_DATAGRAM bytes)."""
    s = _Stream(data)
    out: list = []
    try:
        if s.peek()[0] is None:
            raise _Syntax(0)
        while s.peek()[0] is not None:
            kind, value, off = s.take()
            if kind == _SAYT:
                out.append(Say(value, False))
                continue
            if kind != _LP:
                raise _Syntax(off)
            kind, value, off = s.take()
            parser = _PARSERS.get(value) if kind == _WORDT else None
            if parser is None:
                raise _Syntax(off)
            out.append(parser(s))
    except _Syntax as e:
        return ParsedCommands(out, "illegal_command_form", e.offset)
    return ParsedCommands(out)


# ---------------------------------------------------------------- argument ranges

ARG_RANGES: dict[tuple[type, str], tuple[str, str]] = {
    (Dash, "power"): ("min_dash_power", "max_dash_power"),
    (Dash, "dir"): ("min_dash_angle", "max_dash_angle"),
    (Turn, "moment"): ("minmoment", "maxmoment"),
    (TurnNeck, "moment"): ("minneckmoment", "maxneckmoment"),
    (Kick, "power"): ("minpower", "maxpower"),
    (Kick, "dir"): ("minmoment", "maxmoment"),
    (Catch, "dir"): ("min_catch_angle", "max_catch_angle"),
}
"""(command, argument) -> (ServerParam names of the lower and upper bound rcssserver clamps to).

Tackle: a v12+ direction is clamped to [minmoment, maxmoment]; a v<12 power to
[-max_back_tackle_power, max_tackle_power] (see :func:`clamp`).  The result of turn_neck is
further clamped to [minneckang, maxneckang] and change_focus to its state limits by the server.
"""


def clamp(cmd: _Cmd, sp, version: int = 19) -> _Cmd:
    """``cmd`` with its arguments clamped to rcssserver's ranges (a dash direction is also
    rounded to ``dash_angle_step``, a bipedal dash per leg)."""
    if isinstance(cmd, Tackle):
        lo, hi = ((sp.minmoment, sp.maxmoment) if version >= 12
                  else (-sp.max_back_tackle_power, sp.max_tackle_power))
        return msgspec.structs.replace(cmd, power_or_dir=min(max(cmd.power_or_dir, lo), hi))
    if isinstance(cmd, DashLegs):
        legs = tuple((side, _clip(p, sp.min_dash_power, sp.max_dash_power), dash_direction(sp, d))
                     for side, p, d in cmd.legs)
        return DashLegs(legs)
    changes = {}
    for (cls, arg), (lo, hi) in ARG_RANGES.items():
        if type(cmd) is cls:
            v = getattr(cmd, arg)
            if v is not None:
                changes[arg] = _clip(v, getattr(sp, lo), getattr(sp, hi))
    if isinstance(cmd, Dash) and cmd.dir is not None:
        changes["dir"] = dash_direction(sp, cmd.dir)
    return msgspec.structs.replace(cmd, **changes) if changes else cmd


def _clip(v: float, lo: float, hi: float) -> float:
    return lo if v < lo else hi if v > hi else v


def dash_direction(sp, direction: float) -> float:
    """A dash direction clamped to [min_dash_angle, max_dash_angle] and rounded (rint) to dash_angle_step."""
    d = _clip(direction, sp.min_dash_angle, sp.max_dash_angle)
    step = sp.dash_angle_step
    return d if step < 1e-10 else step * round(d / step)


def is_finite(cmd: _Cmd) -> bool:
    """False when a numeric argument is inf/nan (rcssserver's atof would accept them; ignore such commands)."""
    isfinite = math.isfinite
    for v in msgspec.structs.astuple(cmd):
        if v.__class__ is float and not isfinite(v):
            return False
    return True
