"""``python -m launch evaluate RUN [RUN ...]``: learned weights against the benchmark policies.

Each run's final weights are played frozen and greedily (``--no-learn``), and the benchmark
policies are played too, all on the same seeds.  A seed fixes the see phases that move a
policy's mean by more than a second (docs/determinism.md), so one policy's figure has a wide
interval, but two policies on the same seed face the same phases: the difference of their
means, seed by seed, varies much less.  A learner "beats" a benchmark when the 95 % interval of
those paired differences lies above zero.

Every (policy, seed) is a run directory of its own under ``--out``; one that already holds its
episodes is read, not played again, so an interrupted evaluation goes on where it stopped.
Results: ``evaluation.json``, ``evaluation.md`` (a table) and ``evaluation.png`` (with the
``plot`` extra) in ``--out``.
"""

from __future__ import annotations

import argparse
import json
import math
import statistics
import sys
from pathlib import Path
from typing import Any, Callable

from coach.rules import DEFAULT_PROFILE
from launch import benchmarks
from launch.kwy import read_kwy
from launch.options import read_run_config
from protocol.params import THINK_TIMEOUT, valid_think_timeout

TASK_KEYS = ("keepers", "takers", "field", "taker_policy", "synch", "referee", "server_arg",
             "rules", "taker_arg", "say")
"""What must be the same in every evaluated run: the task itself (the server settings too)."""
_TASK_DEFAULTS: dict[str, Any] = {"referee": "coach", "server_arg": [], "rules": DEFAULT_PROFILE,
                                  "taker_arg": [], "say": "off"}
"""Values of keys that config.toml files older than these keys do not hold."""


def paired(a: dict[int, float], b: dict[int, float]) -> dict[str, Any]:
    """Mean of ``a[s] - b[s]`` over the seeds both have, with a 95 % t interval from the spread
    of the differences, and the verdict: 'above', 'below' or 'level' (interval holds 0)."""
    diffs = [a[s] - b[s] for s in sorted(set(a) & set(b))]
    mean, half = benchmarks.mean_t95(diffs)
    verdict = "level"
    if len(diffs) > 1:
        verdict = "above" if mean - half > 0 else "below" if mean + half < 0 else "level"
    return {"seeds": len(diffs), "diff_s": round(mean, 4), "ci95_s": round(half, 4),
            "verdict": verdict}


def run_config(run: Path) -> dict[str, Any]:
    """The [run] table of a learning run, checked to have weights to evaluate."""
    cfg = read_run_config(run)
    if cfg is None:
        raise SystemExit(f"evaluate: {run}: no readable config.toml")
    if cfg.get("keeper_policy") != "learned":
        raise SystemExit(f"evaluate: {run} is not a learning run (keeper policy "
                         f"{cfg.get('keeper_policy')!r})")
    if not sorted((run / "weights").glob("keeper-*.w")):
        raise SystemExit(f"evaluate: {run}/weights holds no keeper-<i>.w files")
    return cfg


def task(cfg: dict[str, Any]) -> dict[str, Any]:
    return {k: cfg.get(k, _TASK_DEFAULTS.get(k)) for k in TASK_KEYS}


def labels(runs: list[Path]) -> list[str]:
    """How the table names each run: its directory name, or its whole path when that name is
    shared with another run or with a benchmark policy."""
    names = [r.name for r in runs]
    out = [r.name if names.count(r.name) == 1 and r.name not in benchmarks.BENCH_POLICIES
           else str(r.resolve()) for r in runs]
    if len(set(out)) < len(out):
        raise SystemExit("evaluate: a run directory is given twice")
    return out


def _argv(cfg: dict[str, Any], keeper_arg: list[str], a: argparse.Namespace, seed: int,
          run_dir: Path, policy: str, weights: Path | None) -> list[str]:
    """The ``python -m launch`` options of one evaluation run: the task of ``cfg`` and the
    keeper options ``keeper_arg``."""
    t = task(cfg)
    argv = ["--keepers", str(t["keepers"]), "--takers", str(t["takers"]),
            "--field", f"{t['field']:g}", "--taker-policy", t["taker_policy"],
            "--referee", t["referee"], "--rules", t["rules"], "--say", t["say"],
            "--keeper-policy", policy,
            "--no-learn",
            "--episodes", str(a.episodes), "--seed", str(seed), "--port", str(a.port),
            "--think-timeout", f"{a.think_timeout:g}", "--run-dir", str(run_dir), "--quiet"]
    if not t["synch"]:
        argv.append("--realtime")
    for s in t["server_arg"]:
        argv += ["--server-arg", s]
    argv += [f"--taker-arg={k}" for k in t["taker_arg"]]
    if weights is not None:
        argv += ["--load-weights", str(weights), "--learner", cfg.get("learner", "sarsa")]
    return argv + [f"--keeper-arg={k}" for k in keeper_arg]


