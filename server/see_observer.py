"""The observing player's side of a see (rcssserver ``src/visualsenderplayer.cpp``): the
object names of each naming generation and :class:`Observer`, the per-message constants of one
observer (position, view cone, noise model, leave-out thresholds by version).

``server.see`` builds the message from these; an observer is kept per player
(``Player.observer``) and refreshed before each see.
"""

from __future__ import annotations

import math
from typing import Any

from protocol.landmarks import FLAGS, LINES
from protocol.see import ball_name, close_name, landmark_name, player_name
from server.see_math import (
    DEG2RAD, EPS, PI, RAD2DEG, SelfFocusDist, noisy_dist, normalize_angle,
)
from server.see_timing import view_angle

_sqrt = math.sqrt
_atan2 = math.atan2

# Fixed thresholds rcssserver uses for clients before v18 (Player::Player).
_OLD_UNUM_FAR, _OLD_UNUM_TOO_FAR = 20.0, 40.0
_OLD_TEAM_FAR, _OLD_TEAM_TOO_FAR = 40.0, 60.0


class _Names:
    """Object names for one naming generation (v6+ short, v1-v5 long), as ``protocol.see``
    names them, in parentheses."""

    __slots__ = ("flags", "flag_close", "ball", "ball_close", "player_close", "lines",
                 "too_far", "far_fmt", "version", "flags_new", "flags_old", "full_names")

    def __init__(self, short: bool) -> None:
        self.version = v = 6 if short else 5
        self.flags = tuple(f"({landmark_name(f, v)})" for f in FLAGS)
        self.flag_close = tuple(f"({close_name(f.name[0].upper(), v)})" for f in FLAGS)
        self.ball = f"({ball_name(v)})"
        self.ball_close = f"({close_name('B', v)})"
        self.player_close = f"({close_name('P', v)})"
        self.lines = tuple(f"({landmark_name(ln, v)})" for ln in LINES)
        self.too_far = f"({player_name(v)})"
        self.far_fmt = f"({player_name(v, '%s')})"
        """A player seen with his team only (team names hold no ``%``: rcssserver's init)."""
        table = [(f.x, f.y, n, c, f.version) for f, n, c in zip(FLAGS, self.flags, self.flag_close)]
        self.flags_new = tuple(t[:4] for t in table)
        self.flags_old = tuple(t[:4] for t in table if t[4] < 4)
        self.full_names: dict[tuple[str, int, bool], str] = {}
        """(team as shown, unum, goalie) -> the player's full name, memoised."""

    def full(self, team: str, unum: int, goalie: bool) -> str:
        """A player seen with his team and number."""
        return f"({player_name(self.version, team, unum, goalie)})"


_SHORT = _Names(True)
_LONG = _Names(False)
_LAND_CACHE: dict[float, SelfFocusDist] = {}
_OBJ_CACHE: dict[float, SelfFocusDist] = {}


def _memo(cache: dict[float, SelfFocusDist], q: float) -> SelfFocusDist:
    m = cache.get(q)
    if m is None:
        m = cache[q] = SelfFocusDist(q)
    return m

