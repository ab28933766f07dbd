"""ServerParam / PlayerParam / PlayerType against the real rcssserver 19 captures."""

from pathlib import Path

import pytest
from hypothesis import given, settings, strategies as st

from protocol.params import (
    ParamError, PlayerParam, PlayerType, ServerParam, apply_overrides, generate_player_types, read_conf,
)
from protocol.sexp import ProtocolError
from tests.shared import CONFORMANCE

CONF = CONFORMANCE


def server_lines(name: str) -> list[str]:
    out = []
    for line in (CONF / name).read_text(encoding="latin-1").splitlines():
        parts = line.split(" ", 3)
        if len(parts) == 4 and parts[1] == "<":
            out.append(parts[3])
    return out


@pytest.mark.parametrize("capture,version", [("player_v15.txt", 15), ("monitor_v4.txt", 999),
                                             ("monitor_v5.txt", 999)])
def test_defaults_match_capture_byte_for_byte(capture: str, version: int) -> None:
    lines = server_lines(capture)
    sp_line = next(l for l in lines if l.startswith("(server_param"))
    pp_line = next(l for l in lines if l.startswith("(player_param"))
    pt_lines = [l for l in lines if l.startswith("(player_type")]
    captured = ServerParam.from_message(sp_line.encode())
    sp = ServerParam()
    for d in ("game_log_dir", "text_log_dir", "keepaway_log_dir"):  # only these were changed
        sp.set(d, getattr(captured, d))
    assert sp.format(version, nul=False).decode() == sp_line
    pp = PlayerParam()
    types = generate_player_types(sp, pp, PlayerParam.from_message(pp_line.encode()).random_seed)
    assert pp.format(version, nul=False).decode() == pp_line
    assert [t.format(version, nul=False).decode() for t in types] == pt_lines


def test_v7_positional_forms_and_back() -> None:
    sp = ServerParam()
    v7 = sp.format(7)
    assert v7.startswith(b"(server_param 14.02 5 0.3 0.4 0.1 60 1.05 1 8000 45 ") and v7.endswith(b" 100)\0")
    assert len(v7[:-1].split()) == 104
    assert ServerParam.from_message(v7) == sp
    pp = PlayerParam()
    assert pp.format(7) == b"(player_param 18 3 1 0 0 0 -0.1 0.1 25 0 0 -100 -0.1 0.1 1 0 50 -0.004 -0.004)\0"
    assert PlayerParam.from_message(pp.format(7)) == pp
    t0 = PlayerType.default(sp)
    assert t0.format(7) == b"(player_type 0 1.05 45 0.4 5 0.006 0.3 0.7 0.1 50 1 0.6)\0"
    assert PlayerType.from_message(t0.format(7)) == t0


def test_version_filters_fields() -> None:
    sp = ServerParam()
    v9 = sp.format(9).decode()
    assert "(keepaway 0)" in v9 and "(back_dash_rate" not in v9 and "(coach_msg_file" not in v9
    t = PlayerType.default(sp)
    assert t.format(12).count(b"(") == 13  # head, id and 11 fields
    assert PlayerType.from_message(t.format(19)).format(19) == t.format(19)  # 125.096 is printed rounded


def test_named_round_trip_after_overrides() -> None:
    sp, pp = apply_overrides(["server::synch_mode=true", "player::player_types=1",
                              "server::game_log_dir='/tmp/x y'", "server::ball_decay", "=", "0.9"])
    assert sp.synch_mode is True and pp.player_types == 1 and sp.game_log_dir == "/tmp/x y"
    assert sp.ball_decay == 0.9
    assert ServerParam.from_message(sp.format()) == sp
    assert b"(synch_mode 1)" in sp.format(15)
    assert len(generate_player_types(sp, pp, 5)) == 1


@pytest.mark.parametrize("arg,msg", [
    ("server::no_such_thing=1", "no parameter called 'no_such_thing'"),
    ("server::synch_mode=2", "expects a bool"),
    ("server::port=6000.5", "expects an int"),
    ("server::ball_decay=fast", "expects a float"),
    ("server::coach=1.0", "expects a bool"),
    ("team::x=1", "unknown module"),
    ("server::port", "expected 'module::name=value'"),
])
def test_bad_overrides_are_clear_errors(arg: str, msg: str) -> None:
    with pytest.raises(ParamError, match=msg):
        apply_overrides([arg])


