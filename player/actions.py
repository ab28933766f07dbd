"""One cycle's commands: at most one main action (dash, turn or kick) plus a neck turn.

The same object feeds the world model's prediction (what the commands will do) and the wire
(what to send), so the two can never disagree.
"""

from __future__ import annotations

from player.geometry import polar
from protocol.commands import short_num
from protocol.sexp import tagged_format

# protocol.commands' Kick, Dash, Turn and TurnNeck as written each cycle, without building them
_KICK = tagged_format("kick", 2)
_DASH = tagged_format("dash", 1)
_DASH_DIR = tagged_format("dash", 2)
_TURN = tagged_format("turn", 1)
_NECK = tagged_format("turn_neck", 1)


class Actions:
    __slots__ = ("dash", "turn", "kick", "kick_acc", "neck", "say")

    def __init__(self) -> None:
        self.dash: tuple[float, float] | None = None   # (power, direction)
        self.turn = 0.0
        self.kick: tuple[float, float] | None = None   # (power, direction)
        self.kick_acc = 0j                             # expected ball acceleration
        self.neck = 0.0
        self.say: str | None = None                    # a written (say "...") command

    @property
    def has_main(self) -> bool:
        return self.dash is not None or self.turn != 0.0 or self.kick is not None

    def do_dash(self, power: float, direction: float = 0.0) -> None:
        self.dash = (power, direction)

    def do_turn(self, moment: float) -> None:
        self.turn = moment if moment != 0.0 else 1e-9

    def do_kick(self, power: float, direction: float, rate: float, body: float) -> None:
        power = max(0.0, min(100.0, power))
        self.kick = (power, direction)
        self.kick_acc = polar(power * rate, body + direction)

    def encode(self) -> str:
        if self.kick is not None:
            p, d = self.kick
            out = _KICK % (short_num(p), short_num(d))
        elif self.dash is not None:
            p, d = self.dash
            out = _DASH % short_num(p) if d == 0 else _DASH_DIR % (short_num(p), short_num(d))
        elif self.turn:
            out = _TURN % short_num(self.turn)
        else:
            out = ""
        if self.neck:
            out += _NECK % short_num(self.neck)
        if self.say is not None:
            out += self.say
        return out
