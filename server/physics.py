"""One simulation step, as rcssserver's ``Stadium::step`` does it (``src/stadium.cpp``).

``step(world)`` runs items 1-4 of ``Stadium::step`` (pending dashes, command-flag reset, movement
with noise, collisions, the caught ball, referees, stamina); the caller then sends monitor shows and
calls ``end_step(world)`` (item 6: per-cycle state bits).  Vector arithmetic follows rcssserver's
``PVector`` operation by operation (``r = sqrt(x*x + y*y)``, ``th = atan2``) so that a noise-free
run reproduces its values to the last printed digit.
"""

from __future__ import annotations

from math import atan2, cos, pi, radians, sin, sqrt

from protocol.angles import normalize_angle
from protocol.landmarks import GOAL_POST_RADIUS, PITCH_LENGTH

from .world import (COLLIDE_BALL, COLLIDE_PLAYER, COLLIDE_POST, STATE_BALL_COLLIDE,
                    STATE_DISCARD, STATE_FOUL_CHARGED, STATE_GOALIE, STATE_KICK,
                    STATE_KICK_FAULT, STATE_PLAYER_COLLIDE, STATE_POST_COLLIDE, STATE_RED_CARD,
                    STATE_STAND, STATE_TACKLE, STATE_TACKLE_FAULT, STATE_YELLOW_CARD, Ball,
                    Player, World)

EPS = 1e-10
_POST_X = PITCH_LENGTH * 0.5 - GOAL_POST_RADIUS
_TWO_PI = pi - -pi
_DEG2RAD = pi / 180.0
"""``math.radians(x)`` is ``x * (pi / 180)``: multiplying by this constant gives the same bits."""

STOPPED_MODES = frozenset((
    "goal_l", "goal_r", "offside_l", "offside_r", "illegal_defense_l", "illegal_defense_r",
    "foul_charge_l", "foul_charge_r", "foul_push_l", "foul_push_r", "back_pass_l", "back_pass_r",
    "free_kick_fault_l", "free_kick_fault_r", "catch_fault_l", "catch_fault_r",
))
"""Play modes in which objects move but time stands still (``Stadium::step``, item 3)."""


def th(x: float, y: float) -> float:
    """Direction of a vector in radians; 0 for the zero vector (rcssserver's ``PVector::th``)."""
    return 0.0 if x == 0.0 and y == 0.0 else atan2(y, x)


def ball_kickable(world: World, p: Player) -> bool:
    """Ball centre within the player's kickable area (type size + margin + ball size)."""
    b = world.ball
    dx = b.x - p.x
    dy = b.y - p.y
    ka = p.ptype.player_size + world.sp.ball_size + p.ptype.kickable_margin
    return dx * dx + dy * dy <= ka * ka


# ---------------------------------------------------------------------------------------------
# step


def step(world: World) -> None:
    """Advance the world by one cycle (``Stadium::step`` items 1-4)."""
    sp = world.sp
    world.refresh_on_pitch()  # insurance: a stale list would leave a player out of the step
    players = [p for p in world.players if p.version]  # slots never taken hold no state
    ban = sp.point_to_ban
    dur = sp.point_to_duration
    for p in players:
        if p.dash_pending:
            _apply_dash(world, p)
            p.dash_pending = 0
            p.dash_lp = p.dash_ld = p.dash_rp = p.dash_rd = 0.0
        # Player::resetCommandFlags
        if p.kick_cycles >= 0:
            p.kick_cycles -= 1
        if p.tackle_expires > 0:
            p.tackle_expires -= 1
        if p.foul_expires > 0:
            p.foul_expires -= 1
        if p.kick_cycles <= 0 and p.tackle_expires == 0 and p.foul_expires == 0:
            p.main_action = False
        p.neck_done = False
        p.done = False
        # the arm ages
        t = p.arm_timer
        if t < dur:
            t += 1
            p.arm_timer = t
            p.arm_movable = 0 if t >= ban else ban - t
            p.arm_expires = dur - t if t < dur else 0

    mode = world.play_mode
    if mode == "before_kick_off":
        for p in players:
            p.angle_body = p.angle_body_next
            p.angle_neck = p.angle_neck_next
            p.vx = p.vy = p.ax = p.ay = 0.0
        world.stoppage += 1
        _analyse(world)
    elif mode in STOPPED_MODES:
        world.ball_holder = None
        _move_all(world)
        world.stoppage += 1
        _analyse(world)
        if world.play_mode != mode:
            world.time += 1
            world.stoppage = 0
    elif mode != "time_over":
        _move_all(world)
        world.time += 1
        world.stoppage = 0
        _analyse(world)
    else:
        world.stoppage += 1

    _update_bodies(players, sp)


