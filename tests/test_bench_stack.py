"""bench/bench_stack.py (the stack benchmark, in ``make bench``) runs end to end: a short run
measures the floor and the learning 3v2 stack and prints the figures of every process."""

from __future__ import annotations

import re
import sys

import pytest

from tests.conftest import run_in_group

PROCESSES = ("server", "keeper-1", "keeper-2", "keeper-3", "taker-1", "taker-2", "coach")


@pytest.mark.timeout(150)
def test_bench_stack_short_run():
    # on a timeout the bench gets SIGTERM, on which it stops the stack it started
    code, out = run_in_group([sys.executable, "bench/bench_stack.py", "--seconds", "3",
                              "--warmup", "1", "--floor-seconds", "1",
                              "--launch-arg=--rules=rcssserver19"], timeout=120)
    assert code == 0, out[-3000:]
    floor = float(re.search(r"transport floor .*: +(\d+) cycles/s", out).group(1))
    m = re.search(r"full run-3v2 stack, learning on: +(\d+) cycles/s .* over (\d+) episodes", out)
    assert m, out
    stack, episodes = float(m.group(1)), int(m.group(2))
    assert floor > 500.0 and stack > 50.0 and episodes >= 1, out
    ratio = float(re.search(r"ratio to the floor: +([\d.]+)%", out).group(1))
    assert abs(ratio - 100.0 * stack / floor) < 1.0, out
    line = next(ln for ln in out.splitlines() if ln.startswith("  CPU per cycle: server"))
    cpu = {k: int(v) for k, v in re.findall(r"([a-z]+(?:-\d)?) (\d+) us", line)}
    assert set(PROCESSES) <= set(cpu), out
    assert all(cpu[p] > 0 for p in PROCESSES), out
