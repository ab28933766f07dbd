"""The keepaway referee judges a real rcssserver 19 game into that server's own ``.kwy``.

tests/data/conformance/keepaway_3v2_hand.rcg.xz is the game log of a run of the original keepaway players
(hand-coded 3v2, 20 m x 20 m, synchronous) on rcssserver 19.0.0, and keepaway_3v2_hand.kwy the
episode log its KeepawayRef wrote.  Each show line is the state the referee analysed in that
cycle, except the cycle an episode ends in, which the log shows after the reset.  Fed the shows
of every cycle between two resets, our judge must stay silent, then end the episode at the cycle
and with the code the real ``.kwy`` gives: this fixes the turnover count and the taker radius
from the real server, not from our rules module.

The turnover count and radius are the rules profile's literals (rcssserver 19: 4 counted taker
cycles, kickable_area 1.085 m = kickable_margin 0.7 + player_size 0.3 + ball_size 0.085); a
profile with other values is one more row of PROFILES once the referee can be built for it.
"""

from __future__ import annotations

import re

import pytest

from coach.rules import EpisodeJudge, KwyReader, Region, keepaway_rules
from protocol.params import ServerParam
from tests.shared import CONFORMANCE

PROFILES = {
    # name: (turnover cycles, taker radius m, capture)
    "rcssserver19": (4, 1.085, "keepaway_3v2_hand"),
}
REGION = Region(20.0, 20.0)
_SHOW = re.compile(r"^\(show (\d+) \(\(b\) (\S+) (\S+) (\S+) (\S+)\)")
_PLAYER = re.compile(r"\(\((l|r) (\d+)\) \d+ (0x[0-9a-f]+|\d+) (\S+) (\S+)")


def _shows(capture: str) -> dict[int, tuple]:
    """time -> (ball (x, y), ball velocity, keepers [(x, y)], takers [(x, y)]): the enabled
    players only (state word non-zero), from the rcg v6 show lines."""
    text = (CONFORMANCE / f"{capture}.rcg").read_text(encoding="latin-1")
    out = {}
    for line in text.splitlines():
        m = _SHOW.match(line)
        if not m:
            continue
        t, bx, by, vx, vy = int(m[1]), *map(float, m.group(2, 3, 4, 5))
        keepers, takers = [], []
        for side, _unum, state, x, y in _PLAYER.findall(line):
            if int(state, 0):
                (keepers if side == "l" else takers).append((float(x), float(y)))
        out[t] = ((bx, by), (vx, vy), keepers, takers)
    return out


def _judge(profile: str) -> EpisodeJudge:
    """The judge as the referees build it for the profile, checked against its literals."""
    turnover, radius, _ = PROFILES[profile]
    rules = keepaway_rules(profile)
    assert rules.turnover_time == turnover, "the referee's turnover count is not this profile's"
    assert rules.possession_radius(ServerParam()) == pytest.approx(radius, abs=1e-12)
    return EpisodeJudge(REGION, rules.possession_radius(ServerParam()), rules.turnover_time)


@pytest.mark.parametrize("profile", PROFILES)
def test_referee_judges_the_real_game_into_the_real_kwy(profile):
    capture = PROFILES[profile][2]
    shows = _shows(capture)
    kwy = KwyReader(CONFORMANCE / f"{capture}.kwy")
    kwy.poll(final=True)
    assert kwy.episodes == 10 and len(shows) > 800
    assert shows[kwy.starts[0] + 1][2] and len(shows[kwy.starts[0] + 1][3]) == 2
    judge = _judge(profile)
    taken = 0
    for start, end, code in zip(kwy.starts, kwy.ends, kwy.codes):
        judge.reset()
        for t in range(start + 1, end):
            ball, _vel, keepers, takers = shows[t]
            assert judge.judge(ball, keepers, takers) is None, f"ended at {t}, real end {end}"
        # the end cycle is logged after the reset: the ball it was judged on is taken as last
        # cycle's moved by its velocity (that step's kick and noise are not in the log; they
        # do not change a verdict in this game)
        (bx, by), (vx, vy), keepers, takers = shows[end - 1]
        got = judge.judge((bx + vx, by + vy), keepers, takers)
        assert got == code, f"episode {start}-{end}: judged {got!r}, real {code!r}"
        taken += code == "t"
    assert taken == 7
    # the last, unfinished episode: no end up to the end of the log
    judge.reset()
    last = max(shows)
    for t in range(kwy.ends[-1] + 1, last + 1):
        ball, _vel, keepers, takers = shows[t]
        assert judge.judge(ball, keepers, takers) is None