def end_step(world: World) -> None:
    """Clear the per-cycle state bits after monitors and logs have seen them (``Stadium::step``,
    item 6)."""
    keep0 = STATE_STAND | STATE_GOALIE | STATE_DISCARD | STATE_YELLOW_CARD | STATE_RED_CARD
    for p in world.players:
        if not p.state:
            continue
        keep = keep0
        if p.kick_cycles > 0:
            keep |= STATE_KICK | STATE_KICK_FAULT
        if p.tackle_expires > 0:
            keep |= STATE_TACKLE | STATE_TACKLE_FAULT
        if p.foul_expires > 0:
            keep |= STATE_FOUL_CHARGED
        p.state &= keep


def _analyse(world: World) -> None:
    for ref in world.referees:
        ref.analyse(world)


def _apply_dash(world: World, p: Player) -> None:
    """Leg model of ``Player::applyDashEffect`` (``src/player.cpp``, ``src/leg.cpp``)."""
    pt = p.ptype
    p.dash_count += 1
    lp = p.dash_lp
    rp = p.dash_rp
    lc = -lp if lp < 0.0 else lp * 0.5
    rc = -rp if rp < 0.0 else rp * 0.5
    total = lc + rc
    if total < 1.0e-5:
        return
    total = min(total, p.stamina + pt.extra_stamina)
    lc2 = total * lc / (lc + rc)
    # rcssserver divides by the already rescaled left share here; reproduced as is (it makes the
    # legs unequal, hence a turn, once the dash is limited by stamina + extra_stamina).
    rc2 = total * rc / (lc2 + rc)
    alx, aly = _leg_accel(world, p, lp, p.dash_ld, lc2)
    if lc2 == rc2 and lp == rp and p.dash_ld == p.dash_rd:
        # Both legs alike (every ordinary dash): the same arithmetic with one accel, no turn.
        vx = p.vx
        vy = p.vy
        p.ax += (vx + alx + (vx + alx)) / 2.0 - vx
        p.ay += (vy + aly + (vy + aly)) / 2.0 - vy
        p.stamina = max(0.0, p.stamina - total)
        return
    arx, ary = _leg_accel(world, p, rp, p.dash_rd, rc2)
    brad = p.angle_body
    bux = cos(brad)
    buy = sin(brad)
    vlx = p.vx + alx
    vly = p.vy + aly
    vrx = p.vx + arx
    vry = p.vy + ary
    vl_b = bux * vlx + buy * vly
    vr_b = bux * vrx + buy * vry
    nvx = (vrx + vlx) / 2.0
    nvy = (vry + vly) / 2.0
    p.ax += nvx - p.vx
    p.ay += nvy - p.vy
    if p.dash_pending & 1:
        omega = (vl_b - vr_b) / (pt.player_size * 2.0)
        if omega != 0.0:
            r = p.randp
            noise = world.rng_action.uniform(-r, r) if r > 0.0 else 0.0
            p.angle_body_next = normalize_angle(p.angle_body + (1.0 + noise) * omega)
    p.stamina = max(0.0, p.stamina - total)


