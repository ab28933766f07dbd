"""Episode-length statistics of ``.kwy`` files: is a run stationary, do runs agree?

    .venv/bin/python tools/kwy_stats.py [--parts N] RUN.kwy [RUN.kwy ...]

For each file: mean episode length (s) with a 95 % normal interval, the same for N consecutive
parts (default 4: quarters), the lag-1 autocorrelation of the lengths (about 0 if episodes are
independent, which the interval assumes) and a one-way ANOVA F test of the parts' means.  With
several files, the same F test across the files' means: a p-value far below 0.05 says the runs
differ by more than their episode-to-episode spread allows.
"""

from __future__ import annotations

import argparse
import math
import statistics
import sys

from launch.kwy import read_kwy

CYCLE_S = 0.1


def lengths(path: str) -> list[float]:
    """Episode durations in seconds, read by the project's one .kwy reader."""
    return [d * CYCLE_S for d in read_kwy(path).durations]


def mean_ci(xs: list[float]) -> str:
    m = statistics.fmean(xs)
    h = 1.96 * statistics.stdev(xs) / math.sqrt(len(xs)) if len(xs) > 1 else float("nan")
    return f"{m:5.2f} +- {h:4.2f} (n={len(xs)})"


def autocorr1(xs: list[float]) -> float:
    m = statistics.fmean(xs)
    den = sum((x - m) ** 2 for x in xs)
    return sum((a - m) * (b - m) for a, b in zip(xs, xs[1:])) / den if den else 0.0


def f_test(groups: list[list[float]]) -> tuple[float, float]:
    """One-way ANOVA F and its p-value (F distribution by the regularised incomplete beta)."""
    k = len(groups)
    n = sum(len(g) for g in groups)
    grand = statistics.fmean([x for g in groups for x in g])
    ssb = sum(len(g) * (statistics.fmean(g) - grand) ** 2 for g in groups)
    ssw = sum((x - statistics.fmean(g)) ** 2 for g in groups for x in g)
    d1, d2 = k - 1, n - k
    if d1 <= 0 or d2 <= 0 or ssw == 0:
        return float("nan"), float("nan")
    f = (ssb / d1) / (ssw / d2)
    return f, _betainc(d2 / 2, d1 / 2, d2 / (d2 + d1 * f))


def _betainc(a: float, b: float, x: float) -> float:
    """Regularised incomplete beta I_x(a, b) by its continued fraction (Numerical Recipes)."""
    if x <= 0.0:
        return 0.0
    if x >= 1.0:
        return 1.0
    lbeta = math.lgamma(a + b) - math.lgamma(a) - math.lgamma(b)
    front = math.exp(lbeta + a * math.log(x) + b * math.log(1.0 - x))
    if x > (a + 1.0) / (a + b + 2.0):
        return 1.0 - _betainc(b, a, 1.0 - x)
    c, d = 1.0, 1.0 - (a + b) * x / (a + 1.0)
    d = 1.0 / (d if abs(d) > 1e-300 else 1e-300)
    h = d
    for m in range(1, 300):
        for num in (m * (b - m) * x / ((a + 2 * m - 1) * (a + 2 * m)),
                    -(a + m) * (a + b + m) * x / ((a + 2 * m) * (a + 2 * m + 1))):
            d = 1.0 + num * d
            d = 1.0 / (d if abs(d) > 1e-300 else 1e-300)
            c = 1.0 + num / c
            c = c if abs(c) > 1e-300 else 1e-300
            h *= d * c
    return front * h / a


def main(argv: list[str]) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--parts", type=int, default=4)
    ap.add_argument("files", nargs="+")
    a = ap.parse_args(argv)
    runs = []
    for path in a.files:
        xs = lengths(path)
        if len(xs) < 2 * a.parts:
            print(f"{path}: only {len(xs)} episodes")
            continue
        runs.append(xs)
        size = len(xs) // a.parts
        parts = [xs[i * size:(i + 1) * size] for i in range(a.parts)]
        f, p = f_test(parts)
        print(f"{path}: {mean_ci(xs)}, lag-1 autocorrelation {autocorr1(xs):+.3f}")
        for i, g in enumerate(parts, 1):
            print(f"  part {i}/{a.parts}: {mean_ci(g)}")
        print(f"  parts differ? F = {f:.2f}, p = {p:.3f}")
    if len(runs) > 1:
        f, p = f_test(runs)
        pooled = [x for g in runs for x in g]
        print(f"all {len(runs)} runs pooled: {mean_ci(pooled)}; runs differ? F = {f:.2f}, p = {p:.3f}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
