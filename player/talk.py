"""Say and hear among team-mates as keepaway 0.6's players do (``--say on``).

Saying (``KeepawayPlayer.cc``: ``shallISaySomething``, ``makeSayMessage``): in every cycle after
0 in which ``hear_decay`` cycles have passed since the last say (every cycle with the defaults),
the player packs into ``say_msg_size`` characters (protocol.teamsay):

* the ball, if it was seen this cycle with its velocity and is nearer than 20 m, or seen this
  cycle within ``visible_distance``, or is within kick range and leaves it with this cycle's
  command: the believed position and velocity, said one cycle old; a player kicking it away
  (the ball more than 0.2 m past kick range of where it drifts to) says the ball predicted after
  the kick, 0 cycles old; one keeping it close says its position at rest;
* the closest opponent seen this cycle within ``visible_distance`` (of the first
  ``n_takers`` opponents, as the original's loop over ``getNumTakers`` takes them), one cycle old;
* its own position predicted after the command, when its own localisation is confident
  (``player_high_conf_thr`` 0.92) and there is room.

Hearing (``SenseHandler.cc`` ``analyzePlayerMessage``, ``WorldModelUpdate.cc``
``processPlayerMessage``, ``WorldModelSayMsgTypes.cc``): only team-mates' messages are read, the
last one heard before the decision.  Unlike the original, a message heard in the cycle of an
episode reset is dropped: it was said before the reset, about the ball and players of the
episode that ended, and a listener whose ball is unknown since the reset would take it (the
original's code confidence forgets it within 8 cycles, the paper's only after 69; taken, it
sends our takers the wrong way and lengthened Hand-coded episodes by about 2 s).  The rules that accept them are the world model's
(:meth:`WorldModel.hear_ball`, :meth:`WorldModel.hear_player`).  A team-mate's own position
(``our_pos``) is not used: the original decodes every message with the listener's own number as
the sender's, so it reaches ``processPerfectHearInfo`` as the listener itself, which refuses it.

Coordinates are the team's own (the original's world model mirrors them for the right side), so
the characters are those the original would say in the same place.
"""

from __future__ import annotations

from protocol.commands import Say
from protocol.messages import parse_hear
from protocol.sexp import ProtocolError
from protocol.teamsay import Unit, decode, encode

from player.worldmodel import NEVER, WorldModel

BALL_SAY_DIST = 20.0
"""A ball seen with its velocity is said up to this far (``makeSayMessage``)."""
HIGH_CONF = 0.92
"""``player_high_conf_thr``, keepaway 0.6's compiled default (``PlayerSettings.cc``; its
``player.conf`` says 0.94 but ``keepaway.sh`` does not load it): own position said above it."""
HEARD_BALL_DECAY = 0.94
"""The heard ball is rolled on with this decay (``WMBallInfo::process`` hard-codes it)."""


def _conf(age: int) -> float:
    """keepaway 0.6's confidence of information ``age`` cycles old (``Objects.cc``)."""
    return max(0.0, 1.0 - age / 100.0)


def heard_age(cycles: int, less: float) -> int:
    """Age of heard information said ``cycles`` old, at confidence ``_conf(cycles) - less``
    (``getTimeFromConfidence``: now - (int)((1 - conf) * 100))."""
    return int((1.0 - (_conf(cycles) - less)) * 100)


