"""Learning curves: mean episode length over a sliding window against simulated hours.

Like the paper's Figures 10 and 12 (and keepaway's ``winsum`` tool without its extra low-pass
filter): point i is the mean of the W episodes ending at episode i, plotted at the simulated
time spent when episode i ended. W is 1000, as in the paper, or a quarter of the episodes for
runs too short for that.
"""

from __future__ import annotations

import csv
from pathlib import Path

import numpy as np

from launch.kwy import CYCLE_SECONDS, KwyLog

PAPER_WINDOW = 1000
HEADER = ("episode", "sim_hours", "mean_episode_s", "window")
MAX_ROWS = 5000


def window_for(episodes: int, window: int = PAPER_WINDOW) -> int:
    return max(1, min(window, episodes // 4 if episodes < 4 * window else window))


def curve(durations, window: int = PAPER_WINDOW) -> tuple[np.ndarray, np.ndarray, np.ndarray, int]:
    """(episode numbers, simulated hours, sliding mean in seconds, W) for one run."""
    d = np.asarray(durations, dtype=np.float64)
    n = len(d)
    if n == 0:
        e = np.zeros(0)
        return e, e, e, 0
    w = window_for(n, window)
    cum = np.concatenate(([0.0], np.cumsum(d)))
    idx = np.arange(w, n + 1)
    step = max(1, len(idx) // MAX_ROWS)
    sel = idx[::step]
    if sel[-1] != idx[-1]:
        sel = np.append(sel, idx[-1])
    idx = sel
    mean = (cum[idx] - cum[idx - w]) / w * CYCLE_SECONDS
    hours = cum[idx] * CYCLE_SECONDS / 3600.0
    return idx, hours, mean, w


def write_curve_csv(log: KwyLog, path: Path, window: int = PAPER_WINDOW) -> int:
    """Write curve.csv atomically; returns the number of rows."""
    ep, hours, mean, w = curve(log.durations, window)
    tmp = path.with_suffix(".csv.tmp")
    with open(tmp, "w", newline="") as f:
        out = csv.writer(f)
        out.writerow(HEADER)
        for e, h, m in zip(ep, hours, mean):
            out.writerow((int(e), f"{h:.5f}", f"{m:.4f}", w))
    tmp.replace(path)
    return len(ep)


def read_curve_csv(path: Path) -> tuple[np.ndarray, np.ndarray]:
    """(simulated hours, mean seconds) from a curve.csv."""
    hours, mean = [], []
    with open(path, newline="") as f:
        for row in csv.DictReader(f):
            hours.append(float(row["sim_hours"]))
            mean.append(float(row["mean_episode_s"]))
    return np.array(hours), np.array(mean)
