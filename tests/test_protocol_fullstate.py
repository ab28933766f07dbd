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


_OLD = (b"(fullstate 12 (pmode play_on) (vmode low wide) (score 2 0) (ball 1.5 -2 0.25 -0)"
        b" (l_1 -19.401 -2.902 0 -0 72.035 41.075 8000 0.9805 0.7113) (r_11 3 -37 0 0 -180 90 1.23457e+06 1 1))")


def test_v5_v7_form_round_trips_and_drops_what_it_lacks() -> None:
    """FullStateSenderPlayerV5's form: (ball ...), SIDE_UNUM players, no counts, arm, goalie, type."""
    fs = parse_fullstate(_OLD + b"\0")
    assert (fs.counts, fs.arm, fs.score, fs.view_quality) == ((), None, (2, 0), "low")
    assert [(p.side, p.unum, p.stamina) for p in fs.players] == [
        ("l", 1, (8000, 0.9805, 0.7113)), ("r", 11, (1.23457e+06, 1, 1))]
    for v in (5, 6, 7):
        assert parse_fullstate(fs.format(v)).format(v) == fs.format(v)
    v8 = FullState(12, "play_on", "low", "wide", tuple(range(8)), (0, 0, 0.0, 0.0, 0), (2, 0), fs.ball,
                   [FullStatePlayer(p.side, p.unum, 0, True, p.x, p.y, p.vx, p.vy, p.body, p.neck,
                                    p.stamina, (1.0, 2.0), None, ("t",)) for p in fs.players])
    assert v8.format(7, nul=False).startswith(_OLD[:60])
    assert b"(count" not in v8.format(7) and b" g " not in v8.format(7) and b" t)" not in v8.format(7)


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
