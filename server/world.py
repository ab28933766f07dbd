"""The simulated world: plain ``__slots__`` classes that every server module reads and writes.

Conventions (those of rcssserver, ``src/object.h``, ``src/utility.h``):

* Units: metres, metres per cycle, metres per cycle squared; command and sensor angles in
  degrees, the players' body and neck angles in **radians**, as rcssserver keeps them: every
  turn adds radians to radians, and every printed angle is converted once, at the output, so
  the integers a client reads come out of the same floating-point operations as rcssserver's.
* World frame: origin at the centre spot, +x towards the right team's goal (x = +52.5), +y towards
  the bottom touch line (y = +34).  Angle 0 = +x, positive angles turn towards +y (clockwise on a
  monitor).  ``Player.angle_body`` is the world body direction in [-pi, pi];
  ``Player.angle_neck`` is the head relative to the body, within [minneckang, maxneckang]
  (converted to radians).
* Everything here is in raw world coordinates for both teams.  The right team's mirroring exists
  only in the ``move`` command input; sensors work with relative quantities, so no mirroring is
  stored anywhere.
* ``World.players`` always holds all 22 slots in rcssserver's index order l1..l11, r1..r11.  An
  unconnected slot has ``version == 0`` and ``enabled == False`` and sits at its parking spot
  (-3*unum, -37) left / (+3*unum, -37) right.

Ownership: the server's core modules (physics, actions, commands, the cycle in core) mutate this
state; sensors (see/hear/fullstate), trainer, monitor and referees read it.  Fields below marked
"pending" hold commands received this cycle that the next step applies.
"""

from __future__ import annotations

import random
from typing import TYPE_CHECKING, Any, Iterator

from server.rules import DEFAULT as DEFAULT_RULES
from server.rules import ServerRules

if TYPE_CHECKING:  # pragma: no cover
    from protocol.params import PlayerParam, PlayerType, ServerParam

# Monitor / log player state bits (rcssserver src/types.h PlayerState).
STATE_DISABLE = 0x0
STATE_STAND = 0x1
STATE_KICK = 0x2
STATE_KICK_FAULT = 0x4
STATE_GOALIE = 0x8
STATE_CATCH = 0x10
STATE_CATCH_FAULT = 0x20
STATE_DISCARD = 0x100
STATE_BALL_COLLIDE = 0x400
STATE_PLAYER_COLLIDE = 0x800
STATE_TACKLE = 0x1000
STATE_TACKLE_FAULT = 0x2000
STATE_BACK_PASS = 0x4000
STATE_FREE_KICK_FAULT = 0x8000
STATE_POST_COLLIDE = 0x10000
STATE_FOUL_CHARGED = 0x20000
STATE_YELLOW_CARD = 0x40000
STATE_RED_CARD = 0x80000
STATE_ILLEGAL_DEFENSE = 0x100000
STATE_PER_CYCLE = (STATE_KICK | STATE_KICK_FAULT | STATE_CATCH | STATE_CATCH_FAULT
                   | STATE_BALL_COLLIDE | STATE_PLAYER_COLLIDE | STATE_POST_COLLIDE
                   | STATE_TACKLE | STATE_TACKLE_FAULT | STATE_BACK_PASS | STATE_FREE_KICK_FAULT)
"""Bits cleared once per cycle (kick/catch/tackle attempts and collisions)."""

# Collision bits reported by sense_body v12+ (accumulated since the previous sense_body).
COLLIDE_BALL = 0x1
COLLIDE_PLAYER = 0x2
COLLIDE_POST = 0x4

TEAM_SIZE = 11

PLAY_MODES: tuple[str, ...] = (
    "", "before_kick_off", "time_over", "play_on", "kick_off_l", "kick_off_r", "kick_in_l",
    "kick_in_r", "free_kick_l", "free_kick_r", "corner_kick_l", "corner_kick_r", "goal_kick_l",
    "goal_kick_r", "goal_l", "goal_r", "drop_ball", "offside_l", "offside_r", "penalty_kick_l",
    "penalty_kick_r", "first_half_over", "pause", "human_judge", "foul_charge_l", "foul_charge_r",
    "foul_push_l", "foul_push_r", "foul_multiple_attack_l", "foul_multiple_attack_r",
    "foul_ballout_l", "foul_ballout_r", "back_pass_l", "back_pass_r", "free_kick_fault_l",
    "free_kick_fault_r", "catch_fault_l", "catch_fault_r", "indirect_free_kick_l",
    "indirect_free_kick_r", "penalty_setup_l", "penalty_setup_r", "penalty_ready_l",
    "penalty_ready_r", "penalty_taken_l", "penalty_taken_r", "penalty_miss_l", "penalty_miss_r",
    "penalty_score_l", "penalty_score_r", "illegal_defense_l", "illegal_defense_r",
)
"""Play-mode strings; the index is the id used by monitors ``(pm N)`` (rcssserver ``src/types.h``
``PlayMode``)."""
PLAY_MODE_ID: dict[str, int] = {m: i for i, m in enumerate(PLAY_MODES) if m}


