"""The keepaway rules on constructed positions: end conditions, counter, layout, .kwy format."""

import random
from pathlib import Path

import pytest

from coach.rules import (KICKABLE_AREA, TURNOVER_TIME, EpisodeJudge, KwyLog, Region,
                         kwy_header, kwy_line, parse_kwy, start_layout)
from tests.shared import CONFORMANCE

CONF = CONFORMANCE

R = Region(20, 20)
FAR = (9.0, 9.0)


def test_region_is_strict_and_centred():
    assert R.contains(0, 0)
    assert R.contains(9.999, -9.999)
    assert not R.contains(10.0, 0)
    assert not R.contains(0, -10.0)
    assert not Region(30, 10).contains(0, 5.0)
    assert Region(30, 10).contains(14.9, 4.9)


def test_ball_out_ends_with_o_before_counter():
    j = EpisodeJudge(R)
    j.take_count = 10
    assert j.judge((10.5, 0), [], [(10.5, 0)]) == "o"


def test_taken_after_four_counted_cycles_not_consecutive():
    j = EpisodeJudge(R)
    ball = (0.0, 0.0)
    near = (0.5, 0.0)
    for i in range(TURNOVER_TIME):
        if i:
            # a cycle with nobody near keeps the count
            assert j.judge(ball, [FAR], [FAR]) is None
            assert j.take_count == i
        assert j.judge(ball, [FAR], [near]) is None
        assert j.take_count == i + 1
    assert j.judge(ball, [FAR], [FAR]) == "t"


def test_keeper_alone_resets_counter_but_contested_ball_counts():
    j = EpisodeJudge(R)
    ball = (1.0, 1.0)
    near = (1.5, 1.0)
    j.judge(ball, [FAR], [near])
    j.judge(ball, [near], [near])  # keeper and taker both near: taker wins, counts
    assert j.take_count == 2
    j.judge(ball, [near], [FAR])  # keeper alone: reset
    assert j.take_count == 0


def test_kickable_area_is_strict():
    j = EpisodeJudge(R)
    j.judge((0.0, 0.0), [], [(KICKABLE_AREA, 0.0)])
    assert j.take_count == 0
    j.judge((0.0, 0.0), [], [(KICKABLE_AREA - 1e-6, 0.0)])
    assert j.take_count == 1


def test_reset_clears_counter():
    j = EpisodeJudge(R)
    j.take_count = 3
    j.reset()
    assert j.take_count == 0


@pytest.mark.parametrize("keepers,takers", [(3, 2), (4, 3), (5, 4), (2, 1)])
def test_layout_ranges(keepers, takers):
    rng = random.Random(1)
    region = Region(20, 24)
    corners_seen = set()
    for _ in range(300):
        lay = start_layout(rng, keepers, takers, region)
        assert lay.ball == (-6.0, -8.0)
        assert len(lay.keepers) == keepers and len(lay.takers) == takers
        slots = []
        for x, y in lay.keepers:
            if -10 <= x <= -7 and -12 <= y <= -9:
                slots.append(0)
            elif 7 <= x <= 10 and -12 <= y <= -9:
                slots.append(1)
            elif 7 <= x <= 10 and 9 <= y <= 12:
                slots.append(2)
            else:
                assert -1 <= x <= 1 and -1 <= y <= 1
                slots.append(3)
        # consecutive keepers take consecutive slots
        if keepers <= 3:
            k0 = slots[0]
            assert slots == [(k0 + i) % keepers for i in range(keepers)]
            corners_seen.add(k0)
        else:
            assert sorted(s for s in slots if s < 3) == [0, 1, 2]
            assert slots.count(3) == keepers - 3
        for x, y in lay.takers:
            assert -10 <= x <= -7 and 9 <= y <= 12
    if keepers <= 3:
        assert corners_seen == set(range(keepers))


def test_layout_is_seeded():
    a = start_layout(random.Random(7), 3, 2, R)
    b = start_layout(random.Random(7), 3, 2, R)
    assert a == b


def test_kwy_header_byte_identical_to_rcssserver():
    real = (CONF / "keepaway_3v2_hand.kwy").read_text()
    header = "".join(line for line in real.splitlines(keepends=True) if line.startswith("#"))
    assert kwy_header(3, 2, Region(20, 20)) == header
    assert kwy_header(3, 2, Region(25.5, 20)).splitlines()[2] == "# Region:  25.5 x 20"


def test_kwy_lines_same_format_as_rcssserver():
    real = (CONF / "keepaway_3v2_hand.kwy").read_text().splitlines(keepends=True)
    body = [line for line in real if not line.startswith("#")]
    eps = parse_kwy(body)
    assert len(eps) == len(body) > 5
    assert [kwy_line(e.number, e.start, e.end, e.code) for e in eps] == body


def test_kwylog_appends_and_continues_numbering(tmp_path):
    p = tmp_path / "k.kwy"
    log = KwyLog(p)
    log.header(3, 2, R)
    log.episode(0, 35, "o")
    log.episode(35, 80, "t")
    log.close()
    # a restarted coach goes on with the next number and does not repeat the header
    log = KwyLog(p)
    log.header(3, 2, R)
    assert log.episode(100, 130, "o") == 3
    log.close()
    text = p.read_text()
    assert text == kwy_header(3, 2, R) + "1\t0\t35\t35\to\n2\t35\t80\t45\tt\n3\t100\t130\t30\to\n"


def test_kwylog_is_flushed_per_episode(tmp_path):
    p = tmp_path / "k.kwy"
    log = KwyLog(p, append=False)
    log.header(3, 2, R)
    log.episode(0, 10, "o")
    assert p.read_text().endswith("1\t0\t10\t10\to\n")
    log.close()


def test_kwylog_server_mode_truncates(tmp_path):
    p = tmp_path / "k.kwy"
    p.write_text("junk\n")
    log = KwyLog(p, append=False)
    log.header(1, 1, R)
    log.close()
    assert p.read_text() == kwy_header(1, 1, R)
