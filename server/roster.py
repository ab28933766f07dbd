"""Player connection rules: team and uniform number assignment for a parsed ``(init ...)`` or
``(reconnect ...)`` (``protocol.inits`` reads them), with rcssserver's error strings (rcssserver ``Stadium::parsePlayerInit``,
``Team::newPlayer``, ``Stadium::reconnectPlayer``).  No sockets here: the network layer calls these
and sends the result.
"""

from __future__ import annotations

from typing import Any, Iterable

from protocol import replies
from protocol.inits import InitRefused
from protocol.messages import ChangePlayerType, InitReply, Reconnect

from . import actions
from .world import STATE_GOALIE, STATE_STAND, Player, World

MAX_VERSION = 19
"""rcssserver 19 has serializers for protocol versions 1..19."""

def add_player(world: World, team: str, version: float, goalie: bool) -> Player:
    """Register a new player: side by team order, unum = team size + 1 (``Team::newPlayer``)."""
    sp = world.sp
    if team in (sp.fixed_teamname_l, sp.fixed_teamname_r) and team:
        raise InitRefused(replies.CONFLICT_WITH_FIXED_TEAMNAME)
    if not world.team_l or world.team_l == team:
        side = "l"
        world.team_l = team
    elif not world.team_r or world.team_r == team:
        side = "r"
        world.team_r = team
    else:
        raise InitRefused(replies.NO_MORE_TEAM)
    size = world.team_size[side]
    team_slots = world.players[:size] if side == "l" else world.players[11:11 + size]
    free = next((q for q in team_slots if not q.enabled and q.card != "red"), None)
    if (not 1.0 <= version < MAX_VERSION + 1 or (size >= 11 and free is None)
            or (goalie and any(q.goalie and q is not free for q in team_slots))):
        raise InitRefused(replies.NO_MORE_PLAYER)
    if free is not None:
        # Deviation from rcssserver (which always hands out size + 1): a departed player's
        # slot (bye, or its client gone) goes to the next init of its team, so that a
        # restarted agent takes its old place even in play_on, where reconnect is refused.
        p = free
        _reset_counters(p, sp)
    else:
        p = world.player(side, size + 1)
        world.team_size[side] = size + 1
    p.team = team
    p.version = version
    p.goalie = goalie
    p.enabled = True
    world.refresh_on_pitch()
    p.state = STATE_STAND | (STATE_GOALIE if goalie else 0)
    p.catch_ban = 0
    p.goalie_moves = 0
    # rcssserver starts a right-side player at 180 degrees, but its uncommitted body is 0 and
    # the next before_kick_off step copies that over: whether a first turn turns from 180 or
    # from 0 would depend on the step the client's answer lands in (start-up timing), so
    # every player starts at 0, which is what any show or see after that step says anyway.
    p.angle_body = 0.0
    p.angle_body_next = 0.0
    _set_noise(world, p)
    world.recover(p)
    if version >= 18:
        actions.set_synch_see(world, p)
    return p


def init_reply(world: World, p: Player) -> list[bytes]:
    """What an accepted ``(init)`` is answered: ``(init SIDE UNUM MODE)``, the parameters and
    ``(ok synch_see)`` for v18+, as rcssserver answers."""
    head = InitReply(p.side, p.unum, world.play_mode).format()
    return [head] + param_messages(world, p) + ([replies.OK_SYNCH_SEE.format()] if p.version >= 18 else [])


def reconnect_reply(world: World, p: Player) -> list[bytes]:
    """What an accepted ``(reconnect)`` is answered: ``(reconnect SIDE MODE)`` and the
    parameters, as rcssserver answers."""
    return [Reconnect(p.side, world.play_mode).format()] + param_messages(world, p)


