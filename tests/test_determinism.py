"""Same seed, same clients, synchronous mode: the same game to the bit, whatever the start-up.

Before the first kick-off the server steps every 50 ms while clients connect, so how many steps
pass then, and in which of them each client connects and first turns, depends on process
start-up timing.  None of it may reach the game.  The in-process tests drive the server's core
cycle by cycle (server.core, no sockets); the end-to-end test runs ``python -m launch`` twice with
one keeper started late by different delays and compares the ``.kwy`` and the game logs.

They failed before commit d7342d9, when the visual timer's phase and a taker's initial body
depended on start-up timing (docs/determinism.md).
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from launch.ports import free_base_port
from protocol.params import MONITOR_VERSION
from server.clients import Client, Kind
from server.core import Core
from server.monitor import Monitor

from .core_kit import cycle, join, make_core

ROOT = Path(__file__).resolve().parent.parent


def _game(pre_kickoff: int, taker_joins: int, taker_turn_delay: int, cycles: int = 40,
          seed: int = 7, monitor: bool = False):
    """Everything the two stub players receive from the kick-off on.

    A keeper connects at step 0, a taker after ``taker_joins`` steps and sends ``(turn 60)``
    ``taker_turn_delay`` steps after connecting (0: in its connect cycle); each sends
    ``(turn 60)`` once before kick-off, as our players do, then dashes every cycle.  Kick-off
    after ``pre_kickoff`` steps.  ``monitor``: a monitor watches from the start."""
    core = make_core(seed=seed)
    clients: list[Client] = []
    if monitor:
        core.add(Client(Kind.MONITOR, Monitor(MONITOR_VERSION), ("127.0.0.1", 39999),
                        MONITOR_VERSION))
    keeper = join(core, "keepers")
    clients.append(keeper)
    keeper.pending.append(b"(turn 60)\0")
    taker = None
    for step in range(pre_kickoff):
        if step == taker_joins:
            taker = join(core, "takers")
            clients.append(taker)
        if taker is not None and step == taker_joins + taker_turn_delay:
            taker.pending.append(b"(turn 60)\0")
        cycle(core)
    assert taker is not None
    core.world.change_play_mode("play_on")  # the trainer's (change_mode play_on)
    for c in clients:
        c.outbox.clear()
    for _ in range(cycles):
        for c in clients:
            c.pending.append(b"(dash 60)(turn_neck 30)\0")
        cycle(core)
    return [c.outbox for c in clients]


def test_same_start_gives_the_same_messages():
    a = _game(pre_kickoff=12, taker_joins=5, taker_turn_delay=0)
    b = _game(pre_kickoff=12, taker_joins=5, taker_turn_delay=0)
    assert a == b
    assert sum(m.startswith(b"(see ") for m in a[0]) > 10  # the game was played and seen


def test_messages_do_not_depend_on_the_steps_before_kick_off():
    base = _game(pre_kickoff=12, taker_joins=5, taker_turn_delay=1)
    for pre in (13, 14, 40):
        assert _game(pre_kickoff=pre, taker_joins=5, taker_turn_delay=1) == base, pre


def test_a_monitor_does_not_change_the_game():
    """With a monitor on, every 32nd cycle sends its (think) after a pause and takes the
    non-pipelined path; both paths draw the see noise in the same order."""
    for seed in range(1, 7):  # seed 3 tells the old order (event by event) from this one
        a = _game(pre_kickoff=12, taker_joins=5, taker_turn_delay=1, cycles=200, seed=seed)
        b = _game(pre_kickoff=12, taker_joins=5, taker_turn_delay=1, cycles=200, seed=seed,
                  monitor=True)
        assert a == b, seed


def test_taker_body_does_not_depend_on_when_its_first_turn_arrives():
    assert (_game(pre_kickoff=12, taker_joins=5, taker_turn_delay=0)
            == _game(pre_kickoff=12, taker_joins=5, taker_turn_delay=1))


def test_see_phases_come_from_the_seed():
    """The players' see phases persist for a whole run and move the benchmark by more than
    1 s, so they must vary with the seed (not be pinned, e.g. all to 0) while not depending on
    the start-up."""
    def see_cycles(seed: int, pre: int) -> list[list[int]]:
        got = _game(pre_kickoff=pre, taker_joins=2, taker_turn_delay=1, cycles=12, seed=seed)
        return [[int(m.split(b" ", 2)[1]) for m in g if m.startswith(b"(see ")] for g in got]

    by_seed = [see_cycles(seed, 5) for seed in range(1, 9)]
    assert len({repr(x) for x in by_seed}) > 1
    assert all(see_cycles(seed, 9) == x for seed, x in zip(range(1, 9), by_seed))


# ---------------------------------------------------------------------------- end to end

def _run(run: Path, delay: float, episodes: int) -> tuple[subprocess.Popen, subprocess.Popen]:
    """``python -m launch`` with one external keeper slot, filled by a keeper started ``delay``
    seconds later (the same command the launcher would have used)."""
    port = free_base_port()
    cmd = [sys.executable, "-m", "launch", "--keeper-policy", "handcoded", "--taker-policy",
           "handcoded", "--no-learn", "--episodes", str(episodes), "--seed", "7", "--port",
           str(port), "--run-dir", str(run), "--quiet", "--game-log", "--external-keepers", "1"]
    launch = subprocess.Popen(cmd, cwd=ROOT, start_new_session=True, stdout=subprocess.PIPE,
                              stderr=subprocess.PIPE, text=True)
    time.sleep(delay)
    keeper = subprocess.Popen(
        [sys.executable, "-m", "player.keeper", "--host", "127.0.0.1", "--port", str(port),
         "--keepers", "3", "--takers", "2", "--field", "20", "--policy", "handcoded",
         "--seed", "7000124", "--give-up", "20"],
        cwd=ROOT, start_new_session=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    return launch, keeper


def _kill(p: subprocess.Popen) -> None:
    try:
        os.killpg(p.pid, signal.SIGKILL)
    except ProcessLookupError:
        pass
    p.wait()


def _game_lines(path: Path) -> list[str]:
    """The game of an .rcg: show, playmode and team lines (the header names ports and
    directories)."""
    return [line for line in path.read_text(encoding="latin-1").splitlines()
            if line.startswith(("(show ", "(playmode ", "(team "))]


def _episodes(path: Path) -> list[str]:
    return [line for line in path.read_text().splitlines() if line[:1].isdigit()]


@pytest.mark.timeout(150)
def test_same_seed_runs_are_identical_whatever_the_start_up(tmp_path):
    episodes = 20
    procs = []
    try:
        for name, delay in (("a", 0.2), ("b", 2.5)):
            procs.extend(_run(tmp_path / name, delay, episodes))
        for p in procs[::2]:
            p.communicate(timeout=120)
            assert p.returncode == 0
    finally:
        for p in procs:
            _kill(p)
    ka, kb = (_episodes(tmp_path / n / "keepaway.kwy") for n in "ab")
    assert len(ka) >= episodes and len(kb) >= episodes
    assert ka[:episodes] == kb[:episodes]
    ga, gb = (_game_lines(tmp_path / n / "game.rcg") for n in "ab")
    # up to the last cycle of the compared episodes, not including it: the log's closing
    # (team ...) line carries the time the launcher stopped the server, which is that cycle
    # when the stop comes at once (a run failed so, once)
    end = int(ka[episodes - 1].split("\t")[2])
    ga, gb = ([x for x in g if int(x.split(" ", 2)[1]) < end] for g in (ga, gb))
    assert len(ga) >= end and ga == gb


def _two_players(seed: int = 7):
    core = make_core(seed=seed)
    return core, [join(core, team) for team in ("keepers", "takers")]


def test_a_kick_off_inside_the_step_restarts_the_visual_timer_too():
    """A referee may start play from its analysis inside the step (rcssserver's keepaway
    auto-start); the game from the kick-off on must still not depend on the steps before."""
    from server.trainer import set_play_mode

    def game(pre: int) -> list[list[bytes]]:
        core, clients = _two_players()

        class Starter:
            def analyse(self, world):
                if core.steps == pre and world.play_mode == "before_kick_off":
                    set_play_mode(world, "play_on")

        core.world.referees.append(Starter())
        for _ in range(pre):
            cycle(core)
        for c in clients:
            c.outbox.clear()
        for _ in range(40):
            for c in clients:
                c.pending.append(b"(dash 60)(turn_neck 30)\0")
            cycle(core)
        start = b"(hear 0 referee play_on)\0"
        return [g[g.index(start):] for g in (c.outbox for c in clients)]

    base = game(12)
    for pre in (13, 14, 15, 40):
        assert game(pre) == base, pre


def test_a_failure_composing_one_player_still_sends_one_think_each(monkeypatch, capsys):
    core, clients = _two_players()
    for _ in range(5):
        cycle(core)
    core.world.change_play_mode("play_on")
    for _ in range(3):
        cycle(core)
    for c in clients:
        c.outbox.clear()
    real = Core._send_body

    def fail_for_takers(self, c):
        if c.obj.side == "r":
            raise RuntimeError("boom")
        return real(self, c)

    monkeypatch.setattr(Core, "_send_body", fail_for_takers)
    cycle(core)
    assert [c.outbox.count(b"(think)\0") for c in clients] == [1, 1]
    assert core.thinking and set(core.awaiting) == set(clients)
    assert "boom" in capsys.readouterr().err
