"""Trainer (offline coach, port 6001) and online coach (port 6002) commands (rcssserver
``src/coach.cpp``).

Typed commands with ``wire()`` for coach clients, and :func:`parse_coach_command`, which reads
them as rcssserver 19 does (with ``sscanf``, so more leniently than their S-expression shape: it
accepts ``(look`` without its parenthesis, for instance) and refuses with rcssserver's replies;
the server's trainer and online coaches use it.  Replies (``ok``, ``error``, ``see_global``, ``hear``) are in
:mod:`protocol.messages` and :mod:`protocol.see`.
"""

from __future__ import annotations

import math
import re

import msgspec

from protocol import replies
from protocol.messages import Error
from protocol.sexp import ProtocolError, fmt_num

__all__ = ["KEEPAWAY_END", "exact_num", "CoachCommand", "MoveBall", "MovePlayer", "ChangeMode", "CoachSay",
           "ChangePlayerTypeCmd", "FreeformSay", "CommandRefused", "command_name", "read_move",
           "parse_coach_command", "FLOAT"]

KEEPAWAY_END = "training Keepaway end"
"""Said by the keepaway coach instead of the episode reset after the run's last episode (our
extension; rcssserver's referee has no bound).  Any trainer message ends a keeper's episode, so
older players close the last episode as usual; ours also stop learning and leave the game."""

def exact_num(x: float) -> str:
    """A coordinate with all its digits (the shortest text that reads back as the same double):
    rcssserver reads trainer moves with ``%lf``, so a trainer can place objects exactly where
    it computed them, which ``%g``'s six digits would not."""
    return repr(float(x))




class CoachCommand(msgspec.Struct, frozen=True, gc=False):
    """An argument-less command (``start``, ``look``, ...) or ``eye``/``ear`` with ``arg`` on/off,
    or ``compression`` with ``arg`` the level."""

    name: str
    arg: str | int | None = None

    def wire(self) -> str:
        return f"({self.name})" if self.arg is None else f"({self.name} {self.arg})"


class MoveBall(CoachCommand, frozen=True, gc=False):
    """``(move (ball) X Y)``, or with a velocity ``(move (ball) X Y 0 VX VY)`` (the third number
    is ignored by rcssserver; ``(move (ball) X Y VX VY)`` is refused)."""

    x: float = 0.0
    y: float = 0.0
    vel: tuple[float, float] | None = None

    def wire(self, exact: bool = False) -> str:
        """``exact``: the position with all its digits (see :func:`exact_num`)."""
        f = fmt_num
        p = exact_num if exact else fmt_num
        tail = "" if self.vel is None else f" 0 {f(self.vel[0])} {f(self.vel[1])}"
        return f"(move (ball) {p(self.x)} {p(self.y)}{tail})"


class MovePlayer(CoachCommand, frozen=True, gc=False):
    """``(move (player TEAM UNUM) X Y [DIR [VX VY]])`` in world coordinates."""

    team: str = ""
    unum: int = 0
    x: float = 0.0
    y: float = 0.0
    body: float | None = None
    vel: tuple[float, float] | None = None

    def wire(self, exact: bool = False) -> str:
        """``exact``: the position with all its digits (see :func:`exact_num`)."""
        f = fmt_num
        p = exact_num if exact else fmt_num
        out = f"(move (player {self.team} {self.unum}) {p(self.x)} {p(self.y)}"
        if self.body is not None:
            out += f" {f(self.body)}"
            if self.vel is not None:
                out += f" {f(self.vel[0])} {f(self.vel[1])}"
        return out + ")"


class ChangeMode(CoachCommand, frozen=True, gc=False):
    """``(change_mode PLAY_MODE)``."""

    def wire(self) -> str:
        return f"(change_mode {self.arg})"


class CoachSay(CoachCommand, frozen=True, gc=False):
    """Trainer ``(say MESSAGE)`` (unquoted); online coach ``(say (freeform "TEXT"))`` etc. as raw text."""

    def wire(self) -> str:
        return f"(say {self.arg})"


class ChangePlayerTypeCmd(CoachCommand, frozen=True, gc=False):
    """Trainer ``(change_player_type TEAM UNUM TYPE)``; online coach ``(change_player_type UNUM TYPE)``."""

    team: str | None = None
    unum: int = 0
    type_id: int = 0

    def wire(self) -> str:
        team = f"{self.team} " if self.team is not None else ""
        return f"(change_player_type {team}{self.unum} {self.type_id})"


class FreeformSay(CoachCommand, frozen=True, gc=False):
    """Online coach (v7+) ``(say (freeform "TEXT"))``; ``arg`` is TEXT."""

    def clang(self) -> str:
        """The message as the players hear it: ``(freeform "TEXT")``."""
        return f'(freeform "{self.arg}")'

    def wire(self) -> str:
        return f"(say {self.clang()})"


class CommandRefused(ProtocolError):
    """A command rcssserver refuses; ``reply`` is the error it answers."""

    def __init__(self, reply: Error) -> None:
        super().__init__(reply.message, 0)
        self.reply = reply


