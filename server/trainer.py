"""Trainer (offline coach, port 6001) and online coaches (port 6002), as rcssserver 19 has them.

This module holds the protocol logic only; sockets belong to ``server.network``.  How the
network layer uses it:

* A datagram on the trainer port from an address with no session:
  ``accept_trainer(world, data, have_trainer)`` -> ``(Trainer | None, replies)``.  With a
  session, the replies go out from the session's own new socket; without, from 6001.
* A datagram on the online-coach port from a new address:
  ``accept_online_coach(world, data, coaches)`` -> ``(OnlineCoach | None, replies)``.
* A datagram on a session's own socket: ``session.handle(world, data)`` -> replies.
* Every cycle (after the step) for each session with ``eye`` on: ``session.see_global(world)``.
* ``session.done``: ``(done)`` received since the last step (synchronous mode; clear it at
  each step).  In synchronous mode the server sends ``(think)`` to the trainer and to online
  coaches only while their ``eye`` is on (rcssserver ``src/synctimer.cpp``).
* Audio for a session: ``hear_referee`` / ``hear_player`` / ``hear_coach`` return the datagram
  to send or ``None`` (trainer: only with ``ear`` on).

Commands act on the world through ``server.game_control`` (``kick_off``, ``place_ball``,
``move_player``, ``set_play_mode``, ...), which the monitor port and the referees share.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Iterable

from protocol import replies
from protocol.coach import (CoachCommand, CommandRefused, MoveBall, MovePlayer, command_name,
                            parse_coach_command)
from protocol.inits import InitRefused, parse_coach_init, parse_trainer_init
from protocol.messages import ChangePlayerType, Error, InitReply, Ok, Warning, hear_text
from protocol.see import GlobalWriter
from server.game_control import (ball_pos_info, kick_off, move_player, place_ball, set_play_mode,
                                 substitute)
from server.see_math import RAD2DEG
from server.world import PLAY_MODE_ID, TEAM_SIZE

if TYPE_CHECKING:  # pragma: no cover
    from server.world import Player, World

# rcssserver reads the inits with sscanf, as the commands (``protocol.coach``)


def datagram_text(data: bytes) -> tuple[str, bool]:
    """Datagram text without its NUL, and whether it had one."""
    nul = data.endswith(b"\0")
    end = data.find(b"\0")
    raw = data if end < 0 else data[:end]
    return raw.decode("latin-1"), nul


def _msg(text: str) -> bytes:
    return text.encode("latin-1") + b"\0"


def _param_messages(world: "World", version: float) -> list[bytes]:
    """server_param, player_param and every player_type, for a v7+ client."""
    v = int(version)
    if v < 7:
        return []
    return [world.sp.format(v), world.pp.format(v)] + [t.format(v) for t in world.types]


def _hear_player(version: float, old_form: str, world: "World", p: "Player", msg: str) -> str:
    """A player's say as a coach hears it: ``coach_hears_player`` from v7, ``old_form`` before
    (``protocol.messages.HEAR_FORMS``)."""
    form = "coach_hears_player" if version >= 7 else old_form
    return hear_text(form, time=world.time, team=p.team, unum=p.unum, goalie=p.goalie, message=msg)


def _changed_players(world: "World", side: str) -> list[bytes]:
    """``(change_player_type UNUM [TYPE])`` for every player not of type 0 (type only for own side)."""
    return [ChangePlayerType(p.unum, p.type_id if p.side == side else None).format()
            for p in world.players if p.version > 0 and p.type_id != 0]


def _look(world: "World", writer: GlobalWriter) -> bytes:
    """Goals, ball and players as both coaches see them (rcssserver ``src/visualsendercoach.cpp``):
    a see_global or a look reply, as ``writer`` prints it."""
    b = world.ball
    extras, kicks = writer.extras, writer.kicks
    player = writer.player
    parts = []
    for p in world.on_pitch:
        point = flag = None
        if extras:
            if p.arm_expires > 0:  # pointing
                point = round(math.degrees(math.atan2(p.arm_ty - p.y, p.arm_tx - p.x)))
            if p.tackle_expires > 0:
                flag = "t"
            elif kicks and p.kick_cycles >= 0:  # kicked
                flag = "k"
        # Rad2IDegRound (visualsendercoach.cpp)
        parts.append(player(p.team, p.unum, p.goalie, p.x, p.y, p.vx, p.vy,
                            round(p.angle_body * RAD2DEG), round(p.angle_neck * RAD2DEG),
                            point, flag))
    return writer.message(world.time, (b.x, b.y, b.vx, b.vy), parts)


def see_global_message(world: "World", version: float) -> bytes:
    """The per-cycle visual of a coach with eye on (a session keeps its writer instead)."""
    return _look(world, GlobalWriter(version))


def _team_names(world: "World") -> bytes:
    teams = [f"(team {side} {name})" for side, name in (("l", world.team_l), ("r", world.team_r)) if name]
    return Ok("team_names", " ".join(teams), newline=True).format()


def check_ball_reply(world: "World") -> Ok:
    """``(ok check_ball TIME in_field|goal_l|goal_r|out_of_field)``, to a trainer or a monitor."""
    return Ok("check_ball", f"{world.time} {ball_pos_info(world)}")


# ---------------------------------------------------------------------------------------------
# Sessions


class _Session:
    """What both coaches share: protocol version, eye, done flag, common commands."""

    __slots__ = ("version", "eye", "done", "closed", "_see_writer", "_look_writer")

    def __init__(self, version: float) -> None:
        self.version = version
        self._see_writer = GlobalWriter(version)
        self._look_writer = GlobalWriter(version, look=True)
        self.eye = False
        self.done = False
        self.closed = False

    def see_global(self, world: "World") -> bytes:
        return _look(world, self._see_writer)

    def _common(self, world: "World", cmd: CoachCommand) -> list[bytes] | None:
        """Commands with the same reply on both ports; None if ``cmd`` is not one of them."""
        com = cmd.name
        if com == "look":
            return [_look(world, self._look_writer)]
        if com == "team_names":
            return [_team_names(world)]
        if com == "check_ball":
            return [check_ball_reply(world).format()]
        if com == "eye":
            self.eye = cmd.arg == "on"
            return [Ok("eye", cmd.arg).format()]
        if com == "done":
            self.done = True
            return []
        if com == "compression":
            return [replies.COMPRESSION_UNSUPPORTED.format()]
        return None

    def handle(self, world: "World", data: bytes) -> list[bytes]:
        """Execute one datagram from this client; return the replies."""
        text, nul = datagram_text(data)
        out = [] if nul or self.version < 8 else [replies.NOT_NULL_TERMINATED.format()]
        early = self._before_reading(world, command_name(text))
        if early is not None:
            return out + [early.format()]
        try:
            cmd = parse_coach_command(text, isinstance(self, OnlineCoach), self.version)
        except CommandRefused as refused:
            return out + [refused.reply.format()]
        r = self._common(world, cmd)
        if r is None:
            r = self._command(world, cmd)
        return out + r

    def _before_reading(self, world: "World", com: str | None) -> Warning | None:
        """A reply rcssserver gives before it reads the command's arguments, if any."""
        return None

    def _command(self, world: "World", cmd: CoachCommand) -> list[bytes]:
        raise NotImplementedError


