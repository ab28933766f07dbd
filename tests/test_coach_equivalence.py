"""The coach process's referee and the server's built-in keepaway referee judge one game side by
side, cycle by cycle: they must end the same episodes at the same cycle with the same code,
write byte-identical .kwy files and reset the field the same way.

The coach is ``coach.runner.KeepawayCoach`` fed the datagrams the server would send it (its
see_global, (think), the trainer's replies and referee messages): everything ``python -m coach``
does but the socket (tests/test_coach_process.py runs the process over UDP; test_launch_e2e
runs it against the real server).  The built-in referee is ``server.keepaway.KeepawayReferee``.

One world is shared.  Each cycle the game's next state is set (a frame: ball and players'
positions); the coach gets that state's see_global, then the built-in referee analyses the same
state.  The coach's reset commands (move, recover, say) are compared with what the referee did
to the world instead of being executed, so both go on judging the one game; its other commands
(team_names, change_mode, eye, ear) run through the server's trainer session.

Bodies are whole degrees: the coach can only keep a player's body to the degree its see_global
gives (documented in docs/coach.md), the built-in referee keeps it exactly.
"""

from __future__ import annotations

import math

import random
import tempfile
from dataclasses import dataclass
from pathlib import Path

from hypothesis import given, settings, strategies as st

from coach.rules import RESET_MESSAGE, KwyWriter, Region, kwy_header, kwy_line
from coach.runner import OPENING, KeepawayCoach
from server.keepaway import KeepawayReferee
from server.trainer import accept_trainer
from tests.test_monitor_show import capture_world, keepaway_teams

Point = tuple[float, float]
RESET_COMMANDS = ("(move ", "(recover)", "(say ")


@dataclass(frozen=True)
class Frame:
    """One cycle's state of the game: None keeps the ball or a player where it is."""

    ball: Point | None = None
    keepers: tuple[Point | None, ...] = ()
    takers: tuple[Point | None, ...] = ()


def _datagram(data: bytes) -> bytes:
    """What the coach's session hands on: the datagram up to its NUL."""
    return data.split(b"\0", 1)[0]


