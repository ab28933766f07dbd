"""Typed see / see_global: fast path equals the exact parser; formatting round-trips; fuzzing."""

import re

import pytest
from hypothesis import given, settings, strategies as st

from protocol.landmarks import FLAGS, LINES
from protocol.see import (
    GlobalWriter,
    See, SeeGlobal, SeenObject, _parse_exact, ball_name, close_name, landmark_name, parse_see,
    parse_see_global, player_name,
)
from protocol.sexp import ProtocolError, fmt_num


_SERVER_LIKE_QUOTES = re.compile(rb'"[^" ()]*"')


def server_like(data: bytes) -> bool:
    """Input rcssserver could send: single spaces, none next to a parenthesis, numbers without
    leading zeros, and quoted team names free of spaces and parentheses, each quote next to a
    separator."""
    if any(s in data for s in (b"  ", b"( ", b" )")) or data.count(b'"') & 1:
        return False
    if re.search(rb"(?<![\d.])-?0\d", data):
        return False  # numbers with leading zeros: a name keeps their text, the exact path reprints them
    return all(data[m.start() - 1:m.start()] in (b" ", b"(") and data[m.end():m.end() + 1] in (b" ", b")")
               for m in _SERVER_LIKE_QUOTES.finditer(data)) and \
        2 * len(_SERVER_LIKE_QUOTES.findall(data)) == data.count(b'"')


def unsigned_zero(data: bytes) -> bytes:
    """What the fast path prints back: ``-0`` values read as 0."""
    return re.sub(rb"(?<= )-0(?=[ )])", b"0", data)

_val = st.one_of(st.integers(-180, 180), st.floats(-200, 200, allow_nan=False).map(lambda f: float(fmt_num(f))),
                 st.just(-0.0))
_team = st.from_regex(r"[A-Za-z][A-Za-z0-9_\-]{0,9}", fullmatch=True)


@st.composite
def _object(draw) -> SeenObject:
    version = draw(st.sampled_from([5, 9, 13, 19]))
    kind = draw(st.sampled_from(["flag", "line", "ball", "player", "close"]))
    if kind == "flag":
        name = landmark_name(draw(st.sampled_from(FLAGS)), version)
    elif kind == "line":
        name = landmark_name(draw(st.sampled_from(LINES)), version)
    elif kind == "ball":
        name = ball_name(version)
    elif kind == "close":
        name = close_name(draw(st.sampled_from("FGBP")), version)
    else:
        name = player_name(version, draw(st.none() | _team), draw(st.integers(0, 11)), draw(st.booleans()))
    values = draw(st.lists(_val, min_size=1, max_size=7))
    if kind == "player" and draw(st.booleans()):
        values.append(draw(st.sampled_from(["t", "k"])))
    return SeenObject.make(name, *values)


@settings(deadline=None)
@given(st.integers(0, 6000), st.lists(_object(), max_size=12))
def test_format_then_parse_is_identity_on_both_paths(time: int, objects) -> None:
    see = See(time, objects)
    data = see.format()
    assert parse_see(data) == see
    assert _parse_exact(data, See, False) == see
    assert parse_see(data, exact=True).format() == data
    assert parse_see(data).format() == unsigned_zero(data)


@settings(deadline=None)
@given(st.binary(max_size=200))
def test_arbitrary_bytes_raise_only_protocol_error(data: bytes) -> None:
    for f in (parse_see, parse_see_global):
        try:
            f(b"(see 1 ((f c) " + data)
            f(data)
        except ProtocolError:
            pass


@settings(deadline=None)
@given(st.integers(0, 3), st.binary(max_size=20))
def test_mutated_real_see_agrees_with_exact_parser(cut: int, junk: bytes) -> None:
    base = b'(see 5 ((f c) 11.1 -27 0 0) ((p "Left" 2) 27.1 -2 -0.542 -0 -130 -160 t) ((l r) 62.8 90))'
    data = base[: len(base) - cut] + junk
    canonical = server_like(data)
    try:
        fast = parse_see(data)
    except ProtocolError:
        if canonical:
            with pytest.raises(ProtocolError):
                _parse_exact(data, See, False)
        return
    if canonical:
        assert fast == _parse_exact(data, See, False)


def test_properties_of_seen_objects() -> None:
    see = parse_see(b'(see 5 ((f c) 11.1 -27 0.2 -0.5) ((p "Left" 2 goalie) 27.1 -2 -0.542 -0 -130 -160 44 t)'
                    b' ((p "Left") 24.5 -2 30 k) ((p) 50 3) ((B) 1 2) ((l r) 62.8 90))\0')
    f, g, p, anon, ball, line = see.objects
    assert (f.kind, f.dist, f.dir, f.dist_chg, f.dir_chg, f.name) == ("f", 11.1, -27.0, 0.2, -0.5, "f c")
    assert (g.team, g.unum, g.goalie, g.body, g.head, g.point_dir, g.flag) == ("Left", 2, True, -130, -160, 44, "t")
    assert (p.team, p.unum, p.point_dir, p.flag, p.dist_chg) == ("Left", 0, 30.0, "k", None)
    assert (anon.team, anon.unum, ball.close, line.name) == (None, 0, True, "l r")
    low = parse_see(b"(see 9 ((f g r b) 16) ((l r) 90))\0").objects[0]
    assert (low.dist, low.dir) == (None, 16.0)


def test_long_names_for_old_clients() -> None:
    assert player_name(5, "Keepers", 3, True) == "player Keepers 3"
    assert player_name(19, "Keepers", 3, True) == 'p "Keepers" 3 goalie'
    assert landmark_name(FLAGS[1], 3) == "flag c t" and close_name("B", 5) == "Ball"
    o = parse_see(b"(see 1 ((player Keepers 3) 10 20 0 0 5 6) ((flag c t) 3 4))").objects[0]
    assert (o.team, o.unum, o.kind) == ("Keepers", 3, "p")