class Trainer(_Session):
    """The offline coach: moves anything, changes play modes, hears everything with ear on."""

    __slots__ = ("ear",)

    def __init__(self, version: float) -> None:
        super().__init__(version)
        self.ear = False

    def init_messages(self, world: "World") -> list[bytes]:
        """``(init ok)`` and, for v7+, the parameter messages."""
        return [InitReply(None).format()] + _param_messages(world, self.version)

    def _command(self, world: "World", cmd: CoachCommand) -> list[bytes]:
        com = cmd.name
        if com == "start":
            kick_off(world)
            return [replies.OK_START.format()]
        if com == "change_mode":
            if cmd.arg not in PLAY_MODE_ID:
                return [replies.ILLEGAL_MODE.format()]
            set_play_mode(world, cmd.arg)
            return [replies.OK_CHANGE_MODE.format()]
        if com == "move":
            return [apply_move(world, cmd).format()]
        if com == "recover":
            world.recover_all()
            return [replies.OK_RECOVER_TRAINER.format()]
        if com == "ear":
            self.ear = cmd.arg == "on"
            return [Ok("ear", cmd.arg).format()]
        if com == "say":
            world.coach_says.append(("referee", cmd.arg[:world.sp.say_coach_msg_size]))
            return [replies.OK_SAY.format()]
        # change_player_type (parse_coach_command refuses other names)
        return [self._change_player_type(world, cmd.team, cmd.unum, cmd.type_id).format()]

    @staticmethod
    def _change_player_type(world: "World", team: str, unum: int, tid: int) -> Error | Warning | Ok:
        side = world.side_of(team)
        if side is None:
            return replies.NO_TEAM_FOUND
        if not 0 <= tid < world.pp.player_types:
            return replies.OUT_OF_RANGE_PLAYER_TYPE
        if not 1 <= unum <= TEAM_SIZE or world.player(side, unum).version <= 0:
            return replies.NO_SUCH_PLAYER
        substitute(world, world.player(side, unum), tid)
        return Ok("change_player_type", f"{team} {unum} {tid}")

    def hear_referee(self, world: "World", msg: str) -> bytes | None:
        if not self.ear:
            return None
        return _msg(hear_text("named_first", time=world.time, sender="referee", message=msg))

    def hear_player(self, world: "World", p: "Player", msg: str) -> bytes | None:
        if not self.ear:
            return None
        return _msg(_hear_player(self.version, "player_first", world, p, msg))

    def hear_coach(self, world: "World", name: str, msg: str) -> bytes | None:
        """A trainer or online-coach say (``name`` is ``referee``, ``online_coach_left``...)."""
        if not self.ear:
            return None
        if self.version >= 7:
            return _msg(hear_text("named_quoted", time=world.time, sender=name, message=msg))
        return _msg(hear_text("named_first", time=world.time, sender=name, message=msg))


