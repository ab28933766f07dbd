"""The processes behind an environment: one launcher run whose chosen keepers decide remotely.

The game is started by the launcher's own code (``launch.run.Run``: server, keepers, takers,
coach, in its order and with its waits and clean stop); the only change is the command line of
the keepers the environment plays, which get ``--policy remote --remote SOCKET``. Each of those
keepers is still its own process with its own UDP client and skills; at each SMDP decision it
sends its state to the socket and waits for the action (player/policies/remote.py). So a game
with an environment in the loop is the game the same keepers would play with an in-process
policy choosing the same actions.

The run uses a long synchronous think timeout (``think_timeout``, default 60 s): the server
waits for the deciding keeper's ``(done)`` while the agent thinks, as it waits for any keeper;
the players' idle timeout is longer still, so that none takes the pause for a lost server.
"""

from __future__ import annotations

import argparse
import copy
import io
import os
import select
import shutil
import socket
import tempfile
import time
from collections import deque
import dataclasses
from dataclasses import dataclass
from pathlib import Path

from keepaway_env.spaces import Observer
from launch import commands
from launch.options import add_run_arguments, finish
from launch.ports import free_base_port
from launch.run import Run
from launch.supervisor import ChildFailed
from player.policies.remote import Answer, Decision, LineSocket, decode_decision

IDLE_MARGIN = 5.0
"""The players' idle timeout is the think timeout plus this: while the agent thinks the server
is silent, and a player must not take that for a restarted server (it would reset its world)."""
TICK = 0.2
"""Seconds between checks that every process of the game is alive while waiting for a decision."""


class StackError(RuntimeError):
    """A process of the environment's game died, could not start or stopped deciding; the
    message says which and shows its last output."""


@dataclass
class StackConfig:
    """What defines the game behind an environment (the launcher's options of the same names)."""

    keepers: int = 3
    takers: int = 2
    field: float = 20.0
    remote: tuple[int, ...] = (1,)
    """Keepers (1..n, in start order = uniform numbers) whose decisions the environment makes."""
    keeper_policy: str = "handcoded"
    """The other keepers' policy: learned, handcoded, handcoded-untuned, hold, random or module:Class."""
    taker_policy: str = "handcoded"
    synch: bool = True
    think_timeout: float = 60.0
    run_dir: str | os.PathLike | None = None
    """Kept after close when given; otherwise a temporary directory, removed at close."""
    port: int | None = None
    """Base port (P, P+1, P+2); a free one when None."""
    game_log: bool = False
    launch_args: list[str] = dataclasses.field(default_factory=list)
    """Further ``python -m launch`` options, e.g. ``["--keeper-arg=--hold=ring"]``."""
    decision_timeout: float = 300.0
    """Wall-clock seconds without any decision before the environment gives up on the game."""

    def validate(self) -> None:
        if self.keepers < 2 or self.takers < 1:
            raise ValueError("keepaway needs at least 2 keepers and 1 taker")
        if not self.remote or any(not 1 <= i <= self.keepers for i in self.remote):
            raise ValueError(f"remote keepers must be numbers in 1..{self.keepers}, got {self.remote}")
        if self.game_log and self.run_dir is None:
            raise ValueError("game_log=True needs a run_dir to keep the game log in")