class SideBySide:
    """The two referees on one world; :meth:`cycle` plays one frame and checks they agree."""

    def __init__(self, directory: Path, keepers: int = 3, takers: int = 2,
                 length: float = 20.0, width: float = 20.0, seed: int = 1) -> None:
        w = capture_world(keepaway=True, coach=True, keepaway_length=length,
                          keepaway_width=width, keepaway_log_dir=str(directory),
                          keepaway_log_fixed=True, keepaway_log_fixed_name="builtin")
        keepaway_teams(w, keepers, takers)
        for i, p in enumerate(w.enabled_players()):
            p.angle_body = math.radians(25 * i - 90)
        # The first kick-off re-seeds the world's generators: have it now, then start the
        # referee and the coach from equal generators (the coach draws a layout before the
        # referee does, so they cannot share one).
        w.change_play_mode("kick_off_l")
        w.play_mode = "before_kick_off"
        w.referee_out.clear()
        w.rng_referee = random.Random(seed)
        self.world = w
        self.region = Region(length, width)
        self.referee = KeepawayReferee(w)
        w.referees.append(self.referee)
        self.builtin_kwy = directory / "builtin.kwy"
        self.coach_kwy = directory / "coach.kwy"
        self.coach = KeepawayCoach(self.region, KwyWriter(self.coach_kwy), random.Random(seed),
                                   keepers + takers, w.sp)
        self.trainer, _replies = accept_trainer(w, b"(init (version 15))\0", False)
        self.heard: list[str] = []
        self.layouts: list[tuple] = []
        """The world after each reset (the first start included)."""
        self._execute(list(OPENING))

    # ---------------------------------------------------------------- the server's side

    def _execute(self, cmds: list[str]) -> None:
        """Run coach commands through the trainer session; its replies and the referee
        messages they cause go back to the coach, as the server sends them."""
        for cmd in cmds:
            replies = self.trainer.handle(self.world, cmd.encode() + b"\0")
            self._hear()  # the server announces a play-mode change before the (ok ...)
            for r in replies:
                self._execute(self.coach.on_message(_datagram(r)))

    def _hear(self) -> None:
        """Deliver the referee messages queued on the world (the built-in referee's reset
        message is recorded, not given to the coach: a game has only one of the two)."""
        w = self.world
        msgs = list(w.referee_out)
        w.referee_out.clear()
        for msg in msgs:
            self.heard.append(msg)
            if msg != RESET_MESSAGE:
                self._execute(self.coach.on_message(_datagram(self.trainer.hear_referee(w, msg))))

    def _snapshot(self) -> tuple:
        w = self.world
        b = w.ball
        return ((b.x, b.y, b.vx, b.vy),
                tuple((p.side, p.unum, p.x, p.y, p.vx, p.vy, p.angle_body, p.stamina)
                      for p in w.enabled_players()))

    def _apply(self, frame: Frame) -> None:
        w = self.world
        if frame.ball is not None:
            w.ball.x, w.ball.y = frame.ball
            w.ball.vx, w.ball.vy = 0.75, -0.5  # so that a reset visibly stops it
        for side, spots in (("l", frame.keepers), ("r", frame.takers)):
            for unum, spot in enumerate(spots, 1):
                if spot is not None:
                    p = w.player(side, unum)
                    p.x, p.y = spot
                    p.vx, p.vy = 0.25, 0.125
        for p in w.enabled_players():
            p.stamina = max(0.0, p.stamina - 75.0)  # so that a reset visibly recovers it

    # ---------------------------------------------------------------- the check

    def _coach_reset(self, before: tuple, cmds: list[str]) -> tuple[tuple, list[str]]:
        """The world the coach's reset commands ask for, and what it says."""
        w = self.world
        (ball, players) = before
        players = {(s, u): list(rest) for s, u, *rest in players}
        said = []
        for cmd in cmds:
            words = cmd.strip("()").replace("(", " ").replace(")", " ").split()
            if words[:2] == ["move", "ball"]:
                x, y, _dummy, vx, vy = map(float, words[2:])
                ball = (x, y, vx, vy)
            elif words[:2] == ["move", "player"]:
                side = w.side_of(words[2])
                x, y, body, vx, vy = map(float, words[4:])
                players[(side, int(words[3]))][:5] = [x, y, vx, vy, math.radians(body)]
            elif words == ["recover"]:
                for rest in players.values():
                    rest[5] = w.sp.stamina_max
            elif words[0] == "say":
                said.append(cmd[5:-1])
            else:
                raise AssertionError(f"unexpected coach command {cmd!r}")
        return (ball, tuple((s, u, *rest) for (s, u), rest in players.items())), said

    def cycle(self, frame: Frame = Frame()) -> None:
        """Play one frame (time runs in play_on only, as in rcssserver) and check that both
        referees did the same: same reset (or none), same announcement, same .kwy so far."""
        w = self.world
        if w.play_mode == "play_on":
            w.time += 1
            self._apply(frame)
        before = self._snapshot()
        heard = len(self.heard)
        cmds = self.coach.on_message(_datagram(self.trainer.see_global(w)))
        resets = [c for c in cmds if c.startswith(RESET_COMMANDS)]
        self.referee.analyse(w)
        self._execute([c for c in cmds if not c.startswith(RESET_COMMANDS)])
        assert self.coach.on_message(b"(think)") == ["(done)"]
        self._hear()
        announced = [m for m in self.heard[heard:] if m == RESET_MESSAGE]
        after = self._snapshot()
        if resets:
            self.layouts.append(after)
            wanted, said = self._coach_reset(before, resets)
            assert after != before, f"cycle {w.time}: only the coach reset the field"
            assert after == wanted, f"cycle {w.time}: the referees reset the field differently"
            assert said == announced, f"cycle {w.time}: announced {said} / {announced}"
        else:
            assert after == before, f"cycle {w.time}: only the built-in referee reset the field"
            assert not announced, f"cycle {w.time}: only the built-in referee announced a reset"
        assert self.coach_kwy.read_text() == self.builtin_kwy.read_text(), f"cycle {w.time}"

    def start(self) -> None:
        """Cycles until play_on: the coach asks for the team names, then both start at 0."""
        for _ in range(3):
            if self.world.play_mode == "play_on":
                break
            self.cycle()
        assert self.world.play_mode == "play_on" and self.world.time == 0
        assert len(self.layouts) == 1
        assert self.heard == ["play_on"]  # no reset message at the first start


# ------------------------------------------------------------------------- a scripted game

FAR_K = ((8.0, -8.0), (8.0, 8.0), (-2.0, 9.0))
FAR_T = ((-8.0, 8.0), (-9.0, 7.0))
BALL = (2.0, 3.0)


def held(ball: Point = BALL) -> Frame:
    """Keeper 1 has the ball (0.5 m), the takers are far."""
    return Frame(ball, ((ball[0] + 0.5, ball[1]), *FAR_K[1:]), FAR_T)


def nobody(ball: Point = BALL) -> Frame:
    return Frame(ball, FAR_K, FAR_T)


def taker_at(dx: float, keeper_too: bool = False, ball: Point = BALL) -> Frame:
    """Taker 2 ``dx`` m from the ball (keeper 1 at 0.5 m as well if asked)."""
    k1 = (ball[0] + 0.5, ball[1]) if keeper_too else FAR_K[0]
    return Frame(ball, (k1, *FAR_K[1:]), (FAR_T[0], (ball[0] - dx, ball[1])))


