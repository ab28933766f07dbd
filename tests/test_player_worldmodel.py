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

SCENE = Path(__file__).resolve().parents[2] / "shared" / "conformance" / "see_scene_v15.txt"
if not SCENE.exists():
    SCENE = Path("/work/shared/conformance/see_scene_v15.txt")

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
