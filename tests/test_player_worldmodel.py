"""World-model accuracy on the real rcssserver's see messages (conformance/see_scene_v15.txt).

The capture's header gives the true placement; every see after the placement is fed to each
player's world model, and its estimates are compared with the truth after every see.
Stated bounds (quantisation noise of rcssserver 19, normal/high view):
self position <= 0.2 m, head direction <= 0.5 deg, ball <= 4 % of its distance + 0.1 m,
identified players <= 4 % of their distance + 0.2 m.
"""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from player.confidence import RULES
from player.geometry import norm_angle
from player.params import Params
from player.sense import parse_see, parse_sense_body
from player.worldmodel import WorldModel
from tests.shared import CONFORMANCE

SCENE = CONFORMANCE / "see_scene_v15.txt"

_PLACE = re.compile(r"#\s+(\w+)\s+team (\w+)\s+unum (\d+)\s+version \d+\s+x (\S+)\s+y (\S+)\s+body (\S+)\s+neck (\S+)")
_MSG = re.compile(r"[\d.]+ < \d+ (\w+): (.*)")


def _scene():
    text = SCENE.read_text().split("\n")
    truth = {}
    ball = None
    for line in text:
        m = _PLACE.match(line)
        if m:
            c, team, unum, x, y, body, neck = m.groups()
            truth[c] = (team, int(unum), complex(float(x), float(y)), float(body), float(neck))
        m = re.match(r"#\s+ball x (\S+) y (\S+)", line)
        if m:
            ball = complex(float(m.group(1)), float(m.group(2)))
    return text, truth, ball


def _run(client: str):
    text, truth, ball = _scene()
    team, unum, pos, body, neck = truth[client]
    n_mates = sum(1 for t in truth.values() if t[0] == team)
    wm = WorldModel(Params(), team, n_mates, len(truth) - n_mates, RULES["paper"])
    wm.unum = unum
    placed = False
    samples = []
    for line in text:
        if "(ok look)" in line or ("T: (look)" in line and line.startswith(tuple("0123456789"))):
            placed = True
        m = _MSG.match(line)
        if not m or m.group(1) != client:
            continue
        msg = m.group(2)
        if msg.startswith("(sense_body"):
            wm.on_sense_body(parse_sense_body(msg))
        elif msg.startswith("(see"):
            see = parse_see(msg)
            wm.on_see(see)
            if placed and see.flags:
                samples.append((see, abs(wm.pos - pos), abs(norm_angle(wm.body + wm.neck - body - neck)),
                                wm.ball.pos, {u: (o.pos, o.seen) for u, o in wm.mates.items()},
                                {u: (o.pos, o.seen) for u, o in wm.opps.items()}))
    return truth, ball, team, samples


@pytest.mark.parametrize("client", ["K1", "K2", "K3", "K4", "T1", "T2", "T3"])
def test_self_localisation(client):
    _, _, _, samples = _run(client)
    assert len(samples) >= 10
    assert max(s[1] for s in samples) <= 0.2
    assert max(s[2] for s in samples) <= 0.5


@pytest.mark.parametrize("client", ["K1", "K4", "T1", "T2"])
def test_ball_and_players(client):
    truth, ball, team, samples = _run(client)
    by_team = {(t[0], t[1]): t[2] for t in truth.values()}
    checked = 0
    for see, _, _, ball_est, mates, opps in samples:
        me = truth[client][2]
        if see.ball is not None:
            d = abs(ball - me)
            assert abs(ball_est - ball) <= 0.04 * d + 0.1
            checked += 1
        for sp in see.players:
            if sp.team is None or not sp.unum:
                continue
            est = (mates if sp.team == team else opps)[sp.unum][0]
            true = by_team[(sp.team, sp.unum)]
            assert abs(est - true) <= 0.04 * abs(true - me) + 0.2
            checked += 1
    assert checked > 0


# ---------------------------------------------------------------------------- live, vs fullstate
import os  # noqa: E402
import signal  # noqa: E402
import subprocess  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402