class Ball:
    """The ball: position (m), velocity (m/cycle), acceleration accumulated this cycle."""

    __slots__ = ("x", "y", "vx", "vy", "ax", "ay")

    def __init__(self) -> None:
        self.x = 0.0
        self.y = 0.0
        self.vx = 0.0
        self.vy = 0.0
        self.ax = 0.0
        self.ay = 0.0


class Player:
    """One of the 22 player slots.

    Identity: ``side`` 'l'/'r', ``unum`` 1..11, ``team`` name ('' while unconnected), ``version``
    (float protocol version; 0 while the slot was never taken), ``goalie``, ``ptype`` (the
    ``protocol.params.PlayerType`` in use) and ``type_id``.

    Kinematics: ``x, y`` (m), ``vx, vy`` (m/cycle, after the last step's decay), ``ax, ay``
    (acceleration to apply at the next step), ``angle_body`` (rad, world) and ``angle_neck`` (rad,
    relative to the body): rcssserver's committed angles, which every sensor reads.
    ``angle_body_next``/``angle_neck_next`` are the uncommitted angles set by turn/turn_neck at
    receive time; the step commits them.

    Body: ``stamina``, ``effort``, ``recovery``, ``capacity`` (stamina capacity left).

    Sensing: ``view_width`` 'narrow'|'normal'|'wide', ``view_quality`` 'high'|'low',
    ``visible_angle`` (deg, the whole view cone for the current width and see mode; rules in
    ``server.see_timing``), ``synch_see``
    (sees once per cycle-based interval, automatic for v18+), ``gaussian_see``, ``see_count``
    (visual ticks/cycles since the last see, for the see schedule), ``focus_dist`` (m) and
    ``focus_dir`` (deg relative to the head) from change_focus, ``ear`` flags
    (``ear_our_full``, ``ear_our_part``, ``ear_opp_full``, ``ear_opp_part``), hear capacities
    ``hear_cap_our``/``hear_cap_opp``, ``attention_side``/``attention_unum`` (attentionto target;
    ``None``/0 when off).

    Counters as sense_body prints them (``kick_count`` ... ``change_focus_count``), plus
    ``tackle_count``, ``pointto_count``, ``attentionto_count`` for monitors.

    Timers (cycles): ``tackle_expires`` (tackle freeze left), ``foul_expires``, ``catch_ban``
    (cycles until a catch is allowed again), ``arm_movable`` (until the arm can move),
    ``arm_expires`` (until pointing ends; pointing while > 0), ``arm_tx, arm_ty`` (pointing target,
    world coordinates), ``arm_timer`` (cycles since the last pointto; the two above derive from
    it).  ``kick_cycles``: 1 right after a kick command, counted down each step; the player
    ``kicked`` (see flag ``k``) while it is >= 0.  ``goalie_moves``: moves made since the goalie caught the ball.  ``card``
    'none'|'yellow'|'red'.

    Per-cycle: ``state`` (monitor bit set, ``STATE_*``), ``collided`` (``COLLIDE_*`` bits since the
    last sense_body), ``main_action`` (a main action was taken this cycle), ``neck_done``,
    ``done`` (synch-mode ``(done)`` received), pending dash ``dash_lp, dash_ld, dash_rp, dash_rd``
    (power and direction per leg; ``dash_pending`` bit 1 = left leg, bit 2 = right leg).

    Noise: ``randp`` (movement/turn noise factor) and ``kick_rand``, set at init from the server
    parameters, the type and the team actuator factors.

    ``body_key`` / ``body_tail``: the last sense_body tail and the values it was made of
    (``server.body``; the tail rarely changes, so it is formatted only when they do).

    To set a body angle from outside a command (trainer move, catch), set ``angle_body`` and
    ``angle_body_next`` together.
    """

    __slots__ = (
        "side", "unum", "team", "version", "goalie", "ptype", "type_id", "enabled",
        "x", "y", "vx", "vy", "ax", "ay", "angle_body", "angle_neck", "angle_body_next",
        "angle_neck_next",
        "stamina", "effort", "recovery", "capacity",
        "view_width", "view_quality", "visible_angle", "synch_see", "gaussian_see", "see_count",
        "focus_dist", "focus_dir",
        "ear_our_full", "ear_our_part", "ear_opp_full", "ear_opp_part",
        "hear_cap_our", "hear_cap_opp", "attention_side", "attention_unum",
        "kick_count", "dash_count", "turn_count", "say_count", "turn_neck_count", "catch_count",
        "move_count", "change_view_count", "change_focus_count", "tackle_count",
        "pointto_count", "attentionto_count",
        "tackle_expires", "foul_expires", "catch_ban", "arm_movable", "arm_expires",
        "arm_tx", "arm_ty", "goalie_moves", "card",
        "state", "collided", "main_action", "neck_done", "done",
        "dash_pending", "dash_lp", "dash_ld", "dash_rp", "dash_rd", "kick_cycles",
        "arm_timer", "randp", "kick_rand", "body_key", "body_tail", "observer",
    )

    def __init__(self, side: str, unum: int, ptype: "PlayerType") -> None:
        self.side = side
        self.unum = unum
        self.team = ""
        self.version = 0.0
        self.goalie = False
        self.ptype = ptype
        self.type_id = 0
        self.enabled = False
        self.x, self.y = self.parking_spot()
        self.vx = self.vy = self.ax = self.ay = 0.0
        self.angle_body = self.angle_neck = self.angle_body_next = self.angle_neck_next = 0.0
        self.stamina = self.effort = self.recovery = self.capacity = 0.0
        self.view_width = "normal"
        self.view_quality = "high"
        self.visible_angle = 90.0
        self.synch_see = False
        self.gaussian_see = False
        self.see_count = 0
        self.focus_dist = 0.0
        self.focus_dir = 0.0
        self.ear_our_full = self.ear_our_part = self.ear_opp_full = self.ear_opp_part = True
        self.hear_cap_our = self.hear_cap_opp = 0.0
        self.attention_side: str | None = None
        self.attention_unum = 0
        self.kick_count = self.dash_count = self.turn_count = self.say_count = 0
        self.turn_neck_count = self.catch_count = self.move_count = 0
        self.change_view_count = self.change_focus_count = self.tackle_count = 0
        self.pointto_count = self.attentionto_count = 0
        self.tackle_expires = self.foul_expires = self.catch_ban = 0
        self.arm_movable = self.arm_expires = 0
        self.arm_tx = self.arm_ty = 0.0
        self.goalie_moves = 0
        self.card = "none"
        self.state = STATE_DISABLE
        self.collided = 0
        self.main_action = self.neck_done = self.done = False
        self.dash_pending = 0
        self.dash_lp = self.dash_ld = self.dash_rp = self.dash_rd = 0.0
        self.kick_cycles = -1
        self.arm_timer = 1 << 30
        self.randp = 0.0
        self.kick_rand = 0.0
        self.body_key: tuple | None = None
        self.body_tail = ""
        self.observer = None

    @property
    def kicked(self) -> bool:
        """A kick command was executed in the previous step (see / see_global flag ``k``)."""
        return self.kick_cycles >= 0

    @property
    def tackling(self) -> bool:
        """The tackle freeze is running (see / see_global flag ``t``)."""
        return self.tackle_expires > 0

    @property
    def pointing(self) -> bool:
        return self.arm_expires > 0

    def parking_spot(self) -> tuple[float, float]:
        """Where rcssserver keeps an unconnected or departed player (outside the top touch line)."""
        return (-3.0 * self.unum if self.side == "l" else 3.0 * self.unum), -37.0

    @property
    def index(self) -> int:
        """Slot index 0..21 in rcssserver's order (l1..l11, r1..r11)."""
        return self.unum - 1 + (0 if self.side == "l" else TEAM_SIZE)

    def __repr__(self) -> str:  # debugging aid
        return f"<Player {self.side}{self.unum} {self.team!r} ({self.x:.4g},{self.y:.4g})>"


