"""The synchronous server composes the sees due after a think while the clients think
(``Server._precompose``) and keeps them only if nothing the think phase did can show in them.
Checked against the sees composed at their moment, from the same noise and counters."""

from __future__ import annotations

import random

from protocol import commands as pc
from protocol.params import PlayerParam, ServerParam
from server import commands, roster
from server.app import Server
from server.network import Session
from server.trainer import accept_trainer

# Player commands: mostly ones no see shows before the step, so that many cycles keep their
# precomposed sees; the others (and the trainer's) drop them.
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


class Checked(Server):
    """Every precomposed see it sends is composed once more at its moment, from the see
    generator and counters as they were when it was precomposed; the times of the cycles where
    they differ go to ``stale`` (an exception would only be logged: the cycle catches it)."""

    made = kept = 0

    def __init__(self, *a, **k) -> None:
        super().__init__(*a, **k)
        self.stale: list[int] = []

    def _precompose(self) -> None:
        self._was = (self.world.rng_see.getstate(),
                     [(p, p.see_count) for p in self.active_players])
        super()._precompose()
        self.made += self._precomposed is not None

    @property
    def dropped(self) -> int:
        return self.made - self.kept

    def _take_precomposed(self):
        sends = super()._take_precomposed()
        if sends is None:
            return None
        rng = self.world.rng_see
        now = (rng.getstate(), [(p, p.see_count) for p in self.active_players])
        state, counts = self._was
        rng.setstate(state)
        for p, c in counts:
            p.see_count = c
        fresh = [pair for ev in self._post_think for pair in self._compose_event(ev)]
        if fresh != sends or [(p, p.see_count) for p in self.active_players] != now[1]:
            self.stale.append(self.world.time)
        rng.setstate(now[0])
        self.kept += 1
        return sends


def _game(seed: int) -> tuple[Checked, list[Session], Session]:
    sp = ServerParam()
    for k, v in dict(synch_mode=True, keepaway=True, keepaway_start=0, keepaway_logging=False,
                     game_logging=False, text_logging=False, half_time=-1, coach=True).items():
        sp.set(k, v)
    server = Checked(sp, PlayerParam(), seed=seed)

    class _Loop:  # synch_cycle's timers are not needed in process
        def call_later(self, *_a): return None
        def call_at(self, *_a): return None
        def call_soon(self, *_a): return None
        def time(self): return 0.0

    server.loop = _Loop()

    def session(kind, obj):
        s = Session(kind, obj, ("127.0.0.1", 9), obj.version, server._on_session,
                    server._on_session_error)
        s.send = len
        return s

    players = []
    for i, version in enumerate((15.0, 13.0, 19.0, 15.0, 8.0)):
        p = roster.add_player(server.world, "keepers" if i < 3 else "takers", version, i == 0)
        s = session("player", p)
        server.player_sessions[p.index] = s
        players.append(s)
    server._rebuild_active()
    t, _ = accept_trainer(server.world, b"(init (version 15))\0", False)
    trainer = session("trainer", t)
    server.trainer = trainer
    return server, players, trainer


def test_precomposed_sees_are_the_sees_of_their_moment():
    rnd = random.Random(5)
    server, players, trainer = _game(seed=3)
    for cycle in range(1500):
        for s in players:
            r = rnd.random()
            cmd = rnd.choice(UNSEEN_CMDS if r < 0.93 else SEEN_CMDS)
            s.pending = [cmd + b"\0", b"(done)\0"]
        if rnd.random() < 0.03:
            trainer.pending = [rnd.choice(TRAINER_CMDS) + b"\0"]
        elif trainer.obj.eye:
            trainer.pending = [b"(done)\0"]
        server.synch_cycle()
    assert server.stale == []
    # both ways were taken, many times
    assert server.kept > 300 and server.dropped > 100, (server.kept, server.dropped)


def test_a_game_of_unseen_commands_keeps_every_precomposition():
    server, players, _trainer = _game(seed=4)
    for _ in range(300):
        for s in players:
            s.pending = [b"(dash 70)(turn_neck 5)\0", b"(done)\0"]
        server.synch_cycle()
    assert server.stale == []
    assert server.kept > 100 and server.dropped <= 2  # the kick-off's restart of the timer


def test_every_player_command_is_classed():
    """A new command must be put on one side: shown by a see before the step, or not."""
    seen = {pc.Kick, pc.Tackle, pc.Catch, pc.Move, pc.ChangeView, pc.ChangeFocus, pc.PointTo,
            pc.SynchSee, pc.GaussianSee, pc.Bye}
    assert set(commands._HANDLERS) == commands.UNSEEN | seen
    assert not commands.UNSEEN & seen
    assert commands.unseen(b"(dash 50)(turn_neck 10)\0") and commands.unseen(b"(done)\0")
    assert not commands.unseen(b"(dash 50)(pointto 5 0)\0")
