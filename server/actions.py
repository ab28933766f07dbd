"""What each player command does to the world, with rcssserver's clamping (rcssserver
``src/player.cpp``, ``src/leg.cpp``).

Arguments arrive already parsed (numbers in degrees / power units).  Main actions honour the
one-per-cycle rule through ``Player.main_action``.  Functions return a reply datagram text
(``"(warning ...)"`` / ``"(error ...)"``) when rcssserver answers, else ``None``.  Trainer
placements are ``server.game_control``'s.
"""

from __future__ import annotations

from math import cos, pi, radians, sin, sqrt

from protocol import replies
from protocol.angles import normalize_angle, normalize_deg
from protocol.messages import Error

from . import see_timing
from .physics import ball_kickable, collisions, th
from .see_math import DEG2RAD, RAD2DEG
from .world import (STATE_CATCH, STATE_CATCH_FAULT, STATE_KICK, STATE_KICK_FAULT,
                    STATE_TACKLE, STATE_TACKLE_FAULT, Player, World)

KICK_REFUSED = frozenset((
    "before_kick_off", "goal_l", "goal_r", "offside_l", "offside_r", "illegal_defense_l",
    "illegal_defense_r", "foul_charge_l", "foul_charge_r", "foul_push_l", "foul_push_r",
    "back_pass_l", "back_pass_r", "free_kick_fault_l", "free_kick_fault_r", "catch_fault_l",
    "catch_fault_r", "time_over",
))
"""Play modes in which a kick has no effect (kick fault)."""
TACKLE_NO_EFFECT = KICK_REFUSED - {"catch_fault_l", "catch_fault_r"}
PENALTY_MODES = frozenset(("penalty_setup_l", "penalty_setup_r", "penalty_ready_l",
                           "penalty_ready_r", "penalty_taken_l", "penalty_taken_r",
                           "penalty_miss_l", "penalty_miss_r", "penalty_score_l",
                           "penalty_score_r"))


def _clamp(v: float, lo: float, hi: float) -> float:
    return lo if v < lo else hi if v > hi else v


def _hook(world: World, name: str, *args) -> None:
    """Tell the referees that implement an event hook (``kick_taken`` etc.)."""
    for ref in world.referees:
        fn = getattr(ref, name, None)
        if fn is not None:
            fn(world, *args)


def _dash_args(sp, power: float, direction: float) -> tuple[float, float]:
    """One leg's dash power and direction, clamped and rounded to ``dash_angle_step``."""
    lo, hi = sp.min_dash_power, sp.max_dash_power  # _clamp, spelt out: every dash of a game
    power = lo if power < lo else hi if power > hi else power
    lo, hi = sp.min_dash_angle, sp.max_dash_angle
    direction = lo if direction < lo else hi if direction > hi else direction
    step = sp.dash_angle_step
    if step >= 1e-10:
        direction = step * round(direction / step)
    return power, direction


def _leg_dash(world: World, p: Player, leg: int, power: float, direction: float) -> None:
    power, direction = _dash_args(world.sp, power, direction)
    if leg == 1:
        p.dash_lp, p.dash_ld = power, direction
    else:
        p.dash_rp, p.dash_rd = power, direction
    p.dash_pending |= leg


def dash(world: World, p: Player, power: float, direction: float = 0.0) -> None:
    """Both legs dash alike; the effect is applied at the start of the next step."""
    if p.main_action:
        return
    power, direction = _dash_args(world.sp, power, direction)
    p.dash_lp = p.dash_rp = power
    p.dash_ld = p.dash_rd = direction
    p.dash_pending |= 3
    p.main_action = True


def dash_legs(world: World, p: Player, legs: list[tuple[str, float, float]]) -> None:
    """The server-19 bipedal form ``(dash (l P D) (r P D))``."""
    if p.main_action:
        return
    for leg, power, direction in legs:
        bit = 1 if leg == "l" else 2
        if not p.dash_pending & bit:
            _leg_dash(world, p, bit, power, direction)
    p.main_action = True


def turn(world: World, p: Player, moment: float) -> None:
    if p.main_action:
        return
    sp = world.sp
    m = _clamp(moment, sp.minmoment, sp.maxmoment)
    r = p.randp
    noise = world.rng_action.uniform(-r, r) if r > 0.0 else 0.0
    speed = sqrt(p.vx * p.vx + p.vy * p.vy)
    # rcssserver's Player::turn: radians added to the committed radians, then normalised
    p.angle_body_next = normalize_angle(
        p.angle_body + (1.0 + noise) * (m * DEG2RAD) / (1.0 + p.ptype.inertia_moment * speed))
    p.turn_count += 1
    p.main_action = True


