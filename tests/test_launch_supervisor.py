"""The launcher's supervision against small stand-in children (fast, independent of the real
server and players): start order and readiness, progress, bounded stop, SIGINT, restart of a
killed keeper with its weights, restart limit, port clash, run directory contents."""

from __future__ import annotations

import json
import os
import signal
import socket
import subprocess
import sys
import time
import tomllib
from pathlib import Path

import pytest

from launch.ports import free_base_port
from tests.conftest import read_until
from tests.soak import alive

ROOT = Path(__file__).resolve().parent.parent

STANDINS = r'''
"""Stand-ins for server, coach and players: just enough protocol for the launcher."""
import os, random, re, signal, socket, sys, time

def server(argv):
    port = int(next(a for a in argv if a.startswith("server::port=")).split("=")[1])
    s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    s.bind(("127.0.0.1", port))
    t = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    t.bind(("127.0.0.1", port + 1))
    print(f"stand-in server ready {port} {port+1} {port+2}", flush=True)
    die_at = time.monotonic() + float(os.environ.get("STANDIN_SERVER_DIE", "1e9"))
    teams, players, monitors = [], [], set()
    s.settimeout(0.05)
    while True:
        if time.monotonic() > die_at:
            sys.exit(3)
        try:
            data, addr = s.recvfrom(8192)
        except socket.timeout:
            data = None
        if data:
            m = re.match(rb"\(init (\w+)", data)
            if data.startswith(b"(dispinit"):
                monitors.add(addr)
            elif data.startswith(b"(dispbye"):
                monitors.discard(addr)
            elif m:
                team = m.group(1)
                if team not in teams:
                    teams.append(team)
                side = "lr"[teams.index(team)]
                players.append(side)
                unum = players.count(side)
                s.sendto(f"(init {side} {unum} before_kick_off)\0".encode(), addr)
        slots = []
        for side in "lr":
            n = players.count(side)
            for u in range(1, 12):
                slots.append(f"(({side} {u}) 0 {'0x1' if u <= n else '0'} 0 0 0 0 0 0 (v h 90))")
        show = ("(show 0 (pm 1) (tm a b 0 0) ((b) 0 0 0 0) " + " ".join(slots) + ")\0").encode()
        for m in list(monitors):
            s.sendto(show, m)

def player(argv):
    team = "keepers" if "keeper" in sys.argv[1] else "takers"
    port = int(argv[argv.index("--port") + 1])
    weights = argv[argv.index("--weights") + 1] if "--weights" in argv else None
    if weights and os.path.exists(weights):
        print("loaded weights", open(weights).read().strip(), flush=True)
    def bye(*_):
        if weights:
            with open(weights + ".tmp", "w") as f:
                f.write(str(os.getpid()))
            os.replace(weights + ".tmp", weights)
        sys.exit(0)
    signal.signal(signal.SIGTERM, bye)
    signal.signal(signal.SIGINT, bye)
    if weights:
        with open(weights + ".tmp", "w") as f:
            f.write(str(os.getpid()))
        os.replace(weights + ".tmp", weights)
    s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    s.sendto(f"(init {team} (version 19))\0".encode(), ("127.0.0.1", port))
    print("connected", s.recvfrom(8192)[0], flush=True)
    while True:
        time.sleep(1)

def coach(argv):
    log = argv[argv.index("--log") + 1]
    n, end = 0, 0
    if os.path.exists(log):
        for line in open(log):
            if line[:1].isdigit():
                f = line.split()
                n, end = int(f[0]), int(f[2])
    else:
        with open(log, "w") as f:
            f.write("# Keepers: 3\n# Takers:  2\n# Region:  20 x 20\n#\n")
    signal.signal(signal.SIGTERM, lambda *_: sys.exit(0))
    rng = random.Random(1)
    while True:
        time.sleep(float(os.environ.get("STANDIN_EPISODE_SLEEP", "0.01")))
        n += 1
        d = rng.randint(40, 90)
        with open(log, "a") as f:
            f.write(f"{n}\t{end}\t{end + d}\t{d}\t{rng.choice('ot')}\n")
        end += d

if __name__ == "__main__":
    {"server": server, "keeper": player, "taker": player, "coach": coach}[sys.argv[1]](sys.argv[2:])
'''

RUNNER = r'''
import sys
import launch.commands as c
standins = sys.argv[1]
def swap(f, name):
    def g(*a, **k):
        argv = f(*a, **k)
        return [argv[0], standins, name, *argv[3:]]
    return g
c.server_argv = swap(c.server_argv, "server")
c.coach_argv = swap(c.coach_argv, "coach")
c.keeper_argv = swap(c.keeper_argv, "keeper")
c.taker_argv = swap(c.taker_argv, "taker")
from launch.__main__ import main
sys.exit(main(sys.argv[2:]))
'''


@pytest.fixture
def stack(tmp_path):
    """Start ``python -m launch`` with stand-in children; always kill its group at the end."""
    (tmp_path / "standins.py").write_text(STANDINS)
    (tmp_path / "runner.py").write_text(RUNNER)
    procs = []

    def start(*args, env=None, port=None):
        port = port or free_base_port()
        run_dir = tmp_path / "run"
        cmd = [sys.executable, str(tmp_path / "runner.py"), str(tmp_path / "standins.py"),
               "--port", str(port), "--run-dir", str(run_dir), "--progress-every", "0.3", *args]
        e = dict(os.environ, PYTHONPATH=str(ROOT), **(env or {}))
        p = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                             start_new_session=True, env=e, cwd=tmp_path)
        procs.append(p)
        return p, run_dir

    yield start
    for p in procs:
        try:
            os.killpg(p.pid, signal.SIGKILL)
        except ProcessLookupError:
            pass
        p.wait(5)