def _leg_accel(world: World, p: Player, leg_power: float, leg_dir: float,
               consumed: float) -> tuple[float, float]:
    sp = world.sp
    power = -consumed if leg_power < 0.0 else consumed * 2.0
    lo = sp.min_dash_power
    power = lo if lo > power else power  # min(max(power, lo), hi), compared as min/max do
    hi = sp.max_dash_power
    power = hi if hi < power else power
    ad = abs(leg_dir)
    side_r = sp.side_dash_rate
    back_r = sp.back_dash_rate
    if ad > 90.0:
        rate = back_r - (back_r - side_r) * (1.0 - (ad - 90.0) / 90.0)
    else:
        rate = side_r + (1.0 - side_r) * (1.0 - ad / 90.0)
    rate = 0.0 if 0.0 > rate else 1.0 if 1.0 < rate else rate
    mag = abs(p.effort * power * rate * p.ptype.dash_power_rate)
    if p.y < 0.0:
        mag /= (sp.slowness_on_top_for_left_team if p.side == "l"
                else sp.slowness_on_top_for_right_team)
    ang = p.angle_body + leg_dir * _DEG2RAD  # normalize_angle(body + Deg2Rad(dir)) (leg.cpp)
    if ang < -pi or ang > pi:
        ang = normalize_angle(ang)
    ax = mag * cos(ang)
    ay = mag * sin(ang)
    if power < 0.0:
        return -ax, -ay
    return ax, ay


def _move_all(world: World) -> None:
    """Move the ball and the enabled players in a random order, then resolve collisions."""
    # rcssserver moves the objects in a shuffled order; the noise draws are independent, so a
    # fixed order (ball, then l1..r11) gives the same distribution for less work.
    movers: list = [world.ball]
    movers.extend(world.on_pitch)
    for o in movers:
        _inc(world, o)
    collisions(world)
    h = world.ball_holder
    if h is not None:
        r = h.ptype.player_size + world.sp.ball_size
        a = h.angle_body
        b = world.ball
        b.x = h.x + r * cos(a)
        b.y = h.y + r * sin(a)
        b.vx = b.vy = b.ax = b.ay = 0.0


def _inc(world: World, o) -> None:
    """``MPObject::_inc``: accel and speed caps, angle commit, noise, wind, posts, move, decay."""
    sp = world.sp
    is_ball = type(o) is Ball
    if is_ball:
        max_a = sp.ball_accel_max
        max_s = sp.ball_speed_max
        randp = sp.ball_rand
        decay = sp.ball_decay
        size = sp.ball_size
    else:
        pt = o.ptype
        max_a = sp.player_accel_max
        max_s = pt.player_speed_max
        if o.y < 0.0:
            slow = (sp.slowness_on_top_for_left_team if o.side == "l"
                    else sp.slowness_on_top_for_right_team)
            max_a *= slow
            max_s *= slow
        randp = o.randp
        decay = pt.player_decay
        size = pt.player_size
        o.angle_body = o.angle_body_next
        o.angle_neck = o.angle_neck_next
    vx = o.vx
    vy = o.vy
    ax = o.ax
    ay = o.ay
    if ax or ay:
        t = sqrt(ax * ax + ay * ay)
        if t > max_a:
            f = max_a / t
            ax *= f
            ay *= f
        vx += ax
        vy += ay
        t = sqrt(vx * vx + vy * vy)
        if t > max_s:
            f = max_s / t
            vx *= f
            vy *= f
    if randp > 0.0:
        rnd = world.rng_move.random
        if world.rules.square_noise:
            # rcssserver 9.4.5 (object.C, MPObject::noise): drand(-r, r) on each axis
            r = randp * sqrt(vx * vx + vy * vy)
            vx += -r + 2.0 * r * rnd()
            vy += -r + 2.0 * r * rnd()
        else:
            # rng.uniform(0, maxrnd) and rng.uniform(-pi, pi), spelt out (a + (b - a) * random())
            r = 0.0 + randp * sqrt(vx * vx + vy * vy) * rnd()
            a = -pi + _TWO_PI * rnd()
            vx += r * cos(a)
            vy += r * sin(a)
    if sp.wind_rand >= EPS:
        o.vx = vx
        o.vy = vy
        _wind(world, o, sp.ball_weight if is_ball else sp.player_weight)
        vx = o.vx
        vy = o.vy
    else:
        # MPObject::_inc adds wind() = (0, 0) all the same, which turns a -0 speed into +0
        vx += 0.0
        vy += 0.0
    x = o.x
    nx = x + vx
    rad = GOAL_POST_RADIUS + size
    lo = (x if x < nx else nx) - rad - 1.0
    hi = (nx if x < nx else x) + rad + 1.0
    if (hi < -_POST_X or lo > _POST_X) or (lo > -_POST_X and hi < _POST_X):
        # the whole segment stays clear of both goal lines' posts
        o.x = nx
        o.y += vy
    else:
        o.vx = vx
        o.vy = vy
        _posts(world, o, rad)
        vx = o.vx
        vy = o.vy
    o.ax = o.ay = 0.0
    o.vx = vx * decay
    o.vy = vy * decay