def turn_neck(world: World, p: Player, moment: float) -> None:
    if p.neck_done:
        return
    sp = world.sp
    m = _clamp(moment, sp.minneckmoment, sp.maxneckmoment)
    # rcssserver's Player::turn_neck: bound(Deg2Rad(min), neck + Deg2Rad(moment), Deg2Rad(max))
    p.angle_neck_next = _clamp(p.angle_neck + m * DEG2RAD,
                               sp.minneckang * DEG2RAD, sp.maxneckang * DEG2RAD)
    p.turn_neck_count += 1
    p.neck_done = True


def _angle_from_body(p: Player, x: float, y: float) -> float:
    """Direction (rad) of a point relative to the committed body angle, in [-pi, pi]."""
    a = th(x - p.x, y - p.y) - p.angle_body
    if a < -pi:
        a += 2 * pi
    elif a > pi:
        a -= 2 * pi
    return a


def kick(world: World, p: Player, power: float, direction: float) -> None:
    if p.main_action:
        return
    p.main_action = True
    p.kick_cycles = 1
    sp = world.sp
    power = _clamp(power, sp.minpower, sp.maxpower)
    direction = _clamp(direction, sp.minmoment, sp.maxmoment)
    p.state |= STATE_KICK
    if world.play_mode in KICK_REFUSED:
        p.state |= STATE_KICK_FAULT
        return
    if not ball_kickable(world, p):
        p.state |= STATE_KICK_FAULT
        _hook(world, "failed_kick_taken", p)
        return
    ball = world.ball
    pt = p.ptype
    dir_diff = abs(_angle_from_body(p, ball.x, ball.y))
    rx = ball.x - p.x
    ry = ball.y - p.y
    dist_ball = sqrt(rx * rx + ry * ry) - pt.player_size - sp.ball_size
    km = pt.kickable_margin
    eff = power * pt.kick_power_rate * (1.0 - 0.25 * dir_diff / pi - 0.25 * dist_ball / km)
    a = direction * DEG2RAD + p.angle_body
    ax = eff * cos(a)
    ay = eff * sin(a)
    if p.kick_rand > 0.0 and world.rules.square_noise:
        # rcssserver 9.4.5 (player.cc, Player::kick): drand(-m, m) on each axis,
        # m = kick_rand * power / maxpower
        m = p.kick_rand * power / sp.maxpower
        rng = world.rng_action
        ax += rng.uniform(-m, m)
        ay += rng.uniform(-m, m)
    elif p.kick_rand > 0.0:
        pos_rate = 0.5 + 0.25 * (dir_diff / pi + dist_ball / km)
        bspeed = sqrt(ball.vx * ball.vx + ball.vy * ball.vy)
        speed_rate = 0.5 + 0.5 * (bspeed / (sp.ball_speed_max * sp.ball_decay))
        max_rand = p.kick_rand * (power / sp.maxpower) * (pos_rate + speed_rate)
        rng = world.rng_action
        nr = rng.uniform(0.0, max_rand)
        na = rng.uniform(-pi, pi)
        ax += nr * cos(na)
        ay += nr * sin(na)
    world.ball_holder = None
    ball.ax += ax
    ball.ay += ay
    _hook(world, "kick_taken", p, sqrt(ax * ax + ay * ay))
    p.kick_count += 1


