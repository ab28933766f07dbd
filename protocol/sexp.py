"""S-expressions as rcssserver writes and reads them.

A datagram is one or more parenthesised expressions, optionally followed by a NUL byte.
Atoms decode to ``int``, ``float``, ``str`` (bare words) or :class:`Quoted` (a double-quoted
string, kept distinct so that re-encoding gives back the quotes).  ``-0`` decodes to ``-0.0``
so that the sign survives a round trip.
"""

from __future__ import annotations

import re

MAX_DATAGRAM = 8192
"""rcssserver's receive buffer; longer datagrams are refused."""


class ProtocolError(ValueError):
    """Any failure to parse a datagram; ``offset`` is the byte offset of the fault."""

    def __init__(self, message: str, offset: int) -> None:
        super().__init__(f"{message} at byte {offset}")
        self.offset = offset


class Quoted(str):
    """A double-quoted string atom (team names in see messages, some say messages)."""

    __slots__ = ()


_TOKEN = re.compile(rb'\s*(?:(\()|(\))|"((?:[^"\\]|\\.)*)"|([^\s()"]+))')
_ALL_TOKENS = re.compile(rb'\s*(?:(\()|(\))|"((?:[^"\\]|\\.)*)"|([^\s()"]+)|(\S))')
_INT = re.compile(rb"[+-]?\d+\Z")
_FLOAT = re.compile(rb"[+-]?(?:\d+\.?\d*(?:[eE][+-]?\d+)?|\.\d+(?:[eE][+-]?\d+)?|inf|nan)\Z", re.I)
_ATOMS: dict[bytes, object] = {}
"""Decoded atoms by their bytes (bounded), so repeated words and numbers are decoded once."""


def _atom(tok: bytes) -> int | float | str:
    v = _ATOMS.get(tok)
    if v is not None:
        return v
    if _INT.match(tok):
        v = int(tok)
        if v == 0 and tok[:1] == b"-":
            v = -0.0
    elif _FLOAT.match(tok):
        v = float(tok)
    else:
        try:
            v = tok.decode("ascii")
        except UnicodeDecodeError:
            v = tok.decode("latin-1")
    if len(_ATOMS) < 4096 and len(tok) < 32:
        _ATOMS[tok] = v
    return v


def parse(data: bytes | str) -> list:
    """Parse a whole datagram into the list of its top-level expressions.

    Trailing NUL bytes and white space are ignored.  Raises :class:`ProtocolError` (and
    nothing else) for unbalanced parentheses, an unterminated string, an atom outside any
    list, empty input or a datagram over :data:`MAX_DATAGRAM` bytes.
    """
    if isinstance(data, str):
        data = data.encode("latin-1", "replace")
    n = len(data)
    if n > MAX_DATAGRAM:
        raise ProtocolError(f"datagram of {n} bytes exceeds {MAX_DATAGRAM}", MAX_DATAGRAM)
    end = data.find(b"\0")
    if end >= 0:
        data = data[:end]
    top = _parse_fast(data)
    return top if top is not None else _parse_checked(data)


def _parse_fast(data: bytes) -> list | None:
    """All tokens in one regex scan; None on any irregularity (then the checked parser reports it)."""
    top: list = []
    stack: list[list] = []
    cur = top
    for lp, rp, quoted, atom, bad in _ALL_TOKENS.findall(data):
        if lp:
            new: list = []
            cur.append(new)
            stack.append(cur)
            cur = new
        elif rp:
            if not stack:
                return None
            cur = stack.pop()
        elif atom:
            if not stack:
                return None
            cur.append(_atom(atom))
        elif bad or not stack:
            return None
        else:
            cur.append(Quoted(quoted.decode("latin-1")))
    return top if top and not stack else None


