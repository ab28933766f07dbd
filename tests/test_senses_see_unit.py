"""see: cone edges, the near zone, names hidden by distance, view modes, fields by version."""

from __future__ import annotations

import math
import random

import pytest

from protocol.landmarks import FLAGS
from protocol.params import PlayerParam, PlayerType, ServerParam
from server.see import see_message
from server.see_math import noisy_dist, quantize, rint
from server.see_timing import (change_view, cycle_schedule, first_schedule, see_interval,
                               sees_due, synch_see_on, ticks_due, view_angle, visual_due)
from server.world import World
from tests.see_compare import DROP, KEEP, split_objects


def world(version: float = 15.0, quantize: float | None = None):
    """Observer l1 at (-30, 20) facing +x (towards the lower-left quarter: few flags in view);
    ``quantize``: both quantize steps, when given."""
    sp = ServerParam()
    if quantize is not None:
        sp.quantize_step = sp.quantize_step_l = quantize
    w = World(sp, PlayerParam(), [PlayerType.default(sp)], seed=3)
    w.team_l, w.team_r = "A", "B"
    me = w.player("l", 1)
    me.team, me.version, me.enabled = "A", version, True
    w.refresh_on_pitch()
    me.x, me.y, me.angle_body, me.angle_neck = -30.0, 20.0, 0.0, 0.0
    w.ball.x, w.ball.y = 100.0, 100.0  # far away, out of every cone
    return w, me


def other(w, side: str, unum: int, dist: float, deg: float, version: float = 15.0):
    me = w.player("l", 1)
    q = w.player(side, unum)
    q.team, q.version, q.enabled = w.team_name(side), version, True
    w.refresh_on_pitch()
    q.x = me.x + dist * math.cos(math.radians(deg))
    q.y = me.y + dist * math.sin(math.radians(deg))
    return q


def objs(w, me, rng=KEEP, kind: str = ""):
    return [o for o in split_objects(see_message(w, me, rng).decode()) if o.startswith(kind)]


def place_ball(w, me, dist: float, deg: float):
    w.ball.x = me.x + dist * math.cos(math.radians(deg))
    w.ball.y = me.y + dist * math.sin(math.radians(deg))


def test_message_frame_and_nul():
    w, me = world()
    w.time = 42
    msg = see_message(w, me, KEEP)
    assert msg.startswith(b"(see 42 (") and msg.endswith(b")\0") and msg.count(b"\0") == 1


def test_cone_edges_for_the_ball():
    w, me = world()
    place_ball(w, me, 10.0, 44.9)
    assert objs(w, me, kind="((b)") == ["((b) 10 45 0 0)"]
    place_ball(w, me, 10.0, -44.9)
    assert objs(w, me, kind="((b)") == ["((b) 10 -45 0 0)"]
    place_ball(w, me, 10.0, 45.1)
    assert objs(w, me, kind="((b)") == [] and objs(w, me, kind="((B)") == []


def test_near_zone_behind_is_reported_with_close_names():
    w, me = world()
    place_ball(w, me, 2.5, 180.0)
    assert objs(w, me, kind="((B)") == ["((B) 2.5 180)"]
    place_ball(w, me, 3.05, 180.0)
    assert objs(w, me, kind="((B)") == []
    other(w, "r", 4, 2.0, -90.0)
    assert objs(w, me, kind="((P)") == ["((P) 2 -90)"]
    # a flag 2 m behind: (f l b) is at (-52.5, 34)
    me.x, me.y, me.angle_body = -50.5, 34.0, 0.0
    assert "((F) 2 180)" in objs(w, me)


def test_rotated_head_moves_the_cone():
    w, me = world()
    me.angle_body, me.angle_neck = math.radians(90.0), math.radians(-60.0)  # head at +30 deg
    place_ball(w, me, 10.0, 70.0)
    assert objs(w, me, kind="((b)") == ["((b) 10 40 0 0)"]
    place_ball(w, me, 10.0, 80.0)
    assert objs(w, me, kind="((b)") == []