KA = 1.085  # rcssserver's kickable_area: the taker test is strict
O = (0.0, 0.0)  # a ball at the origin puts a taker at exactly KA (0 - 1.085 is exact)
GAME = [
    # episode 1 (starts at 0): the start layout (nobody near the ball), a keeper holding the
    # ball for 40 cycles (no time limit ends an episode), a contested ball, nobody, a keeper
    # alone (count back to 0), a taker at exactly kickable_area (not counted), then 4 counted
    # cycles with a gap: taken at the analysis after the 4th, although a keeper holds it then
    *[Frame()] * 3, *[held()] * 40,                              # 1-43
    taker_at(0.5, keeper_too=True), nobody(), held(),            # 44-46: count 1, 1, 0
    taker_at(KA, ball=O), *[taker_at(1.0)] * 3,                  # 47-50: 0, 1, 2, 3
    nobody(), taker_at(KA - 0.001, ball=O), held(),              # 51-53: 3, 4, taken
    # episode 2 (53): 3 counted cycles, then the ball at x = L/2 exactly, a taker on it: out
    Frame(), *[taker_at(0.5)] * 3, taker_at(0.5, ball=(10.0, 0.0)),     # 54-58: out
    # episode 3 (58): the count restarted at the reset (kept, it would have ended this at 60)
    taker_at(0.5), nobody(), nobody(), held((0.0, -9.99)), nobody((0.0, -10.5)),  # 59-63: out
    # episode 4 (63): nobody touches the ball; it leaves on -x
    *[Frame()] * 3, Frame(ball=(-10.25, 0.0)),                  # 64-67: out
    # episode 5 (67): a taker on it four cycles running
    *[taker_at(0.25)] * 5,                                       # 68-72: taken
    # episode 6 (72): still running at the end, so not logged
    *[Frame()] * 3,
]
EXPECTED = [(1, 0, 53, "t"), (2, 53, 58, "o"), (3, 58, 63, "o"), (4, 63, 67, "o"),
            (5, 67, 72, "t")]


def test_both_referees_judge_a_scripted_game_alike(tmp_path):
    game = SideBySide(tmp_path)
    game.start()
    for frame in GAME:
        game.cycle(frame)
    assert len(game.layouts) == len(EXPECTED) + 1
    assert game.heard.count(RESET_MESSAGE) == len(EXPECTED)
    for ball, players in game.layouts:  # the start layout, 3 m in from the corners
        assert ball == (-6.0, -6.0, 0.0, 0.0)
        keepers = sorted((x > 0, y > 0) for side, _u, x, y, *_ in players if side == "l")
        assert keepers == [(False, False), (True, False), (True, True)]
        assert all(7 <= abs(x) <= 10 and 7 <= abs(y) <= 10 for _s, _u, x, y, *_ in players)
        assert all(x < 0 < y for side, _u, x, y, *_ in players if side == "r")
    expected = kwy_header(3, 2, Region(20, 20)) + "".join(kwy_line(*e) for e in EXPECTED)
    assert game.builtin_kwy.read_text() == expected
    assert game.coach_kwy.read_text() == expected


# ------------------------------------------------------------------------- random games

GRID = 16  # positions on a 1/16 m grid: see_global prints them exactly (%.6g)


@st.composite
def games(draw):
    """Team sizes, region, seed and frames: the ball mostly inside the region (one frame in
    ten anywhere up to 1.5 m out), each player kept, near the ball or anywhere."""
    keepers = draw(st.integers(1, 5))
    takers = draw(st.integers(1, 4))
    length = draw(st.sampled_from([20.0, 25.0, 15.5]))
    width = draw(st.sampled_from([20.0, 12.5]))
    seed = draw(st.integers(0, 2**32))
    inside = int(length / 2 * GRID), int(width / 2 * GRID)
    outside = inside[0] + 24, inside[1] + 24

    def coord(lim: int) -> float:
        return draw(st.integers(-lim, lim)) / GRID

    frames = []
    for _ in range(draw(st.integers(10, 80))):
        if draw(st.integers(0, 4)) == 0:
            frames.append(Frame())  # nobody moves
            continue
        lim = outside if draw(st.integers(0, 9)) == 0 else inside
        bx, by = coord(lim[0]), coord(lim[1])

        def spot() -> Point | None:
            kind = draw(st.integers(0, 3))
            if kind == 0:
                return None
            if kind == 3:
                return coord(inside[0]), coord(inside[1])
            return bx + coord(20), by + coord(20)  # up to 1.25 m from the ball on each axis

        frames.append(Frame((bx, by), tuple(spot() for _ in range(keepers)),
                            tuple(spot() for _ in range(takers))))
    return keepers, takers, length, width, seed, frames


@settings(max_examples=40, deadline=None, derandomize=True, database=None)
@given(games())
def test_both_referees_judge_random_games_alike(game_args):
    keepers, takers, length, width, seed, frames = game_args
    with tempfile.TemporaryDirectory() as d:
        game = SideBySide(Path(d), keepers, takers, length, width, seed)
        game.start()
        for frame in frames:
            game.cycle(frame)
        assert game.builtin_kwy.read_text().startswith(
            kwy_header(keepers, takers, Region(length, width)))