def test_int_to_bool_and_float_to_int_like_rcssserver() -> None:
    sp, _ = apply_overrides(["server::coach=1", "server::half_time=-1", "server::port=7000.0",
                             "server::stamina_max=4000"])
    assert sp.coach is True and sp.half_time == -1 and sp.port == 7000 and sp.stamina_max == 4000.0
    assert isinstance(sp.stamina_max, float)


def test_read_conf(tmp_path: Path) -> None:
    conf = tmp_path / "server.conf"
    conf.write_text("# comment\nserver::synch_mode = on  // trailing\n/* block\n comment */\n"
                    "server::text_log_dir = '/var/log'\nplayer::pt_max = 3\n")
    sp, pp = read_conf(conf)
    assert sp.synch_mode and sp.text_log_dir == "/var/log" and pp.pt_max == 3
    conf.write_text("server::synch_mode = on\nserver::bogus = 1\n")
    with pytest.raises(ParamError, match="bogus"):
        read_conf(conf)


def test_generated_types_respect_ranges() -> None:
    sp, pp = ServerParam(), PlayerParam()
    types = generate_player_types(sp, pp, 42)
    assert pp.random_seed == 42 and len(types) == 18 and types[0] == PlayerType.default(sp)
    for t in types[1:]:
        assert 0.3 <= t.player_decay <= 0.5 and 0.6 <= t.kickable_margin <= 0.8
        assert 50 <= t.extra_stamina <= 100 and 1.0 <= t.catchable_area_l_stretch <= 1.3
        assert sp.player_speed_max_min - 1e-10 < t.real_speed_max(sp) < t.player_speed_max + 1e-10
    assert generate_player_types(sp, PlayerParam(), 42) == types


def test_bad_param_messages_raise_protocol_error() -> None:
    for bad in (b"(server_param 1 2 3)", b"(player_type (id x))", b"(player_param 1)", b"(see 0)",
                b"(player_type 1 2)"):
        with pytest.raises(ProtocolError):
            (ServerParam if b"server" in bad else PlayerParam if b"player_param" in bad else
             PlayerType).from_message(bad)


@settings(deadline=None)
@given(st.lists(st.one_of(st.integers(), st.floats(), st.sampled_from(["x", "inf", "nan"])), max_size=110),
       st.sampled_from(["server_param", "player_param", "player_type"]))
def test_param_messages_with_any_values_raise_only_protocol_error(values, head: str) -> None:
    text = "(" + head + " " + " ".join(str(v) for v in values) + ")"
    named = "(" + head + "".join(f"({n} {v})" for n, v in zip(("half_time", "port", "id", "coach"), values)) + ")"
    for data in (text.encode(), named.encode()):
        try:
            {"server_param": ServerParam, "player_param": PlayerParam, "player_type": PlayerType}[head].from_message(data)
        except ProtocolError:
            pass


def test_v7_messages_with_non_finite_values() -> None:
    values = ServerParam().format(7, nul=False).decode()[len("(server_param "):-1].split()
    values[69] = "inf"  # half_time in cycles
    with pytest.raises(ProtocolError):
        ServerParam.from_message(("(server_param " + " ".join(values) + ")").encode())
    values[69], values[55] = "3000", "nan"  # goalie_max_moves (int)
    with pytest.raises(ProtocolError):
        ServerParam.from_message(("(server_param " + " ".join(values) + ")").encode())


def test_conf_files_in_rcssserver_format_round_trip(tmp_path: Path) -> None:
    from protocol.params import format_conf
    sp, pp = apply_overrides(["server::synch_mode=on", "server::game_log_dir=/tmp/logs", "server::ball_decay=0.9",
                              "player::pt_max=2"])
    text = format_conf(sp)
    assert "server::version = '19.0.0'" in text and "server::synch_mode = true" in text
    assert "server::game_log_dir = '/tmp/logs'" in text and "server::ball_decay = 0.9" in text
    (tmp_path / "server.conf").write_text(text)
    (tmp_path / "player.conf").write_text(format_conf(pp))
    sp2, pp2 = read_conf(tmp_path / "server.conf")
    read_conf(tmp_path / "player.conf", sp2, pp2)
    assert sp2 == sp and pp2 == pp
