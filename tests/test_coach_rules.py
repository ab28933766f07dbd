"""The keepaway rules on constructed positions: end conditions, counter, layout, .kwy format."""

import random

import pytest

from coach.rules import (EpisodeJudge, KwyWriter, KwyReader, Region, kwy_header, kwy_line,
                         start_layout)
from tests.shared import CONFORMANCE

CONF = CONFORMANCE

R = Region(20, 20)
FAR = (9.0, 9.0)
TURNOVER = 4
"""rcssserver 19's KeepawayRef: counted taker cycles before ``t`` (literal, not the module's)."""
KICKABLE = 1.085
"""Its taker radius: kickable_margin 0.7 + player_size 0.3 + ball_size 0.085 (server defaults)."""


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
    for i in range(TURNOVER):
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
    j.judge((0.0, 0.0), [], [(KICKABLE, 0.0)])
    assert j.take_count == 0
    j.judge((0.0, 0.0), [], [(KICKABLE - 1e-6, 0.0)])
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
    path = CONF / "keepaway_3v2_hand.kwy"
    body = [line for line in path.read_text().splitlines(keepends=True) if not line.startswith("#")]
    log = KwyReader(path)
    log.poll(final=True)
    assert log.episodes == len(body) > 5 and log.bad_lines == 0
    assert log.header == {"Keepers": "3", "Takers": "2", "Region": "20 x 20"}
    assert [kwy_line(*e) for e in zip(log.numbers, log.starts, log.ends, log.codes)] == body


def test_reader_takes_complete_lines_until_final(tmp_path):
    p = tmp_path / "k.kwy"
    p.write_text(kwy_header(3, 2, R) + "1\t0\t35\t35\to\n2\t35\t80\t45\tt")
    log = KwyReader(p)
    assert log.poll() == 1 and log.cut_line  # the writer may still be on line 2
    with open(p, "a") as f:
        f.write("\nbad line\n3\t80\t90\t10\to\n4\t90\t99\t9\to")
    assert log.poll() == 2 and list(log.numbers) == [1, 2, 3] and log.bad_lines == 1
    assert log.poll(final=True) == 1 and not log.cut_line  # nobody writes any more
    assert list(log.durations) == [35, 45, 10, 9] and log.codes == ["o", "t", "o", "o"]
    assert log.cycles == 99 and log.header["Takers"] == "2"
    assert KwyReader(tmp_path / "none.kwy").poll(final=True) == 0


def test_kwylog_appends_and_continues_numbering(tmp_path):
    p = tmp_path / "k.kwy"
    log = KwyWriter(p)
    log.header(3, 2, R)
    log.episode(0, 35, "o")
    log.episode(35, 80, "t")
    log.close()
    # a restarted coach goes on with the next number and does not repeat the header
    log = KwyWriter(p)
    log.header(3, 2, R)
    assert log.episode(100, 130, "o") == 3
    log.close()
    text = p.read_text()
    assert text == kwy_header(3, 2, R) + "1\t0\t35\t35\to\n2\t35\t80\t45\tt\n3\t100\t130\t30\to\n"


def test_kwylog_continues_after_a_cut_line(tmp_path):
    p = tmp_path / "k.kwy"
    p.write_text(kwy_header(3, 2, R) + "1\t0\t35\t35\to\n2\t35\t80\t45\tt")
    log = KwyWriter(p)  # the coach died after writing line 2 but before its newline
    assert log.episode(80, 90, "o") == 3
    log.close()
    assert p.read_text().endswith("2\t35\t80\t45\tt\n3\t80\t90\t10\to\n")


def test_kwylog_is_flushed_per_episode(tmp_path):
    p = tmp_path / "k.kwy"
    log = KwyWriter(p, append=False)
    log.header(3, 2, R)
    log.episode(0, 10, "o")
    assert p.read_text().endswith("1\t0\t10\t10\to\n")
    log.close()


def test_kwylog_server_mode_truncates(tmp_path):
    p = tmp_path / "k.kwy"
    p.write_text("junk\n")
    log = KwyWriter(p, append=False)
    log.header(1, 1, R)
    log.close()
    assert p.read_text() == kwy_header(1, 1, R)
