"""``python -m launch [options]``: run an experiment;
``python -m launch plot RUN [RUN ...]``: learning curves of several trials and the histogram;
``python -m launch bench-policies [options]``: measure the benchmark keeper policies;
``python -m launch evaluate RUN [RUN ...]``: learned weights against them, on common seeds;
``python -m launch watch RUN [--episode N]``: a run's game log as an animated GIF;
``python -m launch experiment NAME``: one of the paper's experiments, its trials on Ray."""

from __future__ import annotations

import argparse
import copy
import os
import sys
from pathlib import Path

from launch import benchmarks, plots
from launch.kwy import read_kwy
from launch.options import add_run_arguments, finish


def run_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="python -m launch",
        description="Start a keepaway experiment (server, coach, keepers, takers), watch it, and "
                    "leave a run directory. Subcommands: 'plot RUN...', 'bench-policies', 'evaluate RUN...', "
                    "'experiment NAME|list'.")
    add_run_arguments(p)
    return p


def cmd_run(argv: list[str]) -> int:
    from launch.run import execute
    args = run_parser().parse_args(argv)
    args.argv = list(argv)  # config.toml records it: the run's own command, to rerun it alone
    return execute(finish(args))


def cmd_bench_policies(argv: list[str]) -> int:
    from launch.run import execute
    p = argparse.ArgumentParser(
        prog="python -m launch bench-policies",
        description="Run the benchmark keeper policies (Random, Always Hold, Hand-coded) without "
                    "learning for one configuration and store their mean episode lengths where "
                    "plots find them (<runs>/benchmarks/<key>.json).")
    add_run_arguments(p)
    p.add_argument("--policies", nargs="+", choices=benchmarks.BENCH_POLICIES,
                   default=list(benchmarks.BENCH_POLICIES))
    p.add_argument("--seeds", type=int, default=4,
                   help="runs per policy, each with its own seed (and so its own see phases), "
                        "the same seeds for every policy; the interval comes from the spread "
                        "of their means (default 4)")
    p.add_argument("--runs-root", type=Path, default=Path("runs"))
    p.set_defaults(episodes=300)
    base = p.parse_args(argv)
    if base.seeds < 1:
        p.error("--seeds must be at least 1")
    if base.sim_hours is not None:
        base.episodes = None
    if base.seed is None:
        base.seed = int.from_bytes(os.urandom(3), "little")
    key = benchmarks.bench_key(base.keepers, base.takers, base.field, base.taker_policy, base.synch,
                               base.rules, base.say)
    status = 0
    for policy in base.policies:
        runs = []
        root = base.run_dir / policy if base.run_dir else base.runs_root / "benchmarks" / key / policy
        for j in range(base.seeds):
            a = copy.deepcopy(base)
            a.keeper_policy, a.learn = policy, False
            a.seed = base.seed + j  # common seeds: policies meet the same see phases
            a.run_dir = root / f"seed-{a.seed}"
            finish(a)
            if (a.run_dir / "keepaway.kwy").exists():
                (a.run_dir / "keepaway.kwy").unlink()  # a fresh measurement, not a continuation
            status = execute(a)
            durations = read_kwy(a.run_dir / "keepaway.kwy").durations
            runs.append(durations)
            one = benchmarks.summarize(durations)
            print(f"bench-policies: {benchmarks.LABELS[policy]}, seed {a.seed}: "
                  f"{one['mean_s']:.2f} s ± {one['ci95_s']:.2f} over {one['episodes']} episodes",
                  flush=True)
            if status != 0:
                break
        figures = benchmarks.summarize_seeds(runs)
        figures["run_dir"] = str(root)
        path = benchmarks.store(base.runs_root, key, policy, figures)
        print(f"bench-policies: {benchmarks.LABELS[policy]}: {figures['mean_s']:.2f} s "
              f"± {figures['ci95_s']:.2f} (95 %, {figures['seeds']} seeds) over "
              f"{figures['episodes']} episodes -> {path}", flush=True)
        if status != 0:
            break
    return status


def cmd_plot(argv: list[str]) -> int:
    p = argparse.ArgumentParser(
        prog="python -m launch plot",
        description="Draw the learning curves of several runs in one figure (like the paper's "
                    "Figures 10 and 12, with the benchmark policies when measured) and the "
                    "episode-length histogram (Figure 9).")
    p.add_argument("runs", nargs="+", type=Path, help="run directories")
    p.add_argument("--out", type=Path, help="curves figure (default <parent of first run>/curves.png)")
    p.add_argument("--hist", type=Path, help="histogram (default <parent of first run>/histogram.png)")
    p.add_argument("--runs-root", type=Path, help="where benchmarks/ is (default the first run's parent)")
    p.add_argument("--title")
    a = p.parse_args(argv)
    missing = [r for r in a.runs if not (r / "keepaway.kwy").exists()]
    if missing:
        print(f"plot: no keepaway.kwy in {', '.join(map(str, missing))}", file=sys.stderr)
        return 2
    if not plots.have_matplotlib():
        print("plot: matplotlib is not installed (pip install -e '.[plot]')", file=sys.stderr)
        return 2
    parent = a.runs[0].resolve().parent
    root = a.runs_root or parent
    key = benchmarks.key_of_run(a.runs[0])
    bench = benchmarks.load(root, key) if key else {}
    out = a.out or parent / "curves.png"
    plots.learning_curves(list(a.runs), out, bench, a.title)
    series: dict[str, list[int]] = {}
    for policy, fig in bench.items():
        rd = Path(fig.get("run_dir", ""))
        logs = [rd / "keepaway.kwy"] if (rd / "keepaway.kwy").exists() else \
            sorted(rd.glob("seed-*/keepaway.kwy"))  # a policy measured over several seeds
        if logs and fig.get("run_dir"):
            series[benchmarks.LABELS.get(policy, policy)] = [
                d for log in logs for d in read_kwy(log).durations]
    for r in a.runs:
        series[f"{r.name} (last 1000)"] = list(read_kwy(r / "keepaway.kwy").durations[-1000:])
    hist = a.hist or parent / "histogram.png"
    plots.histograms(series, hist, title=a.title)
    print(f"plot: wrote {out} and {hist}")
    return 0


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    if argv and argv[0] == "plot":
        return cmd_plot(argv[1:])
    if argv and argv[0] == "bench-policies":
        return cmd_bench_policies(argv[1:])
    if argv and argv[0] == "watch":
        from launch import watch
        return watch.main(argv[1:])
    if argv and argv[0] == "evaluate":
        from launch import evaluate
        return evaluate.main(argv[1:])
    if argv and argv[0] == "experiment":
        from launch import experiment
        return experiment.main(argv[1:])
    return cmd_run(argv)


if __name__ == "__main__":
    sys.exit(main())