def _wind(world: World, o, weight: float) -> None:
    sp = world.sp
    wr = sp.wind_rand
    wa = radians(sp.wind_dir)
    wx = sp.wind_force * cos(wa)
    wy = sp.wind_force * sin(wa)
    speed = sqrt(o.vx * o.vx + o.vy * o.vy)
    rng = world.rng_move
    den = weight * 10000.0
    dx = speed * (wx + rng.uniform(-wr, wr)) / den
    dy = speed * (wy + rng.uniform(-wr, wr)) / den
    o.vx += dx
    o.vy += dy


# --- goal posts -------------------------------------------------------------------------------


def _nearest_post(sp, x: float, y: float) -> tuple[float, float]:
    px = PITCH_LENGTH * 0.5 - GOAL_POST_RADIUS
    py = sp.goal_width * 0.5 + GOAL_POST_RADIUS
    return (px if x > 0 else -px), (py if y > 0 else -py)


def _between(x: float, y: float, bx: float, by: float, ex: float, ey: float) -> bool:
    if bx > ex:
        bx, by, ex, ey = ex, ey, bx, by
    if bx <= x <= ex:
        if by < ey:
            return by <= y <= ey
        return by >= y >= ey
    return False


def _intersect(bx: float, by: float, ex: float, ey: float, cx: float, cy: float,
               rad: float) -> tuple[float, float] | None:
    """First intersection of the segment begin->end with a circle (rcssserver's rules)."""
    if bx == ex and by == ey:
        return None
    dbx = bx - ex
    dby = by - ey
    dcx = bx - cx
    dcy = by - cy
    if sqrt(dbx * dbx + dby * dby) < sqrt(dcx * dcx + dcy * dcy) - rad:
        return None
    bx -= cx
    by -= cy
    ex -= cx
    ey -= cy
    dx = ex - bx
    dy = ey - by
    dr = sqrt(dx * dx + dy * dy)
    d = bx * ey - ex * by
    disc = rad * rad * dr * dr - d * d
    if disc <= 0.0:
        return None
    disc = sqrt(disc)
    dr2 = dr * dr
    x1 = (d * dy + dx * disc) / dr2
    x2 = (d * dy - dx * disc) / dr2
    y1 = (-d * dx + abs(dy) * disc) / dr2
    y2 = (-d * dx - abs(dy) * disc) / dr2
    if dy < 0:
        f = (x2, y1)
        s = (x1, y2)
    else:
        f = (x1, y1)
        s = (x2, y2)
    fin = _between(f[0], f[1], bx, by, ex, ey)
    sin_ = _between(s[0], s[1], bx, by, ex, ey)
    if not fin and not sin_:
        return None
    if not fin:
        inter, other = s, f
    elif not sin_:
        inter, other = f, s
    else:
        if sqrt((bx - f[0]) ** 2 + (by - f[1]) ** 2) < sqrt((bx - s[0]) ** 2 + (by - s[1]) ** 2):
            inter, other = f, s
        else:
            inter, other = s, f
    if inter[0] == bx and inter[1] == by and not _between(other[0], other[1], bx, by, ex, ey):
        return None
    return inter[0] + cx, inter[1] + cy


