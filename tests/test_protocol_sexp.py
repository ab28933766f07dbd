"""The S-expression codec: numbers as rcssserver prints them, errors only as ProtocolError."""

import pytest
from hypothesis import given, settings, strategies as st

from protocol.sexp import MAX_DATAGRAM, ProtocolError, Quoted, encode, fmt_num, parse, parse1


def test_numbers_in_every_form_rcssserver_prints() -> None:
    e = parse1(b"(x -0 1e-05 125.096 3 -43 0.0008 130600 1e+06)\0")
    assert e[1] == 0.0 and str(e[1]) == "-0.0"
    assert e[2:] == [1e-05, 125.096, 3, -43, 0.0008, 130600, 1e6]
    assert encode(e, nul=False) == b"(x -0 1e-05 125.096 3 -43 0.0008 130600 1e+06)"
    assert [fmt_num(v) for v in (-0.0, 1e-5, 125.0963, 3.0, 1 / 3)] == ["-0", "1e-05", "125.096", "3", "0.333333"]


def test_quoted_strings_stay_quoted() -> None:
    e = parse1(b'(see 0 ((p "Keepers" 2) 1 2))')
    assert isinstance(e[2][0][1], Quoted) and encode(e, nul=False) == b'(see 0 ((p "Keepers" 2) 1 2))'


@pytest.mark.parametrize("bad,offset", [(b"(a (b)", 6), (b"(a))", 3), (b"a", 0), (b"", 0), (b'(say "x)', 5),
                                        (b"(a) b", 4)])
def test_errors_carry_the_offset(bad: bytes, offset: int) -> None:
    with pytest.raises(ProtocolError) as err:
        parse(bad)
    assert err.value.offset == offset


def test_datagram_limit() -> None:
    parse(b"(s " + b"a" * (MAX_DATAGRAM - 5) + b")")
    with pytest.raises(ProtocolError):
        parse(b"(s " + b"a" * MAX_DATAGRAM + b")")


@settings(deadline=None)
@given(st.binary(max_size=300))
def test_arbitrary_bytes_raise_only_protocol_error(data: bytes) -> None:
    try:
        parse(data)
    except ProtocolError:
        pass


_atom = st.one_of(
    st.integers(-10**6, 10**6),
    st.floats(allow_nan=False, allow_infinity=False).map(lambda f: float(fmt_num(f))),
    st.from_regex(r"[a-z_][a-z0-9_]{0,8}", fullmatch=True),
    st.from_regex(r"[A-Za-z0-9_ .]{1,10}", fullmatch=True).map(Quoted),
)
_expr = st.recursive(_atom, lambda inner: st.lists(inner, max_size=5), max_leaves=30)


@settings(deadline=None)
@given(st.lists(st.lists(_expr, max_size=6), min_size=1, max_size=3))
def test_encode_then_parse_is_identity(exprs) -> None:
    assert parse(encode(*exprs)) == exprs


@settings(deadline=None)
@given(st.one_of(st.binary(max_size=200),
                 st.lists(st.sampled_from([b"(", b")", b" ", b'"', b"a", b"-0", b"1.5", b"\t", b"\\", b"x y"]),
                          max_size=40).map(b"".join)))
def test_one_scan_path_equals_checked_path(data: bytes) -> None:
    from protocol.sexp import _parse_checked, _parse_fast
    fast = _parse_fast(data.split(b"\0")[0])
    try:
        checked = _parse_checked(data.split(b"\0")[0])
    except ProtocolError:
        assert fast is None
        return
    assert fast is None or fast == checked
