"""The rules profiles (server.rules, coach.rules.KEEPAWAY_RULES): rcssserver 19 and 2005
(rcssserver 9.4.5), with the literal values of each, and a short run of the whole stack under
``--rules 2005``."""

from __future__ import annotations

import math
import random
import subprocess
import sys
import tomllib
from pathlib import Path

import pytest

from coach.rules import (KEEPAWAY_RULES, PROFILES, RULES_19, RULES_2005, EpisodeJudge,
                         KwyWriter, Region)
from coach.runner import KeepawayCoach
from launch.kwy import read_kwy
from launch.ports import free_base_port
from protocol.params import PlayerParam, ServerParam, apply_overrides, generate_player_types
from server import actions, physics
from server.keepaway import KeepawayReferee
from server.rules import PROFILES as SERVER_PROFILES
from server.rules import server_rules
from server.trainer import set_play_mode
from server.world import World
from tests.test_monitor_show import keepaway_teams

ROOT = Path(__file__).resolve().parent.parent
R = Region(20.0, 20.0)


def world_of(profile: str, **over) -> World:
    """A keepaway world (3 keepers, 2 takers) with a profile's parameters and rules."""
    rules = SERVER_PROFILES[profile]
    sp, pp = apply_overrides(rules.overrides() + [f"server::{k}={v}" for k, v in over.items()])
    w = World(sp, pp, generate_player_types(sp, pp, seed=1), seed=1, rules=rules)
    keepaway_teams(w, 3, 2)
    return w


def test_profiles_have_the_same_names_everywhere():
    assert PROFILES == ("rcssserver19", "2005") == tuple(SERVER_PROFILES)
    assert all(SERVER_PROFILES[n].keepaway is KEEPAWAY_RULES[n] for n in PROFILES)


def test_each_part_of_2005_alone():
    """``2005:PART`` selects one difference; all parts together are the 2005 profile."""
    ref = server_rules("2005:referee")
    assert (ref.keepaway.turnover_time, ref.params, ref.square_noise) == (5, {}, False)
    # with rcssserver 19's stamina capacity the reset still recovers (it refills the capacity)
    assert ref.keepaway.possession == "kickable_margin" and ref.keepaway.recover_at_reset
    assert not server_rules("2005:defaults").keepaway.recover_at_reset
    assert server_rules("2005:defaults").keepaway.turnover_time == 4
    noise = server_rules("2005:noise")
    assert (noise.keepaway.turnover_time, noise.params, noise.square_noise) == (4, {}, True)
    assert server_rules("2005:dash").params == {"server::min_dash_power": "-100"}
    assert server_rules("2005:ballstuck").params == {"server::ball_stuck_area": "0"}
    assert server_rules("2005:defaults").params["server::ball_speed_max"] == "2.7"
    every = server_rules("2005:referee,dash,defaults,ballstuck,noise")
    whole = SERVER_PROFILES["2005"]
    assert (every.keepaway, every.params, every.square_noise) == \
        (whole.keepaway, whole.params, whole.square_noise)
    for bad in ("2006", "2005:", "2005:referee,wind", "rcssserver19:dash"):
        with pytest.raises(ValueError):
            server_rules(bad)


@pytest.mark.parametrize("profile, turnover, radius", [("rcssserver19", 4, 1.085),
                                                      ("2005", 5, 0.7)])
def test_keepaway_referee_literals(profile, turnover, radius):
    rules = KEEPAWAY_RULES[profile]
    assert rules.turnover_time == turnover
    assert rules.possession_radius(ServerParam()) == pytest.approx(radius, abs=1e-12)
    assert rules.recover_at_reset is (profile == "rcssserver19")


@pytest.mark.parametrize("rules", [RULES_19, RULES_2005])
def test_judge_counts_within_the_profiles_radius(rules):
    j = EpisodeJudge.of(R, rules, ServerParam())
    inside = rules.possession_radius(ServerParam()) - 1e-6
    j.judge((0.0, 0.0), [], [(0.75, 0.0)])  # inside 19's 1.085 m, outside 9.4.5's 0.7 m
    assert j.take_count == (1 if rules is RULES_19 else 0)
    j.reset()
    for _ in range(rules.turnover_time):
        assert j.judge((0.0, 0.0), [], [(inside, 0.0)]) is None
    assert j.judge((0.0, 0.0), [], [(inside, 0.0)]) == "t"