def _posts(world: World, o, rad: float) -> None:
    """Goal-post handling and ``pos += vel`` (the tail of ``MPObject::_inc``) for an object
    (radius + post radius ``rad``) whose move passes near a goal line."""
    sp = world.sp
    cx, cy = _nearest_post(sp, o.x, o.y)
    while True:
        dx = o.x - cx
        dy = o.y - cy
        if sqrt(dx * dx + dy * dy) >= rad:
            break
        if dx == 0.0 and dy == 0.0:
            a = world.rng_collide.uniform(-pi, pi)
            dx = rad * cos(a)
            dy = rad * sin(a)
        else:
            f = rad / max(sqrt(dx * dx + dy * dy), EPS)
            dx *= f
            dy *= f
        o.x = cx + dx
        o.y = cy + dy
        while sqrt((o.x - cx) ** 2 + (o.y - cy) ** 2) < rad:
            f = sqrt(dx * dx + dy * dy) * 1.01 / max(sqrt(dx * dx + dy * dy), EPS)
            dx *= f
            dy *= f
            o.x = cx + dx
            o.y = cy + dy
        if o.vx != 0.0 or o.vy != 0.0:
            th = _th(cx - o.x, cy - o.y)
            o.vx, o.vy = _reflect(o.vx, o.vy, th)
        cx, cy = _nearest_post(sp, o.x, o.y)
        _post_collided(o)
    nx = o.x + o.vx
    ny = o.y + o.vy
    c2x, c2y = _nearest_post(sp, nx, ny)
    while not (o.x == nx and o.y == ny):
        second = False
        inter = _intersect(o.x, o.y, nx, ny, cx, cy, rad)
        if inter is None and (c2x, c2y) != (cx, cy):
            inter = _intersect(o.x, o.y, nx, ny, c2x, c2y, rad)
            second = inter is not None
        if inter is None:
            break
        o.x, o.y = inter
        remx = nx - o.x
        remy = ny - o.y
        if second:
            th = _th(c2x - o.x, c2y - o.y)
        else:
            th = _th(cx - o.x, cy - o.y)
        # rcssserver adds polar(EPS, th + 180) with 180 taken as radians; reproduced as is.
        o.x += EPS * cos(th + 180.0)
        o.y += EPS * sin(th + 180.0)
        remx, remy = _reflect(remx, remy, th)
        nx = o.x + remx
        ny = o.y + remy
        cx, cy = _nearest_post(sp, o.x, o.y)
        c2x, c2y = _nearest_post(sp, nx, ny)
        v = sqrt(o.vx * o.vx + o.vy * o.vy)
        ra = _th(remx, remy)
        o.vx = v * cos(ra)
        o.vy = v * sin(ra)
        _post_collided(o)
    o.x = nx
    o.y = ny


_th = th


def _reflect(vx: float, vy: float, th: float) -> tuple[float, float]:
    """Rotate by -th, negate x, rotate back by th (rcssserver's elastic bounce)."""
    c = cos(-th)
    s = sin(-th)
    rx = vx * c - vy * s
    ry = vx * s + vy * c
    rx = -rx
    c = cos(th)
    s = sin(th)
    return rx * c - ry * s, rx * s + ry * c


def _post_collided(o) -> None:
    if type(o) is Player:
        o.state |= STATE_POST_COLLIDE
        o.collided |= COLLIDE_POST


# --- collisions -------------------------------------------------------------------------------


