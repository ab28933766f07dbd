"""One experiment: the run directory, the processes in their start order, the watch loop.

Start order: server (wait for its ``ready`` line), keepers one by one (each seen connected on
the left side by the monitor probe: the first team to connect is the left team, and keepers
must be left), external keepers, takers, external takers, then the coach, which runs the
episodes and appends to ``keepaway.kwy``. While running, a child that dies is reported and
restarted (a keeper with the same weights file, so it reloads its last save); the server's
death restarts the whole stack in order. Past ``--max-restarts`` per process the run stops.
"""

from __future__ import annotations

import argparse
import os
import re
import shutil
import signal
import sys
import time
from pathlib import Path

from launch import commands
from launch.curve import write_curve_csv
from launch.kwy import KwyLog
from launch.options import config_dict, to_toml
from launch.ports import busy_ports, free_base_port
from launch.probe import MonitorProbe, Unreachable
from launch.progress import Progress
from launch.supervisor import Child, ChildFailed, ProcessGroup

PROJECT_ROOT = Path(__file__).resolve().parent.parent
SERVER_READY_TIMEOUT = 30.0
PLAYER_CONNECT_TIMEOUT = 30.0
TICK = 0.1
CURVE_EVERY = 30.0
LEAVE_TIMEOUT = 20.0
"""How long the launcher waits, after the last episode, for its players to leave the game."""


class Interrupted(Exception):
    """SIGINT or SIGTERM reached the launcher."""

    def __init__(self, signum: int) -> None:
        super().__init__(signal.Signals(signum).name)
        self.signum = signum


