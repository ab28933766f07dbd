"""rcssserver's movement model as the players predict it (ball roll-out, kicks, dash reach).

The server adds noise; these are the expectations the skills plan with.
"""

from __future__ import annotations

import math
from bisect import bisect_left

from player.geometry import angle_of, norm_angle, polar
from player.params import Params


def kick_rate(p: Params, ball_rel: complex, body: float) -> float:
    """Effective kick power rate for a ball at ``ball_rel`` (relative position) and body angle."""
    d = abs(ball_rel)
    dir_diff = abs(norm_angle(angle_of(ball_rel) - body)) if d > 0 else 0.0
    r = p.kick_power_rate * (1.0 - 0.25 * dir_diff / 180.0
                             - 0.25 * (d - p.player_size - p.ball_size) / p.kickable_margin)
    return max(r, 0.0)


def ball_path(p: Params, pos: complex, vel: complex, n: int) -> list[complex]:
    """Ball positions after 0..n cycles with no kicks (decay only)."""
    out = [pos]
    append = out.append
    decay = p.ball_decay
    for _ in range(n):
        pos += vel
        vel *= decay
        append(pos)
    return out


class DashTable:
    """Distance covered after k full-power dashes from rest (straight line), for reach estimates."""

    def __init__(self, p: Params, n: int = 80) -> None:
        v = 0.0
        d = 0.0
        acc = min(p.maxpower * p.dash_power_rate * p.effort_max, p.player_accel_max)
        self.cum = [0.0]
        for _ in range(n):
            v = min(v + acc, p.player_speed_max)
            d += v
            v *= p.player_decay
            self.cum.append(d)

    def dashes_for(self, dist: float) -> int:
        """Fewest dashes that cover ``dist`` metres from rest."""
        if dist <= 0.0:
            return 0
        k = bisect_left(self.cum, dist)
        return k if k < len(self.cum) else len(self.cum) + int(dist - self.cum[-1]) + 1


def turns_needed(p: Params, angle_diff: float, speed: float) -> int:
    """Turns to face a direction ``angle_diff`` degrees away, given the current speed."""
    a = abs(angle_diff)
    if a <= 7.0:
        return 0
    first = p.maxmoment / (1.0 + p.inertia_moment * speed)
    if a <= first:
        return 1
    return 2


def cycles_to_point(p: Params, table: DashTable, pos: complex, vel: complex,
                    body: float | None, target: complex, reach: float) -> int:
    """Cycles for a player at ``pos`` to get within ``reach`` of ``target`` (turns + dashes).

    ``body`` None means unknown heading: assume it already faces the target.
    """
    pos1 = pos + vel  # rolled out one cycle: the first command acts from here
    d = abs(target - pos1) - reach
    if abs(target - pos) <= reach:
        return 0
    if d <= 0.0:
        return 1
    t = 0
    if body is not None:
        t = turns_needed(p, norm_angle(angle_of(target - pos1) - body), abs(vel))
    return t + table.dashes_for(d)


def first_intercept(p: Params, table: DashTable, path: list[complex], pos: complex, vel: complex,
                    body: float | None, reach: float) -> int | None:
    """Earliest cycle t at which the player can be within ``reach`` of the ball's path[t].

    Two cheap bounds skip most t before :func:`cycles_to_point`: running straight at full
    speed, and the dashes alone (``cycles_to_point`` counts at least ``dashes_for(d)`` cycles,
    which exceeds t exactly when d > cum[t]); neither skips a t that function would accept.
    The second is tried first, from the rolled-out position only: when it holds with a margin
    of the speed, the ball is out of reach now as well (triangle inequality).
    """
    vmax = p.player_speed_max
    pos1 = pos + vel
    speed = abs(vel)
    cum = table.cum
    last = len(cum) - 1
    for t, bp in enumerate(path):
        if t <= last:
            d1 = abs(bp - pos1) - reach
            if d1 > cum[t] and d1 > speed:
                continue  # more dashes than t, and not within reach now
        d0 = abs(bp - pos) - reach
        if d0 > vmax * (t + 1):
            continue  # unreachable even running straight at full speed
        if d0 > 0.0 and t <= last and d1 > cum[t]:
            continue
        if cycles_to_point(p, table, pos, vel, body, bp, reach) <= t:
            return t
    return None


def dash_power_to(p: Params, vel: complex, body: float, dist: float, effort: float) -> float:
    """Dash power that covers ``dist`` along the body this cycle (capped), given the velocity."""
    along = vel.real * math.cos(math.radians(body)) + vel.imag * math.sin(math.radians(body))
    want = min(dist, p.player_speed_max) - along
    return max(-p.maxpower, min(p.maxpower, want / (p.dash_power_rate * effort)))


def turn_moment(p: Params, angle: float, speed: float) -> float:
    """Turn command that rotates the body by ``angle`` degrees at the current speed."""
    return max(p.minmoment, min(p.maxmoment, angle * (1.0 + p.inertia_moment * speed)))


def apply_dash(p: Params, vel: complex, body: float, power: float, effort: float) -> complex:
    """Velocity after a dash is applied (before the move and the decay)."""
    acc = polar(abs(power) * p.dash_power_rate * effort, body if power >= 0 else body + 180.0)
    if abs(acc) > p.player_accel_max:
        acc *= p.player_accel_max / abs(acc)
    v = vel + acc
    s = abs(v)
    if s > p.player_speed_max:
        v *= p.player_speed_max / s
    return v
