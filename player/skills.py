"""The low-level skills beneath the keepaway options (paper section 3; keepaway 0.6
``player/BasicPlayer.cc``, ``WorldModel*.cc``).

Each skill writes at most one main action (and maybe a neck turn) into an :class:`Actions`.
They plan with the world model's estimates and the server's motion model.
"""

from __future__ import annotations

import math

from player.actions import Actions
from player.geometry import angle_of, any_in_cone, norm_angle, polar
from player.physics import (DashTable, ball_path, cycles_to_point, dash_power_to, first_intercept,
                            kick_rate, turn_moment)
from player.worldmodel import Mobile, WorldModel
from protocol.landmarks import PITCH_LENGTH, PITCH_WIDTH

INTERCEPT_HORIZON = 30
PASS_END_SPEED = 1.2
CONE_RATIO = 0.3
HOLD_STEP = 60.0
HOLD_DANGER = 5.0      # opponents nearer the ball than this make HoldBall move it
HOLD_OFF_LINE = 45.0   # holdBall: degrees off the line away from the nearest opponent
HOLD_AT_SPOT = 0.3     # holdBall: a ball this near its spot lets the keeper turn instead
HOLD_TURN_KEEP = 0.85  # holdBall: ... if it then stays within this share of the kickable distance
HOLD_MODES = ("code", "code60", "ring")
HOLD_SPOTS = 18        # candidate ball spots round the body
HOLD_MAX_SPEED = 1.0   # a faster ball could not be stopped next cycle
HOLD_MOVE_COST = 0.1   # metres of opponent distance traded per metre of ball movement
GRID_FRACTIONS = (0.15, 0.325, 0.5, 0.675, 0.85)  # GetOpen's grid lines, share of the region


