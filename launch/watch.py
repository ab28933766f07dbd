"""``python -m launch watch RUN [--episode N]``: a run's game log as an animated GIF.

The game log (``game.rcg``, written with ``--game-log``) holds one ``show`` per cycle: the ball
and every player's position, body and neck directions and view width (protocol/monitor.py reads
it). The episodes come from the run's ``keepaway.kwy`` (start and end cycle of each), the
region's size from the log's ``server_param`` (``keepaway_length``/``keepaway_width``). Each
frame draws the region, the keepers (left team, blue) and takers (right team, red) with their
uniform numbers and view cones, the ball, the episode and the cycle; one frame per cycle at
10 frames a second is real time. A GIF opens in any browser or image viewer, so nothing needs
installing to watch; Pillow (which matplotlib brings) writes it.
"""

from __future__ import annotations

import argparse
import math
import re
import sys
from pathlib import Path

from launch.kwy import read_kwy
from protocol.monitor import Show, parse_show
from protocol.sexp import ProtocolError

GAME_LOG = "game.rcg"
MAX_FRAMES = 1500
"""Frames of one GIF unless --max-frames says otherwise (Pillow holds them all in memory)."""
PIXELS = 420
MARGIN_M = 4.0
"""Metres of pitch drawn round the region."""
CONE_M = 5.0
"""Length of a drawn view cone (the real view is unbounded; this only shows its direction)."""
HEADER = 26

# palette indices of the frames (a fixed palette: no per-frame quantisation)
PALETTE = {"grass": (46, 125, 50), "line": (235, 235, 235), "bar": (25, 25, 25),
           "text": (250, 250, 250), "keeper": (30, 90, 220), "keeper_cone": (95, 150, 150),
           "taker": (215, 40, 40), "taker_cone": (150, 130, 75), "keeper_text": (120, 170, 255),
           "taker_text": (255, 120, 120), "ball": (255, 255, 255),
           "ball_edge": (0, 0, 0)}
INDEX = {name: i for i, name in enumerate(PALETTE)}

_SHOW_TIME = re.compile(rb"\(show (\d+) ")
_REGION = re.compile(rb"\(keepaway_(length|width) ([-\d.e]+)\)")


class NoGameLog(Exception):
    """The run directory has no game log; the message says how to get one."""


def find_game_log(run: Path) -> Path:
    """The run's ``game.rcg`` (or the one ``.rcg`` in it)."""
    if run.is_file() and run.suffix == ".rcg":
        return run
    log = run / GAME_LOG
    if log.exists():
        return log
    others = sorted(run.glob("*.rcg"))
    if len(others) == 1:
        return others[0]
    raise NoGameLog(f"watch: {run} has no game log ({GAME_LOG}). Runs write one when started with "
                    f"--game-log, e.g. python -m launch --game-log --episodes 5 --run-dir {run}")


def read_log(path: Path, first: int, last: int) -> tuple[tuple[float, float], list[Show]]:
    """The region (length, width) and the shows of cycles first..last (malformed lines skipped)."""
    region = {"length": 20.0, "width": 20.0}
    shows: list[Show] = []
    with open(path, "rb") as f:
        for line in f:
            if line.startswith(b"(show "):
                m = _SHOW_TIME.match(line)
                if m is None or not first <= int(m.group(1)) <= last:
                    continue
                try:
                    shows.append(parse_show(line.rstrip()))
                except ProtocolError:
                    continue
            elif line.startswith(b"(server_param"):
                for k, v in _REGION.findall(line):
                    region[k.decode()] = float(v)
    return (region["length"], region["width"]), shows


def episode_windows(run: Path, episode: int | None) -> list[tuple[int, int, int]]:
    """(episode number, first cycle, last cycle) of the episodes to draw, from keepaway.kwy;
    the whole log as episode 0 when the run has none."""
    kwy = run / "keepaway.kwy"
    if not kwy.exists():
        if episode is not None:
            raise NoGameLog(f"watch: {run} has no keepaway.kwy, so no episode {episode}")
        return [(0, 0, 2**62)]
    log = read_kwy(kwy)
    windows = list(zip(log.numbers, log.starts, log.ends))
    if episode is None:
        return windows or [(0, 0, 2**62)]
    chosen = [w for w in windows if w[0] == episode]
    if not chosen:
        raise NoGameLog(f"watch: {run}/keepaway.kwy has episodes "
                        f"{windows[0][0] if windows else 0}..{windows[-1][0] if windows else 0}, "
                        f"not {episode}")
    return chosen


