"""Monitor show messages and commands on a constructed world, against rcssserver 19 captures."""

import math
from pathlib import Path

import pytest

from protocol.params import PlayerParam, ServerParam, generate_player_types
from protocol.monitor import is_dispinit
from server.monitor import Monitor, accept_monitor
from server.world import STATE_GOALIE, STATE_STAND, World
from tests.shared import CONFORMANCE

CONF = CONFORMANCE


def capture_world(**sp_over) -> World:
    """The scene of monitor_v4/v5.txt at cycle 0: Keepers 1 at (-10, 0), Takers 1 goalie at (20, -10)."""
    sp = ServerParam()
    for k, v in sp_over.items():
        sp.set(k, v)
    pp = PlayerParam()
    w = World(sp, pp, generate_player_types(sp, pp, seed=1), seed=1)
    w.team_l, w.team_r = "Keepers", "Takers"
    for side, team, x, y, goalie in (("l", "Keepers", -10.0, 0.0, False), ("r", "Takers", 20.0, -10.0, True)):
        p = w.player(side, 1)
        p.team, p.version, p.enabled, p.goalie = team, 15.0, True, goalie
        p.x, p.y = x, y
        p.state = STATE_STAND | (STATE_GOALIE if goalie else 0)
        p.move_count = 1
    w.refresh_on_pitch()
    return w


def keepaway_teams(w: World, keepers: int, takers: int) -> None:
    """Replace the players by ``keepers`` (left, team keepers) and ``takers`` (right, takers)."""
    w.team_l, w.team_r = "keepers", "takers"
    for side, n, team in (("l", keepers, "keepers"), ("r", takers, "takers")):
        for u in range(1, 12):
            p = w.player(side, u)
            p.enabled = u <= n
            p.version = 12.0 if u <= n else 0.0
            p.team = team if u <= n else ""
            p.goalie = False
            p.x, p.y = p.parking_spot()
    w.refresh_on_pitch()


def first_show(name: str) -> bytes:
    for line in (CONF / name).read_text().splitlines():
        parts = line.split(" ", 3)
        if len(parts) == 4 and parts[1] == "<" and parts[3].startswith("(show 0 "):
            return parts[3].encode() + b"\0"
    raise AssertionError("no show 0")


@pytest.mark.parametrize("version,name", [(4, "monitor_v4.txt"), (5, "monitor_v5.txt")])
def test_show_byte_identical_to_capture(version, name):
    w = capture_world()
    mon, replies = accept_monitor(w, b"(dispinit version %d)\0" % version, 0)
    assert mon is not None
    assert replies[0].startswith(b"(server_param (audio_cut_dist 50)") and b"(max_monitors -1)" in replies[0]
    assert len(replies) == 2 + 18
    assert mon.show(w) == first_show(name)


def test_unconnected_slots_have_full_body():
    """rcssserver's Player constructor: stamina_max, effort 1, recovery 1, stamina_capacity."""
    show = Monitor(5).show(capture_world())
    assert b"((l 2) 0 0 -6 -37 0 0 0 0 (v h 90) (fp 0 0) (s 8000 1 1 130600)" in show
    assert b"(s 0 0 0 0)" not in show


def test_show_follows_time_and_pointing_quantisation():
    w = capture_world()
    mon = Monitor(5)
    first = mon.show(w)
    w.ball.x, w.ball.y, w.ball.vx = 1.23456789, -0.00001, 0.5
    assert mon.show(w) == first  # cached within a cycle
    w.time = 1
    s = mon.show(w)
    assert s.startswith(b"(show 1 (pm 1) (tm Keepers Takers 0 0) ((b) 1.2346 -0 0.5 0) ((l 1) 0 0x1 -10 0")


def test_dispinit_errors():
    w = capture_world()
    assert is_dispinit(b"(dispinit version 4)\0") and not is_dispinit(b"(init Keepers)\0")
    assert accept_monitor(w, b"(dispinit version 99)\0", 0) == (None, [b"(error illegal_client_version)\0"])
    w.sp.set("max_monitors", 1)
    assert accept_monitor(w, b"(dispinit version 4)\0", 1) == (None, [b"(error no_more_monitor)\0"])


@pytest.mark.parametrize("cmd", [b"(dispfoo)", b"(dispdiscard)", b"(dispplayer)", b"(dispstart extra)",
                                 b"(dispkick 1 1)", b"\xff\xff", b"(" * 9000])
def test_monitor_bad_input(cmd):
    w = capture_world()
    assert Monitor(4).handle(w, cmd + b"\0") == [b'(msg 0 1 "(error illegal_command_form)")\0']


def test_monitor_commands():
    w = capture_world()
    mon = Monitor(4)
    assert mon.handle(w, b"(dispstart)\0") == []
    assert w.play_mode == "kick_off_l" and w.referee_out[-1] == "kick_off_l"
    assert mon.handle(w, b"(dispfoul 1 1 1)\0") == []
    assert w.play_mode == "free_kick_l" and (w.ball.x, w.ball.y) == (0.0625, 0.0625)
    assert mon.handle(w, b"(dispfoul 160 -160 0)\0") == []
    assert w.play_mode == "play_on" and (w.ball.x, w.ball.y) == (10, -10)
    assert mon.handle(w, b"(dispplayer 1 1 160 320 45)\0") == []
    p = w.player("l", 1)
    assert (p.x, p.y, p.angle_body) == (10, 20, math.radians(45))
    assert mon.handle(w, b"(dispbye)\0") == [] and mon.closed


def test_monitor_dispstart_in_keepaway_goes_to_play_on():
    w = capture_world(keepaway=True)
    Monitor(5).handle(w, b"(dispstart)\0")
    assert w.play_mode == "play_on"
