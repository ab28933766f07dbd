"""Monitor protocol (rcssserver ``src/dispsender.cpp``, ``src/serializermonitor.cpp``): the ``show``
message (v3/v4/v5 text monitors and ULG game logs), board messages ``(msg T B "TEXT")`` and the
monitor commands.

Version differences are data: :data:`SHOW_VERSIONS` says, per monitor version, whether the
stamina capacity, the ``(fp ...)`` focus item and the 12th count are present.  Game logs use
the same player layout (ULG4 = v3, ULG5 = v4, ULG6 = v5) but no ``(pm)``/``(tm)`` items:
pass ``log=True``.
"""

from __future__ import annotations

import re

import msgspec

from protocol import replies
from protocol.coach import CommandRefused, MoveBall, MovePlayer, read_move
from protocol.sexp import ProtocolError, Quoted, as_int as _int, as_number as _num, fmt_num, parse1

__all__ = ["ShowPlayer", "Show", "parse_show", "BoardMessage", "parse_board", "MonitorCommand",
           "parse_monitor_command", "is_dispinit", "read_dispinit", "SHOW_VERSIONS", "LOG_VERSION_TO_MONITOR"]

SHOW_VERSIONS: dict[int, dict[str, bool]] = {
    3: {"capacity": False, "focus_point": False, "change_focus_count": False},
    4: {"capacity": True, "focus_point": False, "change_focus_count": False},
    5: {"capacity": True, "focus_point": True, "change_focus_count": True},
}
LOG_VERSION_TO_MONITOR = {4: 3, 5: 4, 6: 5}
"""ULG game-log version -> monitor version whose player layout it uses."""


class ShowPlayer(msgspec.Struct, gc=False):
    side: str
    unum: int
    type_id: int
    state: int
    """PlayerState bits (0x1 enabled, 0x2 kicked, 0x8 goalie, 0x1000 tackling, ...)."""
    x: float
    y: float
    vx: float
    vy: float
    body: float
    neck: float
    view_quality: str
    """``h`` or ``l``."""
    view_width: float
    stamina: float
    effort: float
    recovery: float
    counts: tuple[int, ...]
    """kick dash turn catch move turn_neck change_view say tackle pointto attentionto [change_focus]."""
    capacity: float | None = None
    point: tuple[float, float] | None = None
    focus_point: tuple[float, float] | None = None
    attention: tuple[str, int] | None = None

    def wire(self, version: int) -> str:
        f = fmt_num
        out = [f"(({self.side} {self.unum}) {self.type_id} {hex(self.state) if self.state else '0'} "
               f"{f(self.x)} {f(self.y)} {f(self.vx)} {f(self.vy)} {f(self.body)} {f(self.neck)}"]
        if self.point is not None:
            out.append(f" {f(self.point[0])} {f(self.point[1])}")
        out.append(f" (v {self.view_quality} {f(self.view_width)})")
        if SHOW_VERSIONS[version]["focus_point"]:
            fd, fdir = self.focus_point or (0.0, 0.0)
            out.append(f" (fp {f(fd)} {f(fdir)})")
        cap = f" {f(self.capacity)}" if SHOW_VERSIONS[version]["capacity"] else ""
        out.append(f" (s {f(self.stamina)} {f(self.effort)} {f(self.recovery)}{cap})")
        if self.attention is not None:
            out.append(f" (f {self.attention[0]} {self.attention[1]})")
        n = 12 if SHOW_VERSIONS[version]["change_focus_count"] else 11
        out.append(" (c " + " ".join(str(c) for c in self.counts[:n]) + "))")
        return "".join(out)


class Show(msgspec.Struct, gc=False):
    """One ``show``; ``play_mode``/teams are None in a game-log show (``log=True``)."""

    time: int
    ball: tuple[float, float, float, float]
    players: list[ShowPlayer]
    play_mode: int | None = None
    teams: tuple[str, str, int, int] | None = None
    """(left name, right name, left score, right score); ``null`` names when not connected."""
    penalties: tuple[int, int, int, int] | None = None

    def format(self, version: int = 5, nul: bool = True) -> bytes:
        """As a monitor of ``version`` receives it (or, with ``play_mode`` None, a log line)."""
        out = [f"(show {self.time}"]
        if self.play_mode is not None:
            out.append(f" (pm {self.play_mode})")
        if self.teams is not None:
            ln, rn, ls, rs = self.teams
            pen = "" if self.penalties is None else " " + " ".join(map(str, self.penalties))
            out.append(f" (tm {ln} {rn} {ls} {rs}{pen})")
        out.append(" ((b) " + " ".join(fmt_num(v) for v in self.ball) + ")")
        for p in self.players:
            out.append(" " + p.wire(version))
        out.append(")")
        return "".join(out).encode("latin-1") + (b"\0" if nul else b"")


