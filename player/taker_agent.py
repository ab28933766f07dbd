"""Takers (paper section 3.2): Hand-coded-T, All-to-ball and Random-T.

With the ball a taker holds it.  Otherwise Hand-coded-T sends the fastest, closest and second
closest takers to the ball and has the others BlockPass the keeper with the widest free lane;
All-to-ball always goes to the ball; Random-T picks uniformly among GoToBall and BlockPass(K2..Kn)
every cycle.  K1 (whose passes are blocked) is the keeper with the ball or, during a pass, the
keeper predicted to reach it first.
"""

from __future__ import annotations

import random

from player.actions import Actions
from player.geometry import angle_at, in_cone
from player.skills import Skills
from player.worldmodel import Mobile, WorldModel

TAKER_POLICIES = ("handcoded", "all-to-ball", "random")


class TakerAgent:
    def __init__(self, wm: WorldModel, policy: str, seed: int | None = None) -> None:
        if policy not in TAKER_POLICIES:
            raise SystemExit(f"taker: unknown policy {policy!r}; choose one of {', '.join(TAKER_POLICIES)}")
        self.wm = wm
        self.sk = Skills(wm)
        self.policy = policy
        self.rng = random.Random(seed)
        self.finished = False
        """Set when the referee ended the game: the client leaves."""

    def decide(self) -> Actions:
        wm = self.wm
        sk = self.sk
        act = Actions()
        wm.new_episode = False
        if wm.game_over:
            self.finished = True
            return act
        if not wm.ball_ok():
            sk.search_ball(act)
            sk.neck_to_angle(act, 0.0)
            return act
        ball = wm.ball.pos
        takers = [(abs(wm.pos - ball), wm.unum, None)]
        takers += [(abs(o.pos - ball), o.unum, o) for o in wm.usable_mates()]
        takers.sort(key=lambda t: (t[0], t[1]))
        if wm.kickable():
            if takers[0][2] is None:
                sk.hold_ball(act, 0.3)
                return act
        if self._mate_has_ball(*takers[0][::2]):
            sk.turn_to_ball(act)  # a fellow taker has it: don't get in its way
            sk.neck_to_angle(act, 0.0)
            return act
        option = self._option(takers)
        if option == 0:
            sk.go_to_ball(act)
        else:
            k1, others = self._keepers()
            if k1 is None or option - 1 >= len(others):
                sk.go_to_ball(act)
            else:
                sk.block_pass(act, k1, others[option - 1])
        sk.neck_to(act, ball)
        return act

    def _mate_has_ball(self, dist: float, nearest: Mobile | None) -> bool:
        """Rule 4 of ``KeepawayPlayer::taker`` (keepaway 0.6): the player of either team nearest the
        ball is another taker (``nearest``, None = me, ``dist`` from the ball), within kickable
        distance of it."""
        if nearest is None or dist >= self.wm.p.kickable_area:
            return False
        ball = self.wm.ball.pos
        return all(abs(o.pos - ball) > dist for o in self.wm.usable_opps())

    def _option(self, takers: list) -> int:
        """0 = GoToBall, k >= 1 = BlockPass(K_{k+1})."""
        if self.policy == "all-to-ball":
            return 0
        n_keepers = len(self.wm.opps)
        if self.policy == "random":
            return self.rng.randrange(n_keepers)
        rank = next(i for i, t in enumerate(takers) if t[2] is None)
        if rank <= 1:
            return 0
        fastest = min(((self.sk.intercept_time(t[2]), t[1]) for t in takers))
        if fastest[1] == self.wm.unum:
            return 0
        return self._widest_lane()

    def _keepers(self) -> tuple[complex | None, list[complex]]:
        """K1 (holder, or first to reach the ball) and K2..Kn by distance to K1."""
        wm = self.wm
        keepers: list[Mobile] = wm.usable_opps()
        if not keepers:
            return None, []
        k1 = min(keepers, key=lambda o: (self.sk.intercept_time(o), o.unum))
        rest = sorted((o for o in keepers if o is not k1), key=lambda o: abs(o.pos - k1.pos))
        return k1.pos, [o.pos for o in rest]

    def _widest_lane(self) -> int:
        """BlockPass target: the keeper with the largest angle at the ball that no taker covers."""
        wm = self.wm
        k1, others = self._keepers()
        if k1 is None or not others:
            return 0
        ball = wm.ball.pos
        takers = [wm.pos] + [o.pos for o in wm.usable_mates()]
        best, best_ang = 0, -1.0
        for i, kk in enumerate(others):
            if any(in_cone(k1, kk, t, 0.3) for t in takers):
                continue
            ang = min((angle_at(ball, kk, t) for t in takers), default=180.0)
            if ang > best_ang:
                best, best_ang = i + 1, ang
        return best
