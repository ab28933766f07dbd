"""Player command parsing against rcssserver 19's answers in the captures, and properties."""

from hypothesis import given, settings, strategies as st

from protocol.commands import (
    ChangeView, Dash, DashLegs, Done, Kick, Say, Tackle, Turn, TurnNeck, clamp, dash_direction,
    format_commands,
    is_finite, parse_commands,
)
from protocol.params import ServerParam
from tests.test_protocol_conformance import CONF, abbreviated, read_capture


def test_player_commands_match_rcssserver_errors() -> None:
    """Each p1 datagram is refused by us exactly when rcssserver answered illegal_command_form."""
    lines = [l for l in read_capture(CONF / "bad_input_player_monitor.txt") if l.client == "p1"]
    checked = 0
    for i, line in enumerate(lines):
        if line.direction != ">" or line.port == 6000 or abbreviated(line) or line.message.startswith(b"(init"):
            continue
        reply = lines[i + 1].message if i + 1 < len(lines) and lines[i + 1].direction == "<" else b""
        if reply == b"(warning message_not_null_terminated)" and i + 2 < len(lines):
            reply = lines[i + 2].message
        refused = reply == b"(error illegal_command_form)"
        assert (parse_commands(line.message).error is not None) == refused, line
        checked += 1
    assert checked > 40


def test_every_captured_player_command_parses() -> None:
    n = 0
    for name in ("player_v15.txt", "physics_norand_v15.txt", "see_scene_v15.txt"):
        for line in read_capture(CONF / name):
            if line.direction == ">" and line.client != "T" and not line.message.startswith((b"(init", b"(disp")):
                r = parse_commands(line.message)
                assert r.error is None and r.commands, line
                assert format_commands(*r.commands, nul=False) == line.message, line
                n += 1
    assert n > 100


def test_say_forms_and_greedy_unquoted() -> None:
    assert parse_commands(b'(say "hi there")(turn 5)').commands == [Say("hi there"), Turn(5.0)]
    assert parse_commands(b"(say hi)(turn 5)").commands == [Say("hi)(turn 5", quoted=False)]


def test_errors_keep_earlier_commands() -> None:
    r = parse_commands(b"(dash 10)(bogus)(turn 3)")
    assert r.commands == [Dash(10.0)] and r.error == "illegal_command_form" and r.error_offset == 10


def test_clamping_ranges() -> None:
    sp = ServerParam()
    assert clamp(Dash(-50, 33.6), sp) == Dash(0.0, 34.0)
    assert clamp(Dash(150, -200), sp) == Dash(100.0, -180.0)
    assert clamp(Kick(200, 270), sp) == Kick(100.0, 180.0)
    assert clamp(Tackle(-150.0), sp, version=9).power_or_dir == 0.0  # max_back_tackle_power 0
    assert clamp(Tackle(-270.0), sp, version=19).power_or_dir == -180.0
    assert clamp(DashLegs((("l", 120.0, 0.4),)), sp) == DashLegs((("l", 100.0, 0.0),))
    sp.set("dash_angle_step", 45.0)
    assert dash_direction(sp, 100) == 90.0


_num = st.one_of(st.integers(-1000, 1000).map(float),
                 st.floats(-1e4, 1e4, allow_nan=False).map(lambda f: float("%g" % f)))


@settings(deadline=None)
@given(st.lists(st.one_of(
    st.builds(Dash, _num, st.none() | _num), st.builds(Turn, _num), st.builds(Kick, _num, _num),
    st.builds(ChangeView, st.sampled_from(["narrow", "normal", "wide"]), st.sampled_from([None, "low", "high"])),
    st.builds(Say, st.text("abcXYZ019 ().+-*/?<>_", min_size=1, max_size=10)),
), min_size=1, max_size=4))
def test_format_then_parse_is_identity(cmds) -> None:
    assert parse_commands(format_commands(*cmds)).commands == cmds


@settings(deadline=None)
@given(st.binary(max_size=200))
def test_arbitrary_bytes_never_crash(data: bytes) -> None:
    r = parse_commands(data)
    assert r.error is None or isinstance(r.error_offset, int)


def test_connection_requests_format_as_captured() -> None:
    from protocol.commands import Init, Reconnect
    assert Init("Keepers", 15).wire() == "(init Keepers (version 15))"
    assert Init("Right", 19, goalie=True).wire() == "(init Right (version 19) (goalie))"
    assert Init(None, 15).wire() == "(init (version 15))"
    assert Reconnect("Keepers", 2).wire() == "(reconnect Keepers 2)"
    assert parse_commands(b"(init Keepers (version 15))").error == "illegal_command_form"


_NAMES = ["dash", "turn", "turn_neck", "kick", "move", "catch", "done", "say", "tackle", "dashx"]
_NUMBERS = st.one_of(
    st.integers(-10**14, 10**14).map(str),
    st.floats(allow_nan=False, allow_infinity=False, width=32).map(lambda f: f"{f:.{abs(hash(f)) % 8}f}"),
    st.sampled_from(["-0", "+0", "-0.0", "1.", ".5", "1e5", "5a", "+-1", "0x10", "00012", "9" * 20]),
)
_SEP = st.sampled_from([" ", " ", " ", "  ", "\t", ""])


@st.composite
def _near_fast_datagrams(draw) -> bytes:
    """Datagrams in and just outside the fast path's form: its commands with 0-3 numbers and
    odd spacing, number forms the fast path leaves to the lexer, junk between commands."""
    parts = []
    for _ in range(draw(st.integers(0, 4))):
        args = "".join(draw(_SEP) + draw(_NUMBERS) for _ in range(draw(st.integers(0, 3))))
        parts.append(f"({draw(st.sampled_from(_NAMES))}{args}{draw(st.sampled_from(['', '', ' ']))})")
        parts.append(draw(st.sampled_from(["", "", "", " ", ")", "("])))
    return "".join(parts).encode()


@given(_near_fast_datagrams())
@settings(max_examples=1500, deadline=None)
def test_fast_path_equals_full_grammar(data: bytes) -> None:
    """Whatever the fast path accepts, it parses exactly as rcssserver's lexer and grammar do
    (same commands, same float values and signs); what it declines takes the full parser."""
    from protocol.commands import _parse_fast, _parse_full

    full = _parse_full(data)
    fast = _parse_fast(data)
    if fast is not None:
        assert full.error is None
        assert fast == full.commands
        assert [repr(x) for x in fast] == [repr(x) for x in full.commands]  # -0.0 vs 0.0
    parsed = parse_commands(data + b"\0")
    assert (parsed.commands, parsed.error, parsed.error_offset) == (
        full.commands, full.error, full.error_offset)
    assert parsed.plain == (fast is not None)  # plain: no inf/nan to look for
    assert not parsed.plain or all(is_finite(c) for c in parsed.commands)


def test_fast_path_takes_agents_commands() -> None:
    from protocol.commands import _parse_fast

    assert _parse_fast(b"(dash 95.5)(turn_neck -32.1234)(done)") == [Dash(95.5), TurnNeck(-32.1234), Done()]
    assert _parse_fast(b"(kick 100 -35)") == [Kick(100.0, -35.0)]
    assert _parse_fast(b"(turn 5 6)") is None and _parse_fast(b"") is None
    assert _parse_fast(b"(dash 1e5)") is None  # exponents: the full lexer