def collisions(world: World) -> None:
    """``Stadium::collisions``: up to 10 passes of ball-player and player-player separation,
    corrections averaged per pass, then ``vel *= -0.1`` for everything that collided."""
    ball = world.ball
    sp = world.sp
    bsize = sp.ball_size
    holder = world.ball_holder
    act = world.on_pitch
    n = len(act)
    if not n or not _overlap(act, ball, bsize, holder):
        return
    collided: set[int] = set()
    ball_hit = False
    play_on = world.play_mode == "play_on"
    for _ in range(10):
        acc: dict[int, list] = {}
        col = False
        for p in act:
            if p is holder:
                continue
            dx = ball.x - p.x
            dy = ball.y - p.y
            rr = bsize + p.ptype.player_size
            if dx * dx + dy * dy < rr * rr:
                col = True
                p.state |= STATE_BALL_COLLIDE
                p.collided |= COLLIDE_BALL
                for ref in world.referees:
                    touched = getattr(ref, "ball_touched", None)
                    if touched is not None:
                        touched(world, p)
                if play_on:
                    _pair_positions(world, ball, bsize, p, p.ptype.player_size, acc)
                else:
                    if ball.x == p.x and ball.y == p.y:
                        a = world.rng_collide.uniform(-pi, pi)
                        bx = (bsize + p.ptype.player_size + EPS) * cos(a)
                        by = (bsize + p.ptype.player_size + EPS) * sin(a)
                    else:
                        bx = p.x - ball.x
                        by = p.y - ball.y
                        f = (bsize + p.ptype.player_size + EPS) / max(sqrt(bx * bx + by * by), EPS)
                        bx *= f
                        by *= f
                    _add(acc, ball, ball.x, ball.y)
                    _add(acc, p, ball.x + bx, ball.y + by)
        for i in range(n - 1):
            a = act[i]
            sa = a.ptype.player_size
            for j in range(i + 1, n):
                b = act[j]
                dx = a.x - b.x
                dy = a.y - b.y
                rr = sa + b.ptype.player_size
                if dx * dx + dy * dy < rr * rr:
                    col = True
                    a.state |= STATE_PLAYER_COLLIDE
                    b.state |= STATE_PLAYER_COLLIDE
                    a.collided |= COLLIDE_PLAYER
                    b.collided |= COLLIDE_PLAYER
                    _pair_positions(world, a, sa, b, b.ptype.player_size, acc)
        for entry in acc.values():
            o, sx, sy, cnt = entry
            o.x = sx / cnt
            o.y = sy / cnt
            if o is ball:
                ball_hit = True
            else:
                collided.add(id(o))
        if not col:
            break
    if ball_hit:
        ball.vx *= -0.1
        ball.vy *= -0.1
    for p in act:
        if id(p) in collided:
            p.vx *= -0.1
            p.vy *= -0.1


def _overlap(act: list, ball, bsize: float, holder) -> bool:
    """Does anything overlap?  The first pass's tests, in locals: most cycles nothing does and
    ``collisions`` has nothing more to do."""
    bx = ball.x
    by = ball.y
    seen: list = []
    for p in act:
        x = p.x
        y = p.y
        s = p.ptype.player_size
        if p is not holder:
            dx = bx - x
            dy = by - y
            rr = bsize + s
            if dx * dx + dy * dy < rr * rr:
                return True
        for qx, qy, qs in seen:  # (q before p: q.x - p.x and qs + s, as the pass computes them)
            dx = qx - x
            dy = qy - y
            rr = qs + s
            if dx * dx + dy * dy < rr * rr:
                return True
        seen.append((x, y, s))
    return False


def _add(acc: dict, o, x: float, y: float) -> None:
    e = acc.get(id(o))
    if e is None:
        acc[id(o)] = [o, x, y, 1]
    else:
        e[1] += x
        e[2] += y
        e[3] += 1