class Stack:
    """One running game; ``next_decision`` and ``answer`` talk to its remote keepers."""

    def __init__(self, config: StackConfig, seed: int) -> None:
        config.validate()
        self.config = config
        self._tmp = tempfile.mkdtemp(prefix="keepaway-env-")  # short: AF_UNIX paths are <108 bytes
        run_dir = Path(config.run_dir) if config.run_dir is not None else Path(self._tmp) / "run"
        self.args = self._launch_args(config, seed, run_dir)
        self.run = Run(self.args, out=io.StringIO())
        self.conns: dict[int, LineSocket] = {}
        self.queue: deque[tuple[int, Decision]] = deque()
        self._listeners: dict[int, socket.socket] = {}
        self._started = False

    @staticmethod
    def _launch_args(c: StackConfig, seed: int, run_dir: Path) -> argparse.Namespace:
        p = argparse.ArgumentParser(prog="keepaway_env")
        add_run_arguments(p)
        port = c.port if c.port is not None else free_base_port("127.0.0.1")
        argv = ["--keepers", str(c.keepers), "--takers", str(c.takers), "--field", f"{c.field:g}",
                "--keeper-policy", c.keeper_policy, "--taker-policy", c.taker_policy,
                "--seed", str(seed), "--run-dir", str(run_dir), "--port", str(port),
                "--think-timeout", f"{c.think_timeout:g}", "--max-restarts", "0", "--quiet",
                "--synch" if c.synch else "--realtime", *(["--game-log"] if c.game_log else []),
                *c.launch_args]
        try:
            return finish(p.parse_args(argv))
        except SystemExit as e:
            raise ValueError(f"keepaway_env: bad game options {argv}: {e}") from None

    @property
    def run_dir(self) -> Path:
        return self.run.dir

    @property
    def running(self) -> bool:
        """Started and not stopped (a failure stops it)."""
        return self._started

    def start(self) -> None:
        """Start every process; return once the remote keepers are connected to their sockets."""
        remote_args = copy.copy(self.args)
        remote_args.keeper_policy = "remote"
        for i in self.config.remote:
            path = os.path.join(self._tmp, f"keeper-{i}.sock")
            lst = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
            lst.bind(path)
            lst.listen(1)
            self._listeners[i] = lst
            child = self.run.keepers[i - 1]
            child.argv = commands.keeper_argv(remote_args, self.run.dir, i) + ["--remote", path]
        idle = ["--idle-timeout", f"{self.config.think_timeout + IDLE_MARGIN:g}"]
        for child in (*self.run.keepers, *self.run.takers):
            child.argv = child.argv + idle
        self._started = True
        try:
            self.run.prepare()
            self.run.start()
        except ChildFailed as e:
            self.stop()
            raise StackError(f"keepaway_env: the game did not start: {e}") from None
        for i, lst in self._listeners.items():
            lst.settimeout(10.0)
            try:
                conn, _ = lst.accept()
            except OSError as e:
                self.stop()
                raise StackError(f"keepaway_env: keeper {i} never reached its socket ({e}):\n"
                                 f"{self.run.keepers[i - 1].tail()}") from None
            conn.setblocking(True)
            self.conns[i] = LineSocket(conn)
            lst.close()
        self._listeners.clear()

    def next_decision(self) -> tuple[int, Decision]:
        """The next message of any remote keeper (keeper number, message), waiting for it."""
        deadline = time.monotonic() + self.config.decision_timeout
        by_sock = {c.sock: (i, c) for i, c in self.conns.items()}
        while not self.queue:
            ready, _, _ = select.select(list(by_sock), [], [], TICK)
            for s in sorted(ready, key=lambda s: by_sock[s][0]):
                i, conn = by_sock[s]
                try:
                    lines = conn.lines()
                except (OSError, EOFError):
                    self.check_alive()
                    raise self._failure(f"keeper {i} closed its connection",
                                        self.run.keepers[i - 1].tail()) from None
                self.queue.extend((i, decode_decision(line)) for line in lines)
            if not ready:
                self.check_alive()
                if time.monotonic() > deadline:
                    raise self._failure(f"no decision for {self.config.decision_timeout:g} s",
                                        self.run.server.tail())
        return self.queue.popleft()

    def answer(self, keeper: int, action: int) -> None:
        try:
            self.conns[keeper].send(Answer(int(action)))
        except OSError:
            self.check_alive()
            raise self._failure(f"keeper {keeper} cannot be answered",
                                self.run.keepers[keeper - 1].tail()) from None

    def check_alive(self) -> None:
        """Raise StackError naming the first process of the game that is no longer running."""
        for c in (self.run.server, *self.run.clients):
            if not c.alive:
                raise self._failure(f"{c.name} {c.describe_exit()}", c.tail())

    def _failure(self, what: str, tail: str) -> StackError:
        self.stop()
        return StackError(f"keepaway_env: {what}; the game is stopped. Its last output:\n{tail}")

    def stop(self) -> None:
        """Stop every process (the remote keepers first learn their socket is closed) and remove
        the temporary directory; safe to call twice."""
        for c in self.conns.values():
            c.close()
        self.conns.clear()
        for lst in self._listeners.values():
            lst.close()
        self._listeners.clear()
        if self._started:
            self._started = False
            self.run.stop()
        shutil.rmtree(self._tmp, ignore_errors=True)


class Game:
    """The environment's current game: started afresh for each seed, its state vectors turned
    into observations (keepaway_env/spaces.py)."""

    def __init__(self, config: StackConfig, state_vars: str) -> None:
        config.validate()
        self.config = config
        self.state_vars = state_vars
        self.observe = Observer(config.keepers, config.takers, state_vars, None)  # checks the variant
        self.stack: Stack | None = None

    @property
    def running(self) -> bool:
        return self.stack is not None and self.stack.running

    def start(self, seed: int) -> None:
        """Stop the current game, if any, and start one seeded with ``seed``."""
        self.stop()
        c = self.config
        self.observe = Observer(c.keepers, c.takers, self.state_vars, seed)
        stack = Stack(c, seed)
        stack.start()
        self.stack = stack

    def stop(self) -> None:
        if self.stack is not None:
            self.stack.stop()
            self.stack = None
