"""One trial of an experiment: a ``python -m launch`` run directory, and how to run it anywhere.

A trial is exactly what ``python -m launch`` writes (config.toml records its command, under
``[commands] launch``), plus ``launch.log``, the launcher's own output.  :func:`run_trial` runs
on any host (a Ray worker): it leases a base port no other trial on that host holds, starts the
launcher as a subprocess in a process group of its own, and stops that group if it is cancelled.
"""

from __future__ import annotations

import os
import shutil
import signal
import subprocess
import sys
import time
import tomllib
from dataclasses import dataclass
from pathlib import Path

from launch.kwy import CYCLE_SECONDS, read_kwy
from launch.ports import PortLease

PROJECT_ROOT = Path(__file__).resolve().parent.parent
STOP_GRACE = 8.0
"""The launcher stops its children within 5 s of SIGTERM (docs/launch.md); then SIGKILL."""
CLASH_TRIES = 3


@dataclass(frozen=True)
class Trial:
    """What one run directory must hold, and the launcher options that make it."""

    name: str                 # "<condition>/trial-<j>"
    condition: str
    index: int
    run_dir: Path
    argv: tuple[str, ...]     # launcher options, without --run-dir and --port
    episodes: int | None      # the bound: episodes, or else simulated hours
    hours: float | None
    processes: int
    needs: str | None = None  # a trial whose weights this one loads (it must be complete)

    def command(self, port: int) -> list[str]:
        return [sys.executable, "-m", "launch", *self.argv, "--run-dir", str(self.run_dir),
                "--port", str(port)]


def recorded_argv(run_dir: Path) -> list[str] | None:
    """The launcher options config.toml records, without the run directory and port."""
    try:
        cmd = tomllib.loads((run_dir / "config.toml").read_text())["commands"]["launch"]
    except (OSError, KeyError, tomllib.TOMLDecodeError):
        return None
    return list(cmd[3:-4]) if len(cmd) >= 7 and cmd[-4] == "--run-dir" else None


def progress_of(t: Trial) -> tuple[int, int]:
    """(episodes, cycles) logged so far in the trial's keepaway.kwy."""
    log = t.run_dir / "keepaway.kwy"
    if not log.exists():
        return 0, 0
    k = read_kwy(log)
    return k.episodes, k.cycles


def reached(t: Trial, episodes: int, cycles: int) -> bool:
    if t.episodes is not None:
        return episodes >= t.episodes
    return cycles * CYCLE_SECONDS / 3600.0 >= (t.hours or 0.0)


def is_complete(t: Trial) -> bool:
    """Its directory was made by this very command and holds its whole bound of episodes."""
    if recorded_argv(t.run_dir) != list(t.argv):
        return False
    return reached(t, *progress_of(t))


def clear(run_dir: Path) -> None:
    """An incomplete trial starts again from nothing (same seed, same command)."""
    if run_dir.exists():
        shutil.rmtree(run_dir)


# ------------------------------------------------------------------------------ running
def _die_with_parent() -> None:
    from launch.supervisor import _child_setup
    _child_setup()


def _kill_tree(proc: subprocess.Popen, run_dir: Path) -> None:
    """SIGTERM to the launcher's group (it stops its children in order), SIGKILL after the
    grace, and SIGKILL to its children's group as recorded in pids.json."""
    _killpg(proc.pid, signal.SIGTERM)
    try:
        proc.wait(timeout=STOP_GRACE)
    except subprocess.TimeoutExpired:
        pass
    _killpg(proc.pid, signal.SIGKILL)
    kill_recorded(run_dir)
    try:
        proc.wait(timeout=2.0)
    except subprocess.TimeoutExpired:
        pass


def _recorded(run_dir: Path) -> dict:
    import json
    try:
        return json.loads((run_dir / "pids.json").read_text())
    except (OSError, ValueError):
        return {}


def kill_recorded(run_dir: Path) -> None:
    """SIGKILL the launcher and the children's group that pids.json names (a last resort)."""
    data = _recorded(run_dir)
    if data.get("pgid"):
        _killpg(int(data["pgid"]), signal.SIGKILL)
    if data.get("launcher"):
        try:
            os.kill(int(data["launcher"]), signal.SIGKILL)
        except (ProcessLookupError, PermissionError):
            pass


def wait_recorded(run_dirs: list[Path], timeout: float) -> None:
    """Until the launchers these run directories record have exited, at most ``timeout`` s."""
    pids = [int(p) for p in (_recorded(d).get("launcher") for d in run_dirs) if p]
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline and any(_alive(p) for p in pids):
        time.sleep(0.1)


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    try:  # a zombie (exited, not yet reaped by its parent) is gone for our purpose
        return Path(f"/proc/{pid}/stat").read_text().split(")")[-1].split()[0] != "Z"
    except OSError:
        return False


def _killpg(pgid: int, sig: int) -> None:
    try:
        os.killpg(pgid, sig)
    except (ProcessLookupError, PermissionError):
        pass


def run_trial(t: Trial) -> dict:
    """Run the launcher for ``t`` to its bound; {"status": exit code, "port": P, "log": tail}.

    Runs where Ray puts it.  A port taken between the lease and the server's bind (by a process
    outside any experiment) is retried on another block.  Cancelled (KeyboardInterrupt from
    ``ray.cancel``, or SIGTERM), it stops the launcher's process group before it returns."""
    t.run_dir.mkdir(parents=True, exist_ok=True)
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join(filter(None, [str(PROJECT_ROOT), env.get("PYTHONPATH")]))
    env["PYTHONUNBUFFERED"] = "1"
    tried: set[int] = set()
    old = signal.signal(signal.SIGTERM, _raise_interrupt)
    try:
        for _ in range(CLASH_TRIES):
            with PortLease(avoid=tried) as lease:
                tried.add(lease.port)
                status = _launch(t, lease.port, env)
            if status != 1 or "already in use" not in tail(t.run_dir / "launch.log", 3):
                break
        return {"status": status, "port": lease.port, "log": tail(t.run_dir / "launch.log")}
    finally:
        signal.signal(signal.SIGTERM, old)


def _raise_interrupt(signum, frame):
    raise KeyboardInterrupt


def _launch(t: Trial, port: int, env: dict) -> int:
    with open(t.run_dir / "launch.log", "ab") as out:
        proc = subprocess.Popen(t.command(port), stdin=subprocess.DEVNULL, stdout=out,
                                stderr=subprocess.STDOUT, env=env, cwd=PROJECT_ROOT,
                                process_group=0, preexec_fn=_die_with_parent)
    try:
        while proc.poll() is None:
            time.sleep(0.2)
    except BaseException:
        _kill_tree(proc, t.run_dir)
        raise
    return proc.returncode


def tail(path: Path, lines: int = 20) -> str:
    try:
        text = path.read_text(errors="replace").rstrip().splitlines()
    except OSError:
        return "(no output)"
    return "\n".join(text[-lines:]) or "(no output)"