def tackle(world: World, p: Player, arg: float, foul: bool = False) -> None:
    """Tackle (v12+: ``arg`` is a direction; older: a power).  Always freezes for tackle_cycles."""
    if p.main_action:
        return
    sp = world.sp
    p.main_action = True
    p.tackle_expires = sp.tackle_cycles
    p.tackle_count += 1
    ball = world.ball
    brad = p.angle_body
    c = cos(-brad)
    s = sin(-brad)
    dx = ball.x - p.x
    dy = ball.y - p.y
    bx = dx * c - dy * s
    by = dx * s + dy * c
    reach = sp.tackle_dist if bx > 0.0 else sp.tackle_back_dist
    if abs(reach) <= 1.0e-5:
        p.state |= STATE_TACKLE_FAULT
        return
    exponent = sp.tackle_exponent
    if foul:
        foul = any(q.enabled and q.side != p.side and ball_kickable(world, q)
                   for q in world.players)
        if foul:
            exponent = sp.foul_exponent
    prob = (abs(bx) / reach) ** exponent + (abs(by) / sp.tackle_width) ** exponent
    if prob >= 1.0:
        _hook(world, "failed_tackle_taken", p, foul)
        p.state |= STATE_TACKLE_FAULT
        return
    if world.rng_action.random() >= 1.0 - prob:
        _hook(world, "failed_tackle_taken", p, foul)
        p.state |= STATE_TACKLE | STATE_TACKLE_FAULT
        return
    p.state |= STATE_TACKLE
    if world.play_mode in TACKLE_NO_EFFECT:
        return
    if foul:
        p.tackle_expires = 0
    power_rate = 1.0
    ball_dir = abs(th(bx, by))
    if p.version >= 12.0:
        angle = radians(_clamp(arg, sp.minmoment, sp.maxmoment))
        eff = (sp.max_back_tackle_power + (sp.max_tackle_power - sp.max_back_tackle_power)
               * (1.0 - abs(angle) / pi)) * sp.tackle_power_rate
        eff *= 1.0 - 0.5 * (ball_dir / pi)
        a = angle + brad
    else:
        power = _clamp(arg, -sp.max_back_tackle_power, sp.max_tackle_power)
        eff = power * sp.tackle_power_rate
        if power >= 0.0:
            power_rate = power / sp.max_tackle_power
        elif abs(power) < 1.0e-10:
            power_rate = 0.0
        elif abs(sp.max_back_tackle_power) > 1.0e-10:
            power_rate = -power / sp.max_back_tackle_power
        eff *= 1.0 - 0.5 * (ball_dir / pi)
        a = brad
    ax = eff * cos(a)
    ay = eff * sin(a)
    max_rand = p.kick_rand * sp.tackle_rand_factor * power_rate
    if max_rand > 0.0:
        pos_rate = 0.5 + 0.5 * (1.0 - prob)
        bspeed = sqrt(ball.vx * ball.vx + ball.vy * ball.vy)
        speed_rate = 0.5 + 0.5 * (bspeed / (sp.ball_speed_max * sp.ball_decay))
        max_rand *= pos_rate + speed_rate
        rng = world.rng_action
        nr = rng.uniform(0.0, max_rand)
        na = rng.uniform(-pi, pi)
        ax += nr * cos(na)
        ay += nr * sin(na)
    world.ball_holder = None
    ball.ax += ax
    ball.ay += ay
    _hook(world, "tackle_taken", p, sqrt(ax * ax + ay * ay), foul)


def catch(world: World, p: Player, direction: float) -> None:
    """Goalie catch with the heterogeneous catch box (``Player::goalieCatch``)."""
    if p.main_action:
        return
    sp = world.sp
    direction = _clamp(direction, sp.min_catch_angle, sp.max_catch_angle)
    p.main_action = True
    p.state |= STATE_CATCH
    if (not p.goalie or p.catch_ban > 0
            or (world.play_mode != "play_on" and world.play_mode not in PENALTY_MODES)):
        p.state |= STATE_CATCH_FAULT
        return
    p.catch_ban = sp.catch_ban_cycle
    delta = sp.catchable_area_l * (p.ptype.catchable_area_l_stretch - 1.0)
    l_max = sp.catchable_area_l + delta
    l_min = sp.catchable_area_l - delta
    half_w = sp.catchable_area_w * 0.5
    ang = p.angle_body + direction * DEG2RAD
    ball = world.ball
    c = cos(-ang)
    s = sin(-ang)
    dx = ball.x - p.x
    dy = ball.y - p.y
    rx = dx * c - dy * s
    ry = dx * s + dy * c
    if not (0.0 <= rx <= l_max and -half_w <= ry <= half_w):
        p.state |= STATE_CATCH_FAULT
        return
    if 0.0 <= rx <= l_min:
        success = world.rng_action.random() < sp.catch_probability
    else:
        prob = sp.catch_probability - sp.catch_probability * ((rx - l_min) / (l_max - l_min))
        success = world.rng_action.random() < _clamp(prob, 0.0, 1.0)
    if success:
        mag = sqrt(dx * dx + dy * dy)
        f = (mag - sp.ball_size - p.ptype.player_size) / max(mag, 1e-10)
        nx = dx * f
        ny = dy * f
        p.x += nx
        p.y += ny
        p.angle_body_next = th(nx, ny)
        p.vx = p.vy = 0.0
        if world.play_mode not in PENALTY_MODES:
            world.announce("goalie_catch_ball_" + p.side)
        collisions(world)
        _hook(world, "ball_touched", p)
        _hook(world, "ball_caught", p)
        if world.play_mode in ("free_kick_l", "free_kick_r"):
            world.ball_holder = p
    else:
        p.state |= STATE_CATCH_FAULT
        c2 = cos(ang)
        s2 = sin(ang)
        vx = ball.vx * c - ball.vy * s
        vy = ball.vx * s + ball.vy * c
        vx = -vx
        nvx = vx * c2 - vy * s2
        nvy = vx * s2 + vy * c2
        ball.ax += nvx - ball.vx
        ball.ay += nvy - ball.vy
        _hook(world, "ball_touched", p)
        _hook(world, "ball_punched", p)
    p.catch_count += 1
    p.goalie_moves = 0


