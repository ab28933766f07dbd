"""The state keeps the configured n keepers and m takers even when more players are seen."""

from __future__ import annotations

from types import SimpleNamespace as NS

from player.orderings import keeper_state


def _wm(mates, opps, me=0j, ball=0j):
    return NS(unum=1, pos=me, ball=NS(pos=ball),
              usable_mates=lambda: [NS(unum=i + 2, pos=p) for i, p in enumerate(mates)],
              usable_opps=lambda: [NS(pos=p) for p in opps])


def test_extra_players_do_not_change_the_state_size():
    base = keeper_state(_wm([5 + 0j, 0 + 5j], [3 + 3j, -4 + 1j]), 3, 2)
    crowd = keeper_state(_wm([5 + 0j, 0 + 5j, 9 + 9j], [3 + 3j, -4 + 1j, 9 - 9j]), 3, 2)
    assert base is not None and crowd is not None
    assert base[0].shape == crowd[0].shape == (13,)
    assert list(base[0]) == list(crowd[0])  # the farther extra keeper and taker are left out
    assert crowd[1] == [1, 2, 3]


def test_too_few_players_is_no_state():
    assert keeper_state(_wm([5 + 0j], [3 + 3j, -4 + 1j]), 3, 2) is None