class Observer:
    """Per-message constants of the observing player.  One is kept per player
    (``Player.observer``): what follows from its type, version and noise model is set when
    those change (``__init__``), the rest before each message (``refresh``)."""

    __slots__ = ("x", "y", "vx", "vy", "body", "head", "half", "rnd", "high", "version",
                 "names", "fx", "fy", "self_focus", "gauss", "land_q", "obj_q", "land_memo",
                 "obj_memo", "vis_dist", "land_max", "ball_max", "player_max", "flag_far",
                 "flag_too", "ball_far", "ball_too", "unum_far", "unum_too", "team_far",
                 "team_too", "side", "pt", "land_rate", "land_frate", "obj_rate", "obj_frate",
                 "sp", "wrap", "land_cache", "obj_cache")

    def __init__(self, sp: Any, p: Any) -> None:
        self.sp = sp
        self.version = v = p.version
        self.rnd = v >= 7.0
        self.names = _SHORT if v >= 6.0 else _LONG
        self.side = p.side
        pt = p.ptype
        self.pt = pt
        self.gauss = bool(p.gaussian_see)
        self.land_q = sp.quantize_step_l
        self.obj_q = sp.quantize_step
        self.land_memo = _memo(_LAND_CACHE, self.land_q)
        self.obj_memo = _memo(_OBJ_CACHE, self.obj_q)
        self.vis_dist = sp.visible_distance
        self.land_max = pt.flag_max_observation_length
        self.ball_max = pt.ball_max_observation_length
        self.player_max = pt.player_max_observation_length
        self.land_rate, self.land_frate = pt.land_dist_noise_rate, pt.land_focus_dist_noise_rate
        self.obj_rate, self.obj_frate = pt.dist_noise_rate, pt.focus_dist_noise_rate
        if v >= 18.0:
            self.flag_far, self.flag_too = pt.flag_chg_far_length, pt.flag_chg_too_far_length
            self.ball_far, self.ball_too = pt.ball_vel_far_length, pt.ball_vel_too_far_length
            self.unum_far, self.unum_too = pt.unum_far_length, pt.unum_too_far_length
            self.team_far, self.team_too = pt.team_far_length, pt.team_too_far_length
        else:
            self.flag_far = self.ball_far = self.unum_far = _OLD_UNUM_FAR
            self.flag_too = self.ball_too = self.unum_too = _OLD_UNUM_TOO_FAR
            self.team_far, self.team_too = _OLD_TEAM_FAR, _OLD_TEAM_TOO_FAR
            self.self_focus = True

    def fits(self, sp: Any, p: Any) -> bool:
        """Still this player's observer (same parameters, type, version, noise model)?"""
        return (self.pt is p.ptype and self.sp is sp and self.version == p.version
                and self.gauss == p.gaussian_see)

    def refresh(self, sp: Any, p: Any) -> None:
        """The observer's state now: position, velocity, angles, view mode, focus point."""
        self.x = x = p.x
        self.y = y = p.y
        self.vx, self.vy = p.vx, p.vy
        self.body = body = p.angle_body
        self.head = head = p.angle_neck
        self.half = view_angle(sp, p) * 0.5
        self.high = p.view_quality == "high"
        if self.version >= 18.0:
            fd = p.focus_dist
            self.self_focus = fd == 0.0
            if self.self_focus:
                self.fx, self.fy = x, y
            else:
                a = normalize_angle(body + head + p.focus_dir * DEG2RAD)
                self.fx = x + fd * math.cos(a)
                self.fy = y + fd * math.sin(a)
        else:
            self.fx, self.fy = x, y
        # body or head outside [-pi, pi]: the directions need _rel_dir's fmod branches
        self.wrap = not (-PI <= body <= PI and -PI <= head <= PI)
        # the noise-free distance texts by quantised log distance, when the focus is the self
        # (keyed by ln(d) / q: none without quantisation, q = 0)
        exact = self.self_focus and not self.gauss
        self.land_cache = self.land_memo.cache if exact and self.land_q >= EPS else None
        self.obj_cache = self.obj_memo.cache if exact and self.obj_q >= EPS else None

    def deg(self, rad: float) -> int:
        return round(rad * RAD2DEG) if self.rnd else int(rad * RAD2DEG)

    def dist(self, ox: float, oy: float, d: float, landmark: bool, rng: Any) -> tuple[float, str]:
        """Noisy distance of an object at (ox, oy), true distance d, and its text."""
        if self.gauss:
            fdx, fdy = ox - self.fx, oy - self.fy
            f = _sqrt(fdx * fdx + fdy * fdy)
            rate, frate = (self.land_rate, self.land_frate) if landmark else (self.obj_rate,
                                                                              self.obj_frate)
            v = rng.gauss(d, d * rate + f * frate)
            v = v if v > 0.0 else 0.0
            return v, "%g" % v
        if self.self_focus:
            return (self.land_memo if landmark else self.obj_memo).get(d)
        fdx, fdy = ox - self.fx, oy - self.fy
        f = _sqrt(fdx * fdx + fdy * fdy)
        v = noisy_dist(d, f, self.land_q if landmark else self.obj_q)
        return v, "%g" % v


def rel_dir(o: Observer, dx: float, dy: float) -> float:
    """Direction of (dx, dy) relative to the observer's head (rcssserver's ``calcRadDir``)."""
    th = _atan2(dy, dx) if (dx != 0.0 or dy != 0.0) else 0.0
    return normalize_angle(normalize_angle(th - o.body) - o.head)

