"""Player command datagrams: rcssserver's lexer and grammar, and their answers (spec 3.1).

``execute(world, p, data)`` runs the commands of one datagram left to right, as rcssserver's
bison parser does: each command takes effect when its closing parenthesis is read; at the first
lexical or grammatical fault the rest is abandoned and ``(error illegal_command_form)`` is
answered.  It returns the reply datagrams (NUL-terminated) to send to that player, in order.
After ``(bye)`` the player is disabled (``p.enabled`` False): the caller closes its socket.
"""

from __future__ import annotations

import re

from . import actions
from .body import sense_body_message
from .world import Player, World

ILLEGAL = b"(error illegal_command_form)\0"
NOT_NULL = b"(warning message_not_null_terminated)\0"

_SAY_CHARS = r"[-0-9a-zA-Z ().+*/?<>_]"
_QUOTED = re.compile(r'"([0-9A-Za-z().+\-*/?<>_ ]+)"')
_RAW_SAY = re.compile(r"\(say\s+(" + _SAY_CHARS + r"+)\)")
_ATOM = re.compile(r"[-+_.a-zA-Z0-9]+")
_NUMBER = re.compile(r"[+-]?(?:[0-9]+|[0-9]*\.[0-9]+(?:[eE][+-]?[0-9]+)?|[0-9]+(?:\.[0-9]*)?[eE][+-]?[0-9]+)\Z")
_WORD = re.compile(r"[-_a-zA-Z0-9]+\Z")
_WS = " \t\n\r"


class _Fault(Exception):
    """A lexical or grammatical error: stop and answer illegal_command_form."""


def _tokens(text: str, pos: int, end: int):
    """Tokenise ``text[pos:end]`` lazily into '(' / ')' / float / str / ('q', str) items."""
    while pos < end:
        c = text[pos]
        if c in _WS:
            pos += 1
            continue
        if c == "(" or c == ")":
            yield c, pos
            pos += 1
            continue
        if c == '"':
            m = _QUOTED.match(text, pos, end)
            if m is None:
                raise _Fault
            yield ("q", m.group(1)), pos
            pos = m.end()
            continue
        m = _ATOM.match(text, pos, end)
        if m is None:
            raise _Fault
        tok = m.group()
        if _NUMBER.match(tok):
            yield float(tok), pos
        elif _WORD.match(tok):
            yield tok, pos
        else:
            raise _Fault
        pos = m.end()


def execute(world: World, p: Player, data: bytes) -> list[bytes]:
    """Run one datagram of player commands; return the replies."""
    replies: list[bytes] = []
    n = len(data)
    if n == 0 or data[-1] != 0 or n >= 8192:
        if p.version >= 8.0:
            replies.append(NOT_NULL)
    end = data.find(b"\0")
    if end >= 0:
        data = data[:end]
    text = data.decode("latin-1")
    try:
        _run(world, p, text, replies)
    except _Fault:
        replies.append(ILLEGAL)
    return replies


def _run(world: World, p: Player, text: str, replies: list[bytes]) -> None:
    end = len(text)
    toks = _tokens(text, 0, end)
    seen = False
    for tok, pos in toks:
        if tok != "(":
            raise _Fault
        seen = True
        name = next(toks, (None, 0))[0]
        if name == "say":
            rest = _say(world, p, text, pos)
            if rest is None:
                raise _Fault
            if rest < 0:
                return  # an unquoted say swallows the rest of the datagram
            toks = _tokens(text, rest, end)
            continue
        if not isinstance(name, str):
            raise _Fault
        args = _args(toks)
        handler = _HANDLERS.get(name)
        if handler is None:
            raise _Fault
        if not p.enabled:
            continue
        reply = handler(world, p, args)
        if reply:
            replies.append(reply)
    if not seen:
        raise _Fault


def _args(toks) -> list:
    """Arguments up to the matching ')' (nested lists for sub-expressions)."""
    out: list = []
    stack = [out]
    for tok, _pos in toks:
        if tok == "(":
            sub: list = []
            stack[-1].append(sub)
            stack.append(sub)
        elif tok == ")":
            stack.pop()
            if not stack:
                return out
        else:
            stack[-1].append(tok)
    raise _Fault


def _say(world: World, p: Player, text: str, pos: int) -> int | None:
    """Handle a say starting at ``pos``; return the resume offset, -1 if it ate the rest, None on
    a fault."""
    m = re.compile(r'\(say\s*"([0-9A-Za-z().+\-*/?<>_ ]+)"\s*\)').match(text, pos)
    if m is not None:
        if p.enabled:
            actions.say(world, p, m.group(1))
        return m.end()
    m = re.compile(r"\(say\s(" + _SAY_CHARS + r"*)").match(text, pos)
    if m is None:
        return None
    body = m.group(1)
    close = body.rfind(")")
    if close <= 0 or not body[:close].strip():
        return None
    if p.enabled:
        actions.say(world, p, body[:close].strip())
    return -1


def _num(a) -> float:
    if type(a) is not float:
        raise _Fault
    return a


def _word(a) -> str:
    if type(a) is not str:
        raise _Fault
    return a


# --- handlers: (world, player, args) -> reply bytes or None ---------------------------------


def _dash(world, p, a):
    if len(a) in (1, 2) and all(type(x) is float for x in a):
        actions.dash(world, p, a[0], a[1] if len(a) == 2 else 0.0)
        return None
    if 1 <= len(a) <= 2 and all(isinstance(x, list) for x in a):
        legs = []
        for sub in a:
            if len(sub) != 3 or sub[0] not in ("l", "r"):
                raise _Fault
            legs.append((sub[0], _num(sub[1]), _num(sub[2])))
        if len(legs) == 2 and legs[0][0] == legs[1][0]:
            raise _Fault
        actions.dash_legs(world, p, legs)
        return None
    raise _Fault


