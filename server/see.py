"""The player's visual sensor: ``see_message(world, player, rng) -> bytes`` (rcssserver
``src/visualsenderplayer.cpp``).

A faithful re-implementation of rcssserver 19's ``VisualSenderPlayerV1..V18`` with the default
``QuantizeObservation`` noise model (and ``GaussianObservation`` after ``(gaussian_see)``):

* objects in rcssserver's order: flags and goals (landmark table order; the outer ``t/b/l/r``
  flags only for clients >= v4), the ball, the other enabled players (l1..l11, r1..r11), lines
  (``l r t b`` order, at most one from inside the pitch and two from outside);
* an object is seen when ``|direction from the head| < view_angle / 2`` and its true distance is
  below the type's ``*_max_observation_length``; otherwise, within ``visible_distance`` (3 m, all
  around) it comes with the capital close name ``(F) (G) (B) (P)`` and distance/direction only;
* distances are log-quantised (``quantize_step`` 0.1 for ball and players, ``quantize_step_l``
  0.01 for landmarks and lines) and rounded to 0.1; directions are degrees relative to the head,
  ``rint`` for v7+, truncated before;
* random leaving-out (a Bernoulli draw on ``rng.random()`` per object, in message order):
  DIST_CHG/DIR_CHG of flags and ball between 20 and 40 m, a player's team between 40 and 60 m
  (v18+: the type's team_far/too_far, 125.096 by default, i.e. never) and otherwise his number
  between 20 and 40 m; the velocity fields, body and head directions of a player only come with
  his number;
* fields by version: v4 body direction, v5 head direction, v8 pointing direction (normal noise,
  ``rng.gauss``) and ``t`` (tackling), v13 ``k`` (kicked this cycle) instead of ``t``; v6+ short
  names, v1-v5 long names; low quality (timer mode only) sends directions only;
* v18+: the focus point (``change_focus``) enters the noisy distance.

``rng`` is a ``random.Random``, or anything with its ``random`` and ``gauss`` (the server passes
``world.rng_see``).  The observer's names and per-message constants are
``server.see_observer``'s; its view mode is read from ``Player.view_width/view_quality/synch_see``; ``server.see_timing`` says
when a see is due.  Everything is computed from the committed state of the last step (``x, y,
vx, vy, body, neck``); view width and quality are those in force when the message is built.
"""

from __future__ import annotations

import math
from typing import Any

from protocol.landmarks import LINES, PITCH_LENGTH, PITCH_WIDTH
from server.see_math import DEG2RAD, EPS, INT_TEXT, PI, RAD2DEG, TWO_PI, itext, normalize_angle, quantize
from server.see_observer import Observer, rel_dir

_INT_TEXT = INT_TEXT
_sqrt = math.sqrt
_copysign = math.copysign
_atan2 = math.atan2
_log = math.log
_exp = math.exp
_HALF_PI = PI * 0.5
_HALF_LEN = PITCH_LENGTH * 0.5
_HALF_WID = PITCH_WIDTH * 0.5
_POINT_MIN_NOISE = 2.5 * DEG2RAD * 0.5


def _omit(noisy: float, far: float, too_far: float, rng: Any) -> bool:
    """rcssserver's ``decide((noisy - far) / (too_far - far))``: leave the field out?"""
    return noisy > far and (noisy >= too_far or rng.random() < (noisy - far) / (too_far - far))


_DIR_CHG_TEXT: dict[int, str] = {}
_DIST_CHG_TEXT: dict[tuple[float, int], str] = {}
_TEXT_CACHE_MAX = 1 << 11
"""Entries of each text cache (emptied when full): a few hundred KB at most."""