class Talk:
    """One player's say and hear; the client calls :meth:`on_hear` for each hear message,
    :meth:`before_decide` and :meth:`after_decide` around each decision."""

    def __init__(self, wm: WorldModel, n_takers: int) -> None:
        self.wm = wm
        self.n_takers = n_takers
        self.last_say = -5
        self.pending: str | None = None
        self.heard = 0
        """Team-mates' messages read (counts for the exit line)."""
        self.taken = 0
        """Heard units the world model took (ball or players)."""

    # ------------------------------------------------------------------ hear
    def on_hear(self, text: str) -> None:
        """Keep a team-mate's message for the next decision (a later one replaces it); one
        heard in the cycle of an episode reset was said before it, about the last episode, and
        is dropped."""
        try:
            h = parse_hear(text.encode("latin-1"))
        except ProtocolError:
            return
        if h.form == "our" and h.unum != self.wm.unum and h.time > self.wm.reset_time:
            self.pending = h.message

    def before_decide(self) -> None:
        text = self.pending
        if text is None:
            return
        self.pending = None
        units = decode(text)
        if units is None:
            return
        self.heard += 1
        wm = self.wm
        sign = -1.0 if wm.side == "r" else 1.0
        for u in units:
            if u.kind == "ball":
                x, y, dx, dy, cycles = u.values
                pos, vel = sign * complex(x, y), sign * complex(dx, dy)
                for _ in range(int(cycles)):
                    pos += vel
                    vel *= HEARD_BALL_DECAY
                self.taken += wm.hear_ball(pos, vel, int(cycles), heard_age(int(cycles), 0.01))
            elif u.kind == "opp_pos" or (u.kind == "mate_pos" and u.unum != wm.unum):
                x, y, cycles = u.values
                o = (wm.opps if u.kind == "opp_pos" else wm.mates).get(u.unum)
                if o is not None:  # an opponent at its confidence less 0.01, a mate at its own
                    less = 0.01 if u.kind == "opp_pos" else 0.0
                    self.taken += wm.hear_player(o, sign * complex(x, y),
                                                 heard_age(int(cycles), less))

    # ------------------------------------------------------------------ say
    def after_decide(self, act) -> None:
        """Set ``act.say`` when a say is due (``shallISaySomething``)."""
        wm = self.wm
        now = wm.time
        if now - self.last_say < wm.p.hear_decay or now <= 0:
            return
        self.last_say = now
        text = encode(self.units(act), wm.p.say_msg_size)
        act.say = Say(text).wire() if text else None

    def units(self, act) -> list[Unit]:
        """What ``makeSayMessage`` packs for this cycle's command ``act``."""
        wm = self.wm
        p = wm.p
        now = wm.time
        sign = -1.0 if wm.side == "r" else 1.0
        kick_dist = p.kickable_area
        ball = wm.ball
        vel = wm.vel
        if act.dash is not None:
            vel = wm.vel_after_dash(act.dash)
        me_pred = wm.pos + vel
        ball_vel = ball.vel
        if act.kick is not None:
            ball_vel = ball_vel + act.kick_acc
            if abs(ball_vel) > p.ball_speed_max:
                ball_vel *= p.ball_speed_max / abs(ball_vel)
        ball_pred = ball.pos + ball_vel
        dist = abs(ball.pos - wm.pos)
        seen_now = ball.seen == now
        out = []
        if ((seen_now and ball.vel_seen == now and dist < BALL_SAY_DIST)
                or (seen_now and dist < p.visible_distance)
                or (dist < kick_dist and abs(ball_pred - me_pred) > kick_dist)):
            pos, v, cycles = ball.pos, ball.vel, 1
            if dist < kick_dist:
                if act.kick is not None and abs(ball_pred - (wm.pos + wm.vel)) > kick_dist + 0.2:
                    pos, v, cycles = ball_pred, ball_vel * p.ball_decay, 0
                else:
                    pos, v = ball.pos, 0j
            pos, v = sign * pos, sign * v
            out.append(Unit("ball", 0, (pos.real, pos.imag, v.real, v.imag, cycles)))
        near = [o for o in wm.opps.values() if o.unum <= self.n_takers and o.seen == now
                and abs(o.pos - wm.pos) < p.visible_distance]
        if near:
            o = min(near, key=lambda o: abs(o.pos - wm.pos))
            pos = sign * o.pos
            out.append(Unit("opp_pos", o.unum, (pos.real, pos.imag, 1)))
        if (sum(u.cost for u in out) <= 7 and wm.localized > NEVER
                and _conf(now - wm.localized) > HIGH_CONF):
            pos = sign * me_pred
            out.append(Unit("our_pos", 0, (pos.real, pos.imag)))
        return out
