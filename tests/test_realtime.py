"""Real-time mode keeps rcssserver's cadence, measured on the wire: a sense_body every 100 ms
(simulator_step) and a see every 150 ms in the normal view, 75 ms in the narrow one (v15 player;
rcssserver's send_step 150 ms scaled by the view width).  Means over a few seconds, within 3 %,
so a loaded machine's jitter does not matter and a wrong period does."""

from __future__ import annotations

import time

import pytest


def _intervals(client, seconds: float) -> tuple[float, float]:
    """Mean interval (s) between sense_bodys and between sees over ``seconds`` of wall time."""
    arrivals: dict[str, list[float]] = {"(sense_body": [], "(see ": []}
    end = time.monotonic() + seconds
    while time.monotonic() < end:
        msg, _port = client.recv()
        for prefix, times in arrivals.items():
            if msg.startswith(prefix):
                times.append(time.monotonic())
    means = []
    for prefix, t in arrivals.items():
        assert len(t) >= 5, f"only {len(t)} {prefix} in {seconds} s"
        means.append((t[-1] - t[0]) / (len(t) - 1))
    return means[0], means[1]


@pytest.mark.timeout(60)
def test_real_time_cycle_and_see_intervals(start_server, client_factory):
    server = start_server("server::synch_mode=false")
    c = client_factory(server.port)
    c.send_init("(init Keepers (version 15))")
    c.until("(init ")
    c.until("(sense_body")  # in step: from here on the arrivals are the server's timer
    body, see = _intervals(c, 3.0)
    assert body == pytest.approx(0.100, rel=0.03)
    assert see == pytest.approx(0.150, rel=0.03)
    c.send("(change_view narrow high)")
    c.until("(sense_body")
    body, see = _intervals(c, 2.0)
    assert body == pytest.approx(0.100, rel=0.03)
    assert see == pytest.approx(0.075, rel=0.03)
