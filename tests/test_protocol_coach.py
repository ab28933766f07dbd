"""Trainer / online-coach commands: every well-formed captured command parses and re-encodes."""

import pytest
from hypothesis import given, settings, strategies as st

from protocol.coach import (ChangePlayerTypeCmd, CoachCommand, CommandRefused, MoveBall, MovePlayer,
                           parse_coach_command)
from protocol.sexp import ProtocolError, fmt_num
from tests.test_protocol_conformance import capture_files, read_capture

_LENIENT = {b"(look": b"(look)", b"(look))": b"(look)"}
"""Captured commands rcssserver's sscanf reading accepts though they are not well formed."""
_SERVER_CHECKS = {b"(error illegal_mode)", b"(error out_of_range_player_type)"}


def test_captured_coach_commands() -> None:
    """Every captured trainer / online-coach command is read as rcssserver 19 answered it: the
    refused ones with the error it sent, the others re-encoding to themselves."""
    n = refused = 0
    for f in capture_files():
        lines = list(read_capture(f))
        for i, line in enumerate(lines):
            coachish = line.port in (6001, 6002) or line.client in ("T", "tr", "oc") or f.name == "trainer_v15.txt"
            if line.direction != ">" or not coachish or line.message.startswith(b"(init"):
                continue
            online = line.port == 6002 or line.client == "oc"
            answer = next((a.message for a in lines[i + 1:] if a.direction == "<" and a.port == line.port
                           and not a.message.startswith((b"(see_global", b"(hear"))), b"")
            if answer.startswith(b"(error ") and (line.port in (6001, 6002) or answer in _SERVER_CHECKS):
                continue  # a session-less datagram or the world's answer (test_trainer_commands)
            if answer.startswith(b"(error "):
                with pytest.raises(CommandRefused) as refusal:
                    parse_coach_command(line.message, online, 15.0)
                assert refusal.value.reply.format(nul=False) == answer, line
                refused += 1
            else:
                cmd = parse_coach_command(line.message, online, 15.0)
                assert cmd.wire().encode() == _LENIENT.get(line.message, line.message), line
                n += 1
    assert n > 100 and refused >= 10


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
    online = isinstance(cmd, ChangePlayerTypeCmd) and cmd.team is None  # the online coach's form
    assert parse_coach_command(cmd.wire().encode(), online) == cmd


@settings(deadline=None)
@given(st.binary(max_size=100))
def test_arbitrary_bytes_raise_only_protocol_error(data: bytes) -> None:
    for prefix in (b"", b"(move ", b"(move (player ", b"(change_player_type "):
        try:
            parse_coach_command(prefix + data)
        except ProtocolError:
            pass