def _one(fn):
    def h(world, p, a):
        if len(a) != 1:
            raise _Fault
        fn(world, p, _num(a[0]))
    return h


def _kick(world, p, a):
    if len(a) != 2:
        raise _Fault
    actions.kick(world, p, _num(a[0]), _num(a[1]))


def _long_kick(world, p, a):
    if len(a) != 2:
        raise _Fault
    _num(a[0]), _num(a[1])  # parsed but disabled in rcssserver 19


def _tackle(world, p, a):
    if len(a) == 1:
        actions.tackle(world, p, _num(a[0]))
        return None
    if len(a) == 2 and a[1] in ("on", "off", "true", "false"):
        actions.tackle(world, p, _num(a[0]), a[1] in ("on", "true"))
        return None
    raise _Fault


def _move(world, p, a):
    if len(a) != 2:
        raise _Fault
    r = actions.move(world, p, _num(a[0]), _num(a[1]))
    return r.encode() + b"\0" if r else None


def _change_view(world, p, a):
    if not 1 <= len(a) <= 2 or a[0] not in ("narrow", "normal", "wide"):
        raise _Fault
    q = None
    if len(a) == 2:
        if a[1] not in ("high", "low"):
            raise _Fault
        q = a[1]
    actions.change_view(world, p, a[0], q)


def _pointto(world, p, a):
    if a == ["off"]:
        actions.pointto(world, p, False)
        return None
    if len(a) != 2:
        raise _Fault
    actions.pointto(world, p, True, _num(a[0]), _num(a[1]))


def _attentionto(world, p, a):
    if a == ["off"]:
        actions.attentionto(world, p, False)
        return None
    if len(a) != 2:
        raise _Fault
    team = a[0] if type(a[0]) is str else ("%g" % a[0])
    unum = _num(a[1])
    if unum != int(unum):
        raise _Fault
    actions.attentionto(world, p, True, team, int(unum))


def _change_focus(world, p, a):
    if len(a) != 2:
        raise _Fault
    actions.change_focus(p, _num(a[0]), _num(a[1]))


def _ear(world, p, a):
    if len(a) != 1 or not isinstance(a[0], list) or not a[0]:
        raise _Fault
    sub = a[0]
    if sub[0] not in ("on", "off"):
        raise _Fault
    team = None
    mode = None
    rest = [x if type(x) is str else ("%g" % x) for x in sub[1:]]
    if len(rest) > 2:
        raise _Fault
    if rest and rest[-1] in ("partial", "complete", "p", "c"):
        mode = rest.pop()
    if rest:
        team = rest[0]
    if rest[1:]:
        raise _Fault
    r = actions.ear(world, p, sub[0] == "on", team, mode)
    return r.encode() + b"\0" if r else None


def _noarg(fn):
    def h(world, p, a):
        if a:
            raise _Fault
        return fn(world, p)
    return h


def _sense_body(world, p):
    return sense_body_message(world, p)[:-1]


def _score(world, p):
    our, their = (world.score_l, world.score_r) if p.side == "l" else (world.score_r, world.score_l)
    return f"(score {world.time} {our} {their})".encode()


def _synch_see(world, p):
    actions.set_synch_see(world, p)
    return b"(ok synch_see)"


def _gaussian_see(world, p):
    p.gaussian_see = True
    return b"(ok gaussian_see)"


def _done(world, p):
    p.done = True


def _bye(world, p):
    disable(world, p)
    p.main_action = True


def _compression(world, p, a):
    if len(a) != 1:
        raise _Fault
    _num(a[0])
    return b"(warning compression_unsupported)"


def _clang(world, p, a):
    if (len(a) != 1 or not isinstance(a[0], list) or len(a[0]) != 3 or a[0][0] != "ver"):
        raise _Fault
    lo, hi = _num(a[0][1]), _num(a[0][2])
    return b"(ok clang (ver %d %d))" % (int(lo), int(hi))


def _wrap(fn):
    """Handlers return bytes without NUL or None; add the NUL here, once."""
    def h(world, p, a):
        r = fn(world, p, a)
        if r is None:
            return None
        return r if r.endswith(b"\0") else r + b"\0"
    return h


def disable(world: World, p: Player) -> None:
    """Take a player off the pitch (bye or a dead connection), as ``Player::disable`` does."""
    if world.ball_holder is p:
        world.ball_holder = None
    p.enabled = False
    p.state = 0
    p.x, p.y = p.parking_spot()
    p.vx = p.vy = p.ax = p.ay = 0.0


_HANDLERS = {k: _wrap(v) for k, v in {
    "dash": _dash,
    "turn": _one(actions.turn),
    "turn_neck": _one(actions.turn_neck),
    "kick": _kick,
    "long_kick": _long_kick,
    "tackle": _tackle,
    "catch": _one(actions.catch),
    "move": _move,
    "change_view": _change_view,
    "pointto": _pointto,
    "attentionto": _attentionto,
    "change_focus": _change_focus,
    "ear": _ear,
    "sense_body": _noarg(_sense_body),
    "score": _noarg(_score),
    "synch_see": _noarg(_synch_see),
    "gaussian_see": _noarg(_gaussian_see),
    "done": _noarg(_done),
    "bye": _noarg(_bye),
    "compression": _compression,
    "clang": _clang,
}.items()}