def _chg(ovx: float, ovy: float, dx: float, dy: float, d: float, noisy: float,
         gaussian: bool) -> str:
    """`` DIST_CHG DIR_CHG`` of an object with velocity relative to the observer (ovx, ovy).

    ``DIR_CHG = Quantize(deg(tangential / d), 0.1)`` (exact 0 stays ``0``) and
    ``DIST_CHG = noisy * Quantize(radial / d, 0.02)``; the texts are memoised by the integer
    steps, keeping rcssserver's ``-0``.
    """
    if d == 0.0:
        return " 0 0"
    ex = dx / d
    ey = dy / d
    dist_chg = ovx * ex + ovy * ey
    dir_chg = (ovy * ex - ovx * ey) / d * RAD2DEG
    if gaussian:
        dir_chg = 0.0 if dir_chg == 0.0 else quantize(dir_chg, 0.1)
        return " %g %g" % (quantize(dist_chg * (noisy / d), 0.01), dir_chg)
    if dir_chg == 0.0:
        dir_text = "0"
    else:
        k = round(dir_chg / 0.1)
        if k:
            dir_text = _DIR_CHG_TEXT.get(k)
            if dir_text is None:
                if len(_DIR_CHG_TEXT) >= _TEXT_CACHE_MAX:
                    _DIR_CHG_TEXT.clear()
                dir_text = _DIR_CHG_TEXT[k] = "%g" % (k * 0.1)
        else:
            dir_text = "-0" if dir_chg < 0.0 else "0"
    ratio = dist_chg / d
    k = round(ratio / 0.02)
    if k:
        key = (noisy, k)
        dist_text = _DIST_CHG_TEXT.get(key)
        if dist_text is None:
            if len(_DIST_CHG_TEXT) >= _TEXT_CACHE_MAX:
                _DIST_CHG_TEXT.clear()
            dist_text = _DIST_CHG_TEXT[key] = "%g" % (noisy * (k * 0.02))
    else:  # noisy * (+-0.0): noisy >= 0, so the sign is the ratio's
        dist_text = "-0" if _copysign(1.0, ratio) < 0.0 else "0"
    return f" {dist_text} {dir_text}"



# Flags that may be seen, per (flag table, cone, near zone, 2 m cell, 10 degree head bin): a
# superset of the flags in the cone or the near zone from any point of the cell with any head
# direction of the bin, in table order.  The exact rcssserver test in ``_flags`` then runs on
# ~25 flags instead of 55, with the same result.  Widening the cone by half a bin and moving
# its apex back by r / sin(half angle) (r: the cell's half diagonal) covers every observer of
# the cell, so a miss costs no more than one plain pre-test of the 55 flags.
_CELL = 2.0
_BINS = 36
_BIN = TWO_PI / _BINS
_CELL_R = _CELL * 0.5 * math.sqrt(2.0) * (1.0 + 1e-9) + 1e-9
_SPAN = 1 << 12
"""Cell rows per column in a cell's integer key; cells with |cy| >= _SPAN / 2 are not cached."""
_CONES: dict[tuple, dict[int, tuple]] = {}
"""(table id, half angle, near) -> cell and bin key -> candidates.  Integer keys (~70 bytes an
entry) and the bound below keep it under 1 MB: a 3v2 game in a 20 m region visits ~5000 keys,
a whole pitch ~120000, and a cache that kept growing would show as server RSS growth."""
_SHARED: dict[tuple, tuple] = {}
_CANDIDATES_MAX = 1 << 13
_stored = 0


def _candidates(table: tuple, half: float, near: float, px: float, py: float,
                hdir: float) -> tuple:
    """The flags of ``table`` that may be seen from (px, py) with head direction ``hdir``."""
    global _stored
    cx = math.floor(px / _CELL)
    cy = math.floor(py / _CELL)
    k = int((hdir % TWO_PI) / _BIN) % _BINS
    cone = _CONES.get((id(table), half, near))
    if cone is None:
        cone = _CONES[(id(table), half, near)] = {}
    key = (cx * _SPAN + cy) * _BINS + k
    hit = cone.get(key)
    if hit is not None:
        return hit
    wide = half + _BIN * 0.5 + 1e-6
    if wide >= _HALF_PI - 1e-3:
        hit = table
    else:
        ccx, ccy = (cx + 0.5) * _CELL, (cy + 0.5) * _CELL
        ux, uy = math.cos((k + 0.5) * _BIN), math.sin((k + 0.5) * _BIN)
        back = _CELL_R / math.sin(wide)
        ax, ay = ccx - back * ux, ccy - back * uy
        tan_w = math.tan(wide)
        near2 = (near + _CELL_R) ** 2 * (1.0 + 1e-9)
        out = []
        for entry in table:
            fx, fy = entry[0], entry[1]
            fwd = (fx - ax) * ux + (fy - ay) * uy
            side = (fy - ay) * ux - (fx - ax) * uy
            if fwd > 0.0 and -tan_w * fwd < side < tan_w * fwd:
                out.append(entry)
            elif (fx - ccx) ** 2 + (fy - ccy) ** 2 <= near2:
                out.append(entry)
        hit = tuple(out)
    if not -_SPAN < 2 * cy < _SPAN:
        return hit
    if _stored >= _CANDIDATES_MAX:
        _CONES.clear()
        _SHARED.clear()
        _stored = 0
        cone = _CONES[(id(table), half, near)] = {}
    _stored += 1
    hit = cone[key] = _SHARED.setdefault(hit, hit)  # neighbouring cells share sets
    return hit


