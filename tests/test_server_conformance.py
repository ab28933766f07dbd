"""Replay the real rcssserver 19's noise-free physics captures through our world and compare
every see_global / sense_body / fullstate value to the printed precision.

The captures (``physics_norand*_v15.txt`` in ``tests.shared.CONFORMANCE``) record a trainer placing
objects and players sending scripted commands in synchronous mode.  We apply the same inputs in the
same order (player datagrams through ``server.commands.execute``, the trainer's through
``server.trainer.Trainer``) and step whenever the captured server stepped (the first sensor message
after a think phase).
"""

from __future__ import annotations

import math
import re
from copy import deepcopy
from pathlib import Path

import pytest

from protocol.params import PlayerParam, apply_overrides, generate_player_types
from protocol.sexp import parse1
from server import commands, physics, roster
from server.trainer import Trainer
from server.body import sense_body_message
from server.world import World
from tests.shared import CONFORMANCE

CONF = CONFORMANCE
FILES = ["physics_norand_v15.txt", "physics_norand_lowstamina_v15.txt"]
LINE = re.compile(r"^(\d+\.\d+) ([<>#]) (\d+|-) ?(\w+)?: ?(.*)$")


def _server_args(text: str) -> list[str]:
    cmd = next(line for line in text.splitlines() if "rcssserver/build/rcssserver" in line)
    return [a for a in cmd.split() if a.startswith("server::") and "_dir=" not in a]


def _close(mine: float, printed: str) -> bool:
    """Does ``mine`` print as ``printed`` (%g, 6 significant digits), up to last-digit rounding?"""
    theirs = float(printed)
    if ("%g" % mine).lstrip("-") == printed.lstrip("-"):
        return True
    if theirs == 0.0:
        return abs(mine) < 1e-9
    tol = 0.5 * 10.0 ** (math.floor(math.log10(abs(theirs))) - 5)
    return abs(mine - theirs) <= tol * 1.000001


def _check_see_global(world: World, msg: str, where: str, errors: list[str]) -> None:
    e = parse1(msg)
    assert e[1] == world.time, f"{where}: time {e[1]} != {world.time}"
    for obj in e[2:]:
        name, vals = obj[0], obj[1:]
        if name[0] == "g":
            continue
        if name == ["b"]:
            b = world.ball
            mine = [b.x, b.y, b.vx, b.vy]
            flags: list = []
        else:
            p = world.player(world.side_of(name[1]), name[2])
            mine = [p.x, p.y, p.vx, p.vy]
            flags = [v for v in vals if isinstance(v, str)]
            nums = [v for v in vals if not isinstance(v, str)]
            body = round(p.body)
            if abs(body - nums[4]) not in (0, 360):
                errors.append(f"{where}: {name} body {p.body} vs {nums[4]}")
            if round(p.neck) != nums[5]:
                errors.append(f"{where}: {name} neck {p.neck} vs {nums[5]}")
            want = "t" if p.tackling else "k" if p.kicked else None
            if flags != ([want] if want else []):
                errors.append(f"{where}: {name} flags {flags} vs mine {want}")
            vals = nums
        for label, m, t in zip("x y vx vy".split(), mine, vals[:4]):
            if not _close(m, "%s" % _fmt(t)):
                errors.append(f"{where}: {name} {label} {m!r} vs {t}")


def _fmt(v) -> str:
    return str(v) if isinstance(v, int) else repr(v)


def _check_tokens(mine: str, theirs: str, where: str, errors: list[str]) -> None:
    a = re.findall(r"[()]|[^\s()]+", mine)
    b = re.findall(r"[()]|[^\s()]+", theirs)
    if len(a) != len(b):
        errors.append(f"{where}: shape\n  mine   {mine}\n  theirs {theirs}")
        return
    for x, y in zip(a, b):
        if x == y:
            continue
        try:
            if _close(float(x), y):
                continue
        except ValueError:
            pass
        errors.append(f"{where}: {x} vs {y}\n  mine   {mine}\n  theirs {theirs}")
        return


def _check_fullstate(world: World, msg: str, where: str, errors: list[str]) -> None:
    e = parse1(msg)
    for obj in e[2:]:
        if not (isinstance(obj, list) and isinstance(obj[0], list) and obj[0][0] == "p"):
            continue
        p = world.player(obj[0][1], obj[0][2])
        st = next(x for x in obj if isinstance(x, list) and x[0] == "stamina")
        for label, m, t in zip(("stamina", "effort", "recovery", "capacity"),
                               (p.stamina, p.effort, p.recovery, p.capacity), st[1:]):
            if not _close(m, _fmt(t)):
                errors.append(f"{where}: {obj[0]} {label} {m!r} vs {t}")


