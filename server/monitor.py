"""Monitors on the player port (rcssserver ``src/monitor.cpp``, ``src/dispsender.cpp``):
``(dispinit version 3|4|5)``, the per-cycle ``show`` message and the commands a monitor sends.

How ``server.network`` uses it:

* A datagram on port 6000 from a new address: if ``protocol.monitor.is_dispinit(data)``,
  ``accept_monitor(world, data, n_monitors)`` -> ``(Monitor | None, replies)`` (replies from
  the new socket when a Monitor is returned, else from 6000); otherwise it is a player init.
* Every step (including before_kick_off): ``monitor.show(world)`` for each monitor.
* A datagram on a monitor's own socket: ``monitor.handle(world, data)`` -> replies;
  afterwards drop the monitor if ``monitor.closed`` (``(dispbye)``).

The show is ``protocol.monitor``'s :class:`~protocol.monitor.Show`, built by ``show(world)``
and shared with the game log (``server.gamelog``).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from protocol import replies
from protocol.coach import CommandRefused, MoveBall, MovePlayer
from protocol.monitor import BoardMessage, Show, ShowPlayer, parse_monitor_command, read_dispinit
from protocol.params import MONITOR_VERSION
from server.see_math import RAD2DEG, quantize
from server.game_control import (call_foul, drop_ball, kick_off, move_player,
                                 set_play_mode)
from server.trainer import apply_move, check_ball_reply
from server.world import PLAY_MODE_ID

if TYPE_CHECKING:  # pragma: no cover
    from server.world import World

SHOWINFO_SCALE = 16.0
"""Monitor coordinates in dispfoul/dispplayer are metres times this."""

MONITOR_VERSIONS = (3, 4, 5)

_SIDES = {1: "l", -1: "r"}


def _q(v: float) -> float:
    return quantize(v, 0.0001)


def _qd(v: float) -> float:
    return quantize(v, 0.001)


def show(world: "World", log: bool = False) -> Show:
    """The cycle's ``show`` (positions to 0.0001, angles to 0.001, as rcssserver's serializer
    rounds them); without play mode and teams for a game log (``log``)."""
    b = world.ball
    players = [ShowPlayer(
        p.side, p.unum, p.type_id, p.state, _q(p.x), _q(p.y), _q(p.vx), _q(p.vy),
        _qd(p.angle_body * RAD2DEG), _qd(p.angle_neck * RAD2DEG),
        "h" if p.view_quality == "high" else "l", _qd(p.visible_angle), p.stamina, p.effort,
        p.recovery, (p.kick_count, p.dash_count, p.turn_count, p.catch_count, p.move_count,
                     p.turn_neck_count, p.change_view_count, p.say_count, p.tackle_count,
                     p.pointto_count, p.attentionto_count, p.change_focus_count),
        p.capacity, (_q(p.arm_tx), _q(p.arm_ty)) if p.pointing else None,  # point
        (_q(p.focus_dist), _q(p.focus_dir)),  # focus_point
        (p.attention_side, p.attention_unum) if p.enabled and p.attention_side else None,
    ) for p in world.players]
    ball = (_q(b.x), _q(b.y), _q(b.vx), _q(b.vy))
    if log:
        return Show(world.time, ball, players)
    return Show(world.time, ball, players, PLAY_MODE_ID.get(world.play_mode, 0),
                (world.team_l or "null", world.team_r or "null", world.score_l, world.score_r))


def team_fields(world: "World") -> str:
    """``LNAME RNAME LSCORE RSCORE`` (``null`` for a missing team), as a game log's team line."""
    return f"{world.team_l or 'null'} {world.team_r or 'null'} {world.score_l} {world.score_r}"


def show_message(world: "World", version: int) -> bytes:
    """The monitor ``show`` datagram of the current cycle."""
    return show(world).format(5 if version >= 5 else 4 if version >= 4 else 3)  # layouts by version


def board_message(world: "World", text: str) -> bytes:
    """A message-board line ``(msg TIME 1 "TEXT")``."""
    return BoardMessage(world.time, 1, text).format()