def apply_move(world: "World", cmd: MoveBall | MovePlayer) -> Ok:
    """A trainer's or a monitor's ``move`` (read by ``protocol.coach.read_move``): the ball, or a
    player with his body direction clamped to ``minmoment..maxmoment``."""
    if isinstance(cmd, MoveBall):
        if cmd.vel is None:
            place_ball(world, cmd.x, cmd.y)
        else:
            place_ball(world, cmd.x, cmd.y, *cmd.vel)
        return replies.OK_MOVE
    side = world.side_of(cmd.team)
    if cmd.body is None:
        move_player(world, side, cmd.unum, cmd.x, cmd.y)
    else:
        ang = max(world.sp.minmoment, min(world.sp.maxmoment, cmd.body))
        move_player(world, side, cmd.unum, cmd.x, cmd.y, ang, cmd.vel)
    return replies.OK_MOVE


def accept_trainer(world: "World", data: bytes, have_trainer: bool) -> tuple[Trainer | None, list[bytes]]:
    """A datagram on the trainer port from an address without a session (rcssserver
    ``src/coach.cpp``)."""
    sp = world.sp
    if not (sp.coach or sp.coach_w_referee):
        return None, [replies.OFFLINE_COACH_WITHOUT_COACH_MODE.format()]
    if have_trainer:
        return None, [replies.ALREADY_HAVE_OFFLINE_COACH.format()]
    text, _ = datagram_text(data)
    text = text.rstrip("\n")
    if command_name(text) != "init":
        # rcssserver would kick off and run the command without a session; we refuse instead.
        return None, [replies.ILLEGAL_COMMAND_FORM.format()]
    version = parse_trainer_init(text)
    if not version >= 1.0:  # also NaN
        return None, [replies.ILLEGAL_COMMAND_FORM.format()]
    if version >= 20:  # rcssserver has serializers for versions 1..19 only
        return None, [replies.ILLEGAL_CLIENT_VERSION.format()]
    t = Trainer(version)
    return t, t.init_messages(world)


# ---------------------------------------------------------------------------------------------
# Online coach