def _player(e: list) -> ShowPlayer:
    if not (isinstance(e, list) and len(e) >= 12 and isinstance(e[0], list) and len(e[0]) == 2):
        raise ProtocolError("malformed show player", 0)
    side, unum = e[0]
    state_text = e[2]
    try:
        state = int(state_text, 16) if isinstance(state_text, str) else _int(state_text)
    except ValueError:
        raise ProtocolError(f"bad player state {state_text!r}", 0) from None
    nums = [_num(v) for v in e[3:9]]
    rest = e[9:]
    point = None
    if len(rest) >= 2 and not isinstance(rest[0], list):
        point = (_num(rest[0]), _num(rest[1]))
        rest = rest[2:]
    items = {}
    for item in rest:
        if not (isinstance(item, list) and item and isinstance(item[0], str)):
            raise ProtocolError("malformed show player item", 0)
        items[item[0]] = item[1:]
    try:
        v, s, c = items["v"], items["s"], items["c"]
        fp = items.get("fp")
        att = items.get("f")
        return ShowPlayer(
            str(side), _int(unum), _int(e[1]), state, *nums, str(v[0]), _num(v[1]),
            _num(s[0]), _num(s[1]), _num(s[2]), tuple(_int(x) for x in c),
            _num(s[3]) if len(s) > 3 else None, point,
            (_num(fp[0]), _num(fp[1])) if fp else None,
            (str(att[0]), _int(att[1])) if att else None)
    except (KeyError, IndexError):
        raise ProtocolError("show player lacks (v), (s) or (c)", 0) from None


def parse_show(data: bytes) -> Show:
    """Parse a monitor or game-log ``show``; :class:`ProtocolError` if malformed."""
    e = parse1(data)
    if not (len(e) >= 3 and e[0] == "show" and isinstance(e[1], int)):
        raise ProtocolError("expected (show TIME ...)", 0)
    pm = teams = pen = ball = None
    players = []
    for item in e[2:]:
        if not (isinstance(item, list) and item):
            raise ProtocolError("malformed show item", 0)
        head = item[0]
        if head == "pm" and len(item) == 2:
            pm = _int(item[1])
        elif head == "tm" and len(item) in (5, 9):
            teams = (str(item[1]), str(item[2]), _int(item[3]), _int(item[4]))
            pen = tuple(_int(v) for v in item[5:]) or None
        elif head == ["b"] and len(item) == 5:
            ball = tuple(_num(v) for v in item[1:])
        else:
            players.append(_player(item))
    if ball is None:
        raise ProtocolError("show without a ball", 0)
    return Show(e[1], ball, players, pm, teams, pen)


class BoardMessage(msgspec.Struct, frozen=True, gc=False):
    """``(msg TIME BOARD "TEXT")``: board 1 is the message board."""

    time: int
    board: int
    text: str

    def format(self, nul: bool = True) -> bytes:
        return f'(msg {self.time} {self.board} "{self.text}")'.encode("latin-1") + (b"\0" if nul else b"")


def parse_board(data: bytes) -> BoardMessage:
    e = parse1(data)
    if not (len(e) == 4 and e[0] == "msg" and isinstance(e[1], int) and isinstance(e[2], int)
            and isinstance(e[3], Quoted)):
        raise ProtocolError("expected (msg TIME BOARD \"TEXT\")", 0)
    return BoardMessage(e[1], e[2], str(e[3]))


class MonitorCommand(msgspec.Struct, frozen=True, gc=False):
    """A monitor command: ``dispinit`` (``args`` = (version,) or ()), ``dispstart``, ``dispbye``,
    ``dispfoul`` (x16, y16, side), ``dispplayer`` (side, unum, x16, y16, angle),
    ``dispdiscard`` (side, unum), ``dispcard`` (side, unum, color), ``compression`` (level)."""

    name: str
    args: tuple = ()

    def format(self, nul: bool = True) -> bytes:
        if self.name == "dispinit" and self.args:
            text = f"(dispinit version {fmt_num(self.args[0])})"
        else:
            text = "(" + " ".join([self.name] + [a if isinstance(a, str) else fmt_num(a) for a in self.args]) + ")"
        return text.encode("latin-1") + (b"\0" if nul else b"")


