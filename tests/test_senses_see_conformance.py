"""Our see messages against real rcssserver 19's for the placed scene of see_scene_v15.txt.

The capture's trainer placed 7 players (v15, v12, v9) and the ball; nobody moves.  For every see
a player received after the placement we rebuild the same world (with the view mode the player
had set by then) and compare object by object.  rcssserver leaves some optional fields out at
random, so for each object the captured text must equal ours with every optional field kept
(``KEEP``), ours with every optional field dropped (``DROP``), or, for a player, the
intermediate "team known, number unknown" form; everything deterministic is compared byte for
byte (names, distances, directions, ``-0``, field order).
"""

from __future__ import annotations

import math

import re
from pathlib import Path

import pytest

from protocol.params import PlayerParam, PlayerType, ServerParam
from server.see import see_message
from server.see_timing import change_view
from server.world import World
from tests.see_compare import DROP, KEEP, object_errors
from tests.shared import CONFORMANCE

CAPTURE = CONFORMANCE / "see_scene_v15.txt"

# client: (side, unum, team, version, x, y, body, neck), from the capture's header
PLACEMENT = {
    "K1": ("l", 1, "Keepers", 15, -10, 0, 0, 0),
    "K2": ("l", 2, "Keepers", 15, -6, 2, 90, -60),
    "K3": ("l", 3, "Keepers", 15, 12, -8, 180, 45),
    "K4": ("l", 4, "Keepers", 12, -12, 1, -45, 90),
    "T1": ("r", 1, "Takers", 15, 25, 10, 180, 0),
    "T2": ("r", 2, "Takers", 15, 38, -12, 135, -90),
    "T3": ("r", 3, "Takers", 9, 50, 5, -90, 30),
}
BALL = (-10.5, -2.5)


def build_world():
    sp = ServerParam()
    w = World(sp, PlayerParam(), [PlayerType.default(sp)], seed=1)
    w.team_l, w.team_r = "Keepers", "Takers"
    w.ball.x, w.ball.y = BALL
    players = {}
    for client, (side, unum, team, ver, x, y, body, neck) in PLACEMENT.items():
        p = w.player(side, unum)
        p.team, p.version, p.enabled = team, float(ver), True
        p.x, p.y, p.angle_body, p.angle_neck = float(x), float(y), math.radians(body), math.radians(neck)
        players[client] = p
    w.refresh_on_pitch()
    return w, players


def captured_sees():
    """(client, see text, view mode) for every see after the placement, in capture order."""
    modes = {c: ("normal", "high") for c in PLACEMENT}
    placed = False
    for line in CAPTURE.read_text().splitlines():
        if line.startswith("#"):
            continue
        parts = line.split(" ", 4)
        if len(parts) < 5:
            continue
        _t, direction, _port, client, msg = parts
        client = client.rstrip(":")
        if client == "T" and msg.startswith("(ok look"):
            placed = True
        m = re.match(r"\(change_view (\w+) (\w+)\)", msg)
        if direction == ">" and m:
            modes[client] = (m.group(1), m.group(2))
        if placed and direction == "<" and msg.startswith("(see ") and client in PLACEMENT:
            yield client, msg, modes[client]


def compare(client: str, see: str, mode: tuple[str, str]) -> tuple[bool, list[str]]:
    w, players = build_world()
    p = players[client]
    assert change_view(w.sp, p, *mode)
    return object_errors(see, see_message(w, p, KEEP).decode(), see_message(w, p, DROP).decode(),
                         f"{client} {mode}")


SEES = list(captured_sees())


def test_capture_has_the_scene():
    assert len(SEES) > 200
    assert {c for c, _s, _m in SEES} == set(PLACEMENT)
    assert {m for _c, _s, m in SEES} >= {("narrow", "high"), ("wide", "high"), ("normal", "low"),
                                         ("narrow", "low"), ("wide", "low"), ("normal", "high")}


@pytest.mark.parametrize("client", sorted(PLACEMENT))
def test_see_matches_rcssserver(client):
    sees = [(s, m) for c, s, m in SEES if c == client]
    assert sees
    all_errors = []
    for see, mode in sees:
        _exact, errors = compare(client, see, mode)
        all_errors += errors
    assert not all_errors, "\n".join(all_errors[:10])


def test_some_sees_are_byte_identical_with_everything_kept():
    """Close-range sees have no random fields: ours must be the very same datagram."""
    w, players = build_world()
    identical = 0
    for client, see, mode in SEES:
        exact, _ = compare(client, see, mode)
        identical += exact
    assert identical >= 20
