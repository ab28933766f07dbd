"""The server's core (server.core) driven directly: datagrams in, datagrams out, one cycle at a
time, with no socket or event loop."""

from __future__ import annotations

from protocol.params import MONITOR_VERSION, ServerParam
from server.clients import Client, Kind
from server.core import THINK, TOO_LONG
from server.monitor import Monitor
from server.trainer import accept_trainer

from .core_kit import cycle, join, make_core


def _kinds(out: list[bytes]) -> list[str]:
    """Each datagram's head: 'sense_body', 'see', 'hear', 'think', ..."""
    return [d[1:].split(b" ", 1)[0].split(b")", 1)[0].decode() for d in out]


def _started(players: int = 2, seed: int = 7):
    """A core past its kick-off, with ``players`` clients (keepers, then takers)."""
    core = make_core(ServerParam(synch_mode=True, coach=True), seed=seed)
    clients = [join(core, "keepers" if i % 2 == 0 else "takers") for i in range(players)]
    cycle(core)
    core.world.change_play_mode("play_on")
    cycle(core)
    for c in clients:
        c.outbox.clear()
    return core, clients


def test_a_cycle_answers_each_player_in_one_burst_ending_in_think():
    core, (a, b) = _started()
    flushed = []
    a.flush = lambda: flushed.append("a")
    b.flush = lambda: flushed.append("b")
    for c in (a, b):
        assert not core.receive(c, b"(dash 50)\0")
    assert core.synch_cycle() is None  # the (think)s went out with the cycle
    assert flushed == ["a", "b"]  # player by player, in slot order
    for c in (a, b):  # the sees of the ticks after the last think, then this cycle's
        kinds = _kinds(c.outbox)
        body = kinds.index("sense_body")
        assert set(kinds[:body]) <= {"see"} and kinds.count("sense_body") == 1
        assert kinds[-1] == "think" and set(kinds[body + 1:-1]) <= {"see"}


def test_the_last_done_ends_the_think_phase():
    core, (a, b) = _started()
    core.synch_cycle()
    assert core.start_think() and core.awaiting == {a, b}
    assert not core.receive(a, b"(turn 10)(done)\0")
    assert core.receive(b, b"(done)\0")
    assert not core.thinking
    core.synch_cycle()
    assert core.start_think()
    assert not core.receive(a, b"(done)\0")
    assert core.drop(b)  # the one still awaited leaves: nobody is left to wait for
    assert b.closed and core.clients.active == [a]


def test_buffered_commands_run_in_slot_order_whatever_their_arrival(monkeypatch):
    """The think phase's datagrams run at the next cycle in a fixed order: players l1..r11,
    then online coaches, then the trainer, each client's in arrival order."""
    from server import core as core_module

    core, (l1, r1, l2) = _started(players=3)
    t, _ = accept_trainer(core.world, b"(init (version 15))\0", False)
    assert t is not None
    trainer = Client(Kind.TRAINER, t, ("127.0.0.1", 9), 15.0)
    core.add(trainer)
    ran = []
    real = core_module.commands.execute

    def execute(world, p, data):
        ran.append((p.side, p.unum, data))
        return real(world, p, data)

    monkeypatch.setattr(core_module.commands, "execute", execute)
    monkeypatch.setattr(type(t), "handle",
                        lambda self, world, data: ran.append(("trainer", data)) or [])
    for c, data in ((trainer, b"(look)\0"), (r1, b"(turn 1)\0"), (l2, b"(turn 2)\0"),
                    (l1, b"(turn 3)\0"), (r1, b"(turn 4)\0")):
        core.receive(c, data)
    cycle(core)
    assert ran == [("l", 1, b"(turn 3)\0"), ("l", 2, b"(turn 2)\0"), ("r", 1, b"(turn 1)\0"),
                   ("r", 1, b"(turn 4)\0"), ("trainer", b"(look)\0")]


def test_what_a_player_hears_comes_after_its_sense_body_and_before_its_sees():
    core, (a, b) = _started()
    core.receive(a, b"(say hi)\0")
    cycle(core)
    for c in (a, b):
        c.outbox.clear()
    for _ in range(3):  # until b's see comes in a cycle with a say
        core.receive(a, b"(say hi)\0")
        cycle(core)
    kinds = _kinds(b.outbox)
    for i, k in enumerate(kinds):
        if k == "hear":
            assert kinds[i - 1] in ("sense_body", "hear"), kinds
    assert "hear" in kinds and kinds.index("hear") < len(kinds) - 1


def test_before_kick_off_the_think_waits_for_the_shell():
    core = make_core()
    a = join(core, "keepers")
    a.outbox.clear()
    assert core.synch_cycle() == 0.05  # rcssserver's pause while time <= 0
    assert THINK not in a.outbox
    core.send_think()
    assert a.outbox[-1] == THINK


def test_too_long_commands_are_refused_and_monitors_run_at_once():
    core, (a, _b) = _started()
    assert not core.receive(a, b"(dash 1)" * 2000 + b"\0")
    assert a.outbox == [TOO_LONG] and not a.pending
    m = Client(Kind.MONITOR, Monitor(MONITOR_VERSION), ("127.0.0.1", 8), MONITOR_VERSION)
    core.add(m)
    core.receive(m, b"(dispstart)\0")  # executed now, not at the next cycle
    assert not m.pending


def test_real_time_steps_send_bodies_and_the_ticks_sees():
    core = make_core(ServerParam(synch_mode=False))
    a = join(core, "keepers")
    a.outbox.clear()
    core.receive(a, b"(turn 30)\0")  # executed as it arrives
    assert a.obj.angle_body_next != 0.0 or a.obj.angle_body != 0.0
    events = core.step()
    assert _kinds(a.outbox) == ["sense_body"]
    for _ms, ev in events:
        if ev != "think":
            core.event(ev)
    assert THINK not in a.outbox