class Run:
    def __init__(self, args: argparse.Namespace, out=sys.stdout, err=sys.stderr) -> None:
        self.args = args
        self.out, self.err = out, err
        self.dir: Path = args.run_dir.resolve()
        self.kwy = KwyLog(self.dir / "keepaway.kwy")
        self.progress = Progress(self.kwy, args.episodes, args.sim_hours)
        env = dict(os.environ)
        env["PYTHONPATH"] = os.pathsep.join(filter(None, [str(PROJECT_ROOT), env.get("PYTHONPATH")]))
        env["PYTHONUNBUFFERED"] = "1"
        self.group = ProcessGroup(self.dir, env, self.dir / "pids.json")
        a, d = args, self.dir
        self.server = Child("server", "server", commands.server_argv(a, d), d / "server.log")
        self.keepers = [Child(f"keeper-{i}", "keeper", commands.keeper_argv(a, d, i),
                              d / f"keeper-{i}.log") for i in range(1, a.keepers - a.external_keepers + 1)]
        self.takers = [Child(f"taker-{i}", "taker", commands.taker_argv(a, i), d / f"taker-{i}.log")
                       for i in range(1, a.takers - a.external_takers + 1)]
        self.coach = Child("coach", "coach", commands.coach_argv(a, d), d / "coach.log")
        self.clients = [*self.keepers, *self.takers]
        if a.referee == "coach":
            self.clients.append(self.coach)
        self._last_curve = 0.0
        self._server_starts = 0

    # ----------------------------------------------------------------- setup
    def say(self, msg: str) -> None:
        if not self.args.quiet:
            print(msg, file=self.out, flush=True)

    def warn(self, msg: str) -> None:
        print(f"launch: {msg}", file=self.err, flush=True)

    def prepare(self) -> None:
        """Create the run directory and record the configuration."""
        (self.dir / "weights").mkdir(parents=True, exist_ok=True)
        if self.args.load_weights:
            src = Path(self.args.load_weights)
            found = 0
            for i in range(1, self.args.keepers + 1):
                f = src / f"keeper-{i}.w"
                if f.exists():
                    shutil.copy2(f, commands.weights_path(self.dir, i))
                    found += 1
            if not found:
                raise ChildFailed(f"--load-weights {src}: no keeper-<i>.w files there")
        cmds = {c.name: c.argv for c in [self.server, *self.clients]}
        if getattr(self.args, "argv", None) is not None:
            cmds = {"launch": [sys.executable, "-m", "launch", *self.args.argv], **cmds}
        (self.dir / "config.toml").write_text(to_toml(config_dict(self.args, cmds)))

    # ----------------------------------------------------------------- start
    def start(self) -> None:
        a = self.args
        busy = busy_ports(a.host, [a.port, a.port + 1, a.port + 2])
        if busy:
            raise ChildFailed(self._clash_message(busy))
        self._start_server()
        with MonitorProbe(commands.client_host(a), a.port) as probe:
            for i, k in enumerate(self.keepers, 1):
                self._start_player(probe, k, left=i, right=0)
            if a.external_keepers:
                self._wait_external(probe, a.keepers, 0, "keepers")
            for i, t in enumerate(self.takers, 1):
                self._start_player(probe, t, left=a.keepers, right=i)
            if a.external_takers:
                self._wait_external(probe, a.keepers, a.takers, "takers")
            if a.referee == "server":
                self._kick_off(probe)
        if a.referee == "coach":
            self.group.spawn(self.coach)
        self.say(f"launch: {a.keepers} keepers vs {a.takers} takers, {a.field:g} m region, "
                 f"{'synchronous' if a.synch else 'real-time'} mode, seed {a.seed}; "
                 f"run directory {self.dir}")

    def _kick_off(self, probe: MonitorProbe) -> None:
        """Built-in referee: start play as keepaway.py did, with a monitor's (dispstart)."""
        deadline = time.monotonic() + 15.0
        while time.monotonic() < deadline:
            probe.kick_off()
            end = time.monotonic() + 1.0
            while time.monotonic() < end:
                if self.kwy.path.exists():
                    return
                time.sleep(0.02)
        raise ChildFailed("the server did not start play after (dispstart) (no keepaway.kwy "
                          f"after 15 s):\n{self.server.tail()}")

    def _clash_message(self, busy: list[int]) -> str:
        try:
            hint = f" (for example --port {free_base_port(self.args.host)})"
        except OSError:
            hint = ""
        return (f"port {', '.join(map(str, busy))} on {self.args.host} is already in use "
                f"(another server or run?). Choose another base port with --port P; a run uses "
                f"P, P+1 and P+2{hint}.")

    def _start_server(self) -> None:
        s = self.server
        self.group.spawn(s)
        deadline = time.monotonic() + SERVER_READY_TIMEOUT
        while time.monotonic() < deadline:
            if "ready" in s.log_text():
                return
            if not s.alive:
                text = s.log_text()
                if "in use" in text.lower():
                    raise ChildFailed(self._clash_message([self.args.port]))
                raise ChildFailed(f"the server {s.describe_exit()} before it was ready:\n{s.tail()}")
            time.sleep(0.02)
        raise ChildFailed(f"the server printed no 'ready' line within {SERVER_READY_TIMEOUT:.0f} s:\n"
                          f"{s.tail()}")

    def _start_player(self, probe: MonitorProbe, c: Child, left: int, right: int) -> None:
        self.group.spawn(c)
        try:
            probe.wait_for(left, right, PLAYER_CONNECT_TIMEOUT, alive=lambda: c.alive and self.server.alive)
        except Unreachable as e:
            who = c if not c.alive else self.server if not self.server.alive else None
            if who is not None:
                raise ChildFailed(f"{who.name} {who.describe_exit()} while {c.name} was connecting:\n"
                                  f"{who.tail()}") from None
            raise ChildFailed(f"{c.name} did not connect within {PLAYER_CONNECT_TIMEOUT:.0f} s ({e}):\n"
                              f"{c.tail()}") from None

    def _wait_external(self, probe: MonitorProbe, left: int, right: int, what: str) -> None:
        a = self.args
        n = a.external_keepers if what == "keepers" else a.external_takers
        self.say(f"launch: waiting for {n} external {what} to connect to "
                 f"{commands.client_host(a)}:{a.port} (team name '{what}'; Ctrl-C to stop)")
        while True:
            try:
                probe.wait_for(left, right, 10.0, alive=lambda: self.server.alive)
                self.say(f"launch: external {what} connected")
                return
            except Unreachable as e:
                if not self.server.alive:
                    raise ChildFailed(f"the server {self.server.describe_exit()}:\n{self.server.tail()}")
                self.say(f"launch: still waiting for external {what} ({e})")

    # ----------------------------------------------------------------- watch
    def watch(self) -> int:
        """Until the bound is reached (0), or a process fails past its restart limit (1)."""
        every = self.args.progress_every
        next_line = time.monotonic() + every
        while True:
            time.sleep(TICK)
            self.kwy.poll()
            self.progress.sample()
            if self.progress.done():
                self.say(self.progress.line())
                self._wait_players_leave()
                return 0
            self._check_children()
            now = time.monotonic()
            if now >= next_line:
                self.say(self.progress.line())
                next_line = now + every
            if now - self._last_curve >= CURVE_EVERY:
                self.write_curve()

    def _wait_players_leave(self) -> None:
        """The referee (the coach or the server's built-in one) announced the last episode:
        each player closes it (a learning keeper makes its last update) and leaves; only then
        is anything stopped, so no keeper is cut off before that update or learns past it."""
        players = [*self.keepers, *self.takers]
        deadline = time.monotonic() + LEAVE_TIMEOUT
        while any(c.alive for c in players) and time.monotonic() < deadline:
            time.sleep(0.02)
        stayed = [c.name for c in players if c.alive]
        if stayed:
            self.warn(f"{', '.join(stayed)} still playing {LEAVE_TIMEOUT:g} s after the last "
                      "episode; stopping them")

    def _check_children(self) -> None:
        self.kwy.poll()
        if self.progress.done():
            return  # the last episode is in: players leaving now are not restarted
        if not self.server.alive:
            self._restart(self.server, self._restart_stack)
            return
        for c in self.clients:
            if not c.alive:
                self._restart(c, lambda c=c: self.group.spawn(c))

    def _restart(self, c: Child, how) -> None:
        limit = self.args.max_restarts
        if c.restarts >= limit:
            raise ChildFailed(f"{c.name} {c.describe_exit()} and was already restarted {limit} "
                              f"times (--max-restarts {limit}); stopping the run. Its last output:\n"
                              f"{c.tail()}")
        c.restarts += 1
        self.warn(f"{c.name} {c.describe_exit()}; restarting it ({c.restarts}/{limit})")
        how()

    def _restart_stack(self) -> None:
        """The server died: every client lost it, so start everything again in order.

        The built-in referee starts a new .kwy (as rcssserver does): the old one is kept aside."""
        limit = self.args.max_restarts
        while True:
            self.group.stop_all([(self.clients, 3.0)])
            if self.args.referee == "server" and self.kwy.path.exists():
                self._server_starts += 1
                aside = self.kwy.path.with_name(f"keepaway-before-restart-{self._server_starts}.kwy")
                self.kwy.path.rename(aside)
                self.warn(f"the server's episodes so far are in {aside}; counting starts again")
                self.kwy = KwyLog(self.kwy.path)
                self.progress.log = self.kwy
            try:
                self.start()
                return
            except ChildFailed as e:
                if self.server.restarts >= limit:
                    raise ChildFailed(f"the stack could not be restarted within --max-restarts "
                                      f"{limit}; the last attempt: {e}") from None
                self.server.restarts += 1
                self.warn(f"restarting the stack failed ({e}); again ({self.server.restarts}/{limit})")

    # ----------------------------------------------------------------- stop
    def stop(self) -> None:
        """Players and coach first (keepers save weights on SIGTERM), then the server: at most
        3 + 1.2 s, so everything is gone within 5 s of the signal."""
        self.group.stop_all([(self.clients, 3.0), ([self.server], 1.2)])

    def write_curve(self) -> None:
        self.kwy.poll()
        write_curve_csv(self.kwy, self.dir / "curve.csv")
        self._last_curve = time.monotonic()

    def finish(self) -> None:
        """Final curve.csv, curve.png (if matplotlib is there), and a summary line."""
        self.write_curve()
        from launch import benchmarks, plots
        key = benchmarks.key_of_run(self.dir)
        bench = benchmarks.load(self.dir.parent, key) if key else {}
        drew = plots.learning_curves([self.dir], self.dir / "curve.png", bench)
        log = self.kwy
        missed, first = (missed_cycles(self.dir / "server.log", until=log.ends[-1])
                         if log.episodes else (0, None))
        if missed and self.args.synch:
            self.warn(f"the server reported {missed} missed cycle{'s' * (missed > 1)} (the "
                      f"first at time {first}): from there the game depended on how fast the "
                      f"processes answered, so a rerun with seed {self.args.seed} will part from "
                      f"this one; --think-timeout waits longer (now {self.args.think_timeout:g} "
                      "s; docs/determinism.md)")
        mean = log.mean_seconds(last=100)
        self.say(f"launch: {log.episodes} episodes, {log.sim_hours:.3f} simulated hours, "
                 f"mean of the last 100 {mean if mean is None else round(mean, 2)} s; "
                 f"wrote {self.dir / 'curve.csv'}"
                 + (f" and curve.png" if drew else " (pip install -e '.[plot]' for curve.png)"))