class OnlineCoach(_Session):
    """A team's online coach: sees everything, talks to its players within the freeform rules."""

    __slots__ = ("side", "name", "freeform_said")

    def __init__(self, version: float, side: str, name: str) -> None:
        super().__init__(version)
        self.side = side
        self.name = name
        self.freeform_said = 0

    @property
    def audio_name(self) -> str:
        return "online_coach_left" if self.side == "l" else "online_coach_right"

    def init_messages(self, world: "World") -> list[bytes]:
        head = InitReply(self.side if self.version >= 6 else None)
        return ([head.format()] + _param_messages(world, self.version)
                + (_changed_players(world, self.side) if self.version >= 7 else []))

    @staticmethod
    def can_send_freeform(world: "World") -> bool:
        """Freeform is allowed outside play_on, and in play_on during the first
        ``freeform_send_period`` cycles of every ``freeform_wait_period`` (counted here from
        cycle 0, rcssserver counts from the start of continuous play)."""
        sp = world.sp
        if world.play_mode != "play_on" or sp.freeform_wait_period <= 0:
            return True
        return world.time % sp.freeform_wait_period < sp.freeform_send_period

    def _before_reading(self, world: "World", com: str | None) -> Warning | None:
        if com == "say" and self.version < 7 and world.play_mode == "play_on":
            return replies.CANNOT_SAY_WHILE_PLAYON
        return None

    def _command(self, world: "World", cmd: CoachCommand) -> list[bytes]:
        com = cmd.name
        if com == "say":
            if self.version < 7:
                world.coach_says.append((self.audio_name, cmd.arg[:world.sp.say_coach_msg_size]))
                return [replies.OK_SAY.format()]
            if len(cmd.arg) > world.sp.say_coach_msg_size:
                return [replies.COULD_NOT_PARSE_SAY.format()]
            if not self.can_send_freeform(world):
                return [replies.CANNOT_SAY_FREEFORM_WHILE_PLAYON.format()]
            limit = world.sp.say_coach_cnt_max
            if 0 <= limit <= self.freeform_said:
                return [replies.SAID_TOO_MANY_FREEFORM.format()]
            self.freeform_said += 1
            world.coach_says.append((self.audio_name, cmd.clang()))
            return [replies.OK_SAY.format()]
        if com == "change_player_type":
            unum, tid = cmd.unum, cmd.type_id
            if world.play_mode == "play_on":
                return [replies.CANNOT_SUB_WHILE_PLAYON.format()]
            if not 1 <= unum <= TEAM_SIZE or world.player(self.side, unum).version <= 0:
                return [replies.NO_SUCH_PLAYER.format()]
            if not 0 <= tid < world.pp.player_types:
                return [replies.OUT_OF_RANGE_PLAYER_TYPE.format()]
            substitute(world, world.player(self.side, unum), tid)
            return [Ok("change_player_type", f"{unum} {tid}").format()]
        if com == "bye":
            self.closed = True
            return []
        return [replies.TEAM_GRAPHIC_UNSUPPORTED.format()]  # team_graphic

    def hear_referee(self, world: "World", msg: str) -> bytes:
        return _msg(hear_text("named", time=world.time, sender="referee", message=msg))

    def hear_player(self, world: "World", p: "Player", msg: str) -> bytes:
        return _msg(_hear_player(self.version, "coach_hears_player_long", world, p, msg))

    def hear_coach(self, world: "World", name: str, msg: str) -> None:
        return None


def accept_online_coach(world: "World", data: bytes,
                        coaches: Iterable[OnlineCoach]) -> tuple[OnlineCoach | None, list[bytes]]:
    """A datagram on the online-coach port from a new address (rcssserver ``src/coach.cpp``)."""
    text, _ = datagram_text(data)
    text = text.rstrip("\n")
    try:
        team, name, version = parse_coach_init(text)
    except InitRefused as e:
        return None, [e.reply.format()]
    if version is None:
        version = 5.0
    elif math.isnan(version) or version < 5.0 or version >= 20:
        return None, [replies.ILLEGAL_CLIENT_VERSION.format()]
    side = world.side_of(team)
    if side is None:
        return None, [replies.NO_SUCH_TEAM.format()]
    if any(c.side == side and not c.closed for c in coaches):
        return None, [replies.ALREADY_HAVE_COACH.format()]
    c = OnlineCoach(version, side, name)
    return c, c.init_messages(world)
