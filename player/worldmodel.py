"""A player's belief about the field: itself, the ball, teammates and opponents.

Positions are complex numbers in rcssserver's world frame (no mirroring for the right side: the
keepaway region is centred on the origin).  Each cycle the model first rolls every object forward
with the server's motion model (and the player's own last commands), then corrects it with what
sense_body and see report.  Distances in a see are quantised (rcssserver
``src/visualsenderplayer.cpp``); an observation is used as the feasible set it stands for: a
prediction that lies inside that set is kept, one outside is moved to its nearest point (or replaced
when far off).
"""

from __future__ import annotations

import math

from protocol.coach import KEEPAWAY_END

from player.confidence import ConfidenceRule
from player.geometry import DEG, angle_of, norm_angle, polar
from player.params import Params
from player.physics import apply_dash, turn_moment  # noqa: F401  (turn_moment used by skills)
from player.sense import See, SenseBody

NEVER = -10**9
KICK_AGE = 2


class Mobile:
    """A moving object's estimate."""

    __slots__ = ("pos", "vel", "seen", "vel_seen", "body", "body_seen", "unum")

    def __init__(self, unum: int = 0) -> None:
        self.pos = 0j
        self.vel = 0j
        self.seen = NEVER
        self.vel_seen = NEVER  # last see that gave its velocity (UvA's timeChangeInformation)
        self.body: float | None = None
        self.body_seen = NEVER
        self.unum = unum


_TURN_UP = complex(math.cos(0.5 * DEG), math.sin(0.5 * DEG))
"""A rotation by +0.5 degrees (half the direction quantum of a see)."""


def _feasible(pred_rel: complex, dist: float, e: complex, lo_f: float, hi_f: float) -> complex:
    """Nearest point to ``pred_rel`` consistent with a quantised (dist, global dir) observation.

    ``e`` is the unit vector of the observed direction, ``lo_f``/``hi_f`` the distance band's
    factors exp(-q/2)/exp(q/2) for quantize step q.
    """
    lo = max(0.0, (dist - 0.05) * lo_f)
    hi = (dist + 0.05) * hi_f
    d = abs(pred_rel)
    obs = dist * e
    if d == 0.0 or abs(pred_rel - obs) > 2.0 * (hi - lo) + 0.05 * dist + 0.2:
        return obs
    dc = min(max(d, lo), hi)
    da = angle_of(pred_rel * e.conjugate())  # the prediction's direction from the observed one
    if da > 0.5:
        return dc * e * _TURN_UP
    if da < -0.5:
        return dc * e * _TURN_UP.conjugate()
    return pred_rel * (dc / d)


_TRIG = {float(a): (math.cos(a * DEG), math.sin(a * DEG)) for a in range(-180, 181) if a}
"""cos and sin of the whole-degree directions a see reports (0 left out: -0.0 keeps its sign)."""


