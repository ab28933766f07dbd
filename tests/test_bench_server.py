"""bench/bench_server.py (issue 3's benchmark, in ``make bench``) runs end to end: a short run
of every part (recording, interleaved slices, Python work alone) prints sane figures."""

from __future__ import annotations

import os
import re
import signal
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent


@pytest.mark.timeout(150)
def test_bench_server_short_run():
    p = subprocess.Popen([sys.executable, "bench/bench_server.py", "--slices", "2",
                          "--seconds", "0.3"], cwd=ROOT, start_new_session=True,
                         stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    try:
        out, _ = p.communicate(timeout=120)
    except subprocess.TimeoutExpired:
        p.terminate()  # the bench stops its server and floors on SIGTERM
        out, _ = p.communicate(timeout=15)
    finally:
        try:
            os.killpg(p.pid, signal.SIGKILL)
        except ProcessLookupError:
            pass
    assert p.returncode == 0, out[-3000:]
    rates = {k: float(v) for k, v in re.findall(r"^  (server|transport floor|busy floor): +"
                                                  r"([\d.]+) cycles/s", out, re.M)}
    assert set(rates) == {"server", "transport floor", "busy floor"}, out
    assert all(r > 50.0 for r in rates.values()), out  # every target actually played
    ratio = float(re.search(r"^  ratio: +([\d.]+) %", out, re.M).group(1))
    assert 0.0 < ratio < 200.0, out
    rss = float(re.search(r"server peak RSS: +([\d.]+) MB", out).group(1))
    assert 5.0 < rss < 80.0, out
    assert re.search(r"server Python work alone: \d+ us", out), out