def accept_monitor(world: "World", data: bytes, n_monitors: int) -> tuple["Monitor | None", list[bytes]]:
    """A ``(dispinit ...)`` from a new address: a Monitor and its parameter messages, or an error."""
    version = read_dispinit(data)
    if version is None:
        return None, [replies.ILLEGAL_COMMAND_FORM.format()]
    max_monitors = world.sp.max_monitors
    if 0 < max_monitors <= n_monitors:
        return None, [replies.NO_MORE_MONITOR.format()]
    if version not in MONITOR_VERSIONS:
        # Versions 1, 2 (binary structs) and -1 (JSON) are not implemented.
        return None, [replies.ILLEGAL_CLIENT_VERSION.format()]
    mon = Monitor(version)
    return mon, mon.init_messages(world)


class Monitor:
    """One connected monitor; its ``show`` message is rebuilt only when the time or the
    stoppage time changes, as rcssserver caches it."""

    __slots__ = ("version", "closed", "_key", "_show")

    def __init__(self, version: int) -> None:
        self.version = version
        self.closed = False
        self._key: tuple[int, int] | None = None
        self._show = b""

    def init_messages(self, world: "World") -> list[bytes]:
        return ([world.sp.format(MONITOR_VERSION), world.pp.format(MONITOR_VERSION)]
                + [t.format(MONITOR_VERSION) for t in world.types])

    def show(self, world: "World") -> bytes:
        key = (world.time, world.stoppage)
        if key != self._key:
            self._key = key
            self._show = show_message(world, self.version)
        return self._show

    def handle(self, world: "World", data: bytes) -> list[bytes]:
        """One datagram from the monitor (``Monitor::parseCommand``; trainer commands in coach
        mode), answered on the message board when rcssserver answers."""
        try:
            cmd = parse_monitor_command(data, bool(world.sp.coach or world.sp.coach_w_referee))
        except CommandRefused as refused:
            return [board_message(world, refused.reply.text())]
        if isinstance(cmd, (MoveBall, MovePlayer)):
            return [board_message(world, apply_move(world, cmd).text())]
        name, args = cmd.name, cmd.args
        if name == "dispbye":
            self.closed = True
        elif name == "dispstart":
            kick_off(world)
        elif name == "dispplayer":
            side, unum, x, y, a = args
            move_player(world, _SIDES.get(side), unum, x / SHOWINFO_SCALE, y / SHOWINFO_SCALE,
                        float(a), (0.0, 0.0))
        elif name == "dispdiscard":
            side, unum = args
            if side in _SIDES and 1 <= unum <= 11:
                p = world.player(_SIDES[side], unum)
                if p.enabled:
                    p.enabled = False
                    world.refresh_on_pitch()
                    p.x, p.y = p.parking_spot()
        elif name == "compression":
            return [board_message(world, replies.COMPRESSION_UNSUPPORTED.text())]
        elif name == "dispfoul":
            x, y, side = args[0] / SHOWINFO_SCALE, args[1] / SHOWINFO_SCALE, args[2]
            if side == 0:
                drop_ball(world, x, y)
            elif side in _SIDES:
                call_foul(world, _SIDES[side], x, y)
        elif name == "dispcard":
            side, unum, color = args
            if side in _SIDES and 1 <= unum <= 11:
                world.player(_SIDES[side], unum).card = color
        elif name == "start":
            kick_off(world)
            return [board_message(world, replies.OK_START.text())]
        elif name == "change_mode":
            if args[0] not in PLAY_MODE_ID:
                return [board_message(world, replies.ILLEGAL_MODE.text())]
            set_play_mode(world, args[0])
            return [board_message(world, replies.OK_CHANGE_MODE.text())]
        elif name == "recover":
            world.recover_all()
            return [board_message(world, replies.OK_RECOVER.text())]
        elif name == "check_ball":
            return [board_message(world, check_ball_reply(world).text())]
        else:  # a second dispinit
            return [board_message(world, replies.ILLEGAL_COMMAND_FORM.text())]
        return []