def test_see_global_and_look() -> None:
    data = b'(ok look 0 ((g r) 52.5 0) ((g l) -52.5 0) ((b) 0 0 0 0) ((p "Keepers" 1) -5 -5 0 0 0 0))'
    g = parse_see_global(data)
    assert g.look and g.time == 0 and g.format(nul=False) == data
    p = parse_see_global(b'(see_global 3 ((p "K" 1 goalie) 1 2 0.5 -0 90 10 45 k))').objects[0]
    assert (p.x, p.y, p.vx, p.vy, p.body, p.neck, p.point_dir, p.flag, p.goalie) == \
        (1, 2, 0.5, 0, 90, 10, 45, "k", True)
    assert SeeGlobal(3, [p]).format(nul=False) == b'(see_global 3 ((p "K" 1 goalie) 1 2 0.5 0 90 10 45 k))'


def test_team_names_with_commas_and_stray_commas() -> None:
    s = parse_see(b'(see 1 ((p "a,b" 3 goalie) 1 2 3 4 5 6) ((p "x") 1 2) ((player K 4) 1 2 3 4 5) ((p) 1 2))')
    assert [(o.team, o.unum, o.goalie) for o in s.objects] == \
        [("a,b", 3, True), ("x", 0, False), ("K", 4, False), (None, 0, False)]
    with pytest.raises(ProtocolError):
        parse_see(b"(see 1 ((f c) 1,2))")


@pytest.mark.parametrize("data", [b'(see 1 ((p "T) 1 2))', b'(see 1 ((p "a) 1 2) ((p b" 3) 1 2))',
                                  b'(see 1 ((p "a b" 3) 1 2))', b'(see 1 ((p x"y" 3) 1 2))',
                                  b'(see 1 ((f "c") 1 2))'])
def test_odd_quotes_never_raise(data: bytes) -> None:
    try:
        see = parse_see(data)
    except ProtocolError:
        return
    for o in see.objects:
        (o.team, o.unum, o.goalie, o.dist, o.flag, o.name)  # never raise


@settings(deadline=None, max_examples=300)
@given(st.lists(st.sampled_from([b"((p ", b'"', b"T", b" ", b")", b"1", b"(", b"f", b"-0", b"k", b" 2)"]),
                max_size=25).map(b"".join))
def test_fragments_agree_with_exact_parser(body: bytes) -> None:
    """Equal results on server-like input (see :func:`server_like`); otherwise no exception."""
    data = b"(see 3 ((f c) 1 2) " + body + b")"
    canonical = server_like(data)
    try:
        fast = parse_see(data)
    except ProtocolError:
        if canonical:
            with pytest.raises(ProtocolError):
                _parse_exact(data, See, False)
        return
    if canonical:
        assert fast == _parse_exact(data, See, False)
    for o in fast.objects:
        (o.team, o.unum, o.goalie, o.dist, o.dir, o.flag, o.point_dir, o.dist_chg, o.name)


_GLOBAL_PLAYER = st.tuples(
    st.sampled_from(["Keepers", "takers", "A-b_1"]), st.integers(1, 11), st.booleans(),
    *[st.floats(-60, 60, allow_nan=False)] * 4, st.integers(-180, 180), st.integers(-90, 90),
    st.one_of(st.none(), st.integers(-180, 180)), st.sampled_from([None, "t", "k"]))


@settings(max_examples=300, deadline=None)
@given(st.sampled_from([1.0, 5.0, 6.0, 7.0, 8.0, 12.0, 13.0, 15.0, 19.0]), st.booleans(),
       st.integers(0, 10 ** 6), st.tuples(*[st.floats(-60, 60, allow_nan=False)] * 4),
       st.lists(_GLOBAL_PLAYER, max_size=6))
def test_global_writer_parses_back_to_itself(version, look, time, ball, players) -> None:
    """What the server writes for a coach reads back as the same objects and formats to the same
    bytes; extras only where the version has them."""
    w = GlobalWriter(version, look)
    texts = [w.player(*p[:9], p[9] if w.extras else None,
                      p[10] if (p[10] == "t" and w.extras) or (p[10] == "k" and w.kicks) else None)
             for p in players]
    data = w.message(time, ball, texts)
    if version < 7.0 and not look:
        assert data.startswith(b"(see %d ((goal r) 52.5 0) ((goal l) -52.5 0) ((ball) " % time)
        return
    sg = parse_see_global(data, exact=True, signed_zero=True)
    assert (sg.time, sg.look, len(sg.objects)) == (time, look, 3 + len(players))
    assert sg.format() == data
    for o, p in zip(sg.objects[3:], players):
        assert (o.x, o.y) == (float("%g" % p[3]), float("%g" % p[4]))
        if version >= 7.0:
            assert (o.vx, o.vy, o.body, o.neck) == (float("%g" % p[5]), float("%g" % p[6]), p[7], p[8])


def test_global_writer_extras_by_version() -> None:
    """Pointing direction and t from v8 in see_global (v13 in look), k from v13 in see_global only."""
    assert [(v, GlobalWriter(v).extras, GlobalWriter(v).kicks) for v in (7.0, 8.0, 13.0)] == [
        (7.0, False, False), (8.0, True, False), (13.0, True, True)]
    assert [(GlobalWriter(v, True).extras, GlobalWriter(v, True).kicks) for v in (12.0, 13.0, 19.0)] == [
        (False, False), (True, False), (True, False)]
    w = GlobalWriter(5.0)
    assert w.player("T", 2, True, 1.5, -2.0, 0.25, 0.0, 90, -10) == "((player T 2 goalie) 1.5 -2 90 -10 0.25 0)"
