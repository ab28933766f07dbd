"""Player command datagrams and their answers (rcssserver ``src/player_command_parser.ypp``,
``src/player.cpp``).

``execute(world, p, data)`` parses one datagram with ``protocol.commands.parse_commands``
(rcssserver's lexer and grammar) and runs the commands left to right; the commands before a
syntax error stand, then ``(error illegal_command_form)`` is answered, as rcssserver's bison
parser does.  It returns the reply datagrams (NUL-terminated) to send to that player, in order.
After ``(bye)`` the player is disabled (``p.enabled`` False): the caller closes its socket.
"""

from __future__ import annotations

from protocol import commands as pc
from protocol import replies
from protocol.messages import Ok, ScoreReply

from . import actions
from .body import sense_body_message
from .world import Player, World

ILLEGAL = replies.ILLEGAL_COMMAND_FORM.format()
NOT_NULL = replies.NOT_NULL_TERMINATED.format()
_OK_SYNCH_SEE = replies.OK_SYNCH_SEE.format()
_OK_GAUSSIAN_SEE = replies.OK_GAUSSIAN_SEE.format()
_COMPRESSION_UNSUPPORTED = replies.COMPRESSION_UNSUPPORTED.format()
DONE = b"(done)\0"
_CACHE: dict[bytes, tuple[tuple, bool]] = {}
"""Per datagram content: the (handler, command) pairs to run (commands with a handler and only
finite numbers) and whether a syntax error follows them.
Agents repeat the same commands and parse results are immutable, so a repeated datagram is
neither parsed nor checked again."""
_CACHE_SIZE = 4096
_CACHE_MAX_LEN = 256
"""Only short datagrams are memoised (agents' commands are far shorter): junk of up to 8 KB must
not be able to hold megabytes in the cache."""


def _plan(data: bytes) -> tuple[tuple, bool]:
    parsed = pc.parse_commands(data)
    steps = []
    plain = parsed.plain
    for cmd in parsed.commands:
        handler = _HANDLERS.get(type(cmd))
        if handler is not None and (plain or pc.is_finite(cmd)):
            steps.append((handler, cmd))
    return tuple(steps), parsed.error is not None


def execute(world: World, p: Player, data: bytes) -> list[bytes]:
    """Run one datagram of player commands; return the replies."""
    if data == DONE:
        p.done = True
        return []
    replies: list[bytes] = []
    n = len(data)
    if (n == 0 or data[-1] != 0 or n >= 8192) and p.version >= 8.0:
        replies.append(NOT_NULL)
    plan = _CACHE.get(data)
    if plan is None:
        plan = _plan(data)
        if n <= _CACHE_MAX_LEN:
            if len(_CACHE) >= _CACHE_SIZE:
                _CACHE.clear()
            _CACHE[data] = plan
    steps, error = plan
    for handler, cmd in steps:
        if not p.enabled:
            break
        r = handler(world, p, cmd)
        if r is not None:
            replies.append(r)
    if error:
        replies.append(ILLEGAL)
    return replies


def _msg(text: str | None) -> bytes | None:
    return None if text is None else text.encode("latin-1") + b"\0"


def _score(world: World, p: Player, _c) -> bytes:
    our, their = (world.score_l, world.score_r) if p.side == "l" else (world.score_r, world.score_l)
    return ScoreReply(world.time, our, their).format()


def _synch_see(world: World, p: Player, _c) -> bytes:
    actions.set_synch_see(world, p)
    return _OK_SYNCH_SEE


def _gaussian_see(world: World, p: Player, _c) -> bytes:
    p.gaussian_see = True
    return _OK_GAUSSIAN_SEE


def _done(world: World, p: Player, _c) -> None:
    p.done = True


def _bye(world: World, p: Player, _c) -> None:
    disable(world, p)
    p.main_action = True


def _ear(world: World, p: Player, c) -> bytes | None:
    return _msg(actions.ear(world, p, c.on, c.team, c.mode))


def _pointto(world: World, p: Player, c) -> None:
    if c.dist is None:
        actions.pointto(world, p, False)
    else:
        actions.pointto(world, p, True, c.dist, c.dir)


def _attentionto(world: World, p: Player, c) -> None:
    if c.team is None:
        actions.attentionto(world, p, False)
    else:
        actions.attentionto(world, p, True, c.team, c.unum)


_HANDLERS = {
    pc.Dash: lambda w, p, c: actions.dash(w, p, c.power, 0.0 if c.dir is None else c.dir),
    pc.DashLegs: lambda w, p, c: actions.dash_legs(w, p, list(c.legs)),
    pc.Turn: lambda w, p, c: actions.turn(w, p, c.moment),
    pc.TurnNeck: lambda w, p, c: actions.turn_neck(w, p, c.moment),
    pc.Kick: lambda w, p, c: actions.kick(w, p, c.power, c.dir),
    pc.LongKick: lambda w, p, c: None,  # parsed but disabled in rcssserver 19
    pc.Tackle: lambda w, p, c: actions.tackle(w, p, c.power_or_dir, bool(c.foul)),
    pc.Catch: lambda w, p, c: actions.catch(w, p, c.dir),
    pc.Move: lambda w, p, c: _msg(actions.move(w, p, c.x, c.y)),
    pc.ChangeView: lambda w, p, c: actions.change_view(w, p, c.width, c.quality),
    pc.ChangeFocus: lambda w, p, c: actions.change_focus(p, c.dist_moment, c.dir_moment),
    pc.Say: lambda w, p, c: actions.say(w, p, c.message),
    pc.PointTo: _pointto,
    pc.AttentionTo: _attentionto,
    pc.Ear: _ear,
    pc.SenseBodyRequest: lambda w, p, c: sense_body_message(w, p),
    pc.Score: _score,
    pc.SynchSee: _synch_see,
    pc.GaussianSee: _gaussian_see,
    pc.Done: _done,
    pc.Bye: _bye,
    pc.Compression: lambda w, p, c: _COMPRESSION_UNSUPPORTED,
    pc.Clang: lambda w, p, c: Ok("clang", f"(ver {c.min_ver} {c.max_ver})").format(),
}


def disable(world: World, p: Player) -> None:
    """Take a player off the pitch (bye or a dead connection), as ``Player::disable`` does."""
    if world.ball_holder is p:
        world.ball_holder = None
    p.enabled = False
    world.refresh_on_pitch()
    p.state = 0
    p.x, p.y = p.parking_spot()
    p.vx = p.vy = p.ax = p.ay = 0.0
