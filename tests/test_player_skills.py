"""Skills on scripted situations.

* PassBall: the kicks PassBall issues, applied with rcssserver's kick rules (written out here from
  rcssserver's ``src/player.cpp``, noise off), send the ball past the receiver within kickable range
  at about the pass end speed, from several ball spots and for receivers in several directions.
* HoldBall: one keeper holding against one charging taker on our server, episodes run by the
  coach; the taker needs about 15 cycles to reach the ball, and episodes must last >= 30
  cycles on average (measured about 39 with the 6.1 HoldBall and with the ring, protocol 15),
  i.e. the keeper keeps the ball for 15+ cycles after the taker arrives.
* HoldBall 6.1 geometry: the ball's spot 45 degrees off the taker-to-me line, on the side away
  from the taker's body direction; straight ahead with no taker near; the turn to the goal.
* Hand-coded-T's "don't interfere" rule (rule 4 of ``KeepawayPlayer::taker``, keepaway 0.6
  ``player/KeepawayPlayer.cc``).
* The benchmark policies' choices on hand-made state vectors.
"""

from __future__ import annotations

import math
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from player.actions import Actions
from player.confidence import RULES
from player.geometry import polar
from player.params import Params
from player.policies.factory import make_keeper_policy
from player.policies.handcoded import HandCodedPolicy
from player.skills import Skills
from player.taker_agent import TakerAgent
from player.worldmodel import WorldModel

ROOT = Path(__file__).resolve().parents[1]


def _world(ball_rel: complex, body: float = 0.0) -> WorldModel:
    wm = WorldModel(Params(), "keepers", 3, 2, RULES["paper"])
    wm.unum = 1
    wm.time = 100
    wm.pos, wm.vel, wm.body, wm.neck = 0j, 0j, body, 0.0
    wm.ball.pos, wm.ball.vel, wm.ball.seen = ball_rel, 0j, 100
    return wm


def _apply_kick(wm: WorldModel, act: Actions) -> None:
    """rcssserver's kick (``Player::kick``) and ball step (``MPObject::_inc``), noise off."""
    p = wm.p
    power, direction = act.kick
    rel = wm.ball.pos - wm.pos
    dir_diff = abs(math.remainder(math.degrees(math.atan2(rel.imag, rel.real)) - wm.body, 360.0))
    dist_ball = abs(rel) - p.player_size - p.ball_size
    eff = power * p.kick_power_rate * (1 - 0.25 * dir_diff / 180 - 0.25 * dist_ball / p.kickable_margin)
    acc = polar(eff, wm.body + direction)
    if abs(acc) > p.ball_accel_max:
        acc *= p.ball_accel_max / abs(acc)
    v = wm.ball.vel + acc
    if abs(v) > p.ball_speed_max:
        v *= p.ball_speed_max / abs(v)
    wm.ball.pos += v
    wm.ball.vel = v * p.ball_decay


@pytest.mark.parametrize("ball_rel", [0.6 + 0j, 0.5 + 0.5j, -0.3 + 0.7j])
@pytest.mark.parametrize("target", [5 + 0j, 10 + 6j, -8 + 4j, 3 - 14j])
def test_pass_reaches_receiver(ball_rel, target):
    wm = _world(ball_rel)
    sk = Skills(wm)
    for _ in range(4):  # the pass may first reposition the ball (a multi-kick pass)
        act = Actions()
        sent = sk.kick_to(act, target)
        assert act.kick is not None
        _apply_kick(wm, act)
        if sent:
            break
    else:
        pytest.fail("the pass never left")
    best, speed_there = 1e9, None
    pos, vel = wm.ball.pos, wm.ball.vel
    for _ in range(60):
        d = abs(pos - target)
        if d < best:
            best, speed_there = d, abs(vel)
        pos += vel
        vel *= wm.p.ball_decay
    assert best < wm.p.kickable_area
    assert 0.6 < speed_there / wm.p.ball_decay < 2.0  # about the 1.2 m/cycle end speed


def _taker(wm: WorldModel, pos: complex, body: float) -> None:
    t = wm.opps[1]
    t.pos, t.vel, t.seen, t.body, t.body_seen = pos, 0j, 100, body, 100