def _measure(run_dir: Path, episodes: int, want: dict[str, Any],
             play: Callable[[], None]) -> tuple[float | None, int, int]:
    """(mean length in s, episodes, missed cycles among them) of the first ``episodes``
    episodes in ``run_dir``.  They are played first (``play()``) unless the directory already
    holds them from a run configured as ``want``.  Only the first ``episodes`` count, so that
    the figure depends on the seed and nothing else."""
    from launch.run import missed_cycles

    log = run_dir / "keepaway.kwy"
    got = read_kwy(log) if log.exists() else None
    rec = read_run_config(run_dir)
    same = rec is not None and all(rec.get(k, _TASK_DEFAULTS.get(k)) == v
                                   for k, v in want.items())
    if got is None or got.episodes < episodes or not same:
        log.unlink(missing_ok=True)  # an interrupted or other measurement: play it again
        play()
        got = read_kwy(log) if log.exists() else None
    if got is None or not got.episodes:
        return None, 0, 0
    n = min(episodes, got.episodes)
    missed, _first = missed_cycles(run_dir / "server.log", until=got.ends[n - 1])
    return got.mean_seconds(first=n), n, missed


def _play(argv: list[str], what: str, run_dir: Path) -> None:
    """One evaluation run through the launcher; a failed one stops the evaluation."""
    from launch.__main__ import run_parser
    from launch.options import finish
    from launch.run import execute

    status = execute(finish(run_parser().parse_args(argv)))
    if status != 0:
        raise SystemExit(f"evaluate: {what} failed (exit {status}); see {run_dir}")


def evaluate(a: argparse.Namespace) -> dict[str, Any]:
    """Play every (policy, seed) not yet measured and summarise (see ``table``)."""
    cfgs = [run_config(r) for r in a.runs]
    first = cfgs[0]
    for r, c in zip(a.runs, cfgs):
        diff = [k for k in TASK_KEYS if task(c)[k] != task(first)[k]]
        if diff:
            raise SystemExit(f"evaluate: {r} and {a.runs[0]} differ in {', '.join(diff)}: "
                             "evaluate runs of one task together")
    seeds = [a.seed + j for j in range(a.seeds)]
    # A learner plays with its own keeper options, a benchmark with the first run's (one keeper
    # command line serves every policy; learning options are ignored by the others).
    entries: list[tuple[str, str, Path | None, dict[str, Any], list[str]]] = [
        (label, "learned", r / "weights", c, c.get("keeper_arg", []))
        for label, r, c in zip(labels(a.runs), a.runs, cfgs)]
    entries += [(pol, pol, None, first, first.get("keeper_arg", [])) for pol in a.against]
    total, done = len(entries) * len(seeds), 0
    means: dict[str, dict[int, float]] = {}
    for label, policy, weights, cfg, keeper_arg in entries:
        means[label] = {}
        for seed in seeds:
            d = a.out / label.replace("/", "_") / f"seed-{seed}"
            argv = _argv(cfg, keeper_arg, a, seed, d, policy, weights)
            want = {**task(cfg), "keeper_policy": policy, "seed": seed,
                    "load_weights": str(weights or ""), "keeper_arg": keeper_arg}
            m, n, missed = _measure(d, a.episodes, want,
                                    lambda: _play(argv, f"{label}, seed {seed}", d))
            if m is not None:
                means[label][seed] = m
            done += 1
            if not a.quiet:
                print(f"evaluate: {label}, seed {seed}: "
                      f"{'no episodes' if m is None else f'{m:.2f} s'} ({done}/{total})",
                      flush=True)
            if n < a.episodes:
                print(f"evaluate: {label}, seed {seed}: only {n} of {a.episodes} episodes; "
                      f"see {d}", file=sys.stderr, flush=True)
            if missed:
                print(f"evaluate: {label}, seed {seed}: the server missed {missed} cycles "
                      "within the measured episodes, so this figure depends on machine load; "
                      "--think-timeout waits longer", file=sys.stderr, flush=True)
    return summarize(means, seeds, a.episodes, [e[0] for e in entries if e[1] == "learned"],
                     list(a.against), task(first))


def summarize(means: dict[str, dict[int, float]], seeds: list[int], episodes: int,
              learners: list[str], against: list[str], task: dict[str, Any]) -> dict[str, Any]:
    """Each policy's figure (mean of its seed means, t interval over the seeds; its seed
    means listed in the order of ``seeds``, None where missing) and each learner's (and the
    learners' mean's) paired difference with every benchmark."""
    result: dict[str, Any] = {"seeds": seeds, "episodes_per_seed": episodes, "task": task,
                              "policies": {}, "paired": {}}
    for label, m in means.items():
        mean, half = benchmarks.mean_t95([m[s] for s in seeds if s in m])
        result["policies"][label] = {
            "mean_s": round(mean, 4), "ci95_s": round(half, 4), "seeds": len(m),
            "seed_means_s": [round(m[s], 4) if s in m else None for s in seeds]}
    if not against:
        return result
    for learner in learners:
        result["paired"][learner] = {pol: paired(means[learner], means[pol]) for pol in against}
    if len(learners) > 1:
        avg = {s: statistics.mean(means[x][s] for x in learners) for s in seeds
               if all(s in means[x] for x in learners)}
        result["paired"]["mean of the learners"] = {pol: paired(avg, means[pol])
                                                    for pol in against}
    return result


