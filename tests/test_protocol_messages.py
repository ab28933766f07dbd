"""Short server messages and hear forms: typed parse and exact formatting."""

import pytest
from hypothesis import given, settings, strategies as st

from protocol.messages import (
    ChangePlayerType, Error, Hear, InitReply, Ok, Reconnect, ScoreReply, Think, Warning, parse_hear,
    parse_server_message,
)
from protocol.sexp import ProtocolError


@pytest.mark.parametrize("data,expected", [
    (b"(init l 1 before_kick_off)", InitReply("l", 1, "before_kick_off")),
    (b"(init ok)", InitReply(None)),
    (b"(init r ok)", InitReply("r")),
    (b"(reconnect l before_kick_off)", Reconnect("l", "before_kick_off")),
    (b"(error no team with name Foo)", Error("no team with name Foo")),
    (b"(warning message_not_null_terminated)", Warning("message_not_null_terminated")),
    (b"(ok team_names (team l Keepers))\n", Ok("team_names", "(team l Keepers)", True)),
    (b"(ok check_ball 0 in_field)", Ok("check_ball", "0 in_field")),
    (b"(think)", Think()),
    (b"(score 18 0 0)", ScoreReply(18, 0, 0)),
    (b"(change_player_type 2 1)", ChangePlayerType(2, 1)),
    (b"(change_player_type 2)", ChangePlayerType(2)),
    (b"(change_player_type l 1 goalie)", ChangePlayerType(1, None, "l")),
])
def test_typed_short_messages(data: bytes, expected) -> None:
    msg = parse_server_message(data + b"\0")
    assert msg == expected and msg.format() == data + b"\0"


@pytest.mark.parametrize("data,sender,message,direction,unum", [
    (b"(hear 3 referee play_on)", "referee", "play_on", None, 0),
    (b"(hear 52 referee training Keepaway 1)", "referee", "training Keepaway 1", None, 0),
    (b'(hear 7 referee "hello_from_trainer")', "referee", "hello_from_trainer", None, 0),
    (b"(hear referee 0 play_on)", "referee", "play_on", None, 0),
    (b'(hear 10 self "hello")', "self", "hello", None, 0),
    (b'(hear 10 -29 our 1 "he(ll)o")', "our", "he(ll)o", -29.0, 1),
    (b'(hear 10 136 opp "hi")', "opp", "hi", 136.0, 0),
    (b"(hear 10 our 4)", "our", None, None, 4),
    (b"(hear 10 opp)", "opp", None, None, 0),
    (b'(hear 10 -43 "hi")', "player", "hi", -43.0, 0),
    (b"(hear 10 -43 hi there)", "player", "hi there", -43.0, 0),
    (b'(hear 5 (p "Keepers" 3) "x y")', "player", "x y", None, 3),
    (b'(hear 5 coach "go")', "coach", "go", None, 0),
    (b'(hear 5 (p "Keepers" 1 goalie) "x")', "player", "x", None, 1),
    (b"(hear 5 (player Keepers 3) x (y))", "player", "x (y)", None, 3),
    (b"(hear (player Keepers 3) 5 x y)", "player", "x y", None, 3),
    (b"(hear online_coach_left 5 x y)", "online_coach_left", "x y", None, 0),
])
def test_hear_forms(data: bytes, sender: str, message, direction, unum: int) -> None:
    h = parse_hear(data + b"\0")
    assert (h.sender, h.message, h.direction, h.unum) == (sender, message, direction, unum)
    assert h.format() == data + b"\0"


@settings(deadline=None)
@given(st.binary(max_size=120))
def test_arbitrary_bytes_raise_only_protocol_error(data: bytes) -> None:
    for prefix in (b"", b"(hear ", b"(ok ", b"(init ", b"(sense_body ", b"(server_param ", b"(player_type "):
        try:
            parse_server_message(prefix + data)
        except ProtocolError:
            pass


@settings(deadline=None)
@given(st.builds(Hear, st.integers(0, 9999), st.sampled_from(["our", "opp", "player_quoted"]),
                 st.just("x"), st.from_regex(r"[A-Za-z0-9 ().+\-*/?<>_]{1,10}", fullmatch=True),
                 st.integers(-180, 180).map(float), st.integers(1, 11)))
def test_hear_format_then_parse(h: Hear) -> None:
    sender = {"our": "our", "opp": "opp", "player_quoted": "player"}[h.form]
    h = Hear(h.time, h.form, sender, h.message, h.direction, h.unum if h.form == "our" else 0)
    assert parse_hear(h.format()) == h
