"""The say-message codec (protocol.teamsay) against keepaway 0.6's own encoder.

tests/data/teamsay_original.jsonl holds say texts written by keepaway 0.6's ``SayMsgEncoder``
(compiled from its headers) for random units and for values at every bin edge, and the
original's decoded value of every character.
"""

from __future__ import annotations

import json
import struct
from pathlib import Path

from hypothesis import given, settings, strategies as st

from protocol.teamsay import (ALPHABET, FIELDS, KINDS, N, Unit, decode, decode_field, encode,
                              encode_field)

DATA = Path(__file__).parent / "data" / "teamsay_original.jsonl"


def _f32(v: float) -> float:
    return struct.unpack("f", struct.pack("f", v))[0]


def _cases():
    lines = [json.loads(line) for line in DATA.read_text().splitlines()]
    return [d for d in lines if "text" in d], next(d["decode"] for d in lines if "decode" in d)


def _unit(u: list) -> Unit:
    if u[0] == "opp_pos":
        return Unit("opp_pos", u[1], tuple(u[2:]))
    return Unit(u[0], 0, tuple(u[1:]))


def test_encodes_as_the_original():
    cases, _ = _cases()
    assert len(cases) > 300
    for d in cases:
        assert encode([_unit(u) for u in d["units"]]) == d["text"], d


def test_decodes_as_the_original():
    _, table = _cases()
    assert [c for c, *_ in table] == list(ALPHABET)
    for c, x, y, dx in table:
        assert (decode_field("x", c), decode_field("y", c), decode_field("dx", c)) == \
            (_f32(x), _f32(y), _f32(dx))


def test_units_that_do_not_fit_are_left_out():
    ball = Unit("ball", 0, (1.0, 2.0, 0.5, -0.5, 1))
    opp = Unit("opp_pos", 2, (3.0, 4.0, 1))
    me = Unit("our_pos", 0, (5.0, 6.0))
    assert len(encode([ball, opp, me])) == 10       # 6 + 4: no room for the 3 of our_pos
    assert decode(encode([ball, opp, me]))[1].kind == "opp_pos"
    assert [u.kind for u in decode(encode([ball, me, opp]))] == ["ball", "our_pos"]


def test_refuses_what_is_not_a_say():
    assert decode("") == []
    assert decode("2") is None          # id 2 is unused
    assert decode("1abc") is None       # a ball unit cut short
    assert decode("0a ") is None        # a character outside the alphabet
    assert decode("7") == [Unit("want_pass", 0, ())]


_unit_st = st.sampled_from(sorted(KINDS)).flatmap(
    lambda kind: st.tuples(
        st.just(kind),
        st.integers(1, 11) if KINDS[kind][1] > 1 else st.just(0),
        st.tuples(*(st.integers(0, 11 if f == "unum" else N - 1) for f in KINDS[kind][2]))))


def _centre(field: str, i: int) -> float:
    """The middle of character ``i``'s bin (a value that encodes to it in any precision)."""
    rng = FIELDS[field]
    return i if rng is None else rng[0] + (i + 0.5) * rng[1] / N


@settings(max_examples=300, deadline=None)
@given(st.lists(_unit_st, max_size=6))
def test_round_trip(raw):
    """Units encode to their characters, those that fit in 10 in order, and the text decodes
    to the same units with each value at its bin's low edge."""
    units, chars, used = [], [], 0
    for kind, unum, idx in raw:
        first, _n, fields = KINDS[kind]
        units.append(Unit(kind, unum, tuple(_centre(f, i) for f, i in zip(fields, idx))))
        if used + 1 + len(fields) <= 10:
            used += 1 + len(fields)
            chars.append((kind, unum, fields, ALPHABET[first + max(unum - 1, 0)]
                          + "".join(ALPHABET[i] for i in idx)))
    text = encode(units)
    assert text == "".join(c[3] for c in chars)
    assert decode(text) == [Unit(kind, unum, tuple(decode_field(f, c) for f, c in zip(fields, t[1:])))
                            for kind, unum, fields, t in chars]


@settings(max_examples=300, deadline=None)
@given(st.sampled_from(["x", "y", "dx", "dy"]), st.floats(-60, 60))
def test_value_lands_in_its_bin(field, v):
    """A value decodes to the low edge of the bin holding it (clipped to the range)."""
    lo, width, _single = FIELDS[field]
    step = width / N
    got = decode_field(field, encode_field(field, v))
    clipped = min(max(v, lo), lo + width - 1e-9)
    assert got - 1e-4 <= clipped < got + step + 1e-4