@pytest.mark.parametrize("body", [0.0, 30.0, -100.0])
@pytest.mark.parametrize("taker_body, off_line", [(200.0, -45.0), (160.0, 45.0)])
def test_hold_ball_code_puts_the_ball_45_degrees_off_the_line_from_the_taker(body, taker_body, off_line):
    """6.1: ball at 0.875 m from me, 45 degrees off the taker->me line, away from its body's turn."""
    wm = _world(polar(0.8, body), body)
    _taker(wm, 3.0 + 0j, taker_body)   # me -> away from the taker = 180 degrees
    sk = Skills(wm)
    assert sk.hold_angle() == pytest.approx(math.remainder(180.0 + off_line - body, 360.0))
    act = Actions()
    sk.hold_ball(act)
    assert act.kick is not None
    _apply_kick(wm, act)
    p = wm.p
    spot = polar(p.player_size + p.ball_size + 0.7 * p.kickable_margin, 180.0 + off_line)
    assert abs(wm.ball.pos - spot) < 0.02


def test_hold_ball_code60_moves_the_ball_at_most_60_degrees_round_the_body():
    wm = _world(polar(0.8, 0.0))
    _taker(wm, 3.0 + 0j, 200.0)        # 6.1 wants the ball at 135 degrees
    sk = Skills(wm)
    sk.hold_mode = "code60"
    act = Actions()
    sk.hold_ball(act)
    _apply_kick(wm, act)
    assert abs(wm.ball.pos - polar(0.875, 60.0)) < 0.02


def test_hold_ball_code_far_taker_means_straight_ahead():
    wm = _world(0.3 + 0.6j, 90.0)
    _taker(wm, 0.3 + 6.0j, -90.0)      # 5.4 m from the ball: not a threat
    sk = Skills(wm)
    assert sk.hold_angle() == 0.0
    act = Actions()
    sk.hold_ball(act)
    _apply_kick(wm, act)
    assert abs(wm.ball.pos - polar(0.875, 90.0)) < 0.02


def test_hold_ball_code_turns_to_the_goal_when_the_ball_is_at_its_spot():
    # The spot test reads the relative angle (0 here) as global: a ball at (0.7, 0) is "there".
    wm = _world(0.72 + 0.05j, 90.0)
    act = Actions()
    Skills(wm).hold_ball(act)
    assert act.kick is None and act.turn < 0.0      # towards (52.5, 0), to my right
    wm = _world(0.0 + 0.875j, 90.0)                 # in front of the body: not "there"
    act = Actions()
    Skills(wm).hold_ball(act)
    assert act.kick is not None


def test_hold_ball_ring_keeps_the_ball_still_without_opponents():
    wm = _world(0.8 + 0.1j)
    act = Actions()
    sk = Skills(wm)
    sk.hold_mode = "ring"
    sk.hold_ball(act)
    assert act.kick is None  # a settled ball with nobody near is left alone


def test_hold_ball_moves_the_ball_away_from_a_close_taker():
    for mode in ("code", "ring"):
        wm = _world(0.8 + 0j)
        t = wm.opps[1]
        t.pos, t.vel, t.seen = 2.0 + 0j, -0.5 + 0j, 100
        act = Actions()
        sk = Skills(wm)
        sk.hold_mode = mode
        sk.hold_ball(act)
        assert act.kick is not None
        _apply_kick(wm, act)
        assert abs(wm.ball.pos - wm.pos) < wm.p.kickable_area
        assert abs(wm.ball.pos - (t.pos + t.vel)) > abs(0.8 - (t.pos + t.vel)) + 0.3


@pytest.mark.parametrize("keeper_at, interferes", [(0.3 - 0.3j, True), (0.5 - 3.0j, False)])
def test_taker_leaves_the_ball_to_a_fellow_taker_only_if_it_is_nearest_of_all(keeper_at, interferes):
    """Rule 4 of ``KeepawayPlayer::taker``: turn to the ball (don't interfere) only when the player
    of either team nearest the ball is another taker within kickable range; else intercept."""
    wm = WorldModel(Params(), "takers", 2, 3, RULES["paper"])
    wm.unum, wm.time, wm.side = 1, 100, "r"
    wm.pos, wm.vel, wm.body, wm.neck = 0j, 0j, 90.0, 0.0
    wm.ball.pos, wm.ball.vel, wm.ball.seen = 2.0j, 0j, 100      # 2 m straight ahead
    mate = wm.mates[2]
    mate.pos, mate.vel, mate.seen = 2.6j, 0j, 100               # 0.6 m from the ball
    k = wm.opps[1]
    k.pos, k.vel, k.seen = 2.0j + keeper_at, 0j, 100            # 0.42 m / 3 m from the ball
    act = TakerAgent(wm, "handcoded").decide()
    assert (act.dash is not None) == interferes and (act.turn != 0.0) != interferes


