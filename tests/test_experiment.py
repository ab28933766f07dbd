"""``python -m launch experiment``: trials as Ray tasks, end to end on a local Ray.

One Ray session (started here, small object store, no dashboard) serves the in-process runs:
a tiny experiment and its resume, a trial whose launcher is killed (retried once, then reported
while the other trial goes on).  The Ctrl-C test runs the command as a user does, with its own
local Ray, and checks that every process it started is gone within seconds.
"""

from __future__ import annotations

import fcntl
import json
import os
import signal
import subprocess
import sys
import threading
import time
import tomllib
from pathlib import Path

import pytest
import ray

from launch import experiment
from launch.__main__ import run_parser
from launch.kwy import read_kwy
from launch.ports import LOCK_DIR, PortLease
from tests.conftest import ROOT

EPISODES = 10
TINY = ["fig12", "--only", "learned", "--trials", "2", "--episodes", str(EPISODES),
        "--progress-every", "2"]
pytestmark = pytest.mark.timeout(600)  # a loaded machine slows every trial's start
START = 240.0
"""Seconds allowed for the trials' launchers to have their players up."""


@pytest.fixture(scope="module")
def ray_session():
    ray.init(num_cpus=2, include_dashboard=False, object_store_memory=80 * 1024 * 1024,
             log_to_driver=False, logging_level="warning", _system_config=experiment.RAY_SYSTEM)
    yield
    ray.shutdown()


def _launch_cmd(run_dir: Path) -> list[str]:
    return tomllib.loads((run_dir / "config.toml").read_text())["commands"]["launch"]


