"""Child processes of one run: start in order, watch, restart up to a limit, stop cleanly.

All children share one process group (not the launcher's), so a terminal's Ctrl-C reaches only
the launcher, which then stops them in order: players and coach first (keepers save their
weights on SIGTERM), the server last, SIGKILL for anything left after the grace period, and a
final SIGKILL to the whole group. Each child also gets PR_SET_PDEATHSIG, so even a launcher
killed with SIGKILL leaves no process behind.
"""

from __future__ import annotations

import ctypes
import json
import os
import signal
import subprocess
import time
from pathlib import Path

_PR_SET_PDEATHSIG = 1
try:
    _libc = ctypes.CDLL(None, use_errno=True)
except OSError:  # pragma: no cover - non-glibc platforms
    _libc = None


def _child_setup() -> None:
    """Runs in the child between fork and exec: die with the launcher."""
    if _libc is not None:
        _libc.prctl(_PR_SET_PDEATHSIG, signal.SIGTERM, 0, 0, 0)


class ChildFailed(Exception):
    """A child could not be started or kept running; the message says why, plainly."""


class Child:
    """One supervised process and its restart bookkeeping."""

    __slots__ = ("name", "kind", "argv", "log", "proc", "restarts", "started", "log_offset")

    def __init__(self, name: str, kind: str, argv: list[str], log: Path) -> None:
        self.name, self.kind, self.argv, self.log = name, kind, argv, log
        self.proc: subprocess.Popen | None = None
        self.restarts = 0
        self.started = 0.0
        self.log_offset = 0

    @property
    def alive(self) -> bool:
        return self.proc is not None and self.proc.poll() is None

    def describe_exit(self) -> str:
        rc = self.proc.returncode if self.proc else None
        if rc is None:
            return "running"
        if rc < 0:
            try:
                return f"killed by {signal.Signals(-rc).name}"
            except ValueError:
                return f"killed by signal {-rc}"
        return f"exited with code {rc}"

    def log_text(self, since_start: bool = True) -> str:
        try:
            with open(self.log, "rb") as f:
                if since_start:
                    f.seek(self.log_offset)
                return f.read().decode("utf-8", "replace")
        except OSError:
            return ""

    def tail(self, lines: int = 8) -> str:
        text = self.log_text().rstrip().splitlines()[-lines:]
        return "\n".join("    | " + t for t in text) if text else "    | (no output)"


class ProcessGroup:
    """Spawns children into one process group and stops them all."""

    def __init__(self, cwd: Path, env: dict[str, str], pids_file: Path | None = None) -> None:
        self.cwd, self.env, self.pids_file = cwd, env, pids_file
        self.pgid: int | None = None
        self.children: list[Child] = []
        self.started: dict[str, list[int]] = {}

    def spawn(self, child: Child) -> None:
        child.log.parent.mkdir(parents=True, exist_ok=True)
        with open(child.log, "ab") as out:
            child.log_offset = out.tell()
            header = f"--- {time.strftime('%Y-%m-%d %H:%M:%S')} start {' '.join(child.argv)}\n"
            out.write(header.encode())
            out.flush()
            child.log_offset += len(header)
            child.proc = self._popen(child.argv, out)
        child.started = time.monotonic()
        self.started.setdefault(child.name, []).append(child.proc.pid)
        if child not in self.children:
            self.children.append(child)
        self.write_pids()

    def _popen(self, argv: list[str], out) -> subprocess.Popen:
        kw = dict(stdin=subprocess.DEVNULL, stdout=out, stderr=subprocess.STDOUT, cwd=self.cwd,
                  env=self.env, preexec_fn=_child_setup)
        if self.pgid is not None:
            try:
                return subprocess.Popen(argv, process_group=self.pgid, **kw)
            except (PermissionError, ProcessLookupError, subprocess.SubprocessError):
                self.pgid = None  # the group died out with its last member; start a new one
        proc = subprocess.Popen(argv, process_group=0, **kw)
        self.pgid = proc.pid
        return proc

    def write_pids(self) -> None:
        """pids.json in the run directory: what runs now, and every pid started (the soak
        harness and the tests read it)."""
        if self.pids_file is None:
            return
        data = {"launcher": os.getpid(), "pgid": self.pgid,
                "children": {c.name: c.proc.pid for c in self.children if c.alive},
                "started": self.started}
        tmp = self.pids_file.with_suffix(".tmp")
        tmp.write_text(json.dumps(data, indent=1))
        os.replace(tmp, self.pids_file)

    def terminate(self, children: list[Child], grace: float) -> None:
        """SIGTERM, wait up to ``grace`` seconds, then SIGKILL what is left."""
        live = [c for c in children if c.alive]
        for c in live:
            _signal(c, signal.SIGTERM)
        deadline = time.monotonic() + grace
        while time.monotonic() < deadline and any(c.alive for c in live):
            time.sleep(0.02)
        for c in live:
            if c.alive:
                _signal(c, signal.SIGKILL)
        for c in live:
            try:
                c.proc.wait(timeout=1.0)
            except subprocess.TimeoutExpired:
                pass

    def stop_all(self, order: list[tuple[list[Child], float]]) -> None:
        """Stop each (group, grace seconds) in turn, then SIGKILL whatever is left in the group."""
        for group, grace in order:
            self.terminate(group, grace)
        if self.pgid is not None:
            try:
                os.killpg(self.pgid, signal.SIGKILL)
            except (ProcessLookupError, PermissionError):
                pass
        for c in self.children:
            if c.proc is not None:
                try:
                    c.proc.wait(timeout=0.5)
                except subprocess.TimeoutExpired:
                    pass
        self.write_pids()


def _signal(c: Child, sig: int) -> None:
    try:
        c.proc.send_signal(sig)
    except ProcessLookupError:
        pass
