"""Short server messages: init/reconnect replies, error, warning, ok, think, score,
change_player_type, and ``hear`` in every form rcssserver sends.

Each message is a frozen msgspec Struct with ``format(nul=True) -> bytes``.
:func:`parse_server_message` reads any server datagram for a player, trainer or online coach
and returns the typed message (see, sense_body and the parameter messages included) or, for a
kind it does not model, the generic S-expression list; it raises only
:class:`~protocol.sexp.ProtocolError`.

``hear`` forms (rcssserver ``src/serializerplayerstd*.cpp``, ``src/serializercoachstd*.cpp``) are
one table, :data:`HEAR_FORMS`: a regular expression to read the part after ``(hear`` and a template
to write it, keyed by the form name stored in :attr:`Hear.form`.  Say texts may contain parentheses
(players' says allow them), so hear is read with these patterns, not with the S-expression parser.
"""

from __future__ import annotations

import re

import msgspec

from protocol.fullstate import parse_fullstate
from protocol.params import PlayerParam, PlayerType, ServerParam
from protocol.see import parse_see, parse_see_global
from protocol.sense_body import parse_sense_body
from protocol.sexp import ProtocolError, Quoted, fmt_num, parse, tagged_text

__all__ = [
    "InitReply", "Reconnect", "Error", "Warning", "Ok", "Think", "ScoreReply", "ChangePlayerType",
    "Hear", "HEAR_FORMS", "hear_text", "parse_hear", "parse_server_message",
]


class _Msg(msgspec.Struct, frozen=True, gc=False):
    def text(self) -> str:
        """``(TAG FIELD ...)`` (:func:`protocol.sexp.tagged_text`); replies of another shape
        write themselves."""
        return tagged_text(self)

    def format(self, nul: bool = True) -> bytes:
        data = self.text().encode("latin-1")
        return data + b"\0" if nul else data


class InitReply(_Msg, tag="init"):
    """Player ``(init l 3 before_kick_off)``; trainer ``(init ok)``; online coach ``(init l ok)``."""

    side: str | None
    unum: int | None = None
    play_mode: str | None = None

    def text(self) -> str:
        if self.unum is None:
            return f"(init {self.side} ok)" if self.side else "(init ok)"
        return f"(init {self.side} {self.unum} {self.play_mode})"


class Reconnect(_Msg, tag="reconnect"):
    side: str
    play_mode: str


class Error(_Msg, tag="error"):
    """``(error TEXT)``; TEXT may hold spaces (``no team with name X``)."""

    message: str


class Warning(_Msg, tag="warning"):
    message: str


class Ok(_Msg, tag="ok"):
    """``(ok WHAT ARGS...)``; ``rest`` is the raw text after WHAT (e.g. ``check_ball 0 in_field``
    gives what=check_ball, rest=``0 in_field``); ``newline`` for replies rcssserver ends with ``\\n``."""

    what: str
    rest: str = ""
    newline: bool = False

    def text(self) -> str:
        body = f"(ok {self.what} {self.rest})" if self.rest else f"(ok {self.what})"
        return body + "\n" if self.newline else body


class Think(_Msg, tag="think"):
    """``(think)``: the synchronous server's call for this cycle's commands."""


class ScoreReply(_Msg, tag="score"):
    time: int
    our: int
    their: int


class ChangePlayerType(_Msg, tag="change_player_type"):
    """Teammates get ``(change_player_type UNUM TYPE)``, opponents ``(change_player_type UNUM)``;
    v16+ also ``(change_player_type l|r UNUM goalie)`` (``side`` set, ``type_id`` None)."""

    unum: int
    type_id: int | None = None
    side: str | None = None

    def text(self) -> str:
        if self.side is not None:
            return f"(change_player_type {self.side} {self.unum} goalie)"
        return tagged_text(self)


