"""K1..Kn and T1..Tm as the keepers see them, and the state vector built from them.

K1 is the usable keeper closest to the ball; the keepers are sorted by distance to K1, the takers
too (keepaway 0.6 ``WorldModelKeepaway.cc`` ``keeperStateVars``).  The state is "not computable"
when K1 is not a teammate or any keeper or taker is unreliable.
"""

from __future__ import annotations

import numpy as np

from player.learning.state import state_vars
from player.worldmodel import WorldModel

ME = None
"""Stands for the player itself in orderings (it has no Mobile of its own)."""


def keeper_positions(wm: WorldModel) -> list[tuple[int, complex]]:
    """(unum, position) of every keeper including me (usable ones only)."""
    out = [(wm.unum, wm.pos)]
    out += [(o.unum, o.pos) for o in wm.usable_mates()]
    return out


def keeper_state(wm: WorldModel, n_keepers: int, n_takers: int,
                 center: complex = 0j) -> tuple[np.ndarray, list[int]] | None:
    """(state vector, keeper unums ordered K1..Kn) or None when the state is not computable."""
    if n_keepers < 2 or n_takers < 1:
        return None  # no state without a teammate and a taker: the keeper can only hold
    keepers = keeper_positions(wm)
    takers = [o.pos for o in wm.usable_opps()]
    if len(keepers) < n_keepers or len(takers) < n_takers:
        return None
    ball = wm.ball.pos
    k1 = min(keepers, key=lambda k: (abs(k[1] - ball), k[0]))
    keepers.sort(key=lambda k: abs(k[1] - k1[1]))
    keepers.remove(k1)
    keepers.insert(0, k1)
    takers.sort(key=lambda t: abs(t - k1[1]))
    # A configured n-vs-m state even when more players are on the pitch (e.g. a restarted keeper's
    # old slot still standing there until the server drops it): the closest ones count.
    del keepers[n_keepers:], takers[n_takers:]
    kxy = np.array([[k[1].real, k[1].imag] for k in keepers])
    txy = np.array([[t.real, t.imag] for t in takers])
    return state_vars(kxy, txy, (center.real, center.imag)), [k[0] for k in keepers]


def pass_targets(wm: WorldModel) -> list[tuple[int, complex]]:
    """Teammates by increasing distance from me (the a-th entry is action a's receiver, 1-based).

    When some teammate is unreliable the list keeps uniform-number order, as the original code's
    ignored sort failure does.
    """
    mates = [o for o in wm.mates.values() if o.unum != wm.unum]
    if all(wm.player_ok(o) for o in mates):
        mates.sort(key=lambda o: abs(o.pos - wm.pos))
    return [(o.unum, o.pos) for o in mates]
