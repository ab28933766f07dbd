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
import statistics
import tomllib
from pathlib import Path
from typing import Any, Callable

from launch import benchmarks
from launch.kwy import read_kwy

TASK_KEYS = ("keepers", "takers", "field", "taker_policy", "synch")
"""What must be the same in every evaluated run: the task itself."""


def paired(a: dict[int, float], b: dict[int, float]) -> dict[str, Any]:
    """Mean of ``a[s] - b[s]`` over the seeds both have, with a 95 % t interval from the spread
    of the differences, and the verdict: 'above', 'below' or 'level' (interval holds 0)."""
    diffs = [a[s] - b[s] for s in sorted(set(a) & set(b))]
    mean, half = benchmarks.mean_t95(diffs)
    if len(diffs) < 2:
        return {"seeds": len(diffs), "diff_s": mean, "ci95_s": half, "verdict": "level"}
    verdict = "above" if mean - half > 0 else "below" if mean + half < 0 else "level"
    return {"seeds": len(diffs), "diff_s": round(mean, 4), "ci95_s": round(half, 4),
            "verdict": verdict}


def run_config(run: Path) -> dict[str, Any]:
    """The [run] table of a learning run, checked to have weights to evaluate."""
    try:
        cfg = tomllib.loads((run / "config.toml").read_text())["run"]
    except (OSError, KeyError, tomllib.TOMLDecodeError) as e:
        raise SystemExit(f"evaluate: {run}: no readable config.toml ({e})") from None
    if cfg.get("keeper_policy") != "learned":
        raise SystemExit(f"evaluate: {run} is not a learning run (keeper policy "
                         f"{cfg.get('keeper_policy')!r})")
    if not sorted((run / "weights").glob("keeper-*.w")):
        raise SystemExit(f"evaluate: {run}/weights holds no keeper-<i>.w files")
    return cfg


def _argv(cfg: dict[str, Any], a: argparse.Namespace, seed: int, run_dir: Path,
          policy: str, weights: Path | None) -> list[str]:
    """The ``python -m launch`` options of one evaluation run."""
    argv = ["--keepers", str(cfg["keepers"]), "--takers", str(cfg["takers"]),
            "--field", f"{cfg['field']:g}", "--taker-policy", cfg["taker_policy"],
            "--keeper-policy", policy, "--no-learn", "--episodes", str(a.episodes),
            "--seed", str(seed), "--port", str(a.port), "--run-dir", str(run_dir), "--quiet"]
    if not cfg["synch"]:
        argv.append("--realtime")
    for s in cfg.get("server_arg", []):
        argv += ["--server-arg", s]
    if weights is not None:
        argv += ["--load-weights", str(weights)]
        argv += [f"--keeper-arg={k}" for k in cfg.get("keeper_arg", [])]
    return argv


def _measure(run_dir: Path, episodes: int, play: Callable[[], None]) -> float | None:
    """Mean length (s) of the first ``episodes`` episodes in ``run_dir``, played first
    (``play()``) unless it already holds them; None when the run ended without one.  The first
    ``episodes`` only, so that the figure depends on the seed and nothing else."""
    log = run_dir / "keepaway.kwy"
    got = read_kwy(log).durations if log.exists() else []
    if len(got) < episodes:
        log.unlink(missing_ok=True)  # an interrupted measurement starts again
        play()
        got = read_kwy(log).durations if log.exists() else []
    got = got[:episodes]  # the launcher may log an episode or two more while it stops
    return sum(got) / len(got) * 0.1 if got else None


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
    cfgs = {r: run_config(r) for r in a.runs}
    first = cfgs[a.runs[0]]
    for r, c in cfgs.items():
        diff = [k for k in TASK_KEYS if c.get(k) != first.get(k)]
        if diff:
            raise SystemExit(f"evaluate: {r} and {a.runs[0]} differ in {', '.join(diff)}: "
                             "evaluate runs of one task together")
    seeds = [a.seed + j for j in range(a.seeds)]
    names = [r.name for r in a.runs]
    entries: list[tuple[str, str, Path | None, dict[str, Any]]] = [
        (r.name if names.count(r.name) == 1 and r.name not in benchmarks.BENCH_POLICIES
         else str(r), "learned", r / "weights", cfgs[r]) for r in a.runs]
    entries += [(pol, pol, None, first) for pol in a.against]
    total, done = len(entries) * len(seeds), 0
    means: dict[str, dict[int, float]] = {}
    for label, policy, weights, cfg in entries:
        means[label] = {}
        for seed in seeds:
            d = a.out / label.replace("/", "_") / f"seed-{seed}"
            argv = _argv(cfg, a, seed, d, policy, weights)
            m = _measure(d, a.episodes, lambda: _play(argv, f"{label}, seed {seed}", d))
            if m is not None:
                means[label][seed] = m
            done += 1
            if not a.quiet:
                print(f"evaluate: {label}, seed {seed}: "
                      f"{'no episodes' if m is None else f'{m:.2f} s'} ({done}/{total})",
                      flush=True)
    return summarize(means, seeds, a.episodes, [e[0] for e in entries if e[1] == "learned"],
                     list(a.against), {k: first.get(k) for k in TASK_KEYS})


