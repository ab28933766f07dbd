"""Say and hear among team-mates (player.talk, ``--say on``): what a player says, what a
listener takes, and a short game in which the players hear each other."""

from __future__ import annotations

import re
import sys

from player.actions import Actions
from player.confidence import RULES
from player.params import Params
from player.talk import Talk, heard_age
from player.worldmodel import NEVER, WorldModel
from protocol.messages import hear_text
from protocol.teamsay import decode, encode, Unit
from tests.conftest import run_in_group
from launch.ports import free_base_port


def _world(side: str = "l", unum: int = 1, time: int = 100) -> WorldModel:
    wm = WorldModel(Params(), "keepers", 3, 2, RULES["paper"])
    wm.side, wm.unum, wm.time = side, unum, time
    wm.pos, wm.localized = 1 + 2j, time
    return wm


def _said(talk: Talk, act: Actions | None = None) -> list[Unit]:
    act = act or Actions()
    talk.after_decide(act)
    assert act.say is not None and act.say.startswith('(say "') and act.say.endswith('")')
    return decode(act.say[6:-2])


def _hear(talk: Talk, text: str, unum: int = 2) -> None:
    talk.on_hear(hear_text("our", time=talk.wm.time, dir=30, unum=unum, message=text))
    talk.before_decide()


def test_says_a_seen_ball_its_nearest_opponent_and_itself():
    wm = _world()
    wm.ball.pos, wm.ball.vel, wm.ball.seen, wm.ball.vel_seen = 6 + 2j, 0.5 - 0.2j, 100, 100
    wm.opps[1].pos, wm.opps[1].seen = 2.5 + 2j, 100    # 1.5 m away
    wm.opps[2].pos, wm.opps[2].seen = 1 + 4j, 100      # 2 m away
    units = _said(Talk(wm, 2))
    assert [u.kind for u in units] == ["ball", "opp_pos"]  # 6 + 4: no room for our_pos
    x, y, dx, dy, cycles = units[0].values
    assert abs(x - 6) < 1.5 and abs(y - 2) < 1 and abs(dx - 0.5) < 0.08 and cycles == 1
    assert units[1].unum == 1
    wm.opps[1].seen = wm.opps[2].seen = 99              # not seen this cycle: not said
    assert [u.kind for u in _said(Talk(wm, 2))] == ["ball", "our_pos"]


def test_says_the_ball_after_its_pass_and_nothing_unseen():
    wm = _world()
    wm.ball.pos, wm.ball.seen, wm.ball.vel_seen = 1.5 + 2j, 100, 100
    act = Actions()
    act.do_kick(100, 0, 0.027, 0.0)                     # 2.7 along x
    ball = _said(Talk(wm, 2), act)[0]
    assert ball.values[4] == 0 and abs(ball.values[0] - 1.5 - 2.7) < 1.5
    assert abs(ball.values[2] - 2.7 * 0.94) < 0.08 or ball.values[2] > 2.6  # clipped at 2.7
    wm.ball.seen = wm.ball.vel_seen = 90                # the ball in range but not seen now:
    wm.ball.pos = 9 + 9j                                # and far: no ball unit
    wm.localized = NEVER
    talk = Talk(wm, 2)
    act = Actions()
    talk.after_decide(act)
    assert act.say is None and talk.last_say == 100     # nothing to say, the turn is used


def test_says_every_hear_decay_cycles_after_cycle_0():
    wm = _world(time=0)
    talk = Talk(wm, 2)
    act = Actions()
    talk.after_decide(act)
    assert act.say is None and talk.last_say == -5
    wm.time = 1
    assert _said(talk)[0].kind == "our_pos"
    wm.p.hear_decay = 2
    wm.time = 2
    act = Actions()
    talk.after_decide(act)
    assert act.say is None


def test_a_stale_ball_is_replaced_by_a_heard_one_a_fresh_one_is_not():
    text = encode([Unit("ball", 0, (5.0, -3.0, 1.0, 0.0, 1))])
    wm = _world()
    wm.ball.pos, wm.ball.seen, wm.ball.vel_seen = -8 + 0j, 90, 90   # 10 cycles old, far
    talk = Talk(wm, 2)
    _hear(talk, text)
    assert wm.ball.seen == 100 - heard_age(1, 0.01) == 98
    assert abs(wm.ball.pos - (5 + 1 - 3j)) < 1.5           # rolled on one cycle
    assert talk.heard == 1 and talk.taken == 1
    wm = _world()
    wm.ball.pos, wm.ball.vel, wm.ball.seen, wm.ball.vel_seen = -8 + 0j, 1.0, 99, 99
    talk = Talk(wm, 2)
    _hear(talk, text)
    assert wm.ball.seen == 99 and wm.ball.pos == -8         # seen a cycle ago: kept
    wm.ball.seen = wm.ball.vel_seen = NEVER                 # unknown since the reset: taken
    _hear(talk, text)
    assert wm.ball.seen == 98


def test_heard_opponents_and_the_right_sides_mirror():
    wm = _world(side="r")
    talk = Talk(wm, 2)
    _hear(talk, encode([Unit("opp_pos", 2, (4.0, 3.0, 1)), Unit("our_pos", 0, (7.0, 7.0))]))
    o = wm.opps[2]
    assert o.seen == 98 and abs(o.pos - (-4 - 3j)) < 1.5   # the right side's frame is mirrored
    assert all(m.seen == NEVER for m in wm.mates.values())  # our_pos is not used
    talk.on_hear(hear_text("opp", time=100, dir=0, message="7"))       # opponents: not read
    talk.on_hear(hear_text("our", time=100, dir=0, unum=2, message="2x"))  # not a say: dropped
    talk.before_decide()
    assert talk.heard == 1


def test_keepers_and_takers_hear_each_other_in_a_game(tmp_path):
    run = tmp_path / "run"
    code, out = run_in_group(
        [sys.executable, "-m", "launch", "--say", "on", "--episodes", "3", "--keeper-policy",
         "handcoded", "--seed", "5", "--port", str(free_base_port()), "--run-dir", str(run),
         "--quiet", "--think-timeout", "10"], timeout=120)
    assert code == 0, out
    assert 'say = "on"' in (run / "config.toml").read_text()
    for name in ("keeper-1", "keeper-2", "keeper-3", "taker-1", "taker-2"):
        line = (run / f"{name}.log").read_text().strip().splitlines()[-1]
        m = re.search(r"(\d+) cycles.* (\d+) team-mates' says heard, (\d+) items taken", line)
        assert m, line
        cycles, heard, taken = map(int, m.groups())
        assert heard > cycles / 2 and taken > 0, line


def test_a_say_heard_in_the_reset_cycle_is_about_the_last_episode_and_dropped():
    wm = _world()
    talk = Talk(wm, 2)
    wm.on_trainer('"training Keepaway 1"')            # the reset, heard at cycle 100
    assert wm.ball.seen == NEVER
    text = encode([Unit("ball", 0, (5.0, -3.0, 1.0, 0.0, 1))])
    _hear(talk, text)                                 # said at 99: before the reset
    assert wm.ball.seen == NEVER and talk.heard == 0
    wm.time = 101
    _hear(talk, text)                                 # said at 100, after it: taken
    assert wm.ball.seen == 99 and talk.heard == 1
