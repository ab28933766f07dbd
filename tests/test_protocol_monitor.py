"""Monitor show / board / commands against the captured monitor traffic and game log."""

import pytest
from hypothesis import given, settings, strategies as st

from protocol.monitor import (
    LOG_VERSION_TO_MONITOR, BoardMessage, MonitorCommand, parse_board, parse_monitor_command, parse_show,
)
from protocol.sexp import ProtocolError
from tests.test_protocol_conformance import CONF, read_capture


@pytest.mark.parametrize("name,version", [("monitor_v4.txt", 4), ("monitor_v5.txt", 5)])
def test_monitor_captures_round_trip(name: str, version: int) -> None:
    shows = boards = commands = 0
    for line in read_capture(CONF / name):
        m = line.message
        if line.direction == "<" and m.startswith(b"(show"):
            assert parse_show(m).format(version, nul=False) == m, line
            shows += 1
        elif line.direction == "<" and m.startswith(b"(msg"):
            assert parse_board(m).format(nul=False) == m
            boards += 1
        elif line.direction == ">":
            assert parse_monitor_command(m).format(nul=False) == m
            commands += 1
    assert shows > 20 and commands == 4


def test_game_log_shows_round_trip() -> None:
    lines = (CONF / "keepaway_3v2_hand.rcg").read_text(encoding="latin-1").splitlines()
    version = LOG_VERSION_TO_MONITOR[int(lines[0][3:])]
    shows = [ln.encode() for ln in lines if ln.startswith("(show")]
    for data in shows:
        s = parse_show(data)
        assert s.play_mode is None and len(s.players) == 22
        assert s.format(version, nul=False) == data
    assert len(shows) > 500


def test_show_fields() -> None:
    s = parse_show(b"(show 3 (pm 2) (tm Keepers null 1 0) ((b) 1 2 0.5 -0.5) ((r 1) 0 0x2001 6.6 -6.2 0 0 0 0"
                   b" (v l 45) (fp 0 0) (s 8000 1 1 130500) (f l 2) (c 0 1 0 0 1 0 1 1 1 0 0 0)))")
    p = s.players[0]
    assert (s.play_mode, s.teams, s.ball) == (2, ("Keepers", "null", 1, 0), (1, 2, 0.5, -0.5))
    assert (p.side, p.unum, p.state, p.view_quality, p.view_width, p.capacity, p.attention) == \
        ("r", 1, 0x2001, "l", 45, 130500, ("l", 2))


@settings(deadline=None)
@given(st.binary(max_size=150))
def test_arbitrary_bytes_raise_only_protocol_error(data: bytes) -> None:
    for f in (parse_show, parse_board, parse_monitor_command):
        for prefix in (b"", b"(show 1 ", b"(msg 1 1 ", b"(disp"):
            try:
                f(prefix + data)
            except ProtocolError:
                pass


def test_formatting_commands_and_boards() -> None:
    assert MonitorCommand("dispinit", (5,)).format() == b"(dispinit version 5)\0"
    assert MonitorCommand("dispfoul", (16, -32, 1)).format(nul=False) == b"(dispfoul 16 -32 1)"
    assert BoardMessage(0, 1, "(change_player_type l 2 1)").format(nul=False) == \
        b'(msg 0 1 "(change_player_type l 2 1)")'


def test_non_finite_and_bad_numbers_are_protocol_errors() -> None:
    for bad in (b"(show 1 ((b) 0 0 0 0) ((l 1) 0 0 0 0 0 0 0 0 (v h 90) (s 1 1 1) (c inf)))",
                b"(show 1 ((b) 0 0 0 0) ((l 1) 0 0xZZ 0 0 0 0 0 0 (v h 90) (s 1 1 1) (c 1)))",
                b"(show 1 (pm nan) ((b) 0 0 0 0))"):
        with pytest.raises(ProtocolError):
            parse_show(bad)
