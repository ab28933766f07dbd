"""The coach process and the server's built-in keepaway referee give the same episode
statistics for the same players (3 hold keepers vs 2 all-to-ball takers, synchronous mode)."""

import subprocess
import sys
import time
from pathlib import Path
from statistics import mean

from coach.rules import parse_kwy
from protocol.sexp import parse1
from tests.test_trainer_e2e import Client, free_ports, stop

ROOT = Path(__file__).resolve().parents[1]
EPISODES = 25
COMMON = ["server::synch_mode=1", "server::half_time=-1", "server::use_offside=0",
          "server::forbid_kick_off_offside=0", "server::stamina_inc_max=3500",
          "server::synch_offset=80", "server::keepaway_length=20", "server::keepaway_width=20",
          "server::game_logging=0", "server::text_logging=0"]


def _spawn(argv, log):
    return subprocess.Popen(argv, cwd=ROOT, start_new_session=True, stdout=subprocess.DEVNULL,
                            stderr=open(log, "w"))


def _kill(procs):
    for p in procs:
        stop(p)


def _wait_connected(port: int, side: str, n: int, kick_off: bool = False,
                    timeout: float = 30.0) -> None:
    """Watch the show messages of a raw monitor until players 1..n of ``side`` are on; then
    ``(dispstart)`` if asked (in keepaway mode: play_on, the first episode)."""
    mon = Client(port)
    try:
        end = time.monotonic() + timeout
        while time.monotonic() < end:
            if mon.peer is None:
                mon.send_init("(dispinit version 5)")
            try:
                text, addr = mon.recv(0.3)
            except OSError:
                continue
            mon.peer = addr
            if text.startswith("(show "):
                on = [p[0][1] for p in parse1(text.encode())[5:] if p[0][0] == side and p[2] != 0]
                if len(on) >= n:
                    if kick_off:
                        mon.send("(dispstart)")
                    mon.send("(dispbye)")
                    return
        raise AssertionError(f"{n} players of side {side} did not connect")
    finally:
        mon.close()


def _run(tmp_path, builtin: bool, seed: int):
    port, cport, oport = free_ports(3)
    kwy = tmp_path / ("builtin.kwy" if builtin else "coach.kwy")
    server = [sys.executable, "-m", "server", f"server::port={port}", f"server::coach_port={cport}",
              f"server::olcoach_port={oport}", *COMMON]
    if builtin:
        server += ["server::keepaway=1", "server::keepaway_logging=1",
                   f"server::keepaway_log_dir={tmp_path}", "server::keepaway_log_fixed=1",
                   "server::keepaway_log_fixed_name=builtin"]
    else:
        server += ["server::coach=1", "server::keepaway_logging=0"]
    procs = [_spawn(server + ["--seed", str(seed)], tmp_path / f"server-{builtin}.log")]
    try:
        time.sleep(0.5)
        for i in range(3):
            procs.append(_spawn([sys.executable, "-m", "player.keeper", "--port", str(port),
                                 "--policy", "hold", "--seed", str(seed + i)],
                                tmp_path / f"k{i}-{builtin}.log"))
        _wait_connected(port, "l", 3)  # keepers must be the left team
        for i in range(2):
            procs.append(_spawn([sys.executable, "-m", "player.taker", "--port", str(port),
                                 "--policy", "all-to-ball", "--seed", str(seed + 10 + i)],
                                tmp_path / f"t{i}-{builtin}.log"))
        if builtin:
            _wait_connected(port, "r", 2, kick_off=True)
        else:
            procs.append(_spawn([sys.executable, "-m", "coach", "--log", str(kwy), "--port",
                                 str(cport), "--seed", str(seed)], tmp_path / "coach.log"))
        end = time.monotonic() + 90
        while time.monotonic() < end:
            if kwy.exists() and len(parse_kwy(kwy.read_text().splitlines())) >= EPISODES:
                break
            assert all(p.poll() is None for p in procs), "a process died"
            time.sleep(0.2)
    finally:
        _kill(procs)
    eps = parse_kwy(kwy.read_text().splitlines())
    assert len(eps) >= EPISODES, f"only {len(eps)} episodes"
    assert kwy.read_text().startswith("# Keepers: 3\n# Takers:  2\n# Region:  20 x 20\n")
    return eps[:EPISODES]


def test_coach_and_builtin_referee_agree(tmp_path):
    a = _run(tmp_path, builtin=False, seed=5)
    b = _run(tmp_path, builtin=True, seed=5)
    ma, mb = mean(e.duration for e in a), mean(e.duration for e in b)
    assert abs(ma - mb) <= 0.25 * max(ma, mb) + 3, (ma, mb)
    ta = sum(e.code == "t" for e in a) / len(a)
    tb = sum(e.code == "t" for e in b) / len(b)
    assert abs(ta - tb) <= 0.35, (ta, tb)
