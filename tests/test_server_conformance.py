"""Replay noise-free synchronous sessions recorded from the real rcssserver 19 through our world
and compare every message the server sent, value for value.

Each capture records a trainer placing objects and players sending scripted commands in
synchronous mode (tools/capture_synch.py made the ones in tests/data/rcssserver19/: long turn and
turn_neck sequences, every dash direction, the stamina capacity running out, collisions and
tackles; the header of each file gives the server command and the script).  We apply the same
inputs in the same order (player datagrams through ``server.commands.execute``, the trainer's
through ``server.trainer.Trainer``), step whenever the captured server stepped (the first
sensor message after a think phase) and build our own message for every captured
``sense_body``, ``see_global``, ``fullstate``, ``see`` and monitor ``show`` and every trainer
reply: they must be
the same text (for ``see``, object by object up to the fields rcssserver leaves out at random,
tests.see_compare).
"""

from __future__ import annotations

import functools
import lzma
import math
import re
from dataclasses import dataclass, field
from pathlib import Path

import pytest

from protocol.inits import parse_player_init
from protocol.params import PlayerParam, apply_overrides, generate_player_types
from server import commands, physics, roster
from server.body import sense_body_message
from server.fullstate import fullstate_message
from server.monitor import Monitor
from server.see import see_message
from server.trainer import Trainer, see_global_message
from server.world import World
from tests.see_compare import DROP, KEEP, object_errors, split_objects
from tests.shared import CONFORMANCE

DATA = Path(__file__).parent / "data" / "rcssserver19"
CAPTURES = [CONFORMANCE / "physics_norand_v15.txt", CONFORMANCE / "physics_norand_lowstamina_v15.txt",
            *sorted(DATA.glob("*.txt.xz"))]
LINE = re.compile(r"^(\d+\.\d+) ([<>#]) (\d+|-) ?(\w+)?: ?(.*)$")
KINDS = ("sense_body", "see_global", "fullstate", "see", "trainer", "show")


@dataclass
class Replay:
    """What one capture's replay compared: messages per kind, and the ones that differed."""
    checked: dict[str, int] = field(default_factory=lambda: dict.fromkeys(KINDS, 0))
    differing: dict[str, int] = field(default_factory=lambda: dict.fromkeys(KINDS, 0))
    errors: list[str] = field(default_factory=list)
    moving: int = 0  # see objects shown with change fields (moving relative to the viewer)

    def compare(self, kind: str, mine: str, theirs: str, where: str) -> None:
        self.checked[kind] += 1
        if mine != theirs:
            self.differing[kind] += 1
            self.errors.append(f"{where}:\n  mine   {mine}\n  theirs {theirs}")


def read_capture(path: Path) -> str:
    return lzma.decompress(path.read_bytes()).decode() if path.suffix == ".xz" else path.read_text()


def _server_args(text: str) -> list[str]:
    cmd = next(line for line in text.splitlines()
               if "rcssserver/build/rcssserver" in line or line.startswith("# server command:"))
    return [a for a in cmd.split() if a.startswith("server::") and "_dir=" not in a]


def _text(data: bytes) -> str:
    return data.rstrip(b"\0").decode("latin-1")


_MOVING = ("x", "y", "vx", "vy")
_PLAYER = _MOVING + ("angle_body", "angle_neck", "tackle_expires", "kick_cycles", "arm_expires",
                     "arm_tx", "arm_ty")


def _snapshot(world: World) -> list:
    """What a see shows of the world (objects' positions, motion, angles and states)."""
    out = [[getattr(world.ball, a) for a in _MOVING], world.time]
    out += [[getattr(p, a) for a in _PLAYER] for p in world.players]
    return out


def _restore(world: World, snap: list) -> None:
    for a, v in zip(_MOVING, snap[0]):
        setattr(world.ball, a, v)
    world.time = snap[1]
    for p, vals in zip(world.players, snap[2:]):
        for a, v in zip(_PLAYER, vals):
            setattr(p, a, v)


