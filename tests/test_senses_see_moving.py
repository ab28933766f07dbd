"""Every see of the real rcssserver 19's noise-free physics captures, moving objects and all,
against ours for the same world.

The physics captures (tests/test_server_conformance.py replays them value for value) hold some
600 player sees in which the ball and players move: their distance and direction changes, body
and head directions come from the server's formulas, so they are compared with what rcssserver
printed, never with our own formula.  For each captured see we take our replayed world at that
step (a see stamped N shows the state of step N) and compare object by object, as the placed
scene's test does: the captured text must equal ours with every optional field kept or with
every one dropped (rcssserver leaves some out at random), or the team-only form of a player.
"""

from __future__ import annotations

import pytest

from server.see import see_message
from tests.shared import CONFORMANCE
from tests.test_senses_see_conformance import DROP, KEEP, split_objects, team_only
from tests.test_server_conformance import FILES, replay


class _Judge:
    def __init__(self) -> None:
        self.sees = 0
        self.moving = 0  # objects shown with change fields, i.e. moving relative to the viewer

    @staticmethod
    def compose(world, player) -> tuple[list[str], list[str]]:
        """Our see for ``player`` now, with every optional field kept and with none."""
        return (split_objects(see_message(world, player, KEEP).decode()),
                split_objects(see_message(world, player, DROP).decode()))

    def judge(self, composed, see: str, where: str, errors: list[str]) -> None:
        """The see must match ours in one of the states it can show, object by object."""
        got = split_objects(see)
        self.sees += 1
        first: list[str] = []
        for keep, drop in composed:
            wrong = _mismatches(got, keep, drop)
            if not wrong:
                self.moving += sum(c == k and c.count(" ") >= 4 and not c.startswith("((l ")
                                   for c, k in zip(got, keep))
                return
            first += [f"{where}: {w}" for w in wrong]
        errors.extend(first)


def _mismatches(got: list[str], keep: list[str], drop: list[str]) -> list[str]:
    if len(got) != len(keep):
        return [f"{len(got)} objects captured, {len(keep)} ours\n  {' '.join(got)}\n  "
                + " ".join(keep)]
    return [f"captured {c} ours {k} / {d}" for c, k, d in zip(got, keep, drop)
            if not (c == k or c == d or (d.startswith("((p) ") and c == team_only(k)))]


@pytest.mark.parametrize("name", FILES)
def test_every_captured_see_of_moving_objects_matches(name: str) -> None:
    judge = _Judge()
    _checked, errors = replay(CONFORMANCE / name, on_see=judge)
    assert judge.sees > 250 and judge.moving > 500, (judge.sees, judge.moving)
    assert not errors, f"{len(errors)} mismatches, first ones:\n" + "\n".join(errors[:15])