@pytest.mark.parametrize("dist, keep, drop", [
    (15.0, '((p "B" 2) 14.9 0 0 0 0 0)', '((p "B" 2) 14.9 0 0 0 0 0)'),
    (30.0, '((p "B" 2) 30 0 0 0 0 0)', '((p "B") 30 0)'),
    (50.0, '((p "B") 49.4 0)', "((p) 49.4 0)"),
    (65.0, "((p) 66.7 0)", "((p) 66.7 0)"),
])
def test_names_hidden_by_distance_before_v18(dist, keep, drop):
    w, me = world()
    other(w, "r", 2, dist, 0.0)
    assert objs(w, me, KEEP, "((p") == [keep]
    assert objs(w, me, DROP, "((p") == [drop]


def test_v18_keeps_the_team_name_at_any_distance():
    w, me = world(18.0)
    synch_see_on(me)
    other(w, "r", 2, 65.0, 0.0)
    assert objs(w, me, DROP, "((p") == ['((p "B") 66.7 0)']


def test_goalie_and_teammate_names_and_v13_flags():
    w, me = world()
    q = other(w, "l", 5, 10.0, 10.0)
    q.goalie = True
    q.angle_body, q.angle_neck = math.radians(45.0), math.radians(30.0)
    q.tackle_expires = 3
    assert objs(w, me, kind="((p") == ['((p "A" 5 goalie) 10 10 0 0 45 75 t)']
    q.tackle_expires = 0
    q.kick_cycles = 0
    assert objs(w, me, kind="((p") == ['((p "A" 5 goalie) 10 10 0 0 45 75 k)']
    me.version = 12.0
    assert objs(w, me, kind="((p") == ['((p "A" 5 goalie) 10 10 0 0 45 75)']


def test_pointing_direction_v8():
    w, me = world(9.0)
    q = other(w, "r", 3, 10.0, 0.0)
    q.arm_expires = 10
    q.arm_tx, q.arm_ty = q.x, q.y + 20.0  # points along +y = 90 deg
    assert objs(w, me, kind="((p") == ['((p "B" 3) 10 0 0 0 0 0 90)']


@pytest.mark.parametrize("version, expect", [
    (7.0, '((p "B" 3) 10 11 0 0 20 20)'),
    (6.0, '((p "B" 3) 10 10 0 0 19 19)'),
    (5.0, "((player B 3) 10 10 0 0 19 19)"),
    (4.0, "((player B 3) 10 10 0 0 19)"),
    (3.0, "((player B 3) 10 10 0 0)"),
])
def test_player_fields_and_rounding_by_version(version, expect):
    w, me = world(version)
    q = other(w, "r", 3, 10.0, 10.6)
    q.angle_body = math.radians(19.6)
    assert objs(w, me, kind="((p") == [expect]


def test_low_quality_sends_directions_only():
    w, me = world()
    assert change_view(w.sp, me, "normal", "low")
    place_ball(w, me, 10.0, 20.0)
    other(w, "r", 2, 10.0, -20.0)
    got = objs(w, me)
    assert "((b) 20)" in got and '((p "B" 2) -20)' in got
    assert all(len(o.split(")")[-2].split()) == 1 for o in got)


def test_velocity_fields_use_rcssserver_rounding():
    w, me = world()
    me.vx, me.vy = 0.3, -0.1
    place_ball(w, me, 10.0, 20.0)
    w.ball.vx, w.ball.vy = -1.0, 0.5
    d = 10.0
    ex, ey = math.cos(math.radians(20.0)), math.sin(math.radians(20.0))
    rvx, rvy = w.ball.vx - me.vx, w.ball.vy - me.vy
    noisy = noisy_dist(d, d, 0.1)
    dist_chg = noisy * quantize((rvx * ex + rvy * ey) / d, 0.02)
    dir_chg = quantize(math.degrees((rvy * ex - rvx * ey) / d), 0.1)
    (ball,) = objs(w, me, kind="((b)")
    assert ball == "((b) %g 20 %g %g)" % (noisy, dist_chg, dir_chg)
    assert rint(-0.3) == 0.0 and math.copysign(1.0, rint(-0.3)) < 0


def test_lines_inside_and_outside_the_pitch():
    w, me = world()
    lines = [o for o in objs(w, me) if o.startswith("((l ")]
    assert len(lines) == 1 and lines[0].startswith("((l r) ") and lines[0].endswith(" 90)")
    me.x, me.y, me.angle_body = -55.0, 36.0, math.radians(-45.0)  # outside the bottom-left corner, looking in
    lines = [o for o in objs(w, me) if o.startswith("((l ")]
    assert [ln.split(")")[0] for ln in lines] == ["((l l", "((l t"]


