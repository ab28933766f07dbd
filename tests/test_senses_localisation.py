"""The project's world model localises from our see messages as
accurately as from rcssserver's.

For each player of see_scene_v15.txt the capture's message stream is replayed into
``player.worldmodel.WorldModel`` twice: once as captured, once with every see replaced by ours
for the same placement and view mode (random optional fields drawn from a seeded generator).
Self position, head direction and the estimated ball and player positions are compared with the
truth after every see; ours must be as good as rcssserver's.
"""

from __future__ import annotations

import random

import pytest

from player.confidence import RULES
from player.geometry import norm_angle
from player.params import Params
from player.sense import parse_see, parse_sense_body
from player.worldmodel import WorldModel
from server.see import see_message
from server.see_timing import change_view
from tests.test_senses_see_conformance import BALL, CAPTURE, PLACEMENT, build_world


def _errors(client: str, ours: bool) -> list[tuple[float, float, float]]:
    """(self position error, head error, worst object error) after each see of the placement."""
    side, unum, team, _v, x, y, body, neck = PLACEMENT[client]
    n_mates = sum(1 for t in PLACEMENT.values() if t[2] == team)
    wm = WorldModel(Params(), team, n_mates, len(PLACEMENT) - n_mates, RULES["paper"])
    wm.unum = unum
    w, players = build_world()
    truth = {(t[2], t[1]): complex(t[4], t[5]) for t in PLACEMENT.values()}
    me = complex(x, y)
    ball = complex(*BALL)
    rng = random.Random(11)
    mode = ("normal", "high")
    placed = False
    out = []
    for line in CAPTURE.read_text().splitlines():
        if line.startswith("#"):
            continue
        parts = line.split(" ", 4)
        if len(parts) < 5:
            continue
        _t, direction, _port, who, msg = parts
        who = who.rstrip(":")
        if who == "T" and msg.startswith("(ok look"):
            placed = True
        if who != client:
            continue
        if direction == ">" and msg.startswith("(change_view "):
            mode = tuple(msg[1:-1].split()[1:3])
        if direction != "<":
            continue
        if msg.startswith("(sense_body"):
            wm.on_sense_body(parse_sense_body(msg))
        elif msg.startswith("(see") and placed:
            if ours:
                p = players[client]
                assert change_view(w.sp, p, *mode)
                msg = see_message(w, p, rng).decode().rstrip("\0")
            see = parse_see(msg)
            wm.on_see(see)
            if not see.flags:
                continue
            worst = 0.0
            if see.ball is not None:
                worst = max(worst, abs(wm.ball.pos - ball) / abs(ball - me))
            for sp in see.players:
                if sp.team is not None and sp.unum:
                    est = (wm.mates if sp.team == team else wm.opps)[sp.unum].pos
                    true = truth[(sp.team, sp.unum)]
                    worst = max(worst, abs(est - true) / abs(true - me))
            out.append((abs(wm.pos - me), abs(norm_angle(wm.body + wm.neck - body - neck)), worst))
    return out


@pytest.mark.parametrize("client", sorted(PLACEMENT))
def test_world_model_is_as_accurate_on_our_sees(client):
    real = _errors(client, ours=False)
    mine = _errors(client, ours=True)
    assert len(mine) == len(real) >= 10
    for k, slack in ((0, 0.02), (1, 0.1), (2, 0.01)):
        assert max(e[k] for e in mine) <= max(e[k] for e in real) + slack
        assert sum(e[k] for e in mine) / len(mine) <= sum(e[k] for e in real) / len(real) + slack / 2
    assert max(e[0] for e in mine) <= 0.2 and max(e[1] for e in mine) <= 0.5