class FrameDrawer:
    """Draws one show into a palette image (y grows downwards, as on rcssmonitor)."""

    def __init__(self, region: tuple[float, float], pixels: int = PIXELS) -> None:
        from PIL import ImageFont
        self.half_x = region[0] / 2 + MARGIN_M
        self.half_y = region[1] / 2 + MARGIN_M
        self.scale = pixels / (2 * max(self.half_x, self.half_y))
        self.size = (round(2 * self.half_x * self.scale), round(2 * self.half_y * self.scale) + HEADER)
        self.region = region
        self.font = ImageFont.load_default(size=14)
        self.small = ImageFont.load_default(size=11)
        self.palette = [c for rgb in PALETTE.values() for c in rgb]

    def px(self, x: float, y: float) -> tuple[float, float]:
        return ((x + self.half_x) * self.scale, (y + self.half_y) * self.scale + HEADER)

    def draw(self, show: Show, episode: int, keepers: str, takers: str):
        from PIL import Image, ImageDraw
        img = Image.new("P", self.size, INDEX["grass"])
        img.putpalette(self.palette)
        d = ImageDraw.Draw(img)
        hx, hy = self.region[0] / 2, self.region[1] / 2
        d.rectangle([self.px(-hx, -hy), self.px(hx, hy)], outline=INDEX["line"], width=2)
        players = [p for p in show.players if p.state & 0x1 and abs(p.x) <= self.half_x
                   and abs(p.y) <= self.half_y]
        r_cone = CONE_M * self.scale
        for p in players:
            facing = p.body + p.neck
            cx, cy = self.px(p.x, p.y)
            half = p.view_width / 2
            d.pieslice([cx - r_cone, cy - r_cone, cx + r_cone, cy + r_cone], facing - half,
                       facing + half, fill=INDEX["keeper_cone" if p.side == "l" else "taker_cone"])
        r = 0.8 * self.scale
        for p in players:
            cx, cy = self.px(p.x, p.y)
            team = "keeper" if p.side == "l" else "taker"
            a = math.radians(p.body)  # the body's direction: a tick outside the disc
            d.line([cx + r * math.cos(a), cy + r * math.sin(a), cx + 1.7 * r * math.cos(a),
                    cy + 1.7 * r * math.sin(a)], fill=INDEX["line"], width=3)
            d.ellipse([cx - r, cy - r, cx + r, cy + r], fill=INDEX[team], outline=INDEX["line"])
            d.text((cx, cy), str(p.unum), fill=INDEX["text"], font=self.font, anchor="mm")
        bx, by = self.px(show.ball[0], show.ball[1])
        rb = max(3.0, 0.35 * self.scale)
        d.ellipse([bx - rb, by - rb, bx + rb, by + rb], fill=INDEX["ball"], outline=INDEX["ball_edge"])
        d.rectangle([0, 0, self.size[0], HEADER - 1], fill=INDEX["bar"])
        ep = f"episode {episode}  " if episode else ""
        d.text((6, HEADER / 2), f"{ep}cycle {show.time}", fill=INDEX["text"], font=self.font, anchor="lm")
        d.text((self.size[0] - 6, HEADER / 2), takers, fill=INDEX["taker_text"], font=self.font,
               anchor="rm")
        left = self.size[0] - 12 - d.textlength(takers, font=self.font)
        d.text((left, HEADER / 2), keepers, fill=INDEX["keeper_text"], font=self.font, anchor="rm")
        return img


def render(run: Path, out: Path | None = None, episode: int | None = None,
           max_frames: int = MAX_FRAMES, every: int = 1, fps: float = 10.0) -> tuple[Path, int, list[int]]:
    """Write the GIF; returns (its path, frames, episodes drawn)."""
    log_path = find_game_log(run)
    run_dir = log_path.parent
    windows = episode_windows(run_dir, episode)
    region, shows = read_log(log_path, windows[0][1], windows[-1][2])
    drawer = FrameDrawer(region)
    keepers = sum(1 for p in shows[0].players if p.side == "l" and p.state & 1) if shows else 0
    takers = sum(1 for p in shows[0].players if p.side == "r" and p.state & 1) if shows else 0
    frames, drawn = [], []
    i = 0
    for number, start, end in windows:
        while i < len(shows) and shows[i].time < start:
            i += 1
        while i < len(shows) and shows[i].time <= end and len(frames) < max_frames:
            if (shows[i].time - start) % every == 0:
                frames.append(drawer.draw(shows[i], number, f"{keepers} keepers", f"{takers} takers"))
            i += 1
        if frames and (not drawn or drawn[-1] != number):
            drawn.append(number)
        if len(frames) >= max_frames:
            break
    if not frames:
        raise NoGameLog(f"watch: {log_path} holds no shows for the cycles asked")
    if out is None:
        out = run_dir / (f"episode-{episode}.gif" if episode is not None else "game.gif")
    frames[0].save(out, save_all=True, append_images=frames[1:], duration=round(1000 * every / fps),
                   loop=0, optimize=False, disposal=1)
    return out, len(frames), drawn


def main(argv: list[str]) -> int:
    p = argparse.ArgumentParser(
        prog="python -m launch watch",
        description="Turn a run's game log (game.rcg, written with --game-log) into an animated "
                    "GIF: the region, keepers and takers with their numbers and view cones, the "
                    "ball, the episode and the cycle.")
    p.add_argument("run", type=Path, help="run directory (or an .rcg file)")
    p.add_argument("--episode", type=int, help="only this episode (numbers as in keepaway.kwy)")
    p.add_argument("--out", type=Path, help="the GIF (default RUN/game.gif or RUN/episode-N.gif)")
    p.add_argument("--max-frames", type=int, default=MAX_FRAMES,
                   help=f"stop after this many frames (default {MAX_FRAMES}: 2.5 minutes)")
    p.add_argument("--every", type=int, default=1, metavar="K", help="one frame every K cycles")
    p.add_argument("--fps", type=float, default=10.0,
                   help="frames per second of simulated time shown (10 = real time)")
    a = p.parse_args(argv)
    try:
        import PIL  # noqa: F401
    except ImportError:
        print("watch: Pillow is not installed (pip install -e '.[plot]')", file=sys.stderr)
        return 2
    try:
        out, n, drawn = render(a.run, a.out, a.episode, a.max_frames, max(1, a.every), a.fps)
    except NoGameLog as e:
        print(e, file=sys.stderr)
        return 2
    span = f"episode {drawn[0]}" if len(drawn) == 1 else f"episodes {drawn[0]}..{drawn[-1]}"
    print(f"watch: {out}: {n} frames, {span}"
          + (" (--max-frames reached; --episode N picks a later one)" if n >= a.max_frames else ""))
    return 0