def replay(path: Path, on_see=None) -> tuple[int, list[str]]:
    """Replay one capture; (values checked, mismatches).

    ``on_see`` is an object with ``compose(world, player)`` and ``judge(composed, see, where,
    errors)``, ``composed`` being the list of what compose returned for that player in each
    state the see can show.  rcssserver sends a see on its own timer: one stamped N shows step
    N, before or after the think phase of N (after it, with what acted at once: the trainer's
    moves, a kick's or tackle's flag), even when it arrives after the next step."""
    text = path.read_text()
    sp, pp = apply_overrides(_server_args(text))
    world = World(sp, pp, generate_player_types(sp, PlayerParam(), 1), seed=1)
    clients: dict[str, object] = {}
    bodies: dict[str, str] = {}
    thinking = False
    pending: list = []
    trainer = Trainer(15.0)
    composed: dict[tuple[str, int], list] = {}
    sees: list[tuple[str, int, str, str]] = []
    checked = 0
    errors: list[str] = []
    for line in text.splitlines():
        m = LINE.match(line)
        if not m or m.group(2) == "#":
            continue
        _t, d, _port, who, msg = m.groups()
        if d == ">":
            if who == "T":
                if not msg.startswith(("(init", "(done", "(eye", "(ear", "(look")):
                    pending.append((None, msg))
            elif msg.startswith("(init"):
                team, ver, goalie = roster.parse_init(msg)
                clients[who] = roster.add_player(world, team, ver, goalie)
            elif who in clients:
                pending.append((clients[who], msg))
            continue
        if msg == "(think)":
            thinking = True
            continue
        kind = msg[1:msg.find(" ")] if " " in msg else msg
        stamp = (int(msg.split(" ", 2)[1])
                 if kind in ("sense_body", "see_global", "fullstate", "see") else -1)
        if stamp > world.time or (stamp == 0 and thinking):
            # Commands are logged per client and may precede other clients' sensor lines of the
            # previous step: apply a think phase's commands only when its step comes.
            if on_see is not None and pending:
                _compose_after_commands(world, clients, pending, trainer, on_see, composed)
            for p, cmd in pending:
                if p is None:
                    trainer.handle(world, cmd.encode() + b"\0")
                else:
                    commands.execute(world, p, cmd.encode() + b"\0")
            pending.clear()
            physics.step(world)
            physics.end_step(world)
            bodies = {}
            for name, p in clients.items():
                bodies[name] = sense_body_message(world, p)[:-1].decode()
                if on_see is not None:
                    composed[name, world.time] = [on_see.compose(world, p)]
                p.collided = 0
            thinking = False
        where = f"{path.name}:{_t} {who}"
        if kind == "see_global":
            _check_see_global(world, msg, where, errors)
            checked += 1
        elif kind == "sense_body" and who in bodies:
            _check_tokens(bodies[who], msg, where, errors)
            checked += 1
        elif kind == "fullstate":
            _check_fullstate(world, msg, where, errors)
            checked += 1
        elif kind == "see" and on_see is not None and who in clients and stamp > 0:
            sees.append((who, stamp, msg, where))  # (time 0 spans the setup: not one state)
    for who, stamp, msg, where in sees:  # once the states after each think phase are known too
        on_see.judge(composed[who, stamp], msg, where, errors)
        checked += 1
    return checked, errors


def _compose_after_commands(world, clients, pending, trainer, on_see, composed) -> None:
    """Add to ``composed`` every player's see in the state after this think phase's commands
    and before the step (on a copy: the replay itself applies them at the step)."""
    copy = deepcopy((world, clients, trainer))
    w, cs, tr = copy
    index = {id(p): q for p, q in zip(clients.values(), cs.values())}
    for p, cmd in pending:
        if p is None:
            tr.handle(w, cmd.encode() + b"\0")
        else:
            commands.execute(w, index[id(p)], cmd.encode() + b"\0")
    for name, p in cs.items():
        composed.setdefault((name, w.time), []).append(on_see.compose(w, p))


@pytest.mark.parametrize("name", FILES)
def test_physics_capture_replays_exactly(name: str) -> None:
    checked, errors = replay(CONF / name)
    assert checked > 400
    assert not errors, f"{len(errors)} mismatches, first ones:\n" + "\n".join(errors[:15])
