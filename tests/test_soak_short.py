"""The short form of the soak that CI runs: about 2.5 minutes of 3v2 learning in
synchronous mode with every fault injected once and hostile datagrams on every port."""

from __future__ import annotations

import json
import sys

import pytest

from tests.conftest import run_in_group


@pytest.mark.timeout(300)
def test_short_soak(tmp_path):
    run = tmp_path / "soak"
    cmd = [sys.executable, "-m", "tests.soak", "--duration", "150", "--run-dir", str(run),
           "--hostile-rate", "60", "--hostile-total", "20000", "--hostile-min", "5000",
           "--save-every", "10", "--start-timeout", "60",
           # faults are dense in 150 s and the machine is shared: a looser decay bound
           "--min-speed-ratio", "0.5"]
    code, out = run_in_group(cmd, timeout=265)
    summary = json.loads((run / "soak-summary.json").read_text())
    assert summary["passed"], summary["problems"]
    assert code == 0, out[-3000:]
    injected = {f["fault"] for f in summary["faults"] if f.get("injected")}
    assert {"kill -9 keeper", "kill -9 taker", "kill -9 coach", "SIGSTOP 3 s"} <= injected
    # the killed keeper came back with its own number (as did every restarted player)
    assert len(summary["uniform_numbers"]["keeper-2"]) >= 2
    assert all(len(set(v)) == 1 for v in summary["uniform_numbers"].values())
    assert summary["hostile"]["sent"] >= 5000
    assert summary["kwy"] == {"contiguous": True, "durations_consistent": True, "chained": True}