def children(run_dir: Path) -> dict[str, int]:
    return json.loads((run_dir / "pids.json").read_text())["children"]


def wait_for(pred, timeout: float) -> bool:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if pred():
            return True
        time.sleep(0.05)
    return False


def all_pids(run_dir: Path) -> list[int]:
    """Every pid the launcher ever started."""
    started = json.loads((run_dir / "pids.json").read_text())["started"]
    return [pid for pids in started.values() for pid in pids]


def test_bounded_run_writes_run_directory(stack):
    p, run = stack("--episodes", "60")
    out, err = p.communicate(timeout=60)
    assert p.returncode == 0, err
    kwy = (run / "keepaway.kwy").read_text().splitlines()
    assert sum(1 for l in kwy if l[:1].isdigit()) >= 60
    rows = (run / "curve.csv").read_text().splitlines()
    assert rows[0] == "episode,sim_hours,mean_episode_s,window" and len(rows) > 1
    cfg = tomllib.loads((run / "config.toml").read_text())
    assert cfg["run"]["keepers"] == 3 and cfg["run"]["episodes"] == 60
    assert "server::half_time=-1" in cfg["commands"]["server"]
    assert {f.name for f in (run / "weights").iterdir()} == {"keeper-1.w", "keeper-2.w", "keeper-3.w"}
    for name in ("server", "coach", "keeper-1", "keeper-2", "keeper-3", "taker-1", "taker-2"):
        assert (run / f"{name}.log").exists()
    assert "episodes" in out and "cycles/s" in out and "mean last 100" in out
    # keepers connected before takers: every keeper log says it got the left side
    for i in (1, 2, 3):
        assert "(init l" in (run / f"keeper-{i}.log").read_text()
    for i in (1, 2):
        assert "(init r" in (run / f"taker-{i}.log").read_text()
    assert len(all_pids(run)) == 7 and not any(alive(pid) for pid in all_pids(run))


def test_sigint_stops_everything_quickly(stack):
    p, run = stack()
    assert wait_for(lambda: (run / "pids.json").exists() and len(children(run)) == 7, 60)
    pids = all_pids(run)
    time.sleep(0.5)
    t0 = time.monotonic()
    p.send_signal(signal.SIGINT)
    # the child processes are all gone within 5 s (the curve and plot come after)
    assert wait_for(lambda: not any(alive(x) for x in pids), 5.0)
    assert time.monotonic() - t0 < 5.0
    p.wait(timeout=30)
    assert p.returncode == 130
    assert (run / "curve.csv").exists()


def test_killed_keeper_is_restarted_with_its_weights(stack):
    p, run = stack("--quiet")
    assert wait_for(lambda: (run / "pids.json").exists() and len(children(run)) == 7, 60)
    old = children(run)["keeper-2"]
    os.kill(old, signal.SIGKILL)
    assert wait_for(lambda: children(run).get("keeper-2") not in (None, old), 30)
    assert wait_for(lambda: "loaded weights" in (run / "keeper-2.log").read_text(), 30)
    p.send_signal(signal.SIGTERM)
    out, err = p.communicate(timeout=30)
    assert "keeper-2 killed by SIGKILL; restarting it (1/5)" in err
    assert out == ""  # --quiet
    assert p.returncode == 143


def test_restart_limit_stops_the_run(stack):
    p, run = stack("--max-restarts", "2", env={"STANDIN_SERVER_DIE": "3"})
    out, err = p.communicate(timeout=60)
    assert p.returncode == 1
    assert ("server exited with code 3 and was already restarted 2 times" in err
            or "the stack could not be restarted within --max-restarts 2" in err)  # slow machine
    assert err.count("restarting it (") + err.count("again (") == 2


def test_port_clash_is_reported(stack):
    port = free_base_port()
    s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    s.bind(("127.0.0.1", port + 1))
    try:
        p, run = stack(port=port)
        out, err = p.communicate(timeout=20)
    finally:
        s.close()
    assert p.returncode == 1
    assert f"port {port + 1} on 127.0.0.1 is already in use" in err and "--port" in err


def test_external_keeper_slot_is_waited_for(stack):
    port = free_base_port()
    p, run = stack("--external-keepers", "1", "--episodes", "20", port=port)
    ext = None
    try:
        before = read_until(p.stdout, "waiting for 1 external keepers to connect to 127.0.0.1", 30)
        assert set(children(run)) == {"server", "keeper-1", "keeper-2"}  # takers wait
        ext = subprocess.Popen([sys.executable, str(ROOT / "examples" / "example_player.py"),
                                "--port", str(port)], stdout=subprocess.PIPE, text=True,
                               start_new_session=True)
        out, err = p.communicate(timeout=30)
        assert p.returncode == 0, err
        assert "external keepers connected" in before + out
        assert "joined: (init l 3 before_kick_off)" in ext.stdout.readline()
    finally:
        if ext is not None:
            os.killpg(ext.pid, signal.SIGKILL)
            ext.wait(5)


def test_free_base_port_stays_out_of_the_ephemeral_range():
    """Sockets of a running server and its clients take ephemeral ports: a base port drawn
    among them could be taken between the check and the server's bind."""
    from launch.ports import _outside_ephemeral

    start, stop = _outside_ephemeral()
    low, high = (int(x) for x in open("/proc/sys/net/ipv4/ip_local_port_range").read().split())
    assert stop <= low or start > high
    for _ in range(20):
        p = free_base_port()
        assert start <= p and p + 2 < stop
