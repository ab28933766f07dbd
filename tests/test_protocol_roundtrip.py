"""Hypothesis: format then parse is the identity for sense_body, parameters, show and short messages."""

from hypothesis import given, settings, strategies as st

from protocol.messages import ChangePlayerType, Error, InitReply, Ok, ScoreReply, parse_server_message
from protocol.monitor import Show, ShowPlayer, parse_show
from protocol.params import PLAYER_PARAMS, SERVER_PARAMS, PlayerParam, PlayerType, ServerParam
from protocol.sense_body import (ITEMS, SenseBody, SenseBodyMatcher, format_sense_body,
                                 parse_sense_body)
from protocol.sexp import fmt_num

_f = st.floats(-1e5, 1e5, allow_nan=False).map(lambda v: float(fmt_num(v)))
_i = st.integers(0, 10**6)


@st.composite
def _sense_body(draw):
    version = draw(st.integers(1, 19))
    names = {n.strip("{}") for lo, hi, t in ITEMS if lo <= version <= hi for n in t.split() if "{" in n}
    names = {n.rstrip(")").strip("{}") for n in names}
    kinds = {f: t for f, t in SenseBody.__annotations__.items()}
    values = {"time": draw(st.integers(0, 6000))}
    for name in names:
        kind = kinds[name]
        if "str" in str(kind):
            values[name] = draw({
                "view_quality": st.sampled_from(["high", "low"]),
                "view_width": st.sampled_from(["narrow", "normal", "wide"]),
                "focus_target": st.sampled_from(["none", "l 3", "r 11"]),
                "collision": st.sampled_from(["none", "(ball)", "(ball) (player) (post)"]),
                "card": st.sampled_from(["none", "yellow", "red"]),
            }[name])
        elif "float" in str(kind):
            values[name] = draw(_f)
        else:
            values[name] = draw(_i)
    return version, SenseBody(**values)


@settings(deadline=None)
@given(_sense_body())
def test_sense_body(vs) -> None:
    version, sb = vs
    assert parse_sense_body(format_sense_body(sb, version), version) == sb
    assert parse_sense_body(format_sense_body(sb, version)) == sb  # layout detection


_FIELDS = tuple(f for f in SenseBody.__struct_fields__ if f != "time")


@settings(deadline=None)
@given(_sense_body(), st.lists(st.sampled_from(_FIELDS), min_size=1, max_size=6, unique=True))
def test_sense_body_matcher(vs, fields) -> None:
    """The fast reader gives each asked field's text as written (None where the version has
    none), whichever fields and in whatever order, for every version's layout."""
    version, sb = vs
    text = format_sense_body(sb, version).decode()
    matcher = SenseBodyMatcher(tuple(fields))
    for _ in range(2):  # the first call finds the layout, the second starts from it
        hit = matcher.match(text)
        assert hit is not None and int(hit[0]) == sb.time
        for name, got in zip(fields, hit[1:]):
            want = getattr(sb, name)
            if want is None:
                assert got is None, name
            elif isinstance(want, str):
                assert got == want, name
            else:
                assert type(want)(got) == want, name
    assert matcher.match(text.replace("(sense_body", "(sense_bodx")) is None


def _value(kind):
    return {bool: st.booleans(), int: st.integers(-10**6, 10**6), float: _f,
            str: st.from_regex(r"[A-Za-z0-9_./~%-]{0,12}", fullmatch=True)}[kind]


@settings(deadline=None)
@given(st.data(), st.sampled_from([7, 8, 9, 12, 13, 14, 15, 18, 19, 999]))
def test_parameters(data, version: int) -> None:
    sp, pp = ServerParam(), PlayerParam()
    for table, params in ((SERVER_PARAMS, sp), (PLAYER_PARAMS, pp)):
        # only what this version's message carries (a v7 message has no synch_see_offset,
        # yet its lcm_step depends on it)
        carried = [entry for entry in table if entry[3] <= version]
        for name, kind, _d, ver in data.draw(st.lists(st.sampled_from(carried), max_size=8)):
            params.set(name, data.draw(_value(kind)))
    for params in (sp, pp):
        again = type(params).from_message(params.format(version))
        assert again.format(version) == params.format(version)
    t = PlayerType(data.draw(st.integers(0, 17)), **{k: data.draw(_f) for k in PlayerType.default(sp).as_dict()})
    assert PlayerType.from_message(t.format(version), sp).format(version) == t.format(version)


_player = st.builds(
    ShowPlayer, st.sampled_from("lr"), st.integers(1, 11), st.integers(0, 17), st.integers(0, 0x1FFFFF),
    _f, _f, _f, _f, _f, _f, st.sampled_from("hl"), _f, _f, _f, _f, st.tuples(*[st.integers(0, 999)] * 12),
    _f, st.none() | st.tuples(_f, _f), st.tuples(_f, _f), st.none() | st.tuples(st.sampled_from("lr"),
                                                                                  st.integers(1, 11)))


@settings(deadline=None)
@given(st.integers(0, 6000), st.tuples(_f, _f, _f, _f), st.lists(_player, max_size=4),
       st.none() | st.integers(0, 40), st.none() | st.tuples(st.just("A"), st.just("null"), _i, _i))
def test_show_v5(time, ball, players, pm, teams) -> None:
    show = Show(time, ball, players, pm, teams)
    assert parse_show(show.format(5)) == show


@settings(deadline=None)
@given(st.one_of(
    st.builds(InitReply, st.sampled_from(["l", "r"]), st.integers(1, 11), st.sampled_from(["play_on", "before_kick_off"])),
    st.builds(Error, st.from_regex(r"[a-z_]{1,20}( [a-z]{1,5})?", fullmatch=True)),
    st.builds(Ok, st.from_regex(r"[a-z_]{1,12}", fullmatch=True), st.from_regex(r"([a-z0-9 ]{0,8}[a-z0-9])?", fullmatch=True)),
    st.builds(ScoreReply, _i, _i, _i),
    st.builds(ChangePlayerType, st.integers(1, 11), st.none() | st.integers(0, 17)),
))
def test_short_messages(msg) -> None:
    assert parse_server_message(msg.format()) == msg
