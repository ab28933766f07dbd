"""A client's first datagram as rcssserver 19 reads it: the player's ``(init ...)`` and
``(reconnect ...)`` (``src/stadium.cpp``, ``Stadium::parsePlayerInit``, ``parseReconnect``), the
trainer's ``(init (version V))`` (``src/coach.cpp``, its ``sscanf``) and the online coach's
``(init TEAM [NAME] [(version V)])`` (``src/coach.cpp``, ``OnlineCoach::parseInit``).

Each reader returns what the init names or raises :class:`InitRefused` with rcssserver's reply
to a malformed one; whether the named team, version or slot is accepted is the server's rule.
The player and the online coach take the same team-name rule (:data:`TEAM_NAME`).
"""

from __future__ import annotations

import re

from protocol import replies
from protocol.messages import Error
from protocol.coach import FLOAT

__all__ = ["InitRefused", "TEAM_NAME", "parse_player_init", "parse_reconnect",
           "parse_trainer_init", "parse_coach_init"]

TEAM_NAME = r"[+-_a-zA-Z0-9]{1,15}"
"""A team name as rcssserver's init reads it (at most 15 characters)."""

_INIT_TEAM = re.compile(r"\s*\(\s*init\s+(" + TEAM_NAME + r")\s*")
_PLAYER_VERSION = re.compile(r"\s*\(\s*version\s+([-+0-9.eE]+)\s*\)\s*")
_RECONNECT = re.compile(r"\s*\(\s*reconnect\s+(\S{1,127})\s+([-+]?\d+)")
_TRAINER_VERSION = re.compile(r"\s*\(\s*init\s*\(\s*version" + FLOAT + r"\s*\)")
_COACH_NAME = re.compile(r"\s*([+-_a-zA-Z0-9]{1,127})\s*")
_COACH_VERSION = re.compile(r"\s*\(\s*version" + FLOAT + r"\s*\)\s*")
_SPACE = "() \t\n\r\f\v"


class InitRefused(Exception):
    """An init or reconnect refused; ``reply`` is rcssserver's answer (``reply.format()`` the
    datagram)."""

    def __init__(self, reply: Error) -> None:
        super().__init__(reply)
        self.reply = reply


def parse_player_init(text: str) -> tuple[str, float, bool]:
    """``(init TEAM [(version V)] [(goalie)])`` -> (team, version, goalie); version 3 when
    none is given."""
    m = _INIT_TEAM.match(text)
    if m is None or not text.startswith("(init "):
        raise InitRefused(replies.ILLEGAL_TEAMNAME)
    team = m.group(1)
    pos = m.end(1)
    if pos < len(text) and text[pos] not in _SPACE:
        raise InitRefused(replies.ILLEGAL_TEAMNAME_OR_TOO_LONG)
    pos = m.end()
    version = 3.0
    goalie = False
    while pos < len(text) and text[pos] != "(" and text[pos] != ")":
        pos += 1
    while pos < len(text) and text[pos] != ")":
        if text.startswith("(version ", pos):
            v = _PLAYER_VERSION.match(text, pos)
            if v is None:
                raise InitRefused(replies.ILLEGAL_COMMAND_FORM)
            try:
                version = float(v.group(1))
            except ValueError:
                raise InitRefused(replies.ILLEGAL_COMMAND_FORM) from None
            pos = v.end()
        elif text.startswith("(goalie)", pos):
            goalie = True
            pos += len("(goalie)")
        else:
            raise InitRefused(replies.ILLEGAL_COMMAND_FORM)
        if pos >= len(text) or text[pos] not in _SPACE:
            raise InitRefused(replies.ILLEGAL_COMMAND_FORM)
        while pos < len(text) and text[pos].isspace():
            pos += 1
    return team, version, goalie


def parse_reconnect(text: str) -> tuple[str, int]:
    """``(reconnect TEAM UNUM)`` -> (team, unum)."""
    m = _RECONNECT.match(text)
    if m is None:
        raise InitRefused(replies.ILLEGAL_COMMAND_FORM)
    return m.group(1).rstrip(")"), int(m.group(2))


def parse_trainer_init(text: str) -> float:
    """The version of a trainer's ``(init ...)`` (``sscanf(" ( init ( version %lf ) ) ")``:
    anything else after init leaves the default 3.0)."""
    vm = _TRAINER_VERSION.match(text)
    return float(vm.group(1)) if vm else 3.0


def parse_coach_init(text: str) -> tuple[str, str, float | None]:
    """``(init TEAM [NAME] [(version V)])`` -> (team, name or "", version or None)."""
    if not text.startswith("(init"):
        raise InitRefused(replies.ILLEGAL_COMMAND_FORM)
    m = _INIT_TEAM.match(text)
    if not m:
        raise InitRefused(replies.ILLEGAL_COMMAND_FORM)
    team, rest = m.group(1), text[m.end():]
    name = ""
    if rest and rest[0] != "(":
        nm = _COACH_NAME.match(rest)
        if not nm:
            raise InitRefused(replies.ILLEGAL_COMMAND_FORM)
        name, rest = nm.group(1), rest[nm.end():]
        if rest and rest[0] not in "() \t\n":
            raise InitRefused(replies.ILLEGAL_COACHNAME_OR_TOO_LONG)
    i = rest.find("(")
    if i >= 0 and rest[i:].startswith("(version"):
        vm = _COACH_VERSION.match(rest[i:])
        if not vm:
            raise InitRefused(replies.ILLEGAL_COMMAND_FORM)
        return team, name, float(vm.group(1))
    return team, name, None
