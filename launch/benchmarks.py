"""Where the benchmark policies' figures live, so that plots of any run can find them.

``python -m launch bench-policies`` runs Random, Always Hold and Hand-coded keepers for one
configuration and writes ``<runs>/benchmarks/<key>.json`` (key = team sizes, region, takers,
timing mode); each policy's own run directory is kept under ``<runs>/benchmarks/<key>/``.
"""

from __future__ import annotations

import json
import math
import tomllib
from pathlib import Path

BENCH_POLICIES = ("random", "hold", "handcoded", "handcoded-untuned")
LABELS = {"random": "Random", "hold": "Always Hold", "handcoded": "Hand-coded",
          "handcoded-untuned": "Hand-coded (untuned)"}


def bench_key(keepers: int, takers: int, field: float, taker_policy: str, synch: bool) -> str:
    return f"{keepers}v{takers}-{field:g}m-{taker_policy}-{'synch' if synch else 'realtime'}"


def key_of_run(run_dir: Path) -> str | None:
    """The benchmark key matching a run directory's config.toml, if it has one."""
    try:
        run = tomllib.loads((run_dir / "config.toml").read_text())["run"]
        return bench_key(run["keepers"], run["takers"], run["field"], run["taker_policy"],
                         run["synch"])
    except (OSError, KeyError, tomllib.TOMLDecodeError):
        return None


def bench_file(runs_root: Path, key: str) -> Path:
    return runs_root / "benchmarks" / f"{key}.json"


def load(runs_root: Path, key: str) -> dict[str, dict]:
    """{policy: {"mean_s", "ci95_s", "episodes", "run_dir"}}; empty if never measured."""
    try:
        return json.loads(bench_file(runs_root, key).read_text())
    except (OSError, ValueError):
        return {}


def store(runs_root: Path, key: str, policy: str, figures: dict) -> Path:
    path = bench_file(runs_root, key)
    path.parent.mkdir(parents=True, exist_ok=True)
    data = load(runs_root, key)
    data[policy] = figures
    tmp = path.with_suffix(".tmp")
    tmp.write_text(json.dumps(data, indent=1, sort_keys=True))
    tmp.replace(path)
    return path


def summarize(durations) -> dict:
    """Mean episode length in seconds with a normal-approximation 95% interval."""
    n = len(durations)
    if n == 0:
        return {"episodes": 0, "mean_s": float("nan"), "ci95_s": float("nan")}
    xs = [d * 0.1 for d in durations]
    mean = sum(xs) / n
    var = sum((x - mean) ** 2 for x in xs) / (n - 1) if n > 1 else 0.0
    return {"episodes": n, "mean_s": round(mean, 4), "ci95_s": round(1.96 * math.sqrt(var / n), 4)}
