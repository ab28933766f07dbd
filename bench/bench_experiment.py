"""Two 3v2 trials at once on Ray against the same two run one after the other.

    .venv/bin/python bench/bench_experiment.py [--seconds 20] [--rounds 1]

The trials are the two learning trials of ``python -m launch experiment fig12 --trials 2`` (the
same seeds in both arms).  One after the other: each as a plain ``python -m launch`` subprocess,
alone.  At once: both as the experiment's Ray tasks (one CPU each, port leases, the launcher as a
subprocess) on a local Ray started beforehand.  In each arm the rate is the simulated cycles
logged per wall-clock second over ``--seconds`` once every trial of the arm has finished its
first episode (start-up, the same in both arms, is left out); one after the other the total rate
is the mean of the two trials' rates (the rate of running them back to back), at once it is the
sum.  A third arm runs both at once as plain subprocesses, to tell Ray's own cost from that of
sharing the cores.  The arms alternate over ``--rounds``; the median ratio is printed.  Target:
at least 0.9.
"""

from __future__ import annotations

import argparse
import contextlib
import os
import signal
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from launch import experiment, trials as tr  # noqa: E402
from launch.catalog import EXPERIMENTS  # noqa: E402
from launch.ports import PortLease  # noqa: E402

START_TIMEOUT = 300.0


def _trials(out: Path) -> list[tr.Trial]:
    a = experiment.parser().parse_args(["fig12", "--only", "learned", "--trials", "2"])
    return experiment.trials_of(EXPERIMENTS["fig12"], a, out)


def _rate(ts: list[tr.Trial], seconds: float, alive) -> float:
    """Cycles per second summed over ``ts`` during ``seconds`` after each logged an episode."""
    deadline = time.monotonic() + START_TIMEOUT
    while any(tr.progress_of(t)[0] < 1 for t in ts):
        if time.monotonic() > deadline or not alive():
            raise SystemExit("bench_experiment: a trial did not start:\n" +
                             "\n".join(tr.tail(t.run_dir / "launch.log") for t in ts))
        time.sleep(0.2)
    c0, t0 = sum(tr.progress_of(t)[1] for t in ts), time.monotonic()
    time.sleep(seconds)
    return (sum(tr.progress_of(t)[1] for t in ts) - c0) / (time.monotonic() - t0)


def _plain(out: Path, seconds: float, together: bool) -> float:
    """The trials as plain launcher subprocesses: one after the other (the mean of their rates,
    the rate of running them back to back) or both at once (the sum)."""
    ts = _trials(out)
    groups = [ts] if together else [[t] for t in ts]
    rates = []
    for group in groups:
        with contextlib.ExitStack() as stack:
            procs = []
            for t in group:
                tr.clear(t.run_dir)
                t.run_dir.mkdir(parents=True)
                lease = stack.enter_context(PortLease())
                log = stack.enter_context(open(t.run_dir / "launch.log", "ab"))
                procs.append(subprocess.Popen(t.command(lease.port), stdout=log,
                                              stderr=subprocess.STDOUT, cwd=tr.PROJECT_ROOT,
                                              start_new_session=True))
            try:
                rates.append(_rate(group, seconds, lambda: all(p.poll() is None for p in procs)))
            finally:
                for p in procs:
                    os.killpg(p.pid, signal.SIGTERM)
                for p in procs:
                    p.wait(timeout=tr.STOP_GRACE + 5)
    return rates[0] if together else statistics.mean(rates)


def at_once_on_ray(ray, out: Path, seconds: float) -> float:
    ts = _trials(out)
    task = ray.remote(tr.run_trial)
    for t in ts:
        tr.clear(t.run_dir)
    refs = [task.options(num_cpus=t.processes * experiment.CPUS_PER_PROCESS,
                         max_retries=0).remote(t) for t in ts]
    try:
        return _rate(ts, seconds, lambda: not ray.wait(refs, num_returns=1, timeout=0)[0])
    finally:
        for r in refs:
            ray.cancel(r)
        ray.wait(refs, num_returns=len(refs), timeout=tr.STOP_GRACE + 5)


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--seconds", type=float, default=20.0, help="measured window (default 20)")
    p.add_argument("--rounds", type=int, default=1)
    a = p.parse_args()
    ray, _ = experiment.start_ray(argparse.Namespace(address=None, num_cpus=None))
    ratios = []
    try:
        with tempfile.TemporaryDirectory(prefix="bench-experiment-") as d:
            for r in range(a.rounds):
                arms = [("seq", lambda: _plain(Path(d) / "seq", a.seconds, False)),
                        ("ray", lambda: at_once_on_ray(ray, Path(d) / "ray", a.seconds)),
                        ("both", lambda: _plain(Path(d) / "both", a.seconds, True))]
                if r % 2:
                    arms.reverse()
                rate = {name: run() for name, run in arms}
                ratios.append(rate["ray"] / rate["seq"])
                print(f"bench_experiment: round {r + 1}: one after the other {rate['seq']:.0f} "
                      f"cycles/s, two at once on Ray {rate['ray']:.0f}, two at once without Ray "
                      f"{rate['both']:.0f}; Ray / one after the other {ratios[-1]:.2f}, Ray / "
                      f"at once without it {rate['ray'] / rate['both']:.2f} "
                      f"(load {os.getloadavg()[0]:.1f})", flush=True)
    finally:
        ray.shutdown()
    print(f"bench_experiment: two 3v2 trials at once on Ray / one after the other: "
          f"{statistics.median(ratios):.2f}x total cycles/s (median of {len(ratios)} rounds; "
          f"target >= 0.9)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