# rcssserver reads these commands with sscanf (``src/coach.cpp``), so matching is by regex on the
# text, not by S-expression structure: ``(look`` is a valid look, anything may follow a command's
# arguments, and a number is whatever ``%lf`` / ``%d`` read.
_COMMAND = re.compile(r"\s*\(\s*([-0-9a-zA-Z.+*/?<>_]+)")
FLOAT = r"\s*([+-]?(?:(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?|inf(?:inity)?|nan))"
"""``%lf``: one number after optional white space (also ``inf`` and ``nan``), as a group."""
_MOVE = re.compile(r"\s*\(\s*move\s*\(\s*([^)]{1,127})\)" + ("(?:" + FLOAT + ")?") * 5, re.I)
_PLAYER_OBJ = re.compile(r"\(player\s+(\S+)\s+([+-]?\d+)")
_MODE_ARG = re.compile(r"\s*\(\s*change_mode\s+([-0-9a-zA-Z.+*/?<>_]{1,127})")
_ONOFF = re.compile(r"\s*\(\s*(?:eye|ear)\s+([^ ()]{1,15})")
_SAY = re.compile(r"\s*\(\s*\S*?\s+([-0-9a-zA-Z ().+*/?<>_]+)")
_CPT_TRAINER = re.compile(r"\s*\(\s*change_player_type\s+(\S{1,127})\s+([+-]?\d+)\s+([+-]?\d+)")
_CPT_COACH = re.compile(r"\s*\(\s*change_player_type\s+([+-]?\d+)\s+([+-]?\d+)")
_COMPRESSION = re.compile(r"\s*\(\s*compression\s+([+-]?\d+)")
_FREEFORM = re.compile(r'\s*\(\s*say\s*\(\s*freeform\s+"([^"]*)"\s*\)\s*\)')
_TEAM_SIZE = 11

_COMMON = ("look", "team_names", "check_ball", "eye", "done", "compression")
_TRAINER = _COMMON + ("start", "change_mode", "move", "recover", "ear", "say", "change_player_type")
_ONLINE = _COMMON + ("say", "change_player_type", "bye", "team_graphic")


def _refuse(reply: Error = replies.ILLEGAL_COMMAND_FORM):
    raise CommandRefused(reply)


def command_name(text: str) -> str | None:
    """The command word of a coach datagram's text (``( look`` gives ``look``), None if none."""
    m = _COMMAND.match(text)
    return m.group(1) if m else None


def _chop_say(msg: str) -> str:
    """``chop_last_parenthesis``: the message without the command's closing parenthesis."""
    i = msg.rfind(")")
    return msg[:i] if i >= 0 else msg


def read_move(text: str) -> MoveBall | MovePlayer:
    """A ``move`` as rcssserver's trainer and monitor read it (``Coach::parse_move``): refused
    with ``illegal_object_form`` (no object, no two numbers, NaN, bad player) or
    ``illegal_command_form`` (a count of numbers it has no form for)."""
    m = _MOVE.match(text)
    if not m:
        _refuse(replies.ILLEGAL_OBJECT_FORM)
    nums = []
    for g in m.groups()[1:]:
        if g is None:
            break
        nums.append(float(g))
    if len(nums) < 2 or any(math.isnan(v) for v in nums):
        _refuse(replies.ILLEGAL_OBJECT_FORM)
    obj = "(" + m.group(1) + ")"
    if obj == "(ball)":
        if len(nums) == 4:
            _refuse()
        vel = (nums[3], nums[4]) if len(nums) == 5 else None  # a third number is ignored
        return MoveBall("move", None, nums[0], nums[1], vel)
    pm = _PLAYER_OBJ.match(obj)
    if not pm:
        _refuse(replies.ILLEGAL_OBJECT_FORM)
    unum = int(pm.group(2))
    if not 1 <= unum <= _TEAM_SIZE:
        _refuse(replies.ILLEGAL_OBJECT_FORM)
    if len(nums) == 4:
        _refuse()
    return MovePlayer("move", None, pm.group(1).rstrip(")"), unum, nums[0], nums[1],
                      nums[2] if len(nums) >= 3 else None, (nums[3], nums[4]) if len(nums) == 5 else None)


def _read(name: str, text: str, online: bool, version: float) -> CoachCommand:
    if name in ("eye", "ear"):
        m = _ONOFF.match(text)
        if not m or m.group(1) not in ("on", "off"):
            _refuse()
        return CoachCommand(name, m.group(1))
    if name == "compression":
        m = _COMPRESSION.match(text)
        return CoachCommand(name, int(m.group(1))) if m else _refuse()
    if name == "change_mode":
        m = _MODE_ARG.match(text)
        return ChangeMode(name, m.group(1)) if m else _refuse()
    if name == "move":
        return read_move(text)
    if name == "say":
        if online and version >= 7:
            m = _FREEFORM.match(text)
            return FreeformSay(name, m.group(1)) if m else _refuse(replies.COULD_NOT_PARSE_SAY)
        m = _SAY.match(text)
        return CoachSay(name, _chop_say(m.group(1))) if m else _refuse()
    if name == "change_player_type":
        if online:
            m = _CPT_COACH.match(text)
            return ChangePlayerTypeCmd(name, None, None, int(m.group(1)), int(m.group(2))) if m else _refuse()
        m = _CPT_TRAINER.match(text)
        if not m:
            _refuse()
        return ChangePlayerTypeCmd(name, None, m.group(1), int(m.group(2)), int(m.group(3)))
    return CoachCommand(name)


def parse_coach_command(data: bytes | str, online: bool = False, version: float = 19.0) -> CoachCommand:
    """A trainer's (``online`` False) or an online coach's command of protocol ``version`` as
    rcssserver reads it; :class:`CommandRefused` with rcssserver's reply otherwise
    (``illegal_command_form``, ``unknown_command``, ``illegal_object_form``,
    ``could_not_parse_say``).  ``data`` is the datagram's text without its NUL.  The play mode of
    ``change_mode`` and the sizes of a say are the server's to check."""
    text = data.decode("latin-1") if isinstance(data, bytes) else data
    name = command_name(text)
    if name is None:
        _refuse()
    if name not in (_ONLINE if online else _TRAINER):
        _refuse(replies.UNKNOWN_COMMAND)
    return _read(name, text, online, version)