class Hear(_Msg, tag="hear"):
    """One heard message.

    ``form`` names the wire layout (:data:`HEAR_FORMS`); ``sender`` is ``referee``, ``coach``,
    ``self``, ``online_coach_left``/``online_coach_right``, ``our``/``opp`` (players, v8+),
    ``player`` (v1-v7 players, or a player heard by a coach, then with ``team``); ``direction``
    relative to the listener's body; ``message`` without quotes (None for the short
    ``(hear T our UNUM)`` form).
    """

    time: int
    form: str
    sender: str
    message: str | None = None
    direction: float | None = None
    unum: int = 0
    team: str | None = None
    goalie: bool = False
    """A goalie heard by a v7+ coach (``coach_hears_player``)."""

    def text(self) -> str:
        return hear_text(self.form, time=self.time, sender=self.sender, message=self.message,
                         team=self.team, unum=self.unum, goalie=self.goalie,
                         dir=fmt_num(self.direction) if self.direction is not None else "")


def hear_text(form: str, **fields) -> str:
    """A ``(hear ...)`` in the layout ``form`` of :data:`HEAR_FORMS` from its fields (``time``,
    ``sender``, ``dir`` as printed, ``unum``, ``team``, ``goalie`` (a bool), ``message``): what the
    server sends."""
    if "goalie" in fields:
        fields["goalie"] = " goalie" if fields["goalie"] else ""
    return "(hear " + HEAR_FORMS[form][1].format_map(fields) + ")"


_D = r"(-?\d+(?:\.\d+)?)"
_NAMED = "(referee|coach|self|online_coach_left|online_coach_right)"
HEAR_FORMS: dict[str, tuple[re.Pattern, str, str, tuple[str, ...]]] = {
    # name: (pattern of the text between "(hear " and the final ")", template, sender, group fields)
    "named_first": (re.compile(rf"{_NAMED} (-?\d+) (.*)", re.S), "{sender} {time} {message}", "",
                    ("sender", "time", "message")),
    "named_quoted": (re.compile(rf"(-?\d+) {_NAMED} \"(.*)\"", re.S), '{time} {sender} "{message}"', "",
                     ("time", "sender", "message")),
    "named": (re.compile(rf"(-?\d+) {_NAMED} (.*)", re.S), "{time} {sender} {message}", "",
              ("time", "sender", "message")),
    "our": (re.compile(rf"(-?\d+) {_D} our (\d+) \"(.*)\"", re.S), '{time} {dir} our {unum} "{message}"', "our",
            ("time", "direction", "unum", "message")),
    "opp": (re.compile(rf"(-?\d+) {_D} opp \"(.*)\"", re.S), '{time} {dir} opp "{message}"', "opp",
            ("time", "direction", "message")),
    "our_short": (re.compile(r"(-?\d+) our (\d+)"), "{time} our {unum}", "our", ("time", "unum")),
    "opp_short": (re.compile(r"(-?\d+) opp"), "{time} opp", "opp", ("time",)),
    "player_quoted": (re.compile(rf"(-?\d+) {_D} \"(.*)\"", re.S), '{time} {dir} "{message}"', "player",
                      ("time", "direction", "message")),
    "player": (re.compile(rf"(-?\d+) {_D} (.*)", re.S), "{time} {dir} {message}", "player",
               ("time", "direction", "message")),
    "coach_hears_player": (re.compile(r"(-?\d+) \(p \"([^\"]*)\" (\d+)( goalie)?\) \"(.*)\"", re.S),
                           '{time} (p "{team}" {unum}{goalie}) "{message}"', "player",
                           ("time", "team", "unum", "goalie", "message")),
    "coach_hears_player_long": (re.compile(r"(-?\d+) \(player (\S+) (\d+)\) (.*)", re.S),
                                "{time} (player {team} {unum}) {message}", "player",
                                ("time", "team", "unum", "message")),
    "player_first": (re.compile(r"\(player (\S+) (\d+)\) (-?\d+) (.*)", re.S),
                     "(player {team} {unum}) {time} {message}", "player", ("team", "unum", "time", "message")),
}
"""Every hear layout, tried in this order (the first full match wins).  v1-v6 players get the
unquoted forms, v7 ``player_quoted``/``named_quoted``, v8+ ``our``/``opp`` (short forms when the
hear capacity is exhausted).  Coaches (rcssserver ``src/serializercoachstdv1.cpp``, ``v7.cpp``,
``src/serializeronlinecoachstdv1.cpp``, ``v7.cpp``): the trainer hears the referee as
``named_first`` in every version; v7+ coaches hear players as ``coach_hears_player`` (the short
name, `` goalie`` included) and other coaches as ``named_quoted``; before v7 the trainer hears
``player_first`` and ``named_first``, an online coach ``coach_hears_player_long`` (the long name,
no goalie mark) and ``named``."""

