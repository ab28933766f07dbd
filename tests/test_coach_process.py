"""``python -m coach`` end to end over raw UDP against a minimal synchronous trainer endpoint
built from server.trainer (no physics: the test moves the ball itself), so that the coach
process, its .kwy and its restart behaviour are checked independently of the full server."""

import socket
import subprocess
import sys
import time
from pathlib import Path

from coach.rules import KwyReader, Region, kwy_header
from server.trainer import accept_trainer
from tests.test_monitor_show import capture_world, keepaway_teams
from tests.test_trainer_e2e import stop

ROOT = Path(__file__).resolve().parents[1]


class MiniServer:
    """One trainer port and one session socket; ``cycle()`` = step, see_global, think, wait done."""

    def __init__(self):
        self.world = capture_world(coach=True, synch_mode=True)
        keepaway_teams(self.world, 3, 2)
        self.port_sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.port_sock.bind(("127.0.0.1", 0))
        self.port = self.port_sock.getsockname()[1]
        self.trainer = None
        self.sess = None
        self.peer = None
        self.commands = []

    def _poll(self, timeout):
        """Read everything for up to ``timeout`` s; True once the trainer sent (done)."""
        end = time.monotonic() + timeout
        while time.monotonic() < end:
            socks = [self.port_sock] + ([self.sess] if self.sess else [])
            for s in socks:
                s.settimeout(0.005)
                try:
                    data, addr = s.recvfrom(9000)
                except socket.timeout:
                    continue
                if s is self.port_sock:
                    t, replies = accept_trainer(self.world, data, self.trainer is not None
                                                and addr != self.peer)
                    if t is not None:
                        self.trainer, self.peer = t, addr
                        self.sess = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
                        self.sess.bind(("127.0.0.1", 0))
                        self.sess.connect(addr)
                        for r in replies:
                            self.sess.send(r)
                    else:
                        for r in replies:
                            s.sendto(r, addr)
                else:
                    self.commands.append(data.rstrip(b"\0").decode())
                    for r in self.trainer.handle(self.world, data):
                        s.send(r)
                    if self.trainer.done:
                        self.trainer.done = False
                        return True
        return False

    def connect(self, timeout=20):
        end = time.monotonic() + timeout
        while time.monotonic() < end and not (self.trainer and self.trainer.eye):
            self._poll(0.05)
        assert self.trainer and self.trainer.eye, "coach did not connect"

    def cycle(self):
        w = self.world
        if w.play_mode == "play_on":
            w.time += 1
            w.ball.x += w.ball.vx
            w.ball.y += w.ball.vy
        self.sess.send(self.trainer.see_global(w))
        self.sess.send(b"(think)\0")
        assert self._poll(5.0), "no (done) from the coach"

    def close(self):
        for s in (self.port_sock, self.sess):
            if s:
                s.close()


def start_coach(port, log, *extra):
    return subprocess.Popen([sys.executable, "-m", "coach", "--keepers", "3", "--takers", "2",
                             "--field", "20", "--log", str(log), "--port", str(port),
                             "--seed", "3", *extra],
                            cwd=ROOT, start_new_session=True, stderr=subprocess.PIPE)


def episodes(path) -> KwyReader:
    log = KwyReader(path)
    log.poll(final=True)
    return log


def run_episodes(srv, n_cycles, push_every=True):
    """Each cycle: if the ball is at its start spot, roll it towards -x (out after ~9 cycles)."""
    for _ in range(n_cycles):
        b = srv.world.ball
        if push_every and (b.x, b.y) == (-6.0, -6.0):
            b.vx, b.vy = -0.5, 0.0
        srv.cycle()


def test_coach_runs_episodes_and_restarts(tmp_path):
    log = tmp_path / "k.kwy"
    srv = MiniServer()
    proc = start_coach(srv.port, log)
    try:
        srv.connect()
        for _ in range(3):  # team_names round trip, then the first start
            srv.cycle()
        w = srv.world
        assert w.play_mode == "play_on"
        assert (w.ball.x, w.ball.y) == (-6.0, -6.0)
        keepers = [(p.x, p.y) for p in w.players[:3]]
        corners = sorted((x > 0, y > 0) for x, y in keepers)
        assert corners == [(False, False), (True, False), (True, True)]
        for p in w.players[11:13]:
            assert -10 <= p.x <= -7 and 7 <= p.y <= 10
        run_episodes(srv, 40)
        # a taker sits on the ball: taken away after 4 counted cycles
        w.ball.vx = w.ball.vy = 0.0
        for _ in range(6):
            t = w.player("r", 1)
            t.x, t.y = w.ball.x + 0.3, w.ball.y
            srv.cycle()
        assert any(c.startswith("(say training Keepaway 1)") for c in srv.commands)
        stop(proc)
        eps = episodes(log)
        assert log.read_text().startswith(kwy_header(3, 2, Region(20, 20)))
        n = eps.episodes
        assert n >= 4
        # the ball rolls 0.5 m per cycle from x = -6: out at the 8th step after the reset
        # (the first episode waits one more cycle for the harness to push the ball)
        assert list(eps.durations[:-1]) == [9] + [8] * (n - 2)
        assert eps.codes == ["o"] * (n - 1) + ["t"]
        assert list(eps.numbers) == list(range(1, n + 1))
        assert eps.ends[:-1] == eps.starts[1:]
        # a restarted coach continues the numbering in the same file
        n_before = n
        srv.trainer = None  # the old session is gone (its port closed)
        srv.sess.close()
        srv.sess = None
        proc = start_coach(srv.port, log)
        srv.connect()
        for _ in range(3):
            srv.cycle()
        run_episodes(srv, 25)
        stop(proc)
        eps = episodes(log)
        assert eps.episodes > n_before and eps.bad_lines == 0
        assert list(eps.numbers) == list(range(1, eps.episodes + 1))
        assert log.read_text().count("# Keepers") == 1
    finally:
        stop(proc)
        srv.close()


def test_coach_waits_for_players(tmp_path):
    log = tmp_path / "k.kwy"
    srv = MiniServer()
    proc = start_coach(srv.port, log, "--wait-players", "6")
    try:
        srv.connect()
        for _ in range(5):
            srv.cycle()
        assert srv.world.play_mode == "before_kick_off"
        assert not any(c.startswith("(move") for c in srv.commands)
        p = srv.world.player("r", 3)
        p.enabled, p.version, p.team = True, 12.0, "takers"
        srv.world.refresh_on_pitch()
        for _ in range(3):
            srv.cycle()
        assert srv.world.play_mode == "play_on"
        assert log.read_text().startswith("# Keepers: 3\n# Takers:  3\n")
    finally:
        stop(proc)
        srv.close()