@functools.cache
def replay(path: Path) -> Replay:
    text = read_capture(path)
    sp, pp = apply_overrides(_server_args(text))
    world = World(sp, pp, generate_player_types(sp, PlayerParam(), 1), seed=1)
    clients: dict[str, object] = {}
    before: list = []  # the state before the last step, for a see of the cycle before
    bodies: dict[str, str] = {}
    thinking = False
    thought: set[str] = set()  # the clients that had their (think) since the last step
    pending: list = []
    inits: list = []
    monitors: dict[str, Monitor] = {}
    steps = 0  # steps made, and the step of each player's last sense_body
    body_step: dict[str, int] = {}
    trainer = Trainer(15.0)
    ours: list[str] = []  # the trainer's replies, ours and captured, compared in order at the end
    theirs: list[str] = []
    out = Replay()

    def run_pending() -> None:
        # rcssserver reads the players' socket before the trainer's (Stadium::doRecvFromClients)
        pending.sort(key=lambda pc: pc[0] is None)
        for p, cmd in pending:
            if p is None:
                ours.extend(_text(r) for r in trainer.handle(world, cmd.encode() + b"\0"))
            else:
                commands.execute(world, p, cmd.encode() + b"\0")
        pending.clear()

    for line in text.splitlines():
        m = LINE.match(line)
        if not m or m.group(2) == "#":
            continue
        _t, d, _port, who, msg = m.groups()
        if d == ">":
            if who == "T":
                if not msg.startswith(("(init", "(done", "(eye", "(ear")):
                    pending.append((None, msg))
            elif who.startswith("M"):  # a monitor: it only watches
                monitors[who] = Monitor(5 if "version 5" in msg else 4)
            elif msg.startswith("(init"):
                inits.append((who, parse_player_init(msg)))
            elif who in clients:
                pending.append((clients[who], msg))
            continue
        if msg == "(think)":
            thinking = True
            thought.add(who)
            continue
        kind = msg[1:msg.find(" ")] if " " in msg else msg
        if who == "T" and kind in ("ok", "error") and not msg.startswith(("(ok eye", "(ok ear")):
            theirs.append(msg.replace("\\n", "\n"))
            continue
        stamp = (int(msg.split(" ", 2)[1])
                 if kind in ("sense_body", "see_global", "fullstate", "see", "show") else -1)
        if stamp > world.time or (stamp == 0 and thinking and kind != "see"):
            # Commands are logged per client and may precede other clients' sensor lines of the
            # previous step: apply a think phase's commands only when its step comes.
            run_pending()
            before = _snapshot(world)
            steps += 1
            physics.step(world)
            physics.end_step(world)
            bodies = {}
            for name, p in clients.items():
                bodies[name] = _text(sense_body_message(world, p))
                p.collided = 0
            thinking = False
            thought.clear()
        # The server takes a player on while it waits for (done)s; the log shows it by the
        # first message to the player or by the trainer's see_global (whichever is logged first).
        while inits and (who in (c for c, _i in inits) or (
                kind == "see_global" and msg.count("((p ") > len(world.on_pitch))):
            c, init = inits.pop(0)
            clients[c] = q = roster.add_player(world, *init)
            body_step[c] = steps
            if who == c and q.side == "r":
                # rcssserver's Player::init commits pi for a right-side player until its first
                # step (which commits the uncommitted 0); ours starts at 0 so that a first turn
                # does not depend on start-up timing (server.roster): the sees and see_global
                # sent before that step show pi
                q.angle_body = math.pi
        where = f"{path.name}:{_t} {who}"
        if kind == "see_global":
            out.compare(kind, _text(see_global_message(world, 15.0)), msg, where)
        elif kind == "sense_body" and who in bodies:
            body_step[who] = steps
            out.compare(kind, bodies[who], msg, where)
        elif kind == "show" and who in monitors:
            out.compare(kind, _text(monitors[who].show(world)), msg, where)
        elif kind == "fullstate":
            out.compare(kind, _text(fullstate_message(world, clients[who])), msg, where)
        elif kind == "see" and who in clients:
            if who in thought and stamp == world.time:  # after its think phase: the commands are in
                run_pending()
            p = clients[who]
            late = body_step.get(who, steps) < steps
            if late:
                # sent after the previous think phase (this client's sense_body of the new step
                # is still to come), logged after another client's message of this step (one
                # socket per client): the world as it was then
                now = _snapshot(world)
                _restore(world, before)
            exact, errors = object_errors(msg, _text(see_message(world, p, KEEP)),
                                          _text(see_message(world, p, DROP)), where)
            if late:
                _restore(world, now)
            out.checked[kind] += 1
            out.differing[kind] += bool(errors)
            out.errors += errors
            out.moving += sum(len(o.rsplit(")", 2)[-2].split()) >= 4 for o in split_objects(msg)
                              if not o.startswith("((l "))
    run_pending()
    for i, (a, b) in enumerate(zip(ours, theirs)):
        out.compare("trainer", a, b, f"{path.name}: trainer reply {i}")
    if len(ours) != len(theirs):
        out.errors.append(f"{path.name}: {len(ours)} trainer replies, {len(theirs)} captured")
    return out


@pytest.mark.parametrize("path", CAPTURES, ids=lambda p: p.name)
def test_capture_replays_exactly(path: Path) -> None:
    r = replay(path)
    assert r.checked["sense_body"] > 300 and r.checked["see_global"] > 100, r.checked
    assert not r.errors, (f"{len(r.errors)} mismatches in {r.differing} of {r.checked}, "
                          "first ones:\n" + "\n".join(r.errors[:12]))


def test_the_captures_cover_sees_of_moving_objects_fullstate_and_trainer() -> None:
    """The captured scripts hold what the replay is meant to check."""
    total = dict.fromkeys(KINDS, 0)
    moving = 0
    for path in CAPTURES:
        r = replay(path)
        moving += r.moving
        for k, n in r.checked.items():
            total[k] += n
    assert total["see"] > 1500 and total["fullstate"] > 500 and total["trainer"] > 100, total
    assert total["show"] > 100, total
    assert moving > 3000, moving