class Skills:
    """Skills of one player, sharing its world model and per-cycle caches."""

    def __init__(self, wm: WorldModel) -> None:
        self.wm = wm
        self.p = wm.p
        self.table = DashTable(wm.p)
        self._path_time = -1
        self._path: list[complex] = []
        self._reach: dict = {}  # intercept_time per player (None = me) for _path_time's cycle
        self._grids: dict = {}
        self.search_sign = 1.0
        self.last_search = -100
        self.hold_mode = "code"

    # ------------------------------------------------------------------ predictions
    def ball_path(self) -> list[complex]:
        """Ball positions for the next INTERCEPT_HORIZON cycles (cached per cycle)."""
        wm = self.wm
        if self._path_time != wm.time:
            self._path = ball_path(self.p, wm.ball.pos, wm.ball.vel, INTERCEPT_HORIZON)
            self._path_time = wm.time
            self._reach.clear()
        return self._path

    def intercept_time(self, o: Mobile | None, limit: int = INTERCEPT_HORIZON) -> int:
        """Cycles ``o`` (None = me) needs to reach the rolling ball; 100 if not within the horizon
        (or, when only faster ones matter, not within ``limit`` cycles).

        Kept for the cycle with the ball path: a decision asks it for the same players again.
        """
        wm = self.wm
        path = self.ball_path()
        t = self._reach.get(o)
        if t is not None:
            return t
        if limit + 1 < len(path):
            path = path[:limit + 1]
        reach = self.p.kickable_area
        if o is None:
            t = first_intercept(self.p, self.table, path, wm.pos, wm.vel, wm.body, reach)
        else:
            fresh = wm.time - o.body_seen <= 3
            t = first_intercept(self.p, self.table, path, o.pos, o.vel if fresh else 0j,
                                o.body if fresh else None, reach)
        if t is None:
            if limit < INTERCEPT_HORIZON:
                return 100  # not known beyond the limit: nothing to keep
            t = 100
        self._reach[o] = t
        return t

    def fastest_teammate(self) -> tuple[Mobile | None, int]:
        """The teammate (None = me) who gets to the ball first, with its cycle count; ties -> lower unum.

        A teammate's scan stops at the best time so far: a later one could not win.
        """
        wm = self.wm
        best: Mobile | None = None
        best_t = self.intercept_time(None)
        for o in wm.usable_mates():
            t = self.intercept_time(o, best_t)
            if t < best_t or (t == best_t and o.unum < wm.unum):
                best, best_t = o, t
        return best, best_t

    # ------------------------------------------------------------------ movement
    def turn_to_angle(self, act: Actions, angle: float) -> None:
        wm = self.wm
        act.do_turn(turn_moment(self.p, norm_angle(angle - wm.body), abs(wm.vel)))

    def move_to(self, act: Actions, target: complex, angle_thr: float = 7.0,
                slow_at: float = 0.0) -> None:
        """Turn towards ``target`` if it is off by more than ``angle_thr`` degrees, else dash at it.

        The threshold widens for near targets so that a small miss within ``slow_at`` is accepted.
        """
        wm = self.wm
        p = self.p
        roll = wm.pos + wm.vel / (1.0 - p.player_decay)
        to = target - roll
        dist = abs(to)
        ang = norm_angle(angle_of(to) - wm.body) if dist > 1e-6 else 0.0
        thr = angle_thr
        if slow_at > 0.0 and dist > 0.0:
            thr = max(thr, math.degrees(math.asin(min(1.0, slow_at / dist))))
        if abs(ang) > thr and dist > 0.3:
            act.do_turn(turn_moment(p, ang, abs(wm.vel)))
            return
        along = abs(target - wm.pos) * math.cos(math.radians(ang))
        power = dash_power_to(p, wm.vel, wm.body, along, wm.effort)
        if power >= 0:
            act.do_dash(min(power, p.maxpower))
        else:
            act.do_dash(min(-power / 0.7, p.maxpower), 180.0)

    def go_to_ball(self, act: Actions) -> None:
        """GoToBall: run to the earliest point where I can meet the rolling ball."""
        wm = self.wm
        path = self.ball_path()
        t = self.intercept_time(None)
        if t >= 100:
            self.move_to(act, path[-1])
            return
        point = path[max(t, 1)]
        if t <= 1:
            self._close_intercept(act, path[1])
            return
        self.move_to(act, point, slow_at=0.4 * self.p.kickable_area)

    def _close_intercept(self, act: Actions, ball_next: complex) -> None:
        """The ball is one cycle away: step so it ends in kickable range without running it over."""
        wm = self.wm
        p = self.p
        stand = wm.pos + wm.vel
        if abs(ball_next - stand) < 0.8 * p.kickable_area:
            self.turn_to_angle(act, angle_of(ball_next - stand))  # wait for it; face it
            return
        rel = ball_next - stand
        ang = norm_angle(angle_of(rel) - wm.body)
        if abs(ang) > 45.0:
            self.turn_to_angle(act, angle_of(rel))
            return
        want = abs(rel) * math.cos(math.radians(ang)) - 0.5 * p.kickable_area
        power = dash_power_to(p, 0j, wm.body, max(0.0, want), wm.effort)
        act.do_dash(max(0.0, min(p.maxpower, power)))

    def search_ball(self, act: Actions) -> None:
        """Turn 60 degrees at a time towards where the ball was last seen."""
        wm = self.wm
        if wm.time - self.last_search > 3:
            rel = norm_angle(angle_of(wm.ball.pos - wm.pos) - wm.body)
            self.search_sign = 1.0 if rel >= 0 else -1.0
        self.last_search = wm.time
        act.do_turn(turn_moment(self.p, 60.0 * self.search_sign, abs(wm.vel)))

    # ------------------------------------------------------------------ neck
    def neck_to(self, act: Actions, point: complex) -> None:
        """Point the head at ``point`` after this cycle's body turn (neck clamped to +-90)."""
        wm = self.wm
        p = self.p
        body = wm.body
        if act.turn:
            body = norm_angle(body + act.turn / (1.0 + p.inertia_moment * abs(wm.vel)))
        want = norm_angle(angle_of(point - wm.next_pos()) - body)
        want = max(p.minneckang, min(p.maxneckang, want))
        act.neck = want - wm.neck

    def neck_to_angle(self, act: Actions, rel_body: float) -> None:
        p = self.p
        act.neck = max(p.minneckang, min(p.maxneckang, rel_body)) - self.wm.neck

    # ------------------------------------------------------------------ kicking
    def _rate(self) -> float:
        wm = self.wm
        return kick_rate(self.p, wm.ball.pos - wm.pos, wm.body)

    def _kick_vel(self, act: Actions, delta: complex, rate: float) -> None:
        """Kick that changes the ball velocity by ``delta`` (power capped at max)."""
        wm = self.wm
        if rate <= 0.0:
            return
        power = abs(delta) / rate
        act.do_kick(min(power, self.p.maxpower), norm_angle(angle_of(delta) - wm.body), rate, wm.body)

    def freeze_ball(self, act: Actions) -> None:
        """Stop the ball; if that leaves it badly placed, pull it closer instead."""
        wm = self.wm
        p = self.p
        rate = self._rate()
        me = wm.next_pos()
        if abs(wm.ball.pos - me) < 0.8 * p.kickable_area:
            self._kick_vel(act, -wm.ball.vel, rate)
            return
        rel = wm.ball.pos - me
        target = me + rel * (min(0.7 * p.kickable_area, abs(rel) - 0.1) / abs(rel))
        self._kick_vel(act, (target - wm.ball.pos) - wm.ball.vel, rate)

    def kick_close_to_body(self, act: Actions, rel_angle: float, ratio: float,
                           max_step: float = HOLD_STEP) -> None:
        """Move the ball towards ``rel_angle`` (body-relative) close to my body.

        The ball travels round the body at most ``max_step`` degrees per kick: a kick straight
        across would leave it too fast to stop on the other side (180 = no limit, as the
        original kickBallCloseToBody).  A spot off the pitch is pulled 0.2 m inside it.
        """
        wm = self.wm
        p = self.p
        dist = p.player_size + p.ball_size + ratio * p.kickable_margin
        me = wm.next_pos()
        want = wm.body + rel_angle
        cur = angle_of(wm.ball.pos - me)
        diff = norm_angle(want - cur)
        if diff > max_step:
            want = cur + max_step
        elif diff < -max_step:
            want = cur - max_step
        target = me + polar(dist, want)
        if abs(target.imag) > PITCH_WIDTH / 2 or abs(target.real) > PITCH_LENGTH / 2:
            u = polar(1.0, want)
            if abs(target.imag) > PITCH_WIDTH / 2:
                reach = (math.copysign(PITCH_WIDTH / 2, target.imag) - me.imag) / u.imag
            else:
                reach = (math.copysign(PITCH_LENGTH / 2, target.real) - me.real) / u.real
            target = me + u * (reach - 0.2)
        delta = (target - wm.ball.pos) - wm.ball.vel
        rate = self._rate()
        if rate <= 0.0:
            return
        if abs(delta) / rate > p.maxpower and abs(wm.ball.vel) > 0.1:
            self.freeze_ball(act)
            return
        self._kick_vel(act, delta, rate)

    def hold_ball(self, act: Actions, ratio: float = 0.7) -> None:
        """HoldBall by ``hold_mode``: "code" (default), "code60" or "ring"."""
        if self.hold_mode == "ring":
            self.hold_ball_ring(act, ratio)
        elif self.hold_mode == "code60":
            self.hold_ball_code(act, ratio, HOLD_STEP)
        else:
            self.hold_ball_code(act, ratio)

    def hold_angle(self) -> float:
        """holdBall's ball direction relative to my body (``BasicPlayer::holdBall``).

        With the opponent nearest the ball within HOLD_DANGER metres: 45 degrees off the line
        from it through me, on the side away from where its body points; else straight ahead.
        """
        wm = self.wm
        ball = wm.ball.pos
        opp = min(wm.usable_opps(), key=lambda o: abs(o.pos - ball), default=None)
        if opp is None or abs(opp.pos - ball) >= HOLD_DANGER:
            return 0.0
        away = angle_of(wm.pos - opp.pos)
        facing = away if opp.body is None else opp.body  # unknown body: taken as facing me
        side = -1.0 if norm_angle(facing - away) > 0.0 else 1.0  # -sign(), sign(0) = -1
        return norm_angle(away + side * HOLD_OFF_LINE - wm.body)

    def hold_ball_code(self, act: Actions, ratio: float = 0.7, max_step: float = 180.0) -> None:
        """HoldBall as the original holdBall(ratio) (keepaway 0.6 ``BasicPlayer.cc``).

        If the ball already lies near its spot, turn towards the opponent goal when the ball
        stays kickable through the turn; otherwise kick it to the spot (kickBallCloseToBody;
        ``max_step`` < 180 moves it at most that many degrees round the body per kick).  The spot test reads the body-relative angle as a global one and uses
        ``ratio`` as a distance, as the original code does.
        """
        wm = self.wm
        p = self.p
        ang = self.hold_angle()
        if abs(wm.ball.pos - (wm.pos + polar(ratio, ang))) < HOLD_AT_SPOT:
            goal = complex(PITCH_LENGTH / 2 if wm.side == "l" else -PITCH_LENGTH / 2, 0.0)
            me = wm.next_pos()
            ball_next = wm.ball.pos + wm.ball.vel
            if abs(me - ball_next) < HOLD_TURN_KEEP * p.kickable_area:
                self.turn_to_angle(act, angle_of(goal - me))
                return
        self.kick_close_to_body(act, ang, ratio, max_step)

    def hold_ball_ring(self, act: Actions, ratio: float = 0.7) -> None:
        """HoldBall (option ``--hold ring``): keep the ball where it is farthest from the opponents.

        Candidate spots lie on a ring round my next position (at the kick_close_to_body
        distance); each is scored by its distance to the nearest opponent's next position, less
        a small cost for moving the ball.  Spots the ball cannot reach in one kick, or only so
        fast that it could not be stopped on the next, are skipped.  With nobody within
        HOLD_DANGER metres a controlled ball is left alone.
        """
        wm = self.wm
        p = self.p
        ball = wm.ball
        me = wm.next_pos()
        ball_next = ball.pos + ball.vel
        opps = [o.pos + o.vel for o in wm.usable_opps() if abs(o.pos - ball.pos) < HOLD_DANGER]
        settled = abs(ball.vel) < 0.1 and abs(ball_next - me) < 0.85 * p.kickable_area
        if not opps:
            if not settled:
                self.kick_close_to_body(act, norm_angle(angle_of(ball.pos - wm.pos) - wm.body), ratio)
            return
        rate = self._rate()
        if rate <= 0.0:
            return
        reach = p.maxpower * rate
        radius = p.player_size + p.ball_size + ratio * p.kickable_margin

        def score(spot: complex) -> float:
            return min(abs(spot - q) for q in opps) - HOLD_MOVE_COST * abs(spot - ball_next)

        best = ball_next if settled else None
        best_s = score(ball_next) if settled else -1e9
        for k in range(HOLD_SPOTS):
            spot = me + polar(radius, k * (360.0 / HOLD_SPOTS))
            v = spot - ball.pos
            if abs(v) > HOLD_MAX_SPEED or abs(v - ball.vel) > reach:
                continue
            s_ = score(spot)
            if s_ > best_s:
                best, best_s = spot, s_
        if best is None:
            self.freeze_ball(act)
        elif best is not ball_next:
            self._kick_vel(act, (best - ball.pos) - ball.vel, rate)

    def kick_to(self, act: Actions, target: complex, end_speed: float = PASS_END_SPEED) -> bool:
        """PassBall: kick so the ball arrives at ``target`` at ``end_speed``.

        Returns True when the kick sends the ball away, False when it only repositions it (the
        pass goes on next cycle).
        """
        wm = self.wm
        p = self.p
        ball = wm.ball
        d = abs(target - ball.pos)
        r = p.ball_decay
        n = round(math.log(1.0 + d * (1.0 / r - 1.0) / end_speed) / math.log(1.0 / r))
        v0 = end_speed / r ** n
        direction = angle_of(target - ball.pos)
        rate = self._rate()
        if v0 > p.ball_speed_max:
            max_acc = rate * p.maxpower
            u = polar(1.0, direction)
            perp = ball.vel.imag * u.real - ball.vel.real * u.imag
            along = ball.vel.real * u.real + ball.vel.imag * u.imag
            if max_acc > abs(perp) and along + math.sqrt(max_acc ** 2 - perp ** 2) > 0.85 * p.ball_accel_max:
                kdir = direction - math.degrees(math.asin(perp / max_acc))
                act.do_kick(p.maxpower, norm_angle(kdir - wm.body), rate, wm.body)
                return True
            if rate > 0.85 * p.kick_power_rate:
                self.freeze_ball(act)
            else:
                self.kick_close_to_body(act, 0.0, 0.7)
            return False
        delta = polar(v0, direction) - ball.vel
        limit = 1.05 * p.maxpower
        if any(abs(o.pos - ball.pos) < 2.0 for o in wm.usable_opps()):
            limit = 1.30 * p.maxpower
        if rate > 0.0 and abs(delta) / rate <= limit:
            self._kick_vel(act, delta, rate)
            return True
        self.kick_close_to_body(act, 0.0, 0.7)
        return False

    # ------------------------------------------------------------------ positioning
    def get_open(self, act: Actions, origin: complex, region: tuple[float, float]) -> None:
        """GetOpen: go to the least congested grid point of the region open for a pass from ``origin``.

        Congestion only grows as terms are added, so a point's sum stops once it reaches the best
        so far; the pass-lane test (geometry.any_in_cone) reuses each taker's offset from the
        origin across the grid.
        """
        wm = self.wm
        others = [o.pos for o in wm.usable_mates()]
        takers = [o.pos for o in wm.usable_opps()]
        others += takers
        lanes = [(w, abs(w)) for w in (t - origin for t in takers)]
        best = 0j
        best_score = 1000.0
        for pt in self._grid(region):
            score = 0.0
            for q in others:
                d = abs(q - pt)
                if d > 0.0:
                    score += 1.0 / d
                    if score >= best_score:
                        break
            if score >= best_score:
                continue
            if any_in_cone(origin, pt, lanes, CONE_RATIO):
                continue
            best, best_score = pt, score
        if abs(best - wm.pos) < 1.5:
            self.turn_to_angle(act, angle_of(wm.ball.pos - wm.pos))
        else:
            self.move_to(act, best)

    def _grid(self, region: tuple[float, float]) -> tuple[complex, ...]:
        """GetOpen's 5 x 5 candidate points at 15-85 % of the region (computed once per region)."""
        grid = self._grids.get(region)
        if grid is None:
            length, width = region
            grid = self._grids[region] = tuple(
                complex(-length / 2 + length * fx, -width / 2 + width * fy)
                for fx in GRID_FRACTIONS for fy in GRID_FRACTIONS)
        return grid

    def block_pass(self, act: Actions, k1: complex, kk: complex) -> None:
        """BlockPass(k): stand between the keeper with the ball and keeper k."""
        self.move_to(act, k1 + (kk - k1) * 0.5, angle_thr=15.0)

    def turn_to_ball(self, act: Actions) -> None:
        wm = self.wm
        self.turn_to_angle(act, angle_of(wm.ball.pos - wm.pos))


__all__ = ["Skills", "cycles_to_point", "INTERCEPT_HORIZON"]
