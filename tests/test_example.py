"""examples/gym_keeper_sarsa.py, shortened: a keeper trained through the Gymnasium API alone
keeps the ball longer than Always Hold on the same evaluation seeds. Every seed is fixed (the
games' and the learner's), so the run is a replay and its outcome does not depend on the
machine's load."""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent


@pytest.mark.timeout(300)
def test_the_trained_keeper_beats_always_hold():
    p = subprocess.run([sys.executable, str(ROOT / "examples" / "gym_keeper_sarsa.py"),
                        "--episodes", "20", "--eval-seeds", "1", "--eval-episodes", "10"],
                       cwd=ROOT, capture_output=True, text=True, timeout=280,
                       start_new_session=True)
    assert p.returncode == 0, p.stderr[-2000:]
    learned = float(re.search(r"learned \(greedy\): ([\d.]+) s", p.stdout).group(1))
    hold = float(re.search(r"Always Hold: +([\d.]+) s", p.stdout).group(1))
    assert hold > 0 and learned > hold, p.stdout
