"""``python -m launch watch``: a real rcssserver 19 game log (the 3v2 capture and its .kwy) into
an animated GIF, one frame per cycle of the chosen episodes; a run without a game log is told so."""

from __future__ import annotations

import shutil
import subprocess
import sys

from PIL import Image

from launch.kwy import read_kwy
from launch.watch import PALETTE
from tests.shared import CONFORMANCE


def _watch(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "launch", "watch", *args], capture_output=True,
                          text=True, timeout=120)


def _capture_run(tmp_path):
    run = tmp_path / "run"
    run.mkdir()
    shutil.copy(CONFORMANCE / "keepaway_3v2_hand.rcg", run / "game.rcg")
    shutil.copy(CONFORMANCE / "keepaway_3v2_hand.kwy", run / "keepaway.kwy")
    return run


def test_one_episode_is_one_frame_per_cycle(tmp_path):
    run = _capture_run(tmp_path)
    kwy = read_kwy(run / "keepaway.kwy")
    n, start, end = kwy.numbers[2], kwy.starts[2], kwy.ends[2]
    p = _watch(str(run), "--episode", str(n))
    assert p.returncode == 0, p.stderr
    gif = run / f"episode-{n}.gif"
    assert f"{gif}: {end - start + 1} frames, episode {n}" in p.stdout
    with Image.open(gif) as im:
        assert im.n_frames == end - start + 1
        im.seek(im.n_frames // 2)
        colours = {c for _, c in im.convert("RGB").getcolors(1 << 16)}
    for part in ("keeper", "taker", "keeper_cone", "taker_cone", "ball", "line"):
        assert PALETTE[part] in colours, f"no {part} drawn"


def test_all_episodes_and_the_frame_limit(tmp_path):
    run = _capture_run(tmp_path)
    p = _watch(str(run), "--max-frames", "120", "--every", "2")
    assert p.returncode == 0, p.stderr
    assert "120 frames, episodes 1.." in p.stdout and "--max-frames reached" in p.stdout
    with Image.open(run / "game.gif") as im:
        assert im.n_frames == 120 and im.info["duration"] == 200


def test_a_run_without_a_game_log(tmp_path):
    (tmp_path / "keepaway.kwy").write_text("")
    p = _watch(str(tmp_path))
    assert p.returncode == 2
    assert "has no game log (game.rcg)" in p.stderr and "--game-log" in p.stderr