# rcssserver's Monitor::parseCommand (src/monitor.cpp) reads with sscanf after a prefix test
_DISPINIT = re.compile(rb"\s*\(\s*dispinit(?:\s+version\s+([+-]?\d+(?:\.\d*)?))?\s*\)")
_IS_DISPINIT = re.compile(rb"\s*\(\s*dispinit\b")
_INT = r"\s+([+-]?\d+)"
_READERS = (  # (prefix, pattern), tried in this order
    ("(dispplayer", re.compile(r"\s*\(\s*dispplayer" + _INT * 5 + r"\s*\)")),
    ("(dispdiscard", re.compile(r"\s*\(\s*dispdiscard" + _INT * 2 + r"\s*\)")),
    ("(compression", re.compile(r"\s*\(\s*compression" + _INT + r"\s*\)")),
    ("(dispfoul", re.compile(r"\s*\(\s*dispfoul" + _INT * 3 + r"\s*\)")),
    ("(dispcard", re.compile(r"\s*\(\s*dispcard" + _INT * 2 + r"\s+([^)]{1,7})\s*\)")),
)
_CARDS = ("yellow", "red")
_CHANGE_MODE = re.compile(r"\s*\(\s*change_mode\s+([-0-9a-zA-Z.+*/?<>_]{1,127})\s*\)")
_TRAINER = (("(start)", "start"), ("(recover", "recover"), ("(check_ball", "check_ball"))
"""Argument-less trainer commands a monitor may send in coach mode, by prefix."""


def is_dispinit(data: bytes) -> bool:
    """Whether a datagram on the player port is a monitor's init (tried before player init)."""
    return _IS_DISPINIT.match(data) is not None


def read_dispinit(data: bytes) -> int | None:
    """The monitor version of a ``(dispinit [version V])`` (1 without one), None if malformed."""
    m = _DISPINIT.match(data.split(b"\0", 1)[0])
    if m is None:
        return None
    return int(float(m.group(1))) if m.group(1) is not None else 1


def parse_monitor_command(data: bytes | str, trainer: bool = False) -> MonitorCommand | MoveBall | MovePlayer:
    """A monitor command as rcssserver 19 reads it (``Monitor::parseCommand``): ``dispbye`` and
    ``dispstart`` exactly, the others by prefix and sscanf (integers; a card ``yellow`` or
    ``red``); with ``trainer`` (coach mode) also ``start``, ``change_mode``, ``move`` (a
    :class:`~protocol.coach.MoveBall` / :class:`~protocol.coach.MovePlayer`), ``recover`` and
    ``check_ball``.  Anything else raises :class:`~protocol.coach.CommandRefused` with the
    reply rcssserver writes on the board (``illegal_command_form``, or a move's error)."""
    if isinstance(data, bytes):
        data = data.split(b"\0", 1)[0].decode("latin-1")
    text = data.rstrip("\n")
    if text in ("(dispbye)", "(dispstart)"):
        return MonitorCommand(text[1:-1])
    init = _DISPINIT.match(text.encode("latin-1", "replace"))
    if init is not None:
        v = init.group(1)
        return MonitorCommand("dispinit", () if v is None else (float(v) if b"." in v else int(v),))
    for prefix, pattern in _READERS:
        if text.startswith(prefix):
            m = pattern.match(text)
            if m is None or (prefix == "(dispcard" and m.group(3) not in _CARDS):
                raise CommandRefused(replies.ILLEGAL_COMMAND_FORM)
            return MonitorCommand(prefix[1:], tuple(v if v in _CARDS else int(v) for v in m.groups()))
    if trainer:
        for prefix, name in _TRAINER:
            if text.startswith(prefix):
                return MonitorCommand(name)
        if text.startswith("(change_mode"):
            m = _CHANGE_MODE.match(text)
            if m is not None:
                return MonitorCommand("change_mode", (m.group(1),))
        elif text.startswith("(move"):
            return read_move(text)
    raise CommandRefused(replies.ILLEGAL_COMMAND_FORM)