def _json(x: Any) -> Any:
    """NaN (an interval of one seed) as null: JSON has no NaN."""
    if isinstance(x, float) and math.isnan(x):
        return None
    if isinstance(x, dict):
        return {k: _json(v) for k, v in x.items()}
    if isinstance(x, list):
        return [_json(v) for v in x]
    return x


def _num(x: float | None, fmt: str) -> str:
    return "-" if x is None or math.isnan(x) else format(x, fmt)


def table(result: dict[str, Any]) -> str:
    """The result as a Markdown table: each policy's figure, then each learner's paired
    difference with every benchmark (also from a result read back from evaluation.json)."""
    seeds = result["seeds"]
    lines = [f"Frozen greedy play, {len(seeds)} seeds x {result['episodes_per_seed']} "
             f"episodes (seeds {seeds[0]}-{seeds[-1]}, the same for every policy); "
             "mean ± 95 % (t over the seeds).", "",
             "| policy | mean episode | per seed |", "|---|---|---|"]
    for label, p in result["policies"].items():
        per = " ".join(_num(x, ".2f") for x in p["seed_means_s"])
        name = benchmarks.LABELS.get(label, label)
        lines.append(f"| {name} | {_num(p['mean_s'], '.2f')} ± {_num(p['ci95_s'], '.2f')} s "
                     f"| {per} |")
    if result["paired"]:
        pols = next(iter(result["paired"].values())).keys()
        lines += ["", "Learner minus benchmark, seed by seed (mean ± 95 %):", "",
                  "| learner | " + " | ".join(benchmarks.LABELS.get(p, p) for p in pols) + " |",
                  "|---|" + "---|" * len(pols)]
        for learner, row in result["paired"].items():
            cells = [f"{_num(d['diff_s'], '+.2f')} ± {_num(d['ci95_s'], '.2f')} s "
                     f"({d['verdict']})" for d in row.values()]
            lines.append(f"| {learner} | " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def main(argv: list[str]) -> int:
    p = argparse.ArgumentParser(
        prog="python -m launch evaluate",
        description="Play the final weights of learning runs frozen and greedily, and the "
                    "benchmark policies, on the same seeds; report each figure and each "
                    "learner's paired difference with every benchmark.")
    p.add_argument("runs", nargs="+", type=Path, help="learning run directories (with weights/)")
    p.add_argument("--seeds", type=int, default=6, help="seeds per policy (default 6)")
    p.add_argument("--episodes", type=int, default=300, help="episodes per seed (default 300)")
    p.add_argument("--seed", type=int, default=500,
                   help="first seed; the others follow (default 500, so a rerun resumes)")
    p.add_argument("--against", nargs="*", choices=benchmarks.BENCH_POLICIES,
                   default=list(benchmarks.BENCH_POLICIES),
                   help="benchmark policies to play (default all; none: only the learners)")
    p.add_argument("--out", type=Path, help="default <parent of the first run>/evaluation")
    p.add_argument("--port", type=int, default=6000, help="base port of the runs (default 6000)")
    p.add_argument("--think-timeout", type=float, default=THINK_TIMEOUT, metavar="SECONDS",
                   help="the server's wait for every (done) (default 1.25, rcssserver's); "
                        "longer keeps the figures independent of machine load")
    p.add_argument("--quiet", action="store_true")
    a = p.parse_args(argv)
    if a.seeds < 1 or a.episodes < 1:
        p.error("--seeds and --episodes must be at least 1")
    if not valid_think_timeout(a.think_timeout):
        p.error("--think-timeout must be a positive number of seconds")
    a.out = a.out or a.runs[0].resolve().parent / "evaluation"
    result = evaluate(a)
    a.out.mkdir(parents=True, exist_ok=True)
    (a.out / "evaluation.json").write_text(json.dumps(_json(result), indent=1))
    text = table(result)
    (a.out / "evaluation.md").write_text(text)
    from launch import plots
    drew = plots.evaluation(result, a.out / "evaluation.png")
    print(text, end="")
    print(f"evaluate: wrote {a.out / 'evaluation.md'}, evaluation.json"
          + (" and evaluation.png" if drew else " (pip install -e '.[plot]' for evaluation.png)"))
    return 0
