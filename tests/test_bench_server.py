"""bench/bench_server.py (the server benchmark, in ``make bench``) runs end to end: a short run
of every part (recording, interleaved slices, Python work alone) prints sane figures."""

from __future__ import annotations

import re
import sys

import pytest

from tests.conftest import run_in_group


@pytest.mark.timeout(150)
def test_bench_server_short_run():
    # on a timeout the bench gets SIGTERM, on which it stops its server and floors
    code, out = run_in_group([sys.executable, "bench/bench_server.py", "--slices", "2",
                              "--seconds", "0.3"], timeout=120)
    assert code == 0, out[-3000:]
    rates = {k: float(v) for k, v in re.findall(r"^  (server|transport floor): +"
                                                  r"([\d.]+) cycles/s", out, re.M)}
    assert set(rates) == {"server", "transport floor"}, out
    assert all(r > 50.0 for r in rates.values()), out  # every target actually played
    ratio = float(re.search(r"^  ratio: +([\d.]+) %", out, re.M).group(1))
    assert 0.0 < ratio < 200.0, out
    rss = float(re.search(r"server peak RSS: +([\d.]+) MB", out).group(1))
    assert 5.0 < rss < 80.0, out
    assert re.search(r"server Python work alone: \d+ us", out), out
