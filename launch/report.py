"""An experiment's results beside the paper's: results.md, results.csv, trials.csv, the figure.

A trial's figure is its mean episode length: over all its episodes for a fixed policy, over the
last window of the learning curve (1000 episodes as in the paper, a quarter of the episodes in a
short run: launch.curve) for a learning one.  A condition's figure is the mean over its trials
with a 95 % Student's t interval from their spread (each seed has its own see phases, which
move a mean by more than a second: docs/determinism.md).
"""

from __future__ import annotations

import argparse
import csv
import math
import tomllib
from pathlib import Path

import numpy as np

from launch import plots
from launch.benchmarks import mean_t95
from launch.catalog import Condition, Experiment
from launch.curve import curve, window_for
from launch.kwy import CYCLE_SECONDS, read_kwy
from launch.trials import Trial


def trial_figure(c: Condition, durations) -> float | None:
    n = len(durations)
    if not n:
        return None
    k = n if c.benchmark else window_for(n)
    return float(np.mean(np.asarray(durations[-k:], dtype=float))) * CYCLE_SECONDS


def _fmt(x: float | None, spec: str = ".2f") -> str:
    return "-" if x is None or math.isnan(x) else format(x, spec)


def summarize(exp: Experiment, trials: list[Trial], done: set[str]) -> list[dict]:
    """One row per condition: its complete trials' figures, mean, interval, the paper's."""
    rows = []
    for c in exp.conditions:
        mine = [t for t in trials if t.condition == c.key]
        if not mine:
            continue
        figs = []
        for t in mine:
            if t.name in done:
                f = trial_figure(c, read_kwy(t.run_dir / "keepaway.kwy").durations)
                if f is not None:
                    figs.append(f)
        mean, half = mean_t95(figs)
        sd = float(np.std(figs, ddof=1)) if len(figs) > 1 else math.nan
        paper = c.paper.value if c.paper else None
        rows.append({"condition": c.key, "label": c.label, "group": c.group,
                     "trials": len(figs), "of": len(mine), "mean_s": mean, "ci95_s": half,
                     "sd_s": sd, "trial_means_s": figs,
                     "paper": c.paper.text if c.paper else "not given",
                     "paper_s": paper,
                     "difference_s": (mean - paper) if paper is not None and figs else None})
    return rows


def _command(run_dir: Path) -> str:
    try:
        cmd = tomllib.loads((run_dir / "config.toml").read_text())["commands"]["launch"]
    except (OSError, KeyError, tomllib.TOMLDecodeError):
        return "(not run)"
    return " ".join(["python", *cmd[1:]])


def markdown(exp: Experiment, rows: list[dict], trials: list[Trial], figures: list[Path],
             a: argparse.Namespace) -> str:
    lines = [f"# {exp.name}: {exp.title}", "",
             f"The paper's section {exp.section}. Mean episode length in simulated seconds: "
             "ours is the mean over the trials with its 95 % interval (Student's t over the "
             "trials; a learning trial counts its last window of episodes, a fixed policy all "
             "of them); the difference is ours minus the paper's figure (a range's middle).", ""]
    if exp.note:
        lines += [f"Settings: {exp.note}.", ""]
    lines += ["| condition | trials | ours | σ over trials | paper | difference |",
              "|---|---|---|---|---|---|"]
    for r in rows:
        ours = f"{_fmt(r['mean_s'])} ± {_fmt(r['ci95_s'])} s" if r["trials"] else "not run"
        lines.append(f"| {r['label']} | {r['trials']}/{r['of']} | {ours} | {_fmt(r['sd_s'])} "
                     f"| {r['paper']} | {_fmt(r['difference_s'], '+.2f')} |")
    lines += [""] + [f"![{p.stem}]({p.name})" for p in figures] + [""]
    lines += ["## Commands", "", "The experiment:", "",
              "    " + " ".join(["python -m launch experiment", *a.argv]), "",
              "Each trial alone (its run directory's config.toml records it):", ""]
    lines += [f"    {_command(t.run_dir)}" for t in trials]
    return "\n".join(lines) + "\n"


def write(exp: Experiment, trials: list[Trial], out: Path, done: set[str],
          a: argparse.Namespace) -> list[Path]:
    """Write results.md, results.csv, trials.csv and the figure(s); return their paths."""
    rows = summarize(exp, trials, done)
    figures = draw(exp, trials, rows, done, out)
    (out / "results.md").write_text(markdown(exp, rows, trials, figures, a))
    with open(out / "results.csv", "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["experiment", "condition", "label", "trials", "mean_s", "ci95_s", "sd_s",
                    "paper", "paper_s", "difference_s"])
        for r in rows:
            w.writerow([exp.name, r["condition"], r["label"], r["trials"], _fmt(r["mean_s"], ".4f"),
                        _fmt(r["ci95_s"], ".4f"), _fmt(r["sd_s"], ".4f"), r["paper"],
                        _fmt(r["paper_s"], "g"), _fmt(r["difference_s"], ".4f")])
    with open(out / "trials.csv", "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["condition", "trial", "run_dir", "complete", "episodes", "sim_hours",
                    "mean_s"])
        for t in trials:
            log = read_kwy(t.run_dir / "keepaway.kwy")
            fig = trial_figure(exp.condition(t.condition), log.durations)
            w.writerow([t.condition, t.index, t.run_dir, t.name in done, log.episodes,
                        f"{log.sim_hours:.4f}", _fmt(fig, ".4f")])
    return [out / "results.md", out / "results.csv", out / "trials.csv", *figures]