def test_tiny_experiment_and_resume(ray_session, tmp_path, capsys):
    out = tmp_path / "fig12"
    assert experiment.main([*TINY, "--out", str(out)]) == 0
    t1, t2 = out / "learned" / "trial-1", out / "learned" / "trial-2"
    for t in (t1, t2):
        assert read_kwy(t / "keepaway.kwy").episodes >= EPISODES
        cmd = _launch_cmd(t)  # the trial alone: exactly this command
        a = run_parser().parse_args(cmd[3:])
        assert (a.episodes, Path(a.run_dir)) == (EPISODES, t)
    assert _launch_cmd(t1) != _launch_cmd(t2)  # own seeds and ports
    md = (out / "results.md").read_text()
    assert "| Sarsa | 2/2 |" in md and "9.6-11.1" in md
    assert " ".join(_launch_cmd(t1)[1:]) in md
    rows = (out / "results.csv").read_text().splitlines()
    assert rows[1].startswith("fig12,learned,Sarsa,2,")
    assert (out / "fig12.png").stat().st_size > 10_000

    # resume: the complete trial is kept as it is, the cut one runs again
    kept = (t1 / "keepaway.kwy").stat().st_mtime_ns
    lines = (t2 / "keepaway.kwy").read_text().splitlines(keepends=True)
    (t2 / "keepaway.kwy").write_text("".join(lines[:len(lines) // 2]))
    capsys.readouterr()
    assert experiment.main([*TINY, "--out", str(out)]) == 0
    said = capsys.readouterr().out
    assert "1 of 2 trials already complete" in said and "learned/trial-2 done" in said
    assert "trial-1 done" not in said
    assert (t1 / "keepaway.kwy").stat().st_mtime_ns == kept
    assert read_kwy(t2 / "keepaway.kwy").episodes >= EPISODES


def _launcher_pid(run_dir: Path, not_pid: int | None, deadline: float) -> int:
    """The launcher pid pids.json records once its players run (a new one if ``not_pid``)."""
    while time.monotonic() < deadline:
        try:
            data = json.loads((run_dir / "pids.json").read_text())
        except (OSError, ValueError):
            data = {}
        pid = data.get("launcher")
        if pid and pid != not_pid and len(data.get("children", {})) >= 3:
            return pid
        time.sleep(0.1)
    raise AssertionError(f"no launcher of {run_dir} came up")


def test_killed_trial_is_retried_then_reported(ray_session, tmp_path, capsys):
    out = tmp_path / "fig12"
    t1 = out / "learned" / "trial-1"
    killed = []

    def kill_twice():
        deadline = time.monotonic() + START
        pid = None
        for _ in range(2):
            pid = _launcher_pid(t1, pid, deadline)
            os.kill(pid, signal.SIGKILL)
            killed.append(pid)

    killer = threading.Thread(target=kill_twice, daemon=True)
    killer.start()
    status = experiment.main([*TINY, "--out", str(out)])
    killer.join(timeout=5)
    said = capsys.readouterr()
    assert len(killed) == 2
    assert status == 1
    assert "learned/trial-1 failed (exit status -9); running it again" in said.out
    assert "learned/trial-1 failed twice" in said.out
    assert "learned/trial-1 FAILED" in said.err and "launch.log" in said.err
    assert "| Sarsa | 1/2 |" in (out / "results.md").read_text()  # the other trial went on
    assert read_kwy(out / "learned" / "trial-2" / "keepaway.kwy").episodes >= EPISODES
    for pid in killed:  # the killed launchers' players died with them
        assert not _descendants(pid)


def _parents() -> dict[int, int]:
    out = {}
    for d in Path("/proc").iterdir():
        if d.name.isdigit():
            try:
                stat = (d / "stat").read_text()
            except OSError:
                continue
            out[int(d.name)] = int(stat.rsplit(")", 1)[1].split()[1])
    return out


def _descendants(pid: int) -> set[int]:
    parents = _parents()
    found, frontier = set(), {pid}
    while frontier:
        frontier = {p for p, pp in parents.items() if pp in frontier} - found
        found |= frontier
    return found


def _alive(pids: set[int]) -> set[int]:
    alive = set()
    for p in pids:
        try:
            state = Path(f"/proc/{p}/stat").read_text().rsplit(")", 1)[1].split()[0]
        except OSError:
            continue
        if state != "Z":
            alive.add(p)
    return alive


def test_ctrl_c_stops_every_trial_and_ray(tmp_path):
    out = tmp_path / "fig12"
    cmd = [sys.executable, "-m", "launch", "experiment", "fig12", "--only", "learned",
           "--trials", "2", "--episodes", "5000", "--out", str(out)]
    p = subprocess.Popen(cmd, cwd=ROOT, start_new_session=True, stdout=subprocess.PIPE,
                         stderr=subprocess.STDOUT, text=True)
    try:
        deadline = time.monotonic() + START
        for j in (1, 2):
            _launcher_pid(out / "learned" / f"trial-{j}", None, deadline)
        before = _descendants(p.pid)
        assert len(before) > 14  # Ray's processes, two launchers and their stacks
        p.send_signal(signal.SIGINT)
        said, _ = p.communicate(timeout=40)
        assert p.returncode == 130, said
        assert "SIGINT: stopping every trial" in said
        end = time.monotonic() + 5
        while _alive(before) and time.monotonic() < end:
            time.sleep(0.1)
        assert not _alive(before), said
    finally:
        try:
            os.killpg(p.pid, signal.SIGKILL)
        except ProcessLookupError:
            pass
        p.wait(timeout=5)


def test_port_leases_never_share_a_block():
    with PortLease() as a, PortLease() as b:
        assert abs(a.port - b.port) >= 3
        fd = os.open(LOCK_DIR / f"{a.port}.lock", os.O_RDWR)
        try:
            with pytest.raises(BlockingIOError):  # held for the whole trial
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        finally:
            os.close(fd)
    fd = os.open(LOCK_DIR / f"{a.port}.lock", os.O_RDWR)
    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)  # released with the lease
    finally:
        os.close(fd)


def test_every_experiment_gives_the_launcher_valid_trials(tmp_path):
    from launch.catalog import EXPERIMENTS
    from launch.options import finish
    for name, exp in EXPERIMENTS.items():
        a = experiment.parser().parse_args([name])
        trials = experiment.trials_of(exp, a, tmp_path / name)
        assert len(trials) == experiment.cost(exp)[0]
        for t in trials:
            args = finish(run_parser().parse_args(t.command(6000)[3:]))
            assert args.sim_hours == exp.condition(t.condition).hours and args.seed
            assert t.argv.count("--rules") == 1  # written out: a rerun keeps the profile
        assert len({t.run_dir for t in trials}) == len(trials)
    fig17 = experiment.trials_of(EXPERIMENTS["fig17"], experiment.parser().parse_args(
        ["fig17", "--only", "learn-1", "--trials", "1"]), tmp_path)
    assert [t.name for t in fig17] == ["learn-3/trial-1", "learn-1/trial-1"]
    assert fig17[1].needs == "learn-3/trial-1" and "--freeze-keepers" in fig17[1].argv
    own = experiment.trials_of(EXPERIMENTS["fig12"], experiment.parser().parse_args(
        ["fig12", "--trials", "1", "--launch-arg=--rules=rcssserver19"]), tmp_path)
    assert all("--rules=rcssserver19" in t.argv and "--rules" not in t.argv for t in own)