def _flags(o: Observer, out: list[str], rng: Any) -> None:
    names = o.names
    px, py = o.x, o.y
    half, vmax, near = o.half, o.land_max, o.vis_dist
    near2 = near * near * (1.0 + 1e-9)
    high = o.high
    memo = o.land_cache
    lq = o.land_q
    body, head = o.body, o.head
    wrap = o.wrap
    rnd = o.rnd
    ffar, ftoo = o.flag_far, o.flag_too
    fspan = ftoo - ffar
    rand = rng.random
    mvx, mvy = 0.0 - o.vx, 0.0 - o.vy
    table = names.flags_new if o.version >= 4.0 else names.flags_old
    for fx, fy, name, close in _candidates(table, half, near, px, py, body + head):
        dx = fx - px
        dy = fy - py
        d2 = dx * dx + dy * dy
        d = _sqrt(d2)
        if d >= vmax and d2 > near2:
            continue
        if wrap:
            a = rel_dir(o, dx, dy)
        else:  # the same without the fmod branches, which cannot trigger here
            a = _atan2(dy, dx) - body  # dx = dy = +0.0 gives 0, as PVector::th()
            if a < -PI:
                a += TWO_PI
            elif a > PI:
                a -= TWO_PI
            a -= head
            if a < -PI:
                a += TWO_PI
            elif a > PI:
                a -= TWO_PI
        seen = -half < a < half and d < vmax
        if not seen and d > near:
            continue
        dtext = _INT_TEXT[(round(a * RAD2DEG) if rnd else int(a * RAD2DEG)) + 360]
        if not high:
            out.append(" (%s %s)" % (name if seen else close, dtext))
            continue
        hit = memo.get(round(_log(d + EPS) / lq)) if memo is not None else None
        noisy, ntext = hit if hit is not None else o.dist(fx, fy, d, True, rng)
        if not seen:
            out.append(" (%s %s %s)" % (close, ntext, dtext))
        elif noisy <= ffar or (noisy < ftoo and rand() >= (noisy - ffar) / fspan):  # _omit
            out.append(" (%s %s %s%s)" % (name, ntext, dtext,
                                         _chg(mvx, mvy, dx, dy, d, noisy, o.gauss)))
        else:
            out.append(" (%s %s %s)" % (name, ntext, dtext))


def _ball(o: Observer, ball: Any, out: list[str], rng: Any) -> None:
    names = o.names
    dx = ball.x - o.x
    dy = ball.y - o.y
    d = _sqrt(dx * dx + dy * dy)
    ang = rel_dir(o, dx, dy)
    seen = -o.half < ang < o.half and d < o.ball_max
    if not seen and d > o.vis_dist:
        return
    if not o.high:
        out.append(" (%s %s)" % (names.ball if seen else names.ball_close, itext(o.deg(ang))))
        return
    noisy, ntext = o.dist(ball.x, ball.y, d, False, rng)
    if not seen:
        out.append(" (%s %s %s)" % (names.ball_close, ntext, itext(o.deg(ang))))
    elif _omit(noisy, o.ball_far, o.ball_too, rng):
        out.append(" (%s %s %s)" % (names.ball, ntext, itext(o.deg(ang))))
    else:
        out.append(" (%s %s %s%s)" % (names.ball, ntext, itext(o.deg(ang)),
                                     _chg(ball.vx - o.vx, ball.vy - o.vy, dx, dy, d, noisy,
                                          o.gauss)))