class WorldModel:
    """Belief state of one player; updated from parsed messages, queried by skills and agents."""

    def __init__(self, params: Params, team: str, n_mates: int, n_opps: int,
                 rule: ConfidenceRule) -> None:
        self.p = params
        self.team = team
        self.rule = rule
        self.unum = 0
        self.side = "l"
        self.time = 0
        self.pos = 0j
        self.vel = 0j
        self.body = 0.0
        self.neck = 0.0
        self.effort = 1.0
        self.pos_var = 1e6
        self.localized = NEVER
        self.ball = Mobile()
        self.mates = {u: Mobile(u) for u in range(1, n_mates + 1)}
        self.opps = {u: Mobile(u) for u in range(1, n_opps + 1)}
        self._players = (*self.mates.values(), *self.opps.values())
        self._band = (math.nan, 1.0, 1.0)  # on_see's distance band for a quantize step
        self.new_episode = False
        self.reset_time = NEVER
        """The cycle of the last episode reset (a team-mate's say heard then predates it)."""
        self.game_over = False
        """The coach said the run's last episode is over (protocol.coach.KEEPAWAY_END)."""
        self.play_on = False
        self.last_see = NEVER
        self._dash = None     # (power, dir) sent this cycle
        self._turn = 0.0
        self._neck = 0.0
        self._kick = 0j       # expected ball acceleration from my kick this cycle
        self._kick_sent = False
        self._kick_count = -1
        self.set_thresholds()

    # ------------------------------------------------------------------ confidence
    def set_thresholds(self) -> None:
        self.player_age = self.rule.max_age(self.rule.player_thr)
        self.ball_age = self.rule.max_age(self.rule.ball_thr)

    def conf(self, o: Mobile) -> float:
        return self.rule.value(self.time - o.seen)

    def player_ok(self, o: Mobile) -> bool:
        return self.time - o.seen <= self.player_age

    def ball_ok(self) -> bool:
        return self.time - self.ball.seen <= self.ball_age

    # ------------------------------------------------------------------ own commands
    def note_commands(self, dash: tuple | None, turn: float, neck: float, kick: complex) -> None:
        """Remember this cycle's commands so the next prediction includes their effect."""
        self._dash = dash
        self._turn = turn
        self._neck = neck
        self._kick = kick
        self._kick_sent = bool(kick)

    # ------------------------------------------------------------------ prediction
    def _advance(self, cycles: int) -> None:
        p = self.p
        if cycles > 0:  # my commands act in the first cycle
            if self._turn:
                self.body = norm_angle(self.body + self._turn / (1.0 + p.inertia_moment * abs(self.vel)))
            if self._neck:
                self.neck = max(p.minneckang, min(p.maxneckang, self.neck + self._neck))
            if self._dash is not None:
                self.vel = self.vel_after_dash(self._dash)
            if self._kick:
                acc = self._kick
                if abs(acc) > p.ball_accel_max:
                    acc *= p.ball_accel_max / abs(acc)
                v = self.ball.vel + acc
                if abs(v) > p.ball_speed_max:
                    v *= p.ball_speed_max / abs(v)
                self.ball.vel = v
        player_decay = p.player_decay
        ball_decay = p.ball_decay
        b = self.ball
        for _ in range(cycles):
            self.pos += self.vel
            self.vel *= player_decay
            self.pos_var += 0.003 + (0.1 * abs(self.vel)) ** 2
            b.pos += b.vel
            b.vel *= ball_decay
            self._collide(b)
            for o in self._players:
                o.pos += o.vel
                o.vel *= player_decay
        self._dash = None
        self._turn = self._neck = 0.0
        self._kick = 0j

    def vel_after_dash(self, dash: tuple[float, float]) -> complex:
        """My velocity once ``dash`` (power, direction) is applied, before the move."""
        power, ddir = dash
        rate = 1.0 if ddir == 0 else (0.7 if abs(ddir) >= 180 else 0.4)
        return apply_dash(self.p, self.vel, self.body + ddir, power * rate, self.effort)

    def _collide(self, b: Mobile) -> None:
        """rcssserver's ball-player collision: overlap pushes the ball out, velocity x -0.1."""
        rel = b.pos - self.pos
        d = abs(rel)
        r = self.p.player_size + self.p.ball_size
        if d < r:
            b.pos = self.pos + (rel / d * r if d > 1e-9 else polar(r, self.body))
            b.vel *= -0.1

    # ------------------------------------------------------------------ sensors
    def on_sense_body(self, sb: SenseBody) -> None:
        if sb.time > self.time:
            self._advance(sb.time - self.time)
            self.time = sb.time
        elif sb.time < self.time:  # server restarted or reset its clock
            self.time = sb.time
        if abs(self.neck - sb.head_angle) >= 1.0:
            self.neck = sb.head_angle
        self.effort = sb.effort
        kicks = sb.kick
        if self._kick_sent and kicks == self._kick_count:
            self.ball.seen = NEVER  # the kick missed: the ball is not where I believed
        self._kick_sent = False
        self._kick_count = kicks
        if sb.ball_collision:  # the ball bounced off me: it is at my edge, almost still
            b = self.ball
            rel = b.pos - self.pos
            r = self.p.player_size + self.p.ball_size
            if abs(rel) > r + 0.05:
                b.pos = self.pos + (rel / abs(rel) * r if abs(rel) > 1e-9 else polar(r, self.body))
                b.vel *= -0.1
        self.vel = polar(sb.speed, self.body + self.neck + sb.speed_dir)

    def on_see(self, s: See) -> None:
        if s.time > self.time:  # a see before this cycle's sense_body (old clients)
            self._advance(s.time - self.time)
            self.time = s.time
        self.last_see = s.time
        self._localize(s)
        head = self.body + self.neck
        now = self.time
        q = self.p.quantize_step
        band = self._band
        if band[0] != q:
            band = self._band = (q, math.exp(-q / 2), math.exp(q / 2))
        if s.ball is not None:
            dist, d, dchg, dirchg, _close = s.ball
            self._update_obj(self.ball, dist, head + d, dchg, dirchg, now, band)
        if s.players:
            self._update_players(s.players, head, now, band)

    def _update_obj(self, o: Mobile, dist: float, dirg: float, dchg, dirchg, now: int,
                    band: tuple[float, float, float]) -> None:
        """``band``: (quantize step q, exp(-q/2), exp(q/2)), the distance band's factors."""
        fresh = now - o.seen <= 3
        a = dirg * DEG
        e = complex(math.cos(a), math.sin(a))
        rel = _feasible(o.pos - self.pos, dist, e, band[1], band[2]) if fresh else dist * e
        newpos = self.pos + rel
        if dchg is not None:
            o.vel_seen = now
            obs_v = self.vel + e * complex(dchg, dirchg * DEG * dist)
            if fresh:
                tol = 0.012 * dist + 0.03
                dv = obs_v - o.vel
                o.vel = obs_v if abs(dv) > 2 * tol else o.vel + 0.5 * dv
            else:
                o.vel = obs_v
        elif fresh and now > o.seen:
            jump = newpos - o.pos
            if abs(jump) > 0.3 * (now - o.seen) + 0.1 * dist:
                o.vel = jump / (now - o.seen) * (self.p.ball_decay if o is self.ball else 0.0)
        elif not fresh:
            o.vel = 0j
        o.pos = newpos
        o.seen = now

    def _update_players(self, seen: list, head: float, now: int,
                        band: tuple[float, float, float]) -> None:
        taken = set()
        pending = []
        update = self._update_obj
        for sp in seen:
            team, unum, dist, d, dchg, dirchg, body, _close = sp
            if team is not None and unum:
                mine = team == self.team
                o = (self.mates if mine else self.opps).get(unum)
                if o is None or (mine and unum == self.unum):
                    continue
                taken.add(id(o))
                update(o, dist, head + d, dchg, dirchg, now, band)
                if body is not None:
                    o.body = norm_angle(head + body)
                    o.body_seen = now
            else:
                pending.append(sp)
        for sp in pending:
            pos = self.pos + polar(sp.dist, head + sp.dir)
            if sp.team is None:
                cands = [o for o in self.mates.values() if o.unum != self.unum]
                cands += list(self.opps.values())
            else:
                table = self.mates if sp.team == self.team else self.opps
                cands = [o for o in table.values() if not (table is self.mates and o.unum == self.unum)]
            best = None
            bestd = 1e9
            for o in cands:
                if id(o) in taken:
                    continue
                d = abs(o.pos - pos) if o.seen > NEVER else 50.0 + o.unum
                if d < bestd:
                    best, bestd = o, d
            if best is None or (sp.team is None and bestd > 5.0):
                continue
            taken.add(id(best))
            self._update_obj(best, sp.dist, head + sp.dir, None, None, now, band)

    def _localize(self, s: See) -> None:
        """Position and head direction from the seen flags (weighted 2-D Procrustes fit).

        One pass: the centred sums of the fit come from the raw ones (sum w*conj(l)*f - W*conj(lc)*fc
        and sum w*|l|^2 - W*|lc|^2), so no per-flag list is built.
        """
        fl = s.flags
        if not fl:
            return
        cos, sin = math.cos, math.sin
        trig = _TRIG.get
        sw = swd2 = 0.0
        lc = fc = cross = 0j
        for pos, d, a in fl:
            w = 1.0 / (0.005 * d + 0.02) ** 2
            cs = trig(a)
            if cs is None:
                a *= DEG
                cs = cos(a), sin(a)
            lp = complex(d * cs[0], d * cs[1])
            sw += w
            wl = w * lp
            lc += wl
            fc += w * pos
            cross += wl.conjugate() * pos
            swd2 += w * d * d
        lc /= sw
        fc /= sw
        head = self.body + self.neck
        if len(fl) >= 2:
            s_ = cross - sw * lc.conjugate() * fc
            if (swd2 - sw * (lc.real * lc.real + lc.imag * lc.imag)) / sw > 4.0 and s_ != 0:
                head = angle_of(s_)
        obs = fc - polar(1.0, head) * lc
        var_obs = 1.0 / sw
        if abs(obs - self.pos) > 1.0 or self.pos_var > 1e3:
            self.pos = obs
            self.pos_var = var_obs
        else:
            k = self.pos_var / (self.pos_var + var_obs)
            self.pos += k * (obs - self.pos)
            self.pos_var = (1 - k) * self.pos_var
        self.body = norm_angle(head - self.neck)
        self.localized = s.time

    # ------------------------------------------------------------------ hear
    def hear_ball(self, pos: complex, vel: complex, cycles: int, age: int) -> bool:
        """A team-mate's ball (``--say on``), said ``cycles`` old and rolled on to now, taken as
        information ``age`` cycles old.  keepaway 0.6 (``WMBallInfo::process``,
        ``processPerfectHearInfoBall``) takes it when my ball is unknown since the reset, or
        farther than 3 m and its velocity not seen for over 3 cycles (or for over ``cycles``
        with a heard velocity 0.3 off mine); and then only if mine is older or the velocities
        differ by more than 0.3."""
        b = self.ball
        now = self.time
        far = abs(b.pos - self.pos) > 3.0
        off = abs(vel - b.vel) > 0.3
        if not (b.seen == NEVER or (far and (b.vel_seen < now - 3
                                              or (b.vel_seen < now - cycles and off)))):
            return False
        if now - b.seen <= age and not off:
            return False
        b.pos, b.vel, b.seen = pos, vel, now - age
        return True

    def hear_player(self, o: Mobile, pos: complex, age: int) -> bool:
        """A team-mate's report of player ``o``, ``age`` cycles old: taken if mine is older,
        at rest (keepaway 0.6 ``processPerfectHearInfo``)."""
        if self.time - o.seen <= age:
            return False
        o.pos, o.vel, o.seen = pos, 0j, self.time - age
        return True

    # ------------------------------------------------------------------ referee
    def on_referee(self, text: str) -> None:
        if text.startswith("training"):
            self.on_trainer(text)
        elif text == "play_on":
            self.play_on = True

    def on_trainer(self, text: str) -> None:
        """A trainer message: the original players treat any as an episode reset (keepaway 0.6
        ``SenseHandler.cc`` ``analyzeTrainerMessage``); the coach's end message also ends the
        game."""
        self.reset_episode()
        if text.strip('"') == KEEPAWAY_END:
            self.game_over = True

    def reset_episode(self) -> None:
        """Everything was moved by the referee: forget it (keepaway 0.6
        ``WorldModel::resetEpisode``)."""
        self.new_episode = True
        self.reset_time = self.time
        self.ball.seen = NEVER
        self.ball.vel = 0j
        for o in self._players:
            o.seen = NEVER
            o.body_seen = NEVER
            o.vel = 0j
        self.vel = 0j
        self.pos_var = 1e6

    # ------------------------------------------------------------------ queries
    def next_pos(self) -> complex:
        return self.pos + self.vel

    def ball_rel(self) -> complex:
        return self.ball.pos - self.pos

    def kickable(self) -> bool:
        """The ball is within kick range (by a fresh estimate: at most KICK_AGE cycles old)."""
        return (self.time - self.ball.seen <= KICK_AGE
                and abs(self.ball.pos - self.pos) < self.p.kickable_area)

    def usable_mates(self) -> list[Mobile]:
        now, age, me = self.time, self.player_age, self.unum  # player_ok, written out
        return [o for o in self.mates.values() if o.unum != me and now - o.seen <= age]

    def usable_opps(self) -> list[Mobile]:
        now, age = self.time, self.player_age
        return [o for o in self.opps.values() if now - o.seen <= age]