from launch.kwy import read_kwy  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
_FS_BALL = re.compile(r"\(\(b\) (\S+) (\S+) (\S+) (\S+)\)")
_FS_PLAYER = re.compile(r"\(\(p (l|r) (\d+) [^)]*\) (\S+) (\S+)")


def _quantiles(xs: list[float]) -> tuple[float, float]:
    xs = sorted(xs)
    return xs[len(xs) // 2], xs[int(0.9 * len(xs))]


@pytest.mark.timeout(90)
def test_live_beliefs_against_fullstate(start_server, tmp_path):
    """Keeper 1's beliefs (--trace) against the server's fullstate of the same cycle (3v2 game).

    Bounds: self median <= 0.1 m, p90 <= 0.2 m; objects seen within the last cycle, error
    relative to (distance + 1 m): ball and teammates median <= 0.06, p90 <= 0.15; takers
    median <= 0.08, p90 <= 0.2.
    """
    server = start_server("server::synch_mode=true", "server::coach=true", "server::fullstate_l=true")
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    common = ["--port", str(server.port)]
    procs = []

    def spawn(*args: str) -> None:
        procs.append(subprocess.Popen([sys.executable, *args], cwd=ROOT, env=env, start_new_session=True,
                                      stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL))

    def wait_for(what: str, done, timeout: float) -> None:
        deadline = time.monotonic() + timeout
        while not done():
            assert server.alive() and all(p.poll() is None for p in procs), f"waiting for {what}"
            assert time.monotonic() < deadline, f"no {what} within {timeout} s"
            time.sleep(0.05)

    def connected(team: str) -> int:
        return sum(f"player ({team} " in x and "connected" in x for x in server.lines)

    try:
        spawn("-m", "player.keeper", *common, "--policy", "handcoded",
              "--trace", str(tmp_path / "k.trace"), "--record", str(tmp_path / "k.rec"))
        wait_for("keeper 1 on the server", lambda: connected("keepers") >= 1, 30)
        for _ in range(2):
            spawn("-m", "player.keeper", *common, "--policy", "handcoded")
        wait_for("3 keepers on the server", lambda: connected("keepers") >= 3, 30)
        for _ in range(2):
            spawn("-m", "player.taker", *common)
        spawn("-m", "coach", "--port", str(server.coach_port), "--log", str(tmp_path / "k.kwy"))
        # the samples below need some 400 cycles of play: wait until the episodes hold 800
        wait_for("800 cycles of episodes", lambda: read_kwy(tmp_path / "k.kwy").cycles >= 800, 60)
    finally:
        for p in procs:
            if p.poll() is None:
                os.killpg(p.pid, signal.SIGTERM)
        for p in procs:
            try:
                p.wait(timeout=5)
            except subprocess.TimeoutExpired:
                os.killpg(p.pid, signal.SIGKILL)
    truth = {}
    for line in (tmp_path / "k.rec").read_text().splitlines():
        if line.startswith("(fullstate"):
            b = _FS_BALL.search(line)
            pl = {(m.group(1), int(m.group(2))): complex(float(m.group(3)), float(m.group(4)))
                  for m in _FS_PLAYER.finditer(line)}
            truth[int(line.split()[1])] = (complex(float(b.group(1)), float(b.group(2))), pl)
    me_err, ball_err, mate_err, opp_err = [], [], [], []
    side = {"m": "l", "o": "r"}
    for line in (tmp_path / "k.trace").read_text().splitlines():
        t = int(line.split()[0])
        if t not in truth:
            continue
        ball, pl = truth[t]
        kv = dict(x.split("=", 1) for x in line.split()[1:] if "=" in x and not x.startswith("cmd"))
        me_true = pl.get(("l", 1))
        if me_true is None or abs(me_true.imag) > 36:
            continue
        est = lambda s: complex(*map(float, s.split(",")))  # noqa: E731
        me_err.append(abs(est(kv["me"]) - me_true))
        for key, val in kv.items():
            if not (key == "ball" or (key[0] in "mo" and key[1:].isdigit())):
                continue
            pos, age = val.split("/")
            if int(age) > 1:
                continue
            true = ball if key == "ball" else pl.get((side[key[0]], int(key[1:])))
            if true is None:
                continue
            rel = abs(est(pos) - true) / (abs(true - me_true) + 1.0)
            (ball_err if key == "ball" else mate_err if key[0] == "m" else opp_err).append(rel)
    assert len(me_err) > 300 and len(ball_err) > 100 and len(mate_err) > 100 and len(opp_err) > 100
    med, p90 = _quantiles(me_err)
    assert med <= 0.1 and p90 <= 0.2
    for errs, bound in ((ball_err, (0.06, 0.15)), (mate_err, (0.06, 0.15)), (opp_err, (0.08, 0.2))):
        med, p90 = _quantiles(errs)
        assert med <= bound[0] and p90 <= bound[1], (med, p90)


# ---------------------------------------------------------------------------- fast readers
from protocol.see import parse_see as _protocol_see  # noqa: E402
from protocol.sense_body import parse_sense_body as _protocol_sense_body  # noqa: E402
from player.landmarks import FLAGS  # noqa: E402


def _captured(prefix: str) -> list[str]:
    out = []
    for name in ("see_scene_v15.txt", "player_v15.txt", "physics_norand_v15.txt"):
        for line in (CONFORMANCE / name).read_text().splitlines():
            i = line.find(prefix)
            if i >= 0 and " < " in line[:i]:
                out.append(line[i:])
    return out


def test_fast_see_reader_agrees_with_the_protocol_parser():
    """Every captured see: the same flags, ball and players (values) as protocol.see reads."""
    sees = _captured("(see ")
    assert len(sees) > 300
    for msg in sees:
        mine = parse_see(msg)
        ref = _protocol_see(msg.encode(), exact=True)
        assert mine.time == ref.time
        flags = [(FLAGS[o.name], o.dist, o.dir) for o in ref.objects
                 if o.kind in "fg" and o.dist is not None]
        assert mine.flags == flags, msg
        balls = [o for o in ref.objects if o.kind in "bB" and o.dist is not None]
        if balls:
            b = balls[-1]
            assert mine.ball == (b.dist, b.dir, b.dist_chg, b.dir_chg, b.close), msg
        else:
            assert mine.ball is None
        players = [(o.team, o.unum, o.dist, o.dir, o.dist_chg, o.dir_chg,
                    o.body if o.unum else None, o.close)
                   for o in ref.objects if o.kind in "pP" and o.dist is not None]
        assert [tuple(p) for p in mine.players] == players, msg


def test_fast_sense_body_reader_agrees_with_the_protocol_parser():
    bodies = _captured("(sense_body ")
    assert len(bodies) > 300
    for msg in bodies:
        mine = parse_sense_body(msg)
        ref = _protocol_sense_body(msg.encode())
        assert (mine.time, mine.speed, mine.speed_dir, mine.head_angle, mine.kick, mine.effort) == \
            (ref.time, ref.speed, ref.speed_dir, ref.head_angle, ref.kick, ref.effort), msg
        assert mine.ball_collision == ("ball" in (ref.collision or "")), msg


def test_fast_readers_drop_malformed_values():
    """A malformed value drops its object (see) or the message (sense_body); nothing raises."""
    s = parse_see('(see 3 ((f c) x 2) ((f zz) 1 2) ((f l t) 3 4) ((b) 1 y) ((p "a" 2) 1 2 q 4) '
                  '((p) - -) ((l r) 1 2) ((F) 1 2) ((P) 1))')
    assert s.time == 3 and s.ball is None
    assert s.flags == [(FLAGS["f l t"], 3.0, 4.0)]
    assert [(p.team, p.unum, p.dist, p.dir, p.dist_chg) for p in s.players] == [("a", 2, 1.0, 2.0, None)]
    assert parse_see("(see x") is None and parse_see("") is None
    assert parse_sense_body("(sense_body 1 (view_mode high normal) (stamina 8000 x 1) "
                            "(speed a b) (head_angle 0) (kick 1))") is None
    assert parse_sense_body("(sense_body 1 (kick z))") is None
    assert parse_sense_body("(sense_body 7 (speed 0.5) (kick 2))")[:5] == (7, 0.5, 0.0, 0.0, 2)