class World:
    """The whole simulation state.

    ``sp``/``pp``/``types``: server parameters, player parameters and the list of player types
    (index = type id).  ``time`` (cycle), ``stoppage`` (stoppage-time counter), ``play_mode``
    (string of ``PLAY_MODES``), ``ball``, ``players`` (22 slots, fixed order), ``team_l``/``team_r``
    (names, '' until a team connects), ``team_size`` (players registered per side, as
    rcssserver's ``Team::size``: the next init gets unum size + 1), ``score_l``/``score_r``, ``ball_holder`` (the goalie who
    caught the ball, or None), ``referees`` (objects with ``analyse(world)``, called after each
    step), message queues (``says``: player says of this cycle as (Player, text), delivered next
    cycle by ``server.hear``; ``coach_says``: trainer/online-coach texts for next cycle;
    ``referee_out``: referee/play-mode strings to broadcast now).

    Random generators, one per purpose so that a change in one use does not shift the others
    (all derived from ``seed``): ``rng_move`` (movement noise), ``rng_action`` (turn/kick/tackle/
    catch noise and success draws), ``rng_order`` (per-cycle shuffles), ``rng_see`` (see noise and
    optional fields), ``rng_hear`` (which
    message a listener hears), ``rng_referee`` (referee placements, e.g. keepaway resets),
    ``rng_collide`` (separation of coincident objects).
    All are re-seeded at the first kick-off (``change_play_mode`` out of before_kick_off).
    """

    __slots__ = (
        "sp", "pp", "types", "seed", "time", "stoppage", "play_mode", "ball", "players",
        "team_l", "team_r", "team_size", "score_l", "score_r", "ball_holder", "referees",
        "says", "coach_says", "referee_out",
        "rng_move", "rng_action", "rng_order", "rng_see", "rng_hear",
        "rng_referee", "rng_collide", "_kicked_off", "on_pitch", "rules",
    )

    def __init__(self, sp: "ServerParam", pp: "PlayerParam", types: "list[PlayerType]",
                 seed: int, rules: ServerRules = DEFAULT_RULES) -> None:
        self.sp = sp
        self.rules = rules
        """The rules profile (server.rules): which rcssserver's referee and noise to play."""
        self.pp = pp
        self.types = types
        self.seed = seed
        self.time = 0
        self.stoppage = 0
        self.play_mode = "before_kick_off"
        self.ball = Ball()
        self.players: list[Player] = [Player(side, u, types[0])
                                      for side in ("l", "r") for u in range(1, TEAM_SIZE + 1)]
        self.team_l = ""
        self.team_r = ""
        self.team_size = {"l": 0, "r": 0}
        self.score_l = 0
        self.score_r = 0
        self.ball_holder: Player | None = None
        self.referees: list[Any] = []
        self.says: list[tuple[Player, str]] = []
        self.coach_says: list[tuple[str, str]] = []
        self.referee_out: list[str] = []
        self._kicked_off = False
        self.on_pitch: list[Player] = []
        """The enabled players in slot order (l1..l11, r1..r11), so that the per-cycle loops
        skip the empty slots.  Whatever sets ``Player.enabled`` calls ``refresh_on_pitch``
        (server.roster, commands.disable and the monitor's dispdiscard do; so must a test that
        builds a scene by hand); each step refreshes it as well."""
        self._seed_generators("start")
        for p in self.players:  # rcssserver's Player constructor: full body even off the pitch
            self.recover(p)

    def _seed_generators(self, phase: str) -> None:
        # String seeds hash deterministically (sha512), independent of PYTHONHASHSEED.
        for purpose in ("move", "action", "order", "see", "hear", "referee", "collide"):
            setattr(self, "rng_" + purpose, random.Random(f"{self.seed}:{purpose}:{phase}"))

    @property
    def kicked_off(self) -> bool:
        """Has play left before_kick_off once (the generators were re-seeded then)?"""
        return self._kicked_off

    def refresh_on_pitch(self) -> None:
        """Rebuild ``on_pitch`` from the slots (a player was enabled or disabled)."""
        self.on_pitch = [p for p in self.players if p.enabled]

    def player(self, side: str, unum: int) -> Player:
        """The slot of player ``unum`` (1..11) of side 'l'/'r'."""
        return self.players[unum - 1 + (0 if side == "l" else TEAM_SIZE)]

    def enabled_players(self) -> Iterator[Player]:
        """Players on the pitch (connected and not departed), in index order."""
        return (p for p in self.players if p.enabled)

    def team_name(self, side: str) -> str:
        return self.team_l if side == "l" else self.team_r

    def side_of(self, team: str) -> str | None:
        """'l'/'r' for a registered team name, else None."""
        if team and team == self.team_l:
            return "l"
        if team and team == self.team_r:
            return "r"
        return None

    def change_play_mode(self, mode: str) -> None:
        """Set the play mode and queue its referee announcement (goal modes are announced by
        whoever scores them, as rcssserver's TouchRef does)."""
        if mode == self.play_mode:
            return
        if self.play_mode == "before_kick_off" and not self._kicked_off:
            # Restart every generator at the first kick-off: the game then does not depend on
            # how many cycles (and see / turn draws) passed while clients were connecting.
            self._kicked_off = True
            self._seed_generators("kickoff")
        self.play_mode = mode
        if mode not in ("goal_l", "goal_r"):
            self.referee_out.append(mode)

    def announce(self, msg: str) -> None:
        """Queue a referee message (e.g. ``training Keepaway 1``) for every client now."""
        self.referee_out.append(msg)

    def recover(self, p: Player) -> None:
        """rcssserver's ``recoverAll`` for one player: full stamina, recovery, effort, capacity."""
        p.stamina = self.sp.stamina_max
        p.recovery = 1.0
        p.effort = p.ptype.effort_max
        p.capacity = self.sp.stamina_capacity
        p.hear_cap_our = p.hear_cap_opp = self.sp.hear_max

    def recover_all(self) -> None:
        for p in self.players:
            if p.enabled:
                self.recover(p)
