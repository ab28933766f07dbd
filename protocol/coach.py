"""Trainer (offline coach, port 6001) and online coach (port 6002) commands (rcssserver
``src/coach.cpp``).

Typed commands with ``wire()`` for coach clients, and :func:`parse_coach_command` for their
well-formed shapes.  rcssserver reads these with ``sscanf`` and is more lenient (it accepts
``(look`` without its parenthesis, for instance); the server keeps those acceptance rules itself
(``server/trainer.py``).  Replies (``ok``, ``error``, ``see_global``, ``hear``) are in
:mod:`protocol.messages` and :mod:`protocol.see`.
"""

from __future__ import annotations

import msgspec

from protocol.sexp import ProtocolError, Quoted, fmt_num, parse1

__all__ = ["KEEPAWAY_END", "exact_num", "CoachCommand", "MoveBall", "MovePlayer", "ChangeMode", "CoachSay",
           "ChangePlayerTypeCmd", "parse_coach_command"]

KEEPAWAY_END = "training Keepaway end"
"""Said by the keepaway coach instead of the episode reset after the run's last episode (our
extension; rcssserver's referee has no bound).  Any trainer message ends a keeper's episode, so
older players close the last episode as usual; ours also stop learning and leave the game."""

def exact_num(x: float) -> str:
    """A coordinate with all its digits (the shortest text that reads back as the same double):
    rcssserver reads trainer moves with ``%lf``, so a trainer can place objects exactly where
    it computed them, which ``%g``'s six digits would not."""
    return repr(float(x))


_SIMPLE = ("start", "look", "team_names", "recover", "check_ball", "done", "bye")
_SWITCHES = ("eye", "ear")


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


def _text(item) -> str:
    if isinstance(item, list):
        return "(" + " ".join(_text(i) for i in item) + ")"
    if isinstance(item, Quoted):
        return f'"{item}"'
    return item if isinstance(item, str) else fmt_num(item)


def _nums(items: list) -> list[float]:
    if not all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in items):
        raise ProtocolError("expected numbers", 0)
    return [float(v) for v in items]


def parse_coach_command(data: bytes) -> CoachCommand:
    """Parse a well-formed trainer / online-coach command; :class:`ProtocolError` otherwise."""
    e = parse1(data)
    if not e or not isinstance(e[0], str):
        raise ProtocolError("expected (COMMAND ...)", 0)
    name, args = e[0], e[1:]
    if name in _SIMPLE and not args:
        return CoachCommand(name)
    if name in _SWITCHES and args in (["on"], ["off"]):
        return CoachCommand(name, args[0])
    if name == "compression" and len(args) == 1 and type(args[0]) is int:
        return CoachCommand(name, args[0])
    if name == "change_mode" and len(args) == 1 and isinstance(args[0], str) and not isinstance(args[0], Quoted):
        return ChangeMode(name, args[0])
    if name == "say" and args:
        return CoachSay(name, " ".join(_text(a) for a in args))
    if name == "move" and args and isinstance(args[0], list):
        obj, nums = args[0], _nums(args[1:])
        if obj == ["ball"] and len(nums) in (2, 5):
            return MoveBall(name, None, nums[0], nums[1], None if len(nums) == 2 else (nums[3], nums[4]))
        if len(obj) == 3 and obj[0] == "player" and type(obj[2]) is int and len(nums) in (2, 3, 5):
            return MovePlayer(name, None, _text(obj[1]), obj[2], nums[0], nums[1],
                              nums[2] if len(nums) > 2 else None, (nums[3], nums[4]) if len(nums) == 5 else None)
    if name == "change_player_type" and all(type(a) is int for a in args[-2:]):
        if len(args) == 3 and isinstance(args[0], str):
            return ChangePlayerTypeCmd(name, None, args[0], args[1], args[2])
        if len(args) == 2:
            return ChangePlayerTypeCmd(name, None, None, args[0], args[1])
    raise ProtocolError(f"not a well-formed coach command: {name}", 0)
