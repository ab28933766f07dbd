"""The sees due after a think are composed while the clients think (server.see_ahead) and kept
unless something the think phase did could show in them.  Composing ahead must never change
the game: a server that composes them ahead, and gives them up when a datagram of the think
phase could show in them, sends every client the datagrams of a server that composes every
see at its moment, whatever its clients and monitors send and when."""

from __future__ import annotations

import random

from protocol import commands as pc
from protocol.params import PlayerParam, ServerParam, generate_player_types
from server import commands, monitor, roster
from server.app import Server
from server.network import Session
from server.see_ahead import Twin
from server.world import World
from server.trainer import accept_trainer

from .test_determinism import _Loop

# Player commands no see shows before the step (most of them, so that many think phases keep
# their sees), then those that drop them
UNSEEN_CMDS = [b"(dash 60)", b"(dash 40 30)", b"(turn 20)", b"(turn_neck 15)", b"(turn_neck -30)",
               b"(dash 50)(turn_neck 10)", b"(say hi)", b"(attentionto our 1)", b"(ear off)",
               b"(sense_body)", b"(score)", b"(clang (ver 7 8))", b"(compression 1)",
               b"(bogus 1)", b"(dash (l 50 0) (r 40 10))"]
SEEN_CMDS = [b"(kick 80 0)", b"(kick 30 90)", b"(tackle 40)", b"(pointto 10 20)", b"(pointto off)",
             b"(change_view narrow)", b"(change_view wide high)", b"(change_view normal low)",
             b"(change_view normal)", b"(catch 0)", b"(move -5 5)", b"(gaussian_see)",
             b"(turn 10)(tackle 20)"]
TRAINER_CMDS = [b"(move (ball) 0 0)", b"(move (player keepers 2) -3 4 90 0 0)",
                b"(change_mode play_on)", b"(look)", b"(eye on)", b"(eye off)", b"(recover)"]
MONITOR_CMDS = [b"(compression 1)", b"(nonsense)", b"(dispplayer 1 2 -300 400 45)"]


class NoAhead(Server):
    """The reference: every see after the think composed at its moment, straight from the
    late-see generator (no recorder, no twin)."""

    def _plan_ahead(self) -> None:
        self._ahead = None

    def _post_think_sees(self) -> None:
        for ev in self._post_think:
            self.event(ev, self.world.rng_see_late)


class CountingTwin(Twin):
    __slots__ = ("take_overs",)

    def __init__(self) -> None:
        super().__init__()
        self.take_overs = 0

    def take_over(self, world) -> None:
        self.take_overs += 1
        super().take_over(world)


class Ahead(Server):
    """Counts the think phases whose sees composed ahead were sent."""

    kept = 0

    def __init__(self, *a, **k) -> None:
        super().__init__(*a, **k)
        self._twin = CountingTwin()

    def _post_think_sees(self) -> None:
        ahead = self._ahead
        super()._post_think_sees()
        if ahead is not None and ahead.out:  # (given up, they are cleared)
            self.kept += 1


def _game(cls: type, seed: int):
    sp = ServerParam()
    for k, v in dict(synch_mode=True, keepaway=True, keepaway_start=0, keepaway_logging=False,
                     game_logging=False, text_logging=False, half_time=-1, coach=True).items():
        sp.set(k, v)
    server = cls(sp, PlayerParam(), seed=seed)

    server.loop = _Loop()
    log: dict[str, list[bytes]] = {}  # per client: the order between clients is not kept

    def session(kind, obj, name):
        s = Session(kind, obj, ("127.0.0.1", 9), obj.version, server._on_session,
                    server._on_session_error)
        s.send = log.setdefault(name, []).append
        return s

    players = []
    for i, version in enumerate((15.0, 13.0, 19.0, 15.0, 8.0)):
        p = roster.add_player(server.world, "keepers" if i < 3 else "takers", version, i == 0)
        s = session("player", p, f"p{i}")
        server.player_sessions[p.index] = s
        players.append(s)
    server._rebuild_active()
    t, _ = accept_trainer(server.world, b"(init (version 15))\0", False)
    server.trainer = trainer = session("trainer", t, "trainer")
    m, _ = monitor.accept_monitor(server.world, b"(dispinit version 4)\0", 0)
    mon = session("monitor", m, "monitor")
    server.monitors.append(mon)
    return server, players, trainer, mon, log


