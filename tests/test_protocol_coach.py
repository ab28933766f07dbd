"""Trainer / online-coach commands: every well-formed captured command parses and re-encodes."""

import pytest
from hypothesis import given, settings, strategies as st

from protocol.coach import ChangePlayerTypeCmd, CoachCommand, MoveBall, MovePlayer, parse_coach_command
from protocol.sexp import ProtocolError, fmt_num
from tests.test_protocol_conformance import capture_files, read_capture

_LENIENT_OR_BAD = {b"(foo)", b"(move)", b"(move (ball))", b"(move (ball) a b)", b"(change_mode)", b"(eye maybe)",
                   b"(ear maybe)", b"(say)", b"(look", b"(look))", b"(dash 10)"}
"""Captured trainer inputs that rcssserver refused, or (the last three) accepted only by sscanf leniency."""


def test_captured_coach_commands() -> None:
    n = 0
    for f in capture_files():
        for line in read_capture(f):
            coachish = line.port in (6001, 6002) or line.client in ("T", "tr", "oc") or f.name == "trainer_v15.txt"
            if line.direction != ">" or not coachish or line.message.startswith(b"(init"):
                continue
            if line.message in _LENIENT_OR_BAD:
                with pytest.raises(ProtocolError):
                    parse_coach_command(line.message)
            else:
                assert parse_coach_command(line.message).wire().encode() == line.message, line
                n += 1
    assert n > 100


_f = st.floats(-100, 100, allow_nan=False).map(lambda v: float(fmt_num(v)))


@settings(deadline=None)
@given(st.one_of(
    st.builds(CoachCommand, st.sampled_from(["start", "look", "recover", "check_ball", "team_names", "done"])),
    st.builds(CoachCommand, st.sampled_from(["eye", "ear"]), st.sampled_from(["on", "off"])),
    st.builds(MoveBall, st.just("move"), st.none(), _f, _f, st.none() | st.tuples(_f, _f)),
    st.builds(MovePlayer, st.just("move"), st.none(), st.sampled_from(["Keepers", "Takers"]), st.integers(1, 11),
              _f, _f, st.none(), st.none()),
    st.builds(ChangePlayerTypeCmd, st.just("change_player_type"), st.none(), st.none() | st.just("Keepers"),
              st.integers(1, 11), st.integers(0, 17)),
))
def test_format_then_parse(cmd) -> None:
    assert parse_coach_command(cmd.wire().encode()) == cmd


@settings(deadline=None)
@given(st.binary(max_size=100))
def test_arbitrary_bytes_raise_only_protocol_error(data: bytes) -> None:
    for prefix in (b"", b"(move ", b"(move (player ", b"(change_player_type "):
        try:
            parse_coach_command(prefix + data)
        except ProtocolError:
            pass