def test_2005_parameters_are_rcssserver_945s():
    sp, pp = apply_overrides(SERVER_PROFILES["2005"].overrides())
    assert (pp.player_types, pp.pt_max, pp.kick_rand_delta_factor) == (7, 3, 0.5)
    assert len(generate_player_types(sp, pp, seed=1)) == 7
    assert (sp.min_dash_power, sp.ball_speed_max, sp.player_speed_max, sp.kick_rand) == \
        (-100.0, 2.7, 1.2, 0.0)
    assert (sp.stamina_max, sp.extra_stamina, sp.stamina_capacity, sp.ball_stuck_area) == \
        (4000.0, 0.0, -1.0, 0.0)
    assert (sp.drop_ball_time, sp.catchable_area_l) == (200, 2.0)
    assert SERVER_PROFILES["rcssserver19"].overrides() == []
    # the command line still wins over the profile
    sp, _pp = apply_overrides(SERVER_PROFILES["2005"].overrides() + ["server::kick_rand=0.1"])
    assert sp.kick_rand == 0.1


@pytest.mark.parametrize("profile, x", [("rcssserver19", 0.0), ("2005", -0.6)])
def test_negative_dash(profile, x):
    """(dash -100): nothing on rcssserver 19 (min_dash_power 0), full speed backwards on
    9.4.5 (power clamped to [-100, 100], accel 100 * dash_power_rate)."""
    w = world_of(profile, player_rand=0)
    w.play_mode = "play_on"
    p = w.player("l", 1)
    p.x, p.y, p.angle_body, p.vx, p.vy = 10.0, 10.0, 0.0, 0.0, 0.0  # far from the others and the ball
    actions.dash(w, p, -100.0)
    physics.step(w)
    assert p.x == pytest.approx(10.0 + x, abs=1e-9) and p.y == pytest.approx(10.0, abs=1e-12)


@pytest.mark.parametrize("profile", PROFILES)
def test_movement_noise_shape(profile):
    """Noise of a ball moving at 1 m/cycle with ball_rand 0.5: rcssserver 19 draws it in a
    disc of radius 0.5, 9.4.5 in the square [-0.5, 0.5]² (corners beyond the disc)."""
    w = world_of(profile, ball_rand=0.5)
    b = w.ball
    noise = []
    for _ in range(2000):
        b.x, b.y, b.vx, b.vy, b.ax, b.ay = 0.0, 0.0, 1.0, 0.0, 0.0, 0.0
        physics._inc(w, b)
        noise.append((b.x - 1.0, b.y))
    longest = max(math.hypot(dx, dy) for dx, dy in noise)
    widest = max(max(abs(dx), abs(dy)) for dx, dy in noise)
    if profile == "2005":
        assert widest <= 0.5 + 1e-12 and longest > 0.6
    else:
        assert longest <= 0.5 + 1e-12


@pytest.mark.parametrize("profile", PROFILES)
def test_kick_noise_shape(profile):
    """kick_rand 0.5, power 100: 9.4.5 adds drand(-0.5, 0.5) on each axis; rcssserver 19
    a disc whose radius grows with the ball's place and speed (at most 2 * 0.5 here)."""
    w = world_of(profile, kick_rand=0.5)
    w.play_mode = "play_on"
    p = w.player("l", 1)
    p.kick_rand = 0.5
    b = w.ball
    extra = []
    for _ in range(500):
        p.x, p.y, p.angle_body, p.main_action = 0.0, 0.0, 0.0, False
        b.x, b.y, b.vx, b.vy, b.ax, b.ay = 0.5, 0.0, 0.0, 0.0, 0.0, 0.0
        actions.kick(w, p, 100.0, 0.0)
        dist = 0.5 - w.sp.player_size - w.sp.ball_size
        clean = 100.0 * w.sp.kick_power_rate * (1.0 - 0.25 * dist / w.sp.kickable_margin)
        extra.append((b.ax - clean, b.ay))
    widest = max(max(abs(dx), abs(dy)) for dx, dy in extra)
    longest = max(math.hypot(dx, dy) for dx, dy in extra)
    if profile == "2005":
        assert widest <= 0.5 + 1e-12 and longest > 0.6
    else:
        assert longest <= 0.5 * (0.5 + 0.25 * dist / w.sp.kickable_margin + 0.5) + 1e-12