_HEAR_CONV = {"time": int, "direction": float, "unum": int, "message": str, "sender": str, "team": str,
              "goalie": bool}


def parse_hear(data: bytes) -> Hear:
    """Parse any ``(hear ...)`` datagram; :class:`ProtocolError` if it matches no known form."""
    end = len(data)
    while end and data[end - 1] == 0:
        end -= 1
    if not (data.startswith(b"(hear ") and end > 7 and data[end - 1] == 0x29):
        raise ProtocolError("not a hear message", 0)
    inner = data[6:end - 1].decode("latin-1")
    for form, (pattern, _tmpl, sender, fields) in HEAR_FORMS.items():
        m = pattern.fullmatch(inner)
        if m is not None:
            kw = {f: _HEAR_CONV[f](g) for f, g in zip(fields, m.groups())}
            kw.setdefault("sender", sender)
            return Hear(form=form, **kw)
    raise ProtocolError("unknown hear form", 6)


# ---------------------------------------------------------------- dispatch

def _words(items: list) -> str:
    return " ".join(_atom_text(i) for i in items)


def _atom_text(item) -> str:
    if isinstance(item, list):
        return "(" + " ".join(_atom_text(i) for i in item) + ")"
    if isinstance(item, Quoted):
        return f'"{item}"'
    if isinstance(item, str):
        return item
    return fmt_num(item)


def _ok(data: bytes) -> Ok:
    end = len(data)
    while end and data[end - 1] == 0:
        end -= 1
    newline = data[end - 1:end] == b"\n"
    text = data[:end - 1 if newline else end].decode("latin-1")
    parse(text.encode("latin-1"))  # validates; raises ProtocolError with the offset
    body = text[4:-1]
    what, _, rest = body.partition(" ")
    if not what:
        raise ProtocolError("(ok) without a subject", 0)
    return Ok(what, rest, newline)


_PARAM_MESSAGES = {"server_param": ServerParam, "player_param": PlayerParam, "player_type": PlayerType}


def parse_server_message(data: bytes, version: int | None = None):
    """The typed form of one server datagram (generic S-expression list for unmodelled kinds).

    ``version`` selects the sense_body layout (None: detect it)."""
    if data.startswith(b"(see "):
        return parse_see(data)
    if data.startswith(b"(sense_body "):
        return parse_sense_body(data, version)
    if data.startswith(b"(hear "):
        return parse_hear(data)
    if data.startswith(b"(fullstate "):
        return parse_fullstate(data)
    if data.startswith((b"(see_global ", b"(ok look ")):
        return parse_see_global(data)
    if data.startswith(b"(ok "):
        return _ok(data)
    exprs = parse(data)
    if len(exprs) != 1:
        return exprs
    e = exprs[0]
    if not e or not isinstance(e[0], str):
        return e
    head, args = e[0], e[1:]
    try:
        if head in ("error", "warning"):
            return (Error if head == "error" else Warning)(_words(args))
        if head == "think" and not args:
            return Think()
        if head == "init":
            if len(args) == 3 and isinstance(args[1], int):
                return InitReply(args[0], args[1], args[2])
            if args == ["ok"]:
                return InitReply(None)
            if len(args) == 2 and args[1] == "ok":
                return InitReply(args[0])
        if head == "reconnect" and len(args) == 2:
            return Reconnect(args[0], args[1])
        if head == "score" and len(args) == 3 and all(type(a) is int for a in args):
            return ScoreReply(*args)
        if head == "change_player_type":
            if len(args) == 3 and args[2] == "goalie":
                return ChangePlayerType(args[1], None, args[0])
            if 1 <= len(args) <= 2:
                return ChangePlayerType(*args)
        if head in ("server_param", "player_param", "player_type"):
            return _PARAM_MESSAGES[head].from_message(e)
    except (TypeError, msgspec.ValidationError, ValueError) as err:
        raise ProtocolError(f"malformed {head}: {err}", 0) from None
    return e