def test_focus_point_changes_the_distance_for_v18():
    w, me = world(18.0)
    synch_see_on(me)
    place_ball(w, me, 10.1, 0.0)
    (plain,) = objs(w, me, kind="((b)")
    me.focus_dist, me.focus_dir = 15.0, 0.0
    (focused,) = objs(w, me, kind="((b)")
    assert plain.startswith("((b) 10 0 ")
    assert focused.startswith("((b) %g 0 " % noisy_dist(10.1, 4.9, 0.1)) and "10.1" in focused


def test_ticks_at_once_are_ticks_one_by_one():
    """ticks_due(p, n) (a cycle's ticks at once) leaves the counter and gives the sees that n
    visual_due calls would, also for a counter left above a narrower view's interval."""
    rng = random.Random(5)
    w, a = world()
    b = w.players[1]
    b.enabled = True
    for _ in range(2000):
        width = rng.choice(("narrow", "normal", "wide"))
        quality = rng.choice(("high", "low"))
        start = rng.randrange(0, 9)
        n = rng.randrange(0, 7)
        for p in (a, b):
            change_view(w.sp, p, width, quality)
            p.see_count = start
        one_by_one = sum(visual_due(a) for _ in range(n))
        assert ticks_due(b, n) == one_by_one and b.see_count == a.see_count, (width, quality, start, n)