def param_messages(world: World, p: Player) -> list[bytes]:
    """server_param, player_param and the player types in ``p``'s version's format (v7+), then
    the types of the players already changed (the opponents' without the type)."""
    v = int(p.version)
    if v < 7:
        return []
    out = [world.sp.format(v), world.pp.format(v)] + [t.format(v) for t in world.types]
    for q in world.players:
        if q.version and q.type_id != 0:
            out.append(ChangePlayerType(q.unum, q.type_id if q.side == p.side else None).format())
    return out


class HeldInits:
    """Inits held back for the restart race of synchronous mode.

    A client killed between a (think) and its (done) leaves the server waiting up to 1.25 s
    with nothing to send it, so nothing reveals its closed port (ICMP refused); a restarted
    agent's init in that window would find no free slot and join as a new number, beside a
    ghost.  So an init from the host of a team-mate that owes its (done) waits until the next
    think phase has ended: by then that team-mate has been sent the next cycle's messages and
    either answered (alive: the init gets a new number, as in rcssserver) or been dropped on
    its refused port (dead: the init takes its slot).  The wait is at most two missed-cycle
    timeouts; an init that retries meanwhile (from the same address) stays held, once.
    """

    def __init__(self) -> None:
        self._held: dict[Any, tuple[str, float, bool, int]] = {}

    def __bool__(self) -> bool:
        return bool(self._held)

    def hold(self, addr, team: str, version: float, goalie: bool, step: int,
             owing: Iterable[tuple[str, str]]) -> bool:
        """True if this init must wait: its address has one held already, or a player of
        ``team`` from ``addr``'s host is among ``owing`` ((host, team) of players owing
        their (done)).  ``step`` is the server's step count now."""
        held = self._held.get(addr)
        if held is None:
            if (addr[0], team) not in set(owing):
                return False
            step_held = step
        else:
            step_held = held[3]
        self._held[addr] = (team, version, goalie, step_held)
        return True

    def due(self, step: int) -> list[tuple[Any, str, float, bool]]:
        """The inits to answer now, at the end of a think phase (``step`` steps done): those
        held before the last step, i.e. across one whole think phase since."""
        out = [(addr, t, v, g) for addr, (t, v, g, s) in self._held.items() if s < step]
        for entry in out:
            del self._held[entry[0]]
        return out


def _reset_counters(p: Player, sp) -> None:
    """A new client on a reused slot starts with fresh sense_body counters and view."""
    for name in ("kick_count", "dash_count", "turn_count", "say_count", "turn_neck_count",
                 "catch_count", "move_count", "change_view_count", "change_focus_count",
                 "tackle_count", "pointto_count", "attentionto_count"):
        setattr(p, name, 0)
    p.view_width = "normal"
    p.view_quality = "high"
    p.visible_angle = sp.visible_angle
    p.synch_see = False
    p.see_count = 0
    p.attention_side = None
    p.attention_unum = 0


def _set_noise(world: World, p: Player) -> None:
    sp = world.sp
    p.randp = sp.player_rand
    p.kick_rand = p.ptype.kick_rand
    if sp.team_actuator_noise:
        p.randp *= sp.prand_factor_l if p.side == "l" else sp.prand_factor_r
        p.kick_rand *= sp.kick_rand_factor_l if p.side == "l" else sp.kick_rand_factor_r


def reconnect_player(world: World, team: str, unum: int) -> Player:
    """``(reconnect TEAM UNUM)``: re-enable that slot of a registered team (``src/stadium.cpp``)."""
    if world.play_mode == "play_on":
        raise InitRefused(replies.CANNOT_RECONNECT_WHILE_PLAYON)
    side = world.side_of(team)
    if side is None or not 1 <= unum <= 11:
        raise InitRefused(replies.NO_SUCH_TEAM_OR_PLAYER)
    p = world.player(side, unum)
    if p.card == "red":
        raise InitRefused(replies.RED_CARDED_PLAYER)
    if p.version == 0.0:
        p.version = 3.0
        p.team = team
        world.recover(p)
    _set_noise(world, p)
    p.enabled = True
    world.refresh_on_pitch()
    p.state = STATE_STAND | (STATE_GOALIE if p.goalie else 0)
    return p
