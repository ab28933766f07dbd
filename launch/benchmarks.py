"""Where the benchmark policies' figures live, so that plots of any run can find them.

``python -m launch bench-policies`` runs Random, Always Hold and Hand-coded keepers for one
configuration and writes ``<runs>/benchmarks/<key>.json`` (key = team sizes, region, takers,
timing mode); each policy's own run directories are kept under ``<runs>/benchmarks/<key>/``.

A figure comes from several seeds: each run keeps, for its whole length, the see phases its seed
drew at the kick-off (which cycles bring each player's sees before or after the think), and
these move a policy's mean by more than a second, so one run's interval (episode to episode)
says how well that run is measured, not the policy (docs/determinism.md).  The interval is the
spread of the seeds' means.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

from coach.rules import DEFAULT_PROFILE

BENCH_POLICIES = ("random", "hold", "handcoded", "handcoded-untuned")
LABELS = {"random": "Random", "hold": "Always Hold", "handcoded": "Hand-coded",
          "handcoded-untuned": "Hand-coded (untuned)"}


def bench_key(keepers: int, takers: int, field: float, taker_policy: str, synch: bool,
              rules: str = DEFAULT_PROFILE, say: str = "off") -> str:
    """The configuration's name; rules other than rcssserver 19's add ``-<rules>`` (``2005``,
    ``2005-referee+noise``), players that say and hear add ``-say``."""
    tail = "" if rules == DEFAULT_PROFILE else "-" + rules.replace(":", "-").replace(",", "+")
    tail += "-say" if say == "on" else ""
    return f"{keepers}v{takers}-{field:g}m-{taker_policy}-{'synch' if synch else 'realtime'}{tail}"


def key_of_run(run_dir: Path) -> str | None:
    """The benchmark key matching a run directory's config.toml, if it has one."""
    from launch.options import read_run_config

    run = read_run_config(run_dir)
    if run is None:
        return None
    try:
        return bench_key(run["keepers"], run["takers"], run["field"], run["taker_policy"],
                         run["synch"], run.get("rules", DEFAULT_PROFILE), run.get("say", "off"))
    except KeyError:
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


_T95 = {1: 12.706, 2: 4.303, 3: 3.182, 4: 2.776, 5: 2.571, 6: 2.447, 7: 2.365, 8: 2.306,
        9: 2.262, 10: 2.228, 11: 2.201, 12: 2.179, 13: 2.160, 14: 2.145, 15: 2.131, 20: 2.086,
        30: 2.042}
"""Student's t, two-sided 95 %, by degrees of freedom."""


def t95(df: int) -> float:
    """The two-sided 95 % t quantile for ``df`` degrees of freedom (1.96 beyond 30)."""
    if df in _T95:
        return _T95[df]
    below = [k for k in _T95 if k < df]
    return _T95[max(below)] if df <= 30 else 1.96


def summarize_seeds(runs: list) -> dict:
    """One figure from the episode durations of runs with different seeds: the mean of the
    runs' means, with a 95 % t interval from their spread (one run: its own interval)."""
    per = [summarize(d) for d in runs if len(d)]
    if len(per) < 2:
        out = per[0] if per else summarize([])
        out["seeds"] = len(per)
        return out
    means = [r["mean_s"] for r in per]
    mean, half = mean_t95(means)
    return {"episodes": sum(r["episodes"] for r in per), "mean_s": round(mean, 4),
            "ci95_s": round(half, 4), "seeds": len(means), "seed_means_s": means}


def mean_t95(xs: list[float]) -> tuple[float, float]:
    """Mean of ``xs`` and the half-width of its 95 % Student's t interval (NaN, NaN for no
    values; NaN width for one)."""
    k = len(xs)
    if k == 0:
        return math.nan, math.nan
    mean = sum(xs) / k
    if k == 1:
        return mean, math.nan
    sd = math.sqrt(sum((x - mean) ** 2 for x in xs) / (k - 1))
    return mean, t95(k - 1) * sd / math.sqrt(k)


def summarize(durations) -> dict:
    """Mean episode length in seconds with a normal-approximation 95% interval."""
    n = len(durations)
    if n == 0:
        return {"episodes": 0, "mean_s": float("nan"), "ci95_s": float("nan")}
    xs = [d * 0.1 for d in durations]
    mean = sum(xs) / n
    var = sum((x - mean) ** 2 for x in xs) / (n - 1) if n > 1 else 0.0
    return {"episodes": n, "mean_s": round(mean, 4), "ci95_s": round(1.96 * math.sqrt(var / n), 4)}