def move(world: World, p: Player, x: float, y: float) -> str | None:
    """Player ``(move X Y)`` in the team's own frame (the right side is mirrored)."""
    if p.main_action:
        return None
    mode = world.play_mode
    s = 1.0 if p.side == "l" else -1.0
    reply = None
    if mode in ("before_kick_off", "goal_l", "goal_r"):
        if (mode == "before_kick_off" and world.sp.forbid_kick_off_offside
                and x >= -p.ptype.player_size):
            reply = replies.MOVING_TO_OPPONENT_FIELD.text()
        p.x = x * s
        p.y = y * s
        collisions(world)
    elif mode in ("free_kick_l", "free_kick_r") and world.ball_holder is p:
        gmm = world.sp.goalie_max_moves
        if gmm < 0 or p.goalie_moves < gmm:
            p.x = x * s
            p.y = y * s
            p.goalie_moves += 1
        else:
            return replies.TOO_MANY_MOVES.text()
    else:
        return None
    p.main_action = True
    p.move_count += 1
    return reply


def change_view(world: World, p: Player, width: str, quality: str | None) -> None:
    """``(change_view WIDTH [QUALITY])`` by ``server.see_timing``'s rules; keeps
    ``Player.visible_angle`` (degrees, read by monitors) in step."""
    if see_timing.change_view(world.sp, p, width, quality):
        p.visible_angle = see_timing.view_angle(world.sp, p) * RAD2DEG


def set_synch_see(world: World, p: Player) -> None:
    """Switch a player to synchronous see (the command, and automatically for v18+)."""
    see_timing.synch_see_on(p)
    p.visible_angle = see_timing.view_angle(world.sp, p) * RAD2DEG


def change_focus(p: Player, dist: float, direction: float) -> None:
    p.focus_dist = _clamp(p.focus_dist + dist, 0.0, 40.0)
    half = p.visible_angle * 0.5
    p.focus_dir = _clamp(normalize_deg(p.focus_dir + direction), -half, half)
    p.change_focus_count += 1


def pointto(world: World, p: Player, on: bool, dist: float = 0.0, direction: float = 0.0) -> None:
    sp = world.sp
    if p.arm_timer < sp.point_to_ban:
        return
    if on:
        a = p.angle_body + p.angle_neck + direction * DEG2RAD
        p.arm_tx = p.x + dist * cos(a)
        p.arm_ty = p.y + dist * sin(a)
        p.arm_timer = 0
    else:
        p.arm_tx = p.arm_ty = 0.0
        p.arm_timer = sp.point_to_duration
    p.pointto_count += 1
    t = p.arm_timer
    p.arm_movable = 0 if t >= sp.point_to_ban else sp.point_to_ban - t
    p.arm_expires = sp.point_to_duration - t if t < sp.point_to_duration else 0


def attentionto(world: World, p: Player, on: bool, team: str = "", unum: int = 0) -> None:
    if not on:
        p.attention_side = None
        p.attention_unum = 0
        p.attentionto_count += 1
        return
    if team == "our":
        side = p.side
    elif team == "opp":
        side = "r" if p.side == "l" else "l"
    elif team in ("l", "left"):
        side = "l"
    elif team in ("r", "right"):
        side = "r"
    else:
        side = world.side_of(team)
        if side is None:
            return
    if not world.team_name(side):
        return
    if side == p.side and unum == p.unum:
        return
    if unum < 1 or unum > 11:
        return
    target = world.player(side, unum)
    if target.version == 0:
        return
    p.attention_side = side
    p.attention_unum = unum
    p.attentionto_count += 1


def ear(world: World, p: Player, on: bool, team: str | None, mode: str | None) -> str | None:
    """``(ear (on|off [TEAM] [partial|complete]))``; an unknown team name gets rcssserver's error."""
    sides: tuple[str, ...]
    if team is None:
        sides = ("l", "r")
    elif team == "our":
        sides = (p.side,)
    elif team == "opp":
        sides = ("r" if p.side == "l" else "l",)
    elif team in ("l", "left"):
        sides = ("l",)
    elif team in ("r", "right"):
        sides = ("r",)
    else:
        s = world.side_of(team)
        if s is None:
            return Error(f"no team with name {team}").text()
        sides = (s,)
    partial = mode in (None, "partial", "p")
    complete = mode in (None, "complete", "c")
    for s in sides:
        if s == p.side:
            if complete:
                p.ear_our_full = on
            if partial:
                p.ear_our_part = on
        else:
            if complete:
                p.ear_opp_full = on
            if partial:
                p.ear_opp_part = on
    return None


def say(world: World, p: Player, text: str) -> None:
    """Queue a say for delivery next cycle; longer than say_msg_size is dropped silently."""
    if len(text) > world.sp.say_msg_size:
        return
    world.says.append((p, text))
    p.say_count += 1