def _pair_positions(world: World, a, sa: float, b, sb: float, acc: dict) -> None:
    """``calcCollisionPos``: push a and b apart symmetrically about their midpoint."""
    mx = (a.x + b.x) / 2.0
    my = (a.y + b.y) / 2.0
    ax = a.x - mx
    ay = a.y - my
    bx = b.x - mx
    by = b.y - my
    half = (sa + sb) / 2.0 + EPS
    if (a.x == b.x and a.y == b.y) or (sqrt(ax * ax + ay * ay) < EPS and sqrt(bx * bx + by * by) < EPS):
        ang = world.rng_collide.uniform(-pi, pi)
        bang = ang + pi
        if bang > pi:
            bang -= 2 * pi
        ax = half * cos(ang)
        ay = half * sin(ang)
        bx = half * cos(bang)
        by = half * sin(bang)
    else:
        f = half / max(sqrt(ax * ax + ay * ay), EPS)
        ax *= f
        ay *= f
        f = half / max(sqrt(bx * bx + by * by), EPS)
        bx *= f
        by *= f
    apx = mx + ax
    apy = my + ay
    bpx = mx + bx
    bpy = my + by
    d2 = (sa + sb) ** 2
    count = 0
    while (apx - bpx) ** 2 + (apy - bpy) ** 2 < d2 and count < 10:
        f = sqrt(ax * ax + ay * ay) * 1.0001 / max(sqrt(ax * ax + ay * ay), EPS)
        ax *= f
        ay *= f
        f = sqrt(bx * bx + by * by) * 1.0001 / max(sqrt(bx * bx + by * by), EPS)
        bx *= f
        by *= f
        apx = mx + ax
        apy = my + ay
        bpx = mx + bx
        bpy = my + by
        count += 1
    _add(acc, a, apx, apy)
    _add(acc, b, bpx, bpy)


# --- stamina ----------------------------------------------------------------------------------


def _update_bodies(players: list, sp) -> None:
    """``Player::updateStamina`` (``src/player.cpp``) and the hear capacities, for each enabled
    player."""
    smax = sp.stamina_max
    recover_thr = sp.recover_dec_thr * smax
    recover_min = sp.recover_min
    recover_dec = sp.recover_dec
    effort_dec_thr = sp.effort_dec_thr * smax
    effort_inc_thr = sp.effort_inc_thr * smax
    effort_dec = sp.effort_dec
    effort_inc = sp.effort_inc
    cap_on = sp.stamina_capacity >= 0.0
    hear_max = sp.hear_max
    hm = int(hear_max)
    hear_inc = sp.hear_inc
    for p in players:
        if not p.enabled:
            continue
        s = p.stamina
        pt = p.ptype
        if s <= recover_thr:
            if p.recovery > recover_min:
                p.recovery -= recover_dec
            if p.recovery < recover_min:
                p.recovery = recover_min
        if s <= effort_dec_thr:
            if p.effort > pt.effort_min:
                p.effort -= effort_dec
            if p.effort < pt.effort_min:
                p.effort = pt.effort_min
        if s >= effort_inc_thr:
            if p.effort < pt.effort_max:
                p.effort += effort_inc
                if p.effort > pt.effort_max:
                    p.effort = pt.effort_max
        inc = p.recovery * pt.stamina_inc_max
        if smax - s < inc:
            inc = smax - s
        if cap_on and inc > p.capacity:
            inc = p.capacity
        s += inc
        if s > smax:
            s = smax
        p.stamina = s
        if cap_on:
            p.capacity -= inc
            if p.capacity < 0.0:
                p.capacity = 0.0
        # hear capacities
        p.hear_cap_our += hear_inc
        if p.hear_cap_our > hm:
            p.hear_cap_our = hear_max
        p.hear_cap_opp += hear_inc
        if p.hear_cap_opp > hm:
            p.hear_cap_opp = hear_max
        if p.catch_ban > 0:
            p.catch_ban -= 1