def _spawn(args: list[str], log: Path) -> subprocess.Popen:
    return subprocess.Popen([sys.executable, *args], cwd=ROOT, stdout=log.open("w"),
                            stderr=subprocess.STDOUT, start_new_session=True,
                            env=dict(os.environ, PYTHONPATH=str(ROOT)))


@pytest.mark.timeout(90)
def test_hold_ball_against_one_charging_taker(start_server, tmp_path):
    server = start_server("server::synch_mode=true", "server::coach=true")
    kwy = tmp_path / "k.kwy"
    procs = []
    try:
        common = ["--port", str(server.port), "--keepers", "1", "--takers", "1"]
        procs.append(_spawn(["-m", "player.keeper", *common, "--policy", "hold"], tmp_path / "k.log"))
        deadline = time.monotonic() + 20
        while "connected as l" not in (tmp_path / "k.log").read_text():
            assert time.monotonic() < deadline
            time.sleep(0.1)
        procs.append(_spawn(["-m", "player.taker", *common, "--policy", "all-to-ball"], tmp_path / "t.log"))
        procs.append(_spawn(["-m", "coach", "--port", str(server.coach_port), "--keepers", "1",
                             "--takers", "1", "--log", str(kwy), "--seed", "3"], tmp_path / "c.log"))
        durations: list[int] = []
        deadline = time.monotonic() + 60
        while len(durations) < 40 and time.monotonic() < deadline:
            time.sleep(0.5)
            if kwy.exists():
                durations = [int(ln.split("\t")[3]) for ln in kwy.read_text().splitlines() if ln[:1].isdigit()]
        assert len(durations) >= 40
        assert sum(durations) / len(durations) >= 30
    finally:
        for p in procs:
            if p.poll() is None:
                os.killpg(p.pid, signal.SIGTERM)
        for p in procs:
            try:
                p.wait(timeout=5)
            except subprocess.TimeoutExpired:
                os.killpg(p.pid, signal.SIGKILL)
                p.wait()


def _state(k1t1: float, min_dist: tuple, min_ang: tuple) -> np.ndarray:
    s = np.zeros(13)
    s[3] = k1t1
    s[9:11] = min_dist
    s[11:13] = min_ang
    return s


def test_handcoded_policy_figure_13():
    tuned = HandCodedPolicy(3, 2)
    assert tuned.choose(_state(4.5, (10, 10), (90, 90))) == 0          # no taker within 4 m
    assert tuned.choose(_state(3.0, (12, 5), (45, 30))) == 1           # 45 + 48 = 93 > 90
    assert tuned.choose(_state(3.0, (12, 14), (40, 35))) == 2          # 88 vs 35 + 56 = 91
    assert tuned.choose(_state(3.0, (5, 5), (20, 20))) == 0            # nobody open enough
    untuned = HandCodedPolicy(3, 2, 3.0, 50.0)
    assert untuned.choose(_state(3.0, (5, 5), (20, 20))) == 0          # 35 < 50
    assert untuned.choose(_state(3.0, (10, 5), (25, 20))) == 1         # 55 > 50
    code = HandCodedPolicy(3, 2, threshold=5.0)
    assert code.choose(_state(4.5, (15, 15), (90, 90))) == 1           # the code's 5 m rule


def test_policy_factory_loads_user_class_and_builtins():
    class Args:
        keepers, takers, seed = 3, 2, 7
        hand_alpha = hand_beta = None
        hand_threshold = 4.0
    pol = make_keeper_policy("player.policies.simple:HoldPolicy", Args())
    assert pol.start_episode(np.zeros(13), 3) == 0
    rnd = make_keeper_policy("random", Args())
    assert {rnd.step(1.0, np.zeros(13), 3) for _ in range(200)} == {0, 1, 2}
    with pytest.raises(SystemExit):
        make_keeper_policy("nosuch.module:Nope", Args())