@pytest.mark.parametrize("profile", PROFILES)
def test_builtin_referee_follows_the_profile(tmp_path, profile):
    w = world_of(profile, keepaway=True, keepaway_log_dir=str(tmp_path),
                 keepaway_log_fixed=True, keepaway_log_fixed_name="k")
    ref = KeepawayReferee(w)
    w.referees.append(ref)
    set_play_mode(w, "play_on")
    taker = w.player("r", 1)
    rules = KEEPAWAY_RULES[profile]
    for p in w.enabled_players():
        p.stamina = 100.0
    for _ in range(rules.turnover_time + 1):
        w.time += 1
        taker.x, taker.y = w.ball.x + 0.75, w.ball.y  # within 1.085 m, not within 0.7 m
        ref.analyse(w)
    assert ref.episode == (2 if profile == "rcssserver19" else 1)
    if profile == "rcssserver19":
        assert all(p.stamina == w.sp.stamina_max for p in w.enabled_players())
    else:
        assert ref.judge.take_count == 0
        for _ in range(rules.turnover_time + 1):
            w.time += 1
            taker.x, taker.y = w.ball.x + 0.65, w.ball.y
            ref.analyse(w)
        assert ref.episode == 2
        assert all(p.stamina == 100.0 for p in w.enabled_players())  # no recovery at reset
    ref.close(w)


@pytest.mark.parametrize("rules", [RULES_19, RULES_2005])
def test_coach_recovers_only_under_19(tmp_path, rules):
    coach = KeepawayCoach(R, KwyWriter(tmp_path / "c.kwy"), random.Random(1), 5, ServerParam(),
                          rules=rules)
    coach.sides = {"K": "l", "T": "r"}
    coach.keepers = 3
    cmds = coach._reset([(u, 0.0, 0.0, 0.0) for u in (1, 2, 3)],
                        [(u, 0.0, 0.0, 0.0) for u in (1, 2)], announce=True)
    assert ("(recover)" in cmds) is (rules is RULES_19)
    assert coach.judge.turnover_time == rules.turnover_time


@pytest.mark.timeout(120)
def test_launch_with_rules_2005(tmp_path):
    """The whole stack under --rules 2005: the server plays with 9.4.5's parameters (its game
    log's server_param), the coach referees with 9.4.5's rule, the run records the profile."""
    run = tmp_path / "run"
    cmd = [sys.executable, "-m", "launch", "--rules", "2005", "--keeper-policy", "hold",
           "--no-learn", "--episodes", "8", "--game-log", "--quiet", "--seed", "5",
           "--port", str(free_base_port()), "--run-dir", str(run)]
    p = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True, timeout=110)
    assert p.returncode == 0, p.stderr[-3000:]
    cfg = tomllib.loads((run / "config.toml").read_text())
    assert cfg["run"]["rules"] == "2005"
    for proc in ("server", "coach"):
        argv = cfg["commands"][proc]
        assert argv[argv.index("--rules") + 1] == "2005"
    log = read_kwy(run / "keepaway.kwy")
    assert log.episodes >= 8
    head = (run / "game.rcg").read_bytes()[:200_000]
    for item in (b"(min_dash_power -100)", b"(ball_speed_max 2.7)", b"(player_speed_max 1.2)",
                 b"(kick_rand 0)", b"(stamina_max 4000)", b"(ball_stuck_area 0)"):
        assert item in head, item