def _play(cls: type, cycles: int, seed: int) -> tuple:
    """A scripted game: every cycle's datagrams the same whatever ``cls``; the monitor's come
    while the clients think, as they would from its own socket."""
    rnd = random.Random(5)
    server, players, trainer, mon, log = _game(cls, seed)
    for cycle in range(cycles):
        for s in players:
            cmd = rnd.choice(UNSEEN_CMDS if rnd.random() < 0.9 else SEEN_CMDS)
            s.pending = [cmd + b"\0", b"(done)\0"]
        if cycle == cycles - 100:
            players.pop().pending = [b"(turn_neck 5)(bye)\0"]  # a player leaves
        if cycle == cycles - 200:  # another one's socket fails while the others think
            server._on_session_error(players.pop(0), ConnectionRefusedError())
        r = rnd.random()
        if r < 0.03:
            trainer.pending = [rnd.choice(TRAINER_CMDS) + b"\0"]
        elif r < 0.06:  # the ball to keeper 1's feet, where its kicks and catches work
            k1 = server.world.player("l", 1)
            trainer.pending = [b"(move (ball) %.2f %.2f)\0" % (k1.x + 0.3, k1.y)]
        elif trainer.obj.eye:
            trainer.pending = [b"(done)\0"]
        if rnd.random() < 0.05:
            server._on_session(mon, rnd.choice(MONITOR_CMDS) + b"\0")
        server.synch_cycle()
    return server, log


def test_composing_ahead_never_changes_the_game():
    ref, ref_log = _play(NoAhead, 1500, 3)
    server, log = _play(Ahead, 1500, 3)
    assert ref.world.time > 1000 and ref.world.play_mode == "play_on"
    assert sorted(log) == ["monitor", "p0", "p1", "p2", "p3", "p4", "trainer"]
    for name, sent in ref_log.items():
        assert len(log[name]) == len(sent) > 100 and log[name] == sent, name
    # many think phases sent all their sees composed ahead, many dropped them
    assert server.kept > 200, server.kept
    assert server._twin.take_overs > 50, server._twin.take_overs  # given up after drawing
    # and nothing is left behind once the last think phase's sees, composed ahead but never
    # sent, are given up: the same generator state and see counters
    server._drop_ahead()
    assert server.world.rng_see_late.getstate() == ref.world.rng_see_late.getstate()
    assert [p.see_count for p in server.world.players] == [p.see_count for p in ref.world.players]


def test_what_a_trainer_coach_or_monitor_sends_may_show_but_its_done():
    server, _players, trainer, mon, _log = _game(Ahead, 1)
    for s, data, changed in ((trainer, b"(look)\0", True), (trainer, b"(done)\0", False),
                             (mon, b"(compression 1)\0", True), (mon, b"(done)\0", False)):
        server.world.see_changed = False
        server._execute(s, data)
        assert server.world.see_changed == changed, (s.kind, data)


def test_every_player_command_is_classed():
    """A new command must be put on one side: shown by a see before the step, or not."""
    seen = {pc.Kick, pc.Tackle, pc.Catch, pc.Move, pc.ChangeView, pc.ChangeFocus, pc.PointTo,
            pc.SynchSee, pc.GaussianSee, pc.Bye}
    assert set(commands._HANDLERS) == commands.UNSEEN | seen
    assert not commands.UNSEEN & seen
    world = World(ServerParam(), PlayerParam(), generate_player_types(ServerParam(),
                                                                     PlayerParam(), 1), 1)
    p = roster.add_player(world, "keepers", 15.0, False)
    for data, changed in ((b"(dash 50)(turn_neck 10)\0", False), (b"(done)\0", False),
                          (b"(bogus)\0", False), (b"(dash 50)(pointto 5 0)\0", True)):
        world.see_changed = False
        commands.execute(world, p, data)
        assert world.see_changed == changed, data
