"""The keepaway players' say messages: the CMU coachable-agent communication standard.

keepaway 0.6's players (``SayMsgTypes.h``, ``SayMsgDataTypes.h``, ``SayMsgEncoder.h``,
``SayMsgDecoder.h``) pack a say into at most ``say_msg_size`` (10) characters: each unit is one
character naming its kind (OppPos and TeammatePos carry the player number in it) followed by one
character per field.  A field maps its range onto the 73 characters of :data:`ALPHABET`:
``index = int((value - lo) / width * 73)``, clipped to 0..72; decoding gives the low edge of the
index's bin, ``index / 73 * width + lo``.  The original computes both in single precision
(``float``); :func:`_f32` rounds every step the same way, so the characters and the decoded values
are the original's to the bit (checked against its encoder's output).
"""

from __future__ import annotations

import struct
from typing import NamedTuple

ALPHABET = "0123456789abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ().+-*/?<>_"
"""``validchars`` of ``SayMsgDataTypes.h``: the characters a say unit is written with."""
N = len(ALPHABET)  # 73
_INDEX = {c: i for i, c in enumerate(ALPHABET)}

FIELDS: dict[str, tuple[float, float, bool] | None] = {
    "x": (-53.0, 106.0, True),    # field x, [-53, 53)
    "y": (-34.0, 68.0, True),     # field y, [-34, 34)
    "dx": (-2.7, 5.4, False),     # ball velocity x, [-2.7, 2.7)
    "dy": (-2.7, 5.4, False),     # ball velocity y
    "cycle": None,                # cycles since the information was true, 0..72
    "unum": None,                 # a player number, 0..11
}
"""Each field's (low end, width, encoded in single precision) or None for a small integer
written as its index.  The original encodes x and y with float constants (``(x+53)/106``) and
the velocities with double ones (``(dx+2.7)/5.4``), rounded to float at the end."""

KINDS: dict[str, tuple[int, int, tuple[str, ...]]] = {
    "our_pos": (0, 1, ("x", "y")),
    "ball": (1, 1, ("x", "y", "dx", "dy", "cycle")),
    "we_have_ball": (3, 1, ("unum",)),
    "opp_has_ball": (4, 1, ("unum",)),
    "pass_to_player": (5, 1, ("unum",)),
    "pass_to_coord": (6, 1, ("x", "y")),
    "want_pass": (7, 1, ()),
    "opp_pos": (8, 11, ("x", "y", "cycle")),
    "mate_pos": (19, 11, ("x", "y", "cycle")),
}
"""Unit kinds (``SayMsgIDs.h``): (first id, ids used, fields).  A kind with 11 ids writes the
player number 1..11 as its id's offset (OppPos, TeammatePos)."""

_BY_ID = {first + k: (kind, k + 1 if n > 1 else 0)
          for kind, (first, n, _f) in KINDS.items() for k in range(n)}

_F32 = struct.Struct("f")


def _f32(v: float) -> float:
    """``v`` rounded to single precision (one step of the original's float arithmetic)."""
    return _F32.unpack(_F32.pack(v))[0]


class Unit(NamedTuple):
    """One say unit: its kind, the player number of the 11-id kinds (else 0), its fields."""

    kind: str
    unum: int
    values: tuple[float, ...]

    @property
    def cost(self) -> int:
        """Characters the unit takes."""
        return 1 + len(KINDS[self.kind][2])


def _char(index: float) -> str:
    i = int(index)  # the C cast: truncation toward zero
    return ALPHABET[0 if i < 0 else N - 1 if i >= N else i]


def encode_field(field: str, value: float) -> str:
    """One field's character, as ``DataTypes::<field>::getEncoding`` writes it."""
    rng = FIELDS[field]
    if rng is None:
        return _char(value)
    lo, width, single = rng
    v = _f32(value)
    if single:
        return _char(_f32(_f32(_f32(v - lo) / width) * N))
    return _char(_f32((v - lo) / width * N))


def decode_field(field: str, c: str) -> float:
    """One field's value from its character (``getDecoding``: the low edge of its bin)."""
    i = _INDEX[c]
    rng = FIELDS[field]
    if rng is None:
        return i
    lo, width, _single = rng
    return _f32(_f32(i / N) * width + lo)


def encode(units: list[Unit], size: int = 10) -> str:
    """The say text of ``units``, each added if it still fits in ``size`` characters
    (``SayMsgEncoder::add`` drops a unit that does not)."""
    out = []
    used = 0
    for u in units:
        first, _n, fields = KINDS[u.kind]
        if used + 1 + len(fields) > size:
            continue
        used += 1 + len(fields)
        out.append(ALPHABET[first + max(u.unum - 1, 0)])
        out.extend(encode_field(f, v) for f, v in zip(fields, u.values))
    return "".join(out)


def decode(text: str) -> list[Unit] | None:
    """The units of a say text; None if it is not one (unknown id or character, cut short),
    as ``SayMsgDecoder::decodeStr`` refuses it."""
    units = []
    i = 0
    while i < len(text):
        hit = _BY_ID.get(_INDEX.get(text[i], -1))
        if hit is None:
            return None
        kind, unum = hit
        fields = KINDS[kind][2]
        chunk = text[i + 1:i + 1 + len(fields)]
        if len(chunk) != len(fields) or any(c not in _INDEX for c in chunk):
            return None
        units.append(Unit(kind, unum, tuple(decode_field(f, c) for f, c in zip(fields, chunk))))
        i += 1 + len(fields)
    return units
