"""Typed fullstate: the captured v15 fullstates re-encode exactly; other versions' layouts."""

from hypothesis import given, settings, strategies as st

from protocol.fullstate import FullState, FullStatePlayer, parse_fullstate
from protocol.messages import parse_server_message
from protocol.sexp import ProtocolError, fmt_num
from tests.test_protocol_conformance import capture_files, read_capture


def test_captured_fullstates_round_trip() -> None:
    n = 0
    for f in capture_files():
        for line in read_capture(f):
            if line.direction == "<" and line.message.startswith(b"(fullstate"):
                fs = parse_server_message(line.message)
                assert isinstance(fs, FullState) and fs.format(15, nul=False) == line.message
                n += 1
    assert n > 300


_f = st.floats(-1e4, 1e4, allow_nan=False).map(lambda v: float(fmt_num(v)))
_player = st.builds(
    FullStatePlayer, st.sampled_from("lr"), st.integers(1, 11), st.integers(0, 17), st.booleans(),
    _f, _f, _f, _f, _f, _f, st.tuples(_f, _f, _f, _f), st.none() | st.tuples(_f, _f), st.tuples(_f, _f),
    st.sampled_from([(), ("t",), ("k", "y"), ("f", "r")]))


@settings(deadline=None)
@given(st.integers(0, 6000), st.tuples(*[st.integers(0, 99)] * 9), st.tuples(st.integers(0, 5), st.integers(0, 20),
       _f, _f, st.integers(0, 9)), st.lists(_player, max_size=3), st.sampled_from([14, 18, 19]))
def test_format_then_parse(time, counts, arm, players, version) -> None:
    fs = FullState(time, "play_on", "high", "normal", counts if version >= 18 else counts[:8], arm, (1, 0),
                   (1.5, -2, 0, 0), players)
    again = parse_fullstate(fs.format(version))
    assert again.format(version) == fs.format(version)
    assert [p.type_id for p in again.players] == [p.type_id for p in players]


def test_v8_goalie_has_no_type_and_bad_input() -> None:
    fs = parse_fullstate(b"(fullstate 3 (pmode play_on) (vmode high normal) (count 0 0 0 0 0 0 0 0)"
                         b" (arm (movable 0) (expires 0) (target 0 0) (count 0)) (score 0 0) ((b) 0 0 0 0)"
                         b" ((p r 1 g) 3 -37 0 0 0 0 (stamina 8000 1 1)))")
    assert fs.players[0].goalie and fs.players[0].type_id is None
    assert fs.format(8, nul=False).endswith(b"((p r 1 g) 3 -37 0 0 0 0 (stamina 8000 1 1)))")
    for bad in (b"(fullstate 1)", b"(fullstate x ((b) 0 0 0 0))", b"(fullstate 1 ((b) 0 0 0 0) ((p l) 1))",
                b"(fullstate 1 ((b) 0 0 0 0) (arm ((x)) (a) (b) (c)))"):
        try:
            parse_fullstate(bad)
        except ProtocolError:
            continue
        raise AssertionError(bad)


@settings(deadline=None)
@given(st.binary(max_size=120))
def test_arbitrary_bytes_raise_only_protocol_error(data: bytes) -> None:
    for prefix in (b"", b"(fullstate 1 ((b) 0 0 0 0) ", b"(fullstate 1 (arm "):
        try:
            parse_fullstate(prefix + data)
        except ProtocolError:
            pass
