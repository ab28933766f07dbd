"""The server's built-in keepaway referee (server.keepaway) on a constructed world."""

import math
from pathlib import Path

from coach.rules import kwy_header, Region
from server.keepaway import KeepawayReferee
from server.game_control import set_play_mode
from tests.test_monitor_show import capture_world, keepaway_teams


def keepaway_world(tmp_path, keepers=3, takers=2, **over):
    params = dict(keepaway=True, keepaway_log_dir=str(tmp_path), keepaway_log_fixed=True,
                  keepaway_log_fixed_name="k")
    params.update(over)
    w = capture_world(**params)
    keepaway_teams(w, keepers, takers)
    for p in w.enabled_players():
        p.angle_body = math.radians(33.0)
        p.stamina = 100.0
    ref = KeepawayReferee(w)
    w.referees.append(ref)
    return w, ref


def step(w):
    w.time += 1
    for r in w.referees:
        r.analyse(w)


def test_first_play_on_writes_header_and_resets(tmp_path):
    w, ref = keepaway_world(tmp_path)
    step(w)  # before play_on nothing happens
    assert ref.episode == 0 and w.time == 1
    w.time = 0
    set_play_mode(w, "play_on")
    assert ref.episode == 1 and (ref.keepers, ref.takers) == (3, 2)
    assert (w.ball.x, w.ball.y, w.ball.vx) == (-6, -6, 0)
    assert all(p.stamina == 8000 and p.angle_body == math.radians(33.0) for p in w.players if p.enabled)
    assert "training Keepaway 1" not in w.referee_out
    for p in w.players[11:13]:
        assert -10 <= p.x <= -7 and 7 <= p.y <= 10
    assert (tmp_path / "k.kwy").read_text() == kwy_header(3, 2, Region(20, 20))


def test_episode_ends_out_and_taken(tmp_path):
    w, ref = keepaway_world(tmp_path)
    set_play_mode(w, "play_on")
    for _ in range(10):
        step(w)
    w.ball.x = 10.0  # out of the region
    w.referee_out.clear()
    step(w)
    assert w.referee_out == ["training Keepaway 1"]
    assert ref.episode == 2 and (w.ball.x, w.ball.y) == (-6, -6)
    taker = w.player("r", 1)
    for _ in range(4):
        taker.x, taker.y = -6.5, -6.0
        step(w)
    step(w)
    text = (tmp_path / "k.kwy").read_text()
    assert text.endswith("1\t0\t11\t11\to\n2\t11\t16\t5\tt\n")
    ref.close(w)


def test_keepaway_start_forces_play_on(tmp_path):
    w, ref = keepaway_world(tmp_path, keepaway_start=0)
    ref._wall_start -= 1.0
    step(w)
    assert w.play_mode == "play_on" and ref.episode == 1


def test_unfixed_log_renamed(tmp_path):
    w, ref = keepaway_world(tmp_path, keepaway_log_fixed=False, keepaway_log_dated=False)
    assert (tmp_path / "incomplete.kwy").exists()
    path = ref.close(w)
    assert Path(path).name == "keepers_0-vs-takers_0.kwy" and Path(path).exists()