def _point_dir(o: Observer, q: Any, d: float, rng: Any) -> str:
    """`` POINT_DIR`` while ``q`` points (v8+), with rcssserver's distance-dependent noise."""
    dx = q.arm_tx - q.x
    dy = q.arm_ty - q.y
    qhead = q.angle_body + q.angle_neck
    rel = (_atan2(dy, dx) if (dx != 0.0 or dy != 0.0) else 0.0) - qhead
    rel = _atan2(math.sin(rel), math.cos(rel))
    direction = rel + q.angle_neck + q.angle_body - o.body - o.head
    sigma = (d / o.pt.team_too_far_length) ** 4 * (PI - _POINT_MIN_NOISE) + _POINT_MIN_NOISE
    return " " + itext(o.deg(normalize_angle(rng.gauss(direction, sigma))))


def _state_flag(o: Observer, q: Any) -> str:
    """Trailing `` t`` (tackling, v8+) or `` k`` (kicked, v13+)."""
    if q.tackle_expires > 0:
        return " t"
    if o.version >= 13.0 and q.kicked:
        return " k"
    return ""


def _players(o: Observer, world: Any, me: Any, out: list[str], rng: Any) -> None:
    names = o.names
    sp = world.sp
    v = o.version
    px, py, half, pmax, near, high = o.x, o.y, o.half, o.player_max, o.vis_dist, o.high
    memo = o.obj_cache
    oq = o.obj_q
    rnd = o.rnd
    obody, ohead = o.body, o.head
    wrap = o.wrap
    ovx, ovy = o.vx, o.vy
    tfar, ttoo, ufar, utoo = o.team_far, o.team_too, o.unum_far, o.unum_too
    oside = o.side
    # _team_name: fixed_teamname_l/r hides the opponents' real name
    opp_fixed = sp.fixed_teamname_r if oside == "l" else sp.fixed_teamname_l
    full_names = names.full_names
    for q in world.on_pitch:
        if q is me:
            continue
        dx = q.x - px
        dy = q.y - py
        d = _sqrt(dx * dx + dy * dy)
        if wrap:
            ang = rel_dir(o, dx, dy)
        else:  # rel_dir without the fmod branches, which cannot trigger here (as in _flags)
            ang = _atan2(dy, dx) - obody if (dx != 0.0 or dy != 0.0) else 0.0 - obody
            if ang < -PI:
                ang += TWO_PI
            elif ang > PI:
                ang -= TWO_PI
            ang -= ohead
            if ang < -PI:
                ang += TWO_PI
            elif ang > PI:
                ang -= TWO_PI
        seen = -half < ang < half and d < pmax
        if not seen and d > near:
            continue
        dtext = _INT_TEXT[(round(ang * RAD2DEG) if rnd else int(ang * RAD2DEG)) + 360]
        hit = memo.get(round(_log(d + EPS) / oq)) if memo is not None else None
        noisy, ntext = hit if hit is not None else o.dist(q.x, q.y, d, False, rng)
        if not seen:
            out.append(" (%s %s %s)" % (names.player_close, ntext, dtext) if high
                       else " (%s %s)" % (names.player_close, dtext))
            continue
        if noisy > tfar and _omit(noisy, tfar, ttoo, rng):
            out.append(" (%s %s %s)" % (names.too_far, ntext, dtext) if high
                       else " (%s %s)" % (names.too_far, dtext))
            continue
        team = q.team if q.side == oside or not opp_fixed else opp_fixed
        if noisy > ufar and _omit(noisy, ufar, utoo, rng):
            name = names.far_fmt % team
            if not high:
                out.append(" (%s %s)" % (name, dtext))
            elif v >= 8.0:
                point = _point_dir(o, q, d, rng) if q.arm_expires > 0 else ""
                out.append(" (%s %s %s%s%s)" % (name, ntext, dtext, point, _state_flag(o, q)))
            else:
                out.append(" (%s %s %s)" % (name, ntext, dtext))
            continue
        key = (team, q.unum, q.goalie)
        name = full_names.get(key)
        if name is None:
            if len(full_names) >= _TEXT_CACHE_MAX:
                full_names.clear()
            name = full_names[key] = names.full(team, q.unum, q.goalie)
        if not high:
            out.append(" (%s %s)" % (name, dtext))
            continue
        chg = _chg(q.vx - ovx, q.vy - ovy, dx, dy, d, noisy, o.gauss)
        if v < 4.0:
            out.append(" (%s %s %s%s)" % (name, ntext, dtext, chg))
            continue
        qbody = q.angle_body
        a = normalize_angle(qbody - obody - ohead)
        body_dir = _INT_TEXT[(round(a * RAD2DEG) if rnd else int(a * RAD2DEG)) + 360]
        if v < 5.0:
            out.append(" (%s %s %s%s %s)" % (name, ntext, dtext, chg, body_dir))
            continue
        a = normalize_angle(q.angle_neck + qbody - obody - ohead)
        head_dir = _INT_TEXT[(round(a * RAD2DEG) if rnd else int(a * RAD2DEG)) + 360]
        if v < 8.0:
            out.append(" (%s %s %s%s %s %s)" % (name, ntext, dtext, chg, body_dir, head_dir))
            continue
        point = _point_dir(o, q, d, rng) if q.arm_expires > 0 else ""
        if q.tackle_expires > 0:
            state = " t"
        elif v >= 13.0 and q.kick_cycles >= 0:
            state = " k"
        else:
            state = ""
        out.append(" (%s %s %s%s %s %s%s%s)" % (name, ntext, dtext, chg, body_dir, head_dir,
                                                point, state))