def summarize(means: dict[str, dict[int, float]], seeds: list[int], episodes: int,
              learners: list[str], against: list[str], task: dict[str, Any]) -> dict[str, Any]:
    """Each policy's figure (mean of its seed means, t interval over the seeds) and each
    learner's (and the learners' mean's) paired difference with every benchmark."""
    result: dict[str, Any] = {"seeds": seeds, "episodes_per_seed": episodes, "task": task,
                              "policies": {}, "paired": {}}
    for label, m in means.items():
        mean, half = benchmarks.mean_t95([m[s] for s in seeds if s in m])
        result["policies"][label] = {"mean_s": round(mean, 4), "ci95_s": round(half, 4),
                                     "seed_means_s": m}
    for learner in learners:
        result["paired"][learner] = {pol: paired(means[learner], means[pol]) for pol in against}
    if len(learners) > 1:
        avg = {s: statistics.mean(means[x][s] for x in learners) for s in seeds
               if all(s in means[x] for x in learners)}
        result["paired"]["mean of the learners"] = {pol: paired(avg, means[pol])
                                                    for pol in against}
    return result


def table(result: dict[str, Any]) -> str:
    """The result as a Markdown table: each policy's figure, then each learner's paired
    difference with every benchmark."""
    lines = [f"Frozen greedy play, {len(result['seeds'])} seeds x {result['episodes_per_seed']} "
             f"episodes (seeds {result['seeds'][0]}-{result['seeds'][-1]}, the same for every "
             "policy); mean ± 95 % (t over the seeds).", "",
             "| policy | mean episode | per seed |", "|---|---|---|"]
    for label, p in result["policies"].items():
        per = " ".join(f"{p['seed_means_s'][s]:.2f}" for s in result["seeds"]
                       if s in p["seed_means_s"])
        name = benchmarks.LABELS.get(label, label)
        lines.append(f"| {name} | {p['mean_s']:.2f} ± {p['ci95_s']:.2f} s | {per} |")
    if result["paired"]:
        pols = next(iter(result["paired"].values())).keys()
        lines += ["", "Learner minus benchmark, seed by seed (mean ± 95 %):", "",
                  "| learner | " + " | ".join(benchmarks.LABELS.get(p, p) for p in pols) + " |",
                  "|---|" + "---|" * len(pols)]
        for learner, row in result["paired"].items():
            cells = [f"{d['diff_s']:+.2f} ± {d['ci95_s']:.2f} s ({d['verdict']})"
                     for d in row.values()]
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
    p.add_argument("--quiet", action="store_true")
    a = p.parse_args(argv)
    if a.seeds < 1 or a.episodes < 1:
        p.error("--seeds and --episodes must be at least 1")
    a.out = a.out or a.runs[0].resolve().parent / "evaluation"
    result = evaluate(a)
    a.out.mkdir(parents=True, exist_ok=True)
    (a.out / "evaluation.json").write_text(json.dumps(result, indent=1, sort_keys=True))
    text = table(result)
    (a.out / "evaluation.md").write_text(text)
    from launch import plots
    drew = plots.evaluation(result, a.out / "evaluation.png")
    print(text, end="")
    print(f"evaluate: wrote {a.out / 'evaluation.md'}, evaluation.json"
          + (" and evaluation.png" if drew else " (pip install -e '.[plot]' for evaluation.png)"))
    return 0