def _parse_checked(data: bytes) -> list:
    """Token by token, so that a fault is reported with its byte offset."""
    end = len(data)
    top: list = []
    stack: list[list] = []
    cur: list = top
    pos = 0
    match = _TOKEN.match
    while pos < end:
        m = match(data, pos, end)
        if m is None:
            rest = data[pos:end]
            if not rest.strip():
                break
            off = pos + (len(rest) - len(rest.lstrip()))
            raise ProtocolError("unterminated string", off)
        if m.group(1) is not None:
            new: list = []
            cur.append(new)
            stack.append(cur)
            cur = new
        elif m.group(2) is not None:
            if not stack:
                raise ProtocolError("unbalanced ')'", m.start(2))
            cur = stack.pop()
        elif m.group(3) is not None:
            if not stack:
                raise ProtocolError("string outside an expression", m.start())
            cur.append(Quoted(m.group(3).decode("latin-1")))
        else:
            if not stack:
                raise ProtocolError("atom outside an expression", m.start(4))
            cur.append(_atom(m.group(4)))
        pos = m.end()
    if stack:
        raise ProtocolError("unbalanced '('", end)
    if not top:
        raise ProtocolError("empty datagram", 0)
    return top


def parse1(data: bytes | str) -> list:
    """Parse a datagram that must hold exactly one expression."""
    exprs = parse(data)
    if len(exprs) != 1:
        raise ProtocolError(f"expected one expression, got {len(exprs)}", 0)
    return exprs[0]


def fmt_num(x: float | int) -> str:
    """Format a number as C++ ``ostream << double`` does (``%.6g``): ``-0``, ``1e-05``."""
    if x.__class__ is float:  # the common case first: formatting is per message, per number
        return "%g" % x
    if isinstance(x, int) and not isinstance(x, bool):
        return str(x)
    return "%g" % x


def tagged_text(struct, num=fmt_num) -> str:
    """``(TAG FIELD ...)`` of a tagged msgspec Struct: its fields in order, strings as they are,
    numbers written by ``num``, None left out (the shape of most commands and short replies)."""
    return tagged(struct.__struct_config__.tag,
                  [getattr(struct, name) for name in struct.__struct_fields__], num)


def tagged(tag: str, values, num=fmt_num) -> str:
    """``(TAG VALUE ...)``: strings as they are, numbers written by ``num``, None left out; what
    :func:`tagged_text` writes, for a per-cycle writer that has the values without a struct."""
    out = [tag]
    for v in values:
        if v is not None:
            out.append(v if v.__class__ is str else num(v))
    return "(" + " ".join(out) + ")"


def tagged_format(tag: str, n: int) -> str:
    """The %-format of :func:`tagged`'s ``(TAG VALUE ...)`` with ``n`` values given as texts, for
    per-cycle writers that write their numbers themselves."""
    return "(" + " ".join([tag] + ["%s"] * n) + ")"


def _enc(expr, out: list[str]) -> None:
    if isinstance(expr, list):
        out.append("(")
        first = True
        for e in expr:
            if not first:
                out.append(" ")
            first = False
            _enc(e, out)
        out.append(")")
    elif isinstance(expr, Quoted):
        out.append('"' + expr + '"')
    elif isinstance(expr, str):
        out.append(expr)
    else:
        out.append(fmt_num(expr))


def encode(*exprs, nul: bool = True) -> bytes:
    """Encode expressions into one datagram, with rcssserver's trailing NUL by default."""
    out: list[str] = []
    for e in exprs:
        _enc(e, out)
    s = "".join(out).encode("latin-1")
    return s + b"\0" if nul else s


def as_number(v: object) -> int | float:
    """A parsed atom that must be a number (typed message readers)."""
    if isinstance(v, (int, float)) and not isinstance(v, bool):
        return v
    raise ProtocolError(f"expected a number, got {v!r}", 0)


def as_int(v: object) -> int:
    """A parsed atom that must be an integer."""
    if isinstance(v, int) and not isinstance(v, bool):
        return v
    raise ProtocolError(f"expected an integer, got {v!r}", 0)