# Per line: (index, the coordinate constant on it, its value), for VisualSenderPlayerV1::sendLine
_LINE_GEOM = tuple((i, ln.axis, ln.value) for i, ln in enumerate(LINES))


def _lines(o: Observer, out: list[str]) -> None:
    px, py = o.x, o.y
    body, head = o.body, o.head
    max_lines = 1 if (abs(px) < _HALF_LEN and abs(py) < _HALF_WID) else 2
    count = 0
    for i, axis, val in _LINE_GEOM:
        if axis == "x":
            normal = (0.0 if px < val else PI) if val < 0 else (PI if px > val else 0.0)
        else:
            normal = (_HALF_PI if py < val else -_HALF_PI) if val < 0 else (
                -_HALF_PI if py > val else _HALF_PI)
        sight = normalize_angle(normal - body - head)
        if sight >= _HALF_PI or sight <= -_HALF_PI:
            continue
        if axis == "x":
            to_line = val - px
            cross = py - to_line * math.tan(sight)
            if cross < -_HALF_WID or cross > _HALF_WID:
                continue
        else:
            to_line = val - py
            cross = to_line * math.tan(sight) + px
            if cross < -_HALF_LEN or cross > _HALF_LEN:
                continue
        direction = _INT_TEXT[o.deg(sight - _HALF_PI if sight > 0 else sight + _HALF_PI) + 360]
        name = o.names.lines[i]
        if o.high:
            dist = quantize(_exp(quantize(_log(abs(to_line / math.cos(sight)) + EPS), o.land_q)),
                            0.1)
            out.append(" (%s %g %s)" % (name, dist, direction))
        else:
            out.append(" (%s %s)" % (name, direction))
        count += 1
        if count >= max_lines:
            return


def see_message(world: Any, player: Any, rng: Any) -> bytes:
    """The whole ``(see TIME ...)`` datagram, NUL-terminated, for ``player`` now."""
    sp = world.sp
    o = player.observer
    if o is None or not o.fits(sp, player):
        o = player.observer = Observer(sp, player)
    o.refresh(sp, player)
    out = ["(see %d" % world.time]
    _flags(o, out, rng)
    _ball(o, world.ball, out, rng)
    _players(o, world, player, out, rng)
    _lines(o, out)
    out.append(")\0")
    return "".join(out).encode("latin-1", "replace")