def test_a_cycles_sees_for_all_players_at_once():
    """sees_due gives each player the sees of its own kind of visual event this cycle (timer
    ticks or synch-see moments) by the counter rule, and nothing to a player off the pitch,
    whose counter waits."""
    rng = random.Random(8)
    w, _me = world()
    group = w.players[:6]
    twins = w.players[11:17]
    for _ in range(500):
        ticks, synch = rng.randrange(0, 4), rng.randrange(0, 2)
        for p, q in zip(group, twins):
            p.enabled = q.enabled = rng.random() < 0.8
            p.synch_see = q.synch_see = rng.random() < 0.3
            p.view_width = q.view_width = rng.choice(("narrow", "normal", "wide"))
            p.view_quality = q.view_quality = "high" if p.synch_see else rng.choice(("high", "low"))
            p.see_count = q.see_count = rng.randrange(0, 9)
        got = sees_due(group, ticks, synch)
        want = []
        for q in twins:  # the counter rule by hand: a counter above the interval sees next
            n = synch if q.synch_see else ticks
            if not q.enabled or n == 0:
                want.append(0)
                continue
            interval = see_interval(q)
            c = min(q.see_count, interval - 1) + n
            q.see_count = c % interval
            want.append(c // interval)
        assert got == want
        assert [p.see_count for p in group] == [q.see_count for q in twins]
        assert all(n == 0 for p, n in zip(group, got) if not p.enabled)


def test_view_widths_qualities_intervals_and_cones():
    w, me = world()
    sp = w.sp
    expect = {("narrow", "high"): (45, 2), ("normal", "high"): (90, 4), ("wide", "high"): (180, 8),
              ("narrow", "low"): (45, 1), ("normal", "low"): (90, 2), ("wide", "low"): (180, 4)}
    for (width, quality), (cone, ticks) in expect.items():
        assert change_view(sp, me, width, quality)
        assert math.isclose(math.degrees(view_angle(sp, me)), cone)
        assert see_interval(me) == ticks
        me.see_count = 0
        due = [visual_due(me) for _ in range(3 * ticks)]
        assert due == ([False] * (ticks - 1) + [True]) * 3
    assert me.change_view_count == 6
    assert not change_view(sp, me, "huge", "high") and not change_view(sp, me, "normal", "mid")
    synch_see_on(me)
    for width, cone, cycles in (("narrow", 60, 1), ("normal", 120, 2), ("wide", 180, 3)):
        assert change_view(sp, me, width, "high")
        assert math.isclose(math.degrees(view_angle(sp, me)), cone)
        assert see_interval(me) == cycles
    assert not change_view(sp, me, "normal", "low") and me.view_quality == "high"
    assert me.change_view_count == 9


def test_synch_see_cone_is_wider():
    w, me = world(18.0)
    place_ball(w, me, 10.0, 55.0)
    assert objs(w, me, kind="((b)") == []
    synch_see_on(me)
    assert objs(w, me, kind="((b)") == ["((b) 10 55 0 0)"]


def test_timer_schedule_matches_rcssserver():
    sp = ServerParam()
    sp.synch_mode = True
    sched = cycle_schedule(sp)
    assert len(sched) == 3
    assert sum(ev == "tick" for seg in sched for _t, ev in seg) == 8
    assert all([t for t, ev in seg if ev == "think"] == [60] for seg in sched)
    assert all(seg[0][0] == 0 and "synch_see" in [ev for _t, ev in seg[:2]] for seg in sched)
    assert [t for t, ev in sched[0] if ev == "tick"] == [20, 50, 90]
    assert first_schedule(sp)[0] == (10, "synch_see")
    sp.synch_mode = False
    assert all("think" not in [ev for _t, ev in seg] for seg in cycle_schedule(sp))


def test_memoised_change_texts_equal_the_formula():
    from server.see import _chg
    rng = random.Random(5)
    for _ in range(3000):
        ovx, ovy = rng.uniform(-2, 2), rng.uniform(-2, 2)
        if rng.random() < 0.2:
            ovx = rng.choice([0.0, -0.0])
        dx, dy = rng.uniform(-50, 50), rng.uniform(-50, 50)
        d = math.sqrt(dx * dx + dy * dy)
        noisy = noisy_dist(d, d, 0.01)
        ex, ey = dx / d, dy / d
        dir_chg = (ovy * ex - ovx * ey) / d * (180.0 / math.pi)
        dir_chg = 0.0 if dir_chg == 0.0 else quantize(dir_chg, 0.1)
        dist_chg = noisy * quantize((ovx * ex + ovy * ey) / d, 0.02)
        assert _chg(ovx, ovy, dx, dy, d, noisy, False) == " %g %g" % (dist_chg, dir_chg)


def test_cone_pretest_never_drops_a_flag():
    """Random observers (positions near flags too, every view mode) against a brute-force loop."""
    from protocol.landmarks import FLAGS
    from server.see_math import normalize_angle as norm
    rng = random.Random(9)
    w, me = world()
    sp = w.sp
    modes = [(wd, q) for wd in ("narrow", "normal", "wide") for q in ("high", "low")]
    for n in range(600):
        f = rng.choice(FLAGS)
        if n % 2:
            me.x, me.y = f.x + rng.uniform(-4, 4), f.y + rng.uniform(-4, 4)
        else:
            me.x, me.y = rng.uniform(-60, 60), rng.uniform(-42, 42)
        me.angle_body = math.radians(rng.uniform(-180, 180))
        me.angle_neck = math.radians(rng.uniform(-90, 90))
        me.synch_see = n % 5 == 0
        me.view_width, me.view_quality = modes[n % 6] if not me.synch_see else (modes[n % 6][0], "high")
        half = view_angle(sp, me) * 0.5
        expect = []
        for fl in FLAGS:
            dx, dy = fl.x - me.x, fl.y - me.y
            d = math.sqrt(dx * dx + dy * dy)
            a = norm(norm(math.atan2(dy, dx) - me.angle_body) - me.angle_neck)
            if abs(a) < half and d < 125.096:
                expect.append("(%s)" % fl.name)
            elif d <= 3.0:
                expect.append("(G)" if fl.name[0] == "g" else "(F)")
        got = [o[1:o.index(")") + 1] for o in objs(w, me) if o[2] in "fgFG"]
        assert got == expect, (me.x, me.y, me.angle_body, me.angle_neck, me.view_width)


def test_flag_candidates_give_the_same_sees_as_all_flags(monkeypatch):
    """The per-cell candidate cache only skips flags the exact test would drop: random observers
    (on and off the pitch, flags at the cone edges, narrow/normal/wide, old and new names,
    unnormalised angles) get byte-identical sees with and without it."""
    import server.see as see_mod

    w, me = world()
    rng = random.Random(11)
    widths = ("narrow", "normal", "wide")
    cases = []
    for i in range(1500):
        version = (3.0, 15.0, 18.0)[i % 3]
        x, y = rng.uniform(-70, 70), rng.uniform(-50, 50)
        if i % 5 == 0:  # exactly on cell corners and flag coordinates
            x, y = float(round(x)), float(round(y))
        body = rng.uniform(-180, 180) + (360.0 if i % 7 == 0 else 0.0)
        neck = rng.uniform(-90, 90)
        cases.append((version, x, y, body, neck, widths[i % 3]))
    from protocol.landmarks import FLAGS
    for i in range(1500):  # a flag 3-8 m away just inside the cone's edge
        f = FLAGS[rng.randrange(len(FLAGS))]
        width = widths[i % 3]
        half = {"narrow": 22.5, "normal": 45.0, "wide": 90.0}[width] - 0.01
        head = rng.uniform(-180, 180)
        a = math.radians(head + rng.choice((-half, half)))
        d = rng.uniform(3.05, 8.0)
        neck = rng.uniform(-90, 90)
        cases.append((15.0, f.x - d * math.cos(a), f.y - d * math.sin(a), head - neck, neck, width))

    def sees():
        out = []
        for version, x, y, body, neck, width in cases:
            me.version, me.x, me.y = version, x, y
            me.angle_body, me.angle_neck = math.radians(body), math.radians(neck)
            me.view_width = width
            out.append(see_message(w, me, random.Random(5)))
        return out

    see_mod._CONES.clear()
    see_mod._stored = 0
    cached = sees()
    assert see_mod._stored > 100
    monkeypatch.setattr(see_mod, "_candidates", lambda table, *a: table)
    assert sees() == cached


def test_see_caches_stay_bounded(monkeypatch):
    """The see caches (flag candidates per cell, DIST_CHG / DIR_CHG texts) are emptied when full,
    so a long game all over the pitch cannot grow the server (30-minute soak RSS check)."""
    import server.see as see_mod

    monkeypatch.setattr(see_mod, "_CANDIDATES_MAX", 200)
    monkeypatch.setattr(see_mod, "_TEXT_CACHE_MAX", 300)
    see_mod._CONES.clear()
    see_mod._SHARED.clear()
    see_mod._DIST_CHG_TEXT.clear()
    see_mod._DIR_CHG_TEXT.clear()
    see_mod._stored = 0
    w, me = world()
    q = other(w, "r", 1, 5.0, 0.0)
    rng = random.Random(3)
    emptied = 0
    for _ in range(600):
        before = see_mod._stored
        me.x, me.y = rng.uniform(-52, 52), rng.uniform(-34, 34)
        me.angle_body = math.radians(rng.uniform(-180, 180))
        me.angle_neck = math.radians(rng.uniform(-90, 90))
        me.vx, me.vy = rng.uniform(-1, 1), rng.uniform(-1, 1)
        q.x, q.y = me.x + rng.uniform(-20, 20), me.y + rng.uniform(-20, 20)
        w.ball.x, w.ball.y = me.x + rng.uniform(-20, 20), me.y + rng.uniform(-20, 20)
        see_message(w, me, random.Random(5))
        emptied += see_mod._stored < before
        stored = sum(len(c) for c in see_mod._CONES.values())
        assert stored == see_mod._stored <= 200
        assert len(see_mod._SHARED) <= 200
        assert len(see_mod._DIST_CHG_TEXT) <= 300 and len(see_mod._DIR_CHG_TEXT) <= 300
    assert emptied >= 2 and see_mod._DIST_CHG_TEXT



def test_quantize_step_zero_sees_exact_distances():
    """server::quantize_step=0 and quantize_step_l=0 (the paper's section 5.1 noise-free
    vision): distances unquantised, only rounded to 0.1 m as printed."""
    w, me = world()
    place_ball(w, me, 13.37, 10.0)
    assert objs(w, me, kind="((b)")[0].startswith("((b) 13.5 ")  # ln-quantised by 0.1
    w, me = world(quantize=0.0)
    place_ball(w, me, 13.37, 10.0)
    assert objs(w, me, kind="((b)")[0].startswith("((b) 13.4 ")
    where = {f.name: (f.x, f.y) for f in FLAGS}
    flags = objs(w, me, kind="((f")
    assert flags
    for f in flags:
        name, rest = f[2:].split(")", 1)
        fx, fy = where[name]
        assert float(rest.split()[0]) == pytest.approx(math.hypot(fx - me.x, fy - me.y),
                                                       abs=0.051)
