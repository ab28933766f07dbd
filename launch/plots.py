"""Figures like the paper's: learning curves (Figures 10 and 12) and episode-length histograms
(Figure 9). matplotlib is optional (the ``plot`` extra); without it nothing is drawn."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from launch import benchmarks
from launch.curve import curve
from launch.kwy import CYCLE_SECONDS, read_kwy


def pyplot():
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        return None
    return plt


def have_matplotlib() -> bool:
    return pyplot() is not None


def learning_curves(run_dirs: list[Path], out: Path, bench: dict[str, dict] | None = None,
                    title: str | None = None) -> bool:
    """One line per trial against simulated hours, benchmark policies as horizontal lines."""
    plt = pyplot()
    if plt is None:
        return False
    fig, ax = plt.subplots(figsize=(7, 4.5))
    xmax = 0.0
    for rd in run_dirs:
        log = read_kwy(rd / "keepaway.kwy")
        _, hours, mean, w = curve(log.durations)
        if len(hours):
            ax.plot(hours, mean, lw=1.2, label=f"{rd.name} (window {w})")
            xmax = max(xmax, float(hours[-1]))
    for policy, fig_ in sorted((bench or {}).items()):
        if fig_.get("episodes"):
            bench_line(ax, fig_["mean_s"], f"{benchmarks.LABELS.get(policy, policy)} "
                                           f"{fig_['mean_s']:.1f} s")
    finish_curves(plt, fig, ax, xmax, title or "Keepaway learning curves", out)
    return True


def bench_line(ax, y: float, text: str) -> None:
    """A fixed policy's mean as a labelled horizontal line, as the paper draws its benchmarks."""
    ax.axhline(y, ls="--", lw=1, color="0.4")
    ax.annotate(text, (0.01, y), xycoords=("axes fraction", "data"), va="bottom", fontsize=7,
                color="0.3")


def finish_curves(plt, fig, ax, xmax: float, title: str, out: Path) -> None:
    """The paper's axes for learning curves; save to ``out``."""
    ax.set_xlabel("Training Time (simulated hours)")
    ax.set_ylabel("Episode Duration (seconds)")
    ax.set_xlim(left=0, right=max(xmax, 1e-3) * 1.02)
    ax.set_title(title, fontsize=10)
    if ax.get_legend_handles_labels()[0]:
        ax.legend(fontsize=7, loc="lower right")
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    plt.close(fig)


def histograms(series: dict[str, list[int]], out: Path, bin_s: float = 1.0,
               title: str | None = None) -> bool:
    """Episode-length histograms, one outline per policy or run (durations in cycles)."""
    plt = pyplot()
    if plt is None:
        return False
    fig, ax = plt.subplots(figsize=(7, 4.5))
    top = max((max(d) for d in series.values() if len(d)), default=10) * CYCLE_SECONDS
    bins = np.arange(0.0, top + bin_s, bin_s)
    for label, d in series.items():
        if len(d):
            x = np.asarray(d, dtype=float) * CYCLE_SECONDS
            ax.hist(x, bins=bins, histtype="step", lw=1.4,
                    label=f"{label} (mean {x.mean():.1f} s, n={len(x)})")
    ax.set_xlabel("Episode Duration (seconds)")
    ax.set_ylabel("Episodes")
    ax.set_title(title or "Episode lengths")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    plt.close(fig)
    return True


def evaluation(result: dict, out: Path) -> bool:
    """``launch evaluate``'s figures: each policy's mean over the seeds (bar, 95 % interval)
    with its per-seed means as dots joined across policies, since the seeds are common and the
    lines show what the pairing removes."""
    plt = pyplot()
    if plt is None:
        return False
    pols = list(result["policies"])
    seeds = result["seeds"]
    fig, ax = plt.subplots(figsize=(1.2 * len(pols) + 2.5, 4.5))
    xs = np.arange(len(pols))
    means = [result["policies"][p]["mean_s"] for p in pols]
    errs = [result["policies"][p]["ci95_s"] for p in pols]
    ax.bar(xs, means, yerr=errs, capsize=4, color="#9ecae1", edgecolor="#3182bd")
    for j in range(len(seeds)):
        ys = [result["policies"][p]["seed_means_s"][j] for p in pols]
        ax.plot(xs, [np.nan if y is None else y for y in ys], "o-", color="0.4", lw=0.6, ms=3,
                alpha=0.7)
    ax.set_xticks(xs, [benchmarks.LABELS.get(p, p) for p in pols], rotation=20, ha="right")
    ax.set_ylabel("Mean episode duration (seconds)")
    ax.set_title(f"Frozen greedy play, {len(seeds)} common seeds x "
                 f"{result['episodes_per_seed']} episodes")
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    plt.close(fig)
    return True