_MISSED = re.compile(r"Someone missed a cycle .* at time (\d+)")


def missed_cycles(server_log: Path, until: int | None = None) -> tuple[int, int | None]:
    """(how many cycles the server reported missed, the time of the first) from its log; only
    those up to time ``until`` when given (the end of the last logged episode: cycles missed
    while the players stop, after it, change nothing recorded)."""
    try:
        text = server_log.read_text(errors="replace")
    except OSError:
        return 0, None
    times = [t for t in (int(m.group(1)) for m in _MISSED.finditer(text))
             if until is None or t <= until]
    return len(times), (times[0] if times else None)


def execute(args: argparse.Namespace) -> int:
    """Run an experiment from parsed options; returns the process exit status."""
    run = Run(args)

    def on_signal(signum, _frame):
        raise Interrupted(signum)

    old = {s: signal.signal(s, on_signal) for s in (signal.SIGINT, signal.SIGTERM)}
    status = 0
    try:
        run.prepare()
        run.start()
        status = run.watch()
    except Interrupted as e:
        run.say(f"launch: {e}: stopping")
        status = 128 + e.signum
    except ChildFailed as e:
        run.warn(str(e))
        status = 1
    finally:
        for s in old:
            signal.signal(s, lambda *_: None)  # a second Ctrl-C must not cut the clean-up short
        run.stop()
        if run.dir.exists():
            run.finish()
        for s, h in old.items():
            signal.signal(s, h)
    return status
