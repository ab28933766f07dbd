"""Two 3v2 trials at once on Ray against the same two run one after the other.

    .venv/bin/python bench/bench_experiment.py [--sim-hours 0.2] [--rounds 1]

Both arms run the same two trials of ``python -m launch experiment fig12`` (learning, the same
seeds, --sim-hours H each): one after the other as plain launcher subprocesses, then as two Ray
tasks of one CPU each on a local Ray started beforehand (its start-up is not timed).  The figure
is the total simulated cycles per wall-clock second of each arm and their ratio; the arms
alternate over ``--rounds`` and the median ratio is printed.  Target: at least 0.9 (running
trials side by side on Ray costs nothing that matters).
"""

from __future__ import annotations

import argparse
import statistics
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from launch import experiment, trials as tr  # noqa: E402
from launch.catalog import EXPERIMENTS  # noqa: E402


def _trials(out: Path, hours: float) -> list[tr.Trial]:
    a = experiment.parser().parse_args(["fig12", "--only", "learned", "--trials", "2",
                                        "--sim-hours", f"{hours:g}"])
    return experiment.trials_of(EXPERIMENTS["fig12"], a, out), a


def _cycles(ts: list[tr.Trial]) -> int:
    return sum(tr.progress_of(t)[1] for t in ts)


def sequential(out: Path, hours: float) -> float:
    ts, _ = _trials(out, hours)
    for t in ts:
        tr.clear(t.run_dir)
    t0 = time.monotonic()
    for t in ts:
        if tr.run_trial(t)["status"] != 0:
            raise SystemExit(f"bench_experiment: {t.name} failed:\n{tr.tail(t.run_dir / 'launch.log')}")
    return _cycles(ts) / (time.monotonic() - t0)


def on_ray(ray, out: Path, hours: float) -> float:
    ts, a = _trials(out, hours)
    for t in ts:
        tr.clear(t.run_dir)
    a.progress_every = 1e9
    sched = experiment.Scheduler(ray, EXPERIMENTS["fig12"], ts, out, a)
    t0 = time.monotonic()
    sched.run()
    if sched.failed:
        raise SystemExit(f"bench_experiment: failed: {sched.failed}")
    return _cycles(ts) / (time.monotonic() - t0)


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--sim-hours", type=float, default=0.2, help="per trial (default 0.2)")
    p.add_argument("--rounds", type=int, default=1)
    a = p.parse_args()
    import ray
    ray.init(num_cpus=2, include_dashboard=False, object_store_memory=80 * 1024 * 1024,
             log_to_driver=False, logging_level="warning")
    ratios = []
    try:
        with tempfile.TemporaryDirectory(prefix="bench-experiment-") as d:
            for r in range(a.rounds):
                arms = [("sequential", lambda: sequential(Path(d) / "seq", a.sim_hours)),
                        ("ray", lambda: on_ray(ray, Path(d) / "ray", a.sim_hours))]
                if r % 2:
                    arms.reverse()
                rate = {name: run() for name, run in arms}
                ratios.append(rate["ray"] / rate["sequential"])
                print(f"bench_experiment: round {r + 1}: one after the other "
                      f"{rate['sequential']:.0f} cycles/s, two at once on Ray {rate['ray']:.0f} "
                      f"cycles/s, ratio {ratios[-1]:.2f}", flush=True)
    finally:
        ray.shutdown()
    print(f"bench_experiment: two 3v2 trials at once on Ray / one after the other: "
          f"{statistics.median(ratios):.2f}x total cycles/s (median of {len(ratios)}; "
          f"target >= 0.9)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
