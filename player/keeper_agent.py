"""The keeper's decision loop (paper section 3.1; ``KeepawayPlayer::keeper`` and ``keeperWithBall``
in keepaway 0.6 ``player/KeepawayPlayer.cc``).

Per cycle: close the episode if the referee reset the field (and leave the game if the coach
said it was the run's last); search for a lost ball; with the
ball, make the SMDP choice (Hold or PassK_k) through the policy; without it, Receive: GoToBall if
I am the fastest keeper to the ball, else GetOpen.
"""

from __future__ import annotations

from player.actions import Actions
from player.geometry import polar
from player.orderings import keeper_state, pass_targets
from player.policies.base import HOLD, KeeperPolicy
from player.skills import Skills
from player.worldmodel import WorldModel


class KeeperAgent:
    def __init__(self, wm: WorldModel, policy: KeeperPolicy, n_keepers: int, n_takers: int,
                 region: tuple[float, float]) -> None:
        self.wm = wm
        self.sk = Skills(wm)
        self.policy = policy
        self.n, self.m = n_keepers, n_takers
        self.region = region
        self.last_action: int | None = None
        self.last_time = 0
        self.decisions = 0
        self.episodes = 0
        """Episode resets seen (every keeper of a game counts the same ones)."""
        self.look_target = None
        self.finished = False
        """Set once the referee ended the game and the last episode is closed: the client leaves."""

    def decide(self) -> Actions:
        wm = self.wm
        sk = self.sk
        act = Actions()
        if wm.new_episode:
            wm.new_episode = False
            self.episodes += 1
            if self.last_action is not None:
                self.policy.end_episode(float(wm.time - self.last_time))
            self.last_action = None
            if wm.game_over:  # the run's last episode: nothing is learnt after it
                self.finished = True
                return act
        if not wm.ball_ok():
            sk.search_ball(act)
            sk.neck_to_angle(act, 0.0)
            return act
        if wm.kickable():
            self._with_ball(act)
            return act
        fastest, t = sk.fastest_teammate()
        if fastest is None:
            sk.go_to_ball(act)
            path = sk.ball_path()
            sk.neck_to(act, path[1])
        else:
            origin = sk.ball_path()[min(t, len(sk.ball_path()) - 1)]
            sk.get_open(act, origin, self.region)
            sk.neck_to(act, 0j)
        return act

    def _with_ball(self, act: Actions) -> None:
        wm = self.wm
        sk = self.sk
        st = keeper_state(wm, self.n, self.m)
        self._look_around(act)
        if st is None:
            sk.hold_ball(act)
            return
        state = st[0]
        now = wm.time
        if self.last_action is None:
            action = self.policy.start_episode(state, self.n)
        elif self.last_action > 0 and self.last_time == now - 1:
            action = self.last_action  # pass in progress: not a decision
        else:
            action = self.policy.step(float(now - self.last_time), state, self.n)
        self.decisions += 1
        self.last_action, self.last_time = action, now
        if action == HOLD:
            sk.hold_ball(act)
            return
        targets = pass_targets(wm)
        if action - 1 >= len(targets):
            sk.hold_ball(act)
            return
        sk.kick_to(act, targets[action - 1][1])

    def _look_around(self, act: Actions) -> None:
        """With the ball, keep the state fresh: turn the neck to the least recently seen player.

        This is the paper's limited-vision default ("HoldBall() and turn its neck"), used on
        every cycle in possession, not only while the state is unknown.
        """
        wm = self.wm
        stale = self.look_target
        if stale is None or stale.seen >= wm.last_see:  # pick a new target once this one is seen
            others = [o for o in wm.mates.values() if o.unum != wm.unum] + list(wm.opps.values())
            stale = self.look_target = min(others, key=lambda o: o.seen)
        if stale.seen > -10**8:
            self.sk.neck_to(act, stale.pos)
        else:  # never seen: sweep
            self.sk.neck_to_angle(act, 90.0 if wm.neck <= 0 else -90.0)