# ------------------------------------------------------------------------------ figures
def draw(exp: Experiment, trials: list[Trial], rows: list[dict], done: set[str],
         out: Path) -> list[Path]:
    """The figure as the paper draws it (needs the plot extra; none without matplotlib)."""
    if not plots.have_matplotlib():
        return []
    path = out / f"{exp.name}.png"
    title = f"{exp.name}: {exp.title}"
    logs = {t.name: read_kwy(t.run_dir / "keepaway.kwy").durations for t in trials
            if t.name in done}
    if exp.figure == "histogram":
        series = {}
        for c in exp.conditions:
            d = [x for t in trials if t.condition == c.key and t.name in logs
                 for x in logs[t.name]]
            series[c.label] = d
        plots.histograms(series, path, title=title)
    elif exp.figure == "fields":
        _fields(rows, path, title)
    elif exp.figure == "grid":
        _grid(exp, rows, path, title)
    else:
        _curves(exp, trials, rows, logs, path, title)
    return [path]


def _curves(exp: Experiment, trials: list[Trial], rows: list[dict], logs: dict, path: Path,
            title: str) -> None:
    """Figures 10-12 and 14-17: each trial's learning curve, coloured by condition, and the
    fixed policies as horizontal lines."""
    plt = plots.pyplot()
    fig, ax = plt.subplots(figsize=(7.5, 4.8))
    colors = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    xmax = 0.0
    learners = [c for c in exp.conditions if not c.benchmark]
    for k, c in enumerate(learners):
        first = True
        for t in trials:
            if t.condition != c.key or t.name not in logs:
                continue
            _, hours, mean, _w = curve(logs[t.name])
            if len(hours):
                ax.plot(hours, mean, lw=1.1, color=colors[k % len(colors)],
                        label=c.label if first else None)
                first = False
                xmax = max(xmax, float(hours[-1]))
    by_key = {r["condition"]: r for r in rows}
    for c in exp.conditions:
        r = by_key.get(c.key)
        if not c.benchmark or r is None or not r["trials"]:
            continue
        paper = f", paper {c.paper.text}" if c.paper else ""
        plots.bench_line(ax, r["mean_s"], f"{c.label} {r['mean_s']:.1f} s{paper}")
    plots.finish_curves(plt, fig, ax, xmax, title, path)


def _fields(rows: list[dict], path: Path, title: str) -> None:
    """Table 1 as a figure: both policies against the field size, ours with 95 % intervals,
    the paper's as open markers."""
    plt = plots.pyplot()
    fig, ax = plt.subplots(figsize=(6.5, 4.5))
    for kind, marker in (("Hand-coded", "s"), ("Learned", "o")):
        rs = sorted((r for r in rows if r["label"].startswith(kind)), key=lambda r: float(r["group"]))
        xs = [float(r["group"]) for r in rs]
        ours = [r for r in rs if r["trials"]]
        line = ax.errorbar([float(r["group"]) for r in ours], [r["mean_s"] for r in ours],
                           yerr=[0 if math.isnan(r["ci95_s"]) else r["ci95_s"] for r in ours],
                           marker=marker, capsize=3, label=f"{kind} (ours)")
        ax.plot(xs, [r["paper_s"] for r in rs], marker=marker, ls=":", mfc="none",
                color=line[0].get_color(), label=f"{kind} (paper)")
    ax.set_xlabel("Field size (m)")
    ax.set_ylabel("Mean possession time (seconds)")
    ax.set_title(title, fontsize=10)
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def _grid(exp: Experiment, rows: list[dict], path: Path, title: str) -> None:
    """Section 5.3.2's tuning: the mean of every (α, β) as a heat map."""
    plt = plots.pyplot()
    by_key = {r["condition"]: r for r in rows}
    alphas = sorted({float(c.key.split("-")[0][1:]) for c in exp.conditions})
    betas = sorted({float(c.key.split("-")[1][1:]) for c in exp.conditions})
    z = np.full((len(alphas), len(betas)), np.nan)
    for i, al in enumerate(alphas):
        for j, be in enumerate(betas):
            r = by_key.get(f"a{al:g}-b{be:g}")
            if r and r["trials"]:
                z[i, j] = r["mean_s"]
    fig, ax = plt.subplots(figsize=(6.5, 4.8))
    im = ax.imshow(z, origin="lower", cmap="viridis", aspect="auto")
    for i in range(len(alphas)):
        for j in range(len(betas)):
            if not np.isnan(z[i, j]):
                ax.text(j, i, f"{z[i, j]:.1f}", ha="center", va="center", fontsize=8,
                        color="w")
    ax.set_xticks(range(len(betas)), [f"{b:g}" for b in betas])
    ax.set_yticks(range(len(alphas)), [f"{al:g}" for al in alphas])
    ax.set_xlabel("β")
    ax.set_ylabel("α")
    fig.colorbar(im, label="Mean episode duration (s); paper: 9.6 at α 4, β 90")
    ax.set_title(title, fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
