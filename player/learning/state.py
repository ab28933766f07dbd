"""Keeper state variables (paper section 3.1; keepaway 0.6 ``WorldModelKeepaway.cc``
``keeperStateVars``).

The keeper with the ball describes the situation by distances and angles between K1 (the ball
holder), its teammates K2..Kn (ordered by distance to K1), the takers T1..Tm (ordered by distance
to K1) and the region's centre C. The variables come in the original code's order, which the
hashing (variable index) and the hand-coded policy's indexing rely on:

  dist(K1,C); dist(K1,Ki) i=2..n; dist(K1,Tj) j=1..m; dist(Ki,C) i=2..n; dist(Tj,C) j=1..m;
  min_j dist(Ki,Tj) i=2..n; min_j ang(Ki,K1,Tj) i=2..n                    (4n + 2m - 3 values)

Variants (paper section 5.3.4):
  full        the list above (13 for 3v2)
  five        the hand-coded policy's subset: dist(K1,T1), min dist(Ki,T), min ang(Ki,K1,T)
              (2n - 1 values: 5 for 3v2)
  plus-angles full + ang(K1,C,Ki) i=2..n (relevant but redundant angles)
  plus-random full + 2 irrelevant values drawn uniformly from [-90, 90] every call

Distances are in metres, angles in degrees in [0, 180].
"""

from __future__ import annotations

import math

import numpy as np

VARIANTS = ("full", "five", "plus-angles", "plus-random")
TILE_WIDTH_SCHEMES = ("paper", "code")

# Paper section 4.2: "distances were given widths of about 3.0 meters, angles about 10.0 degrees".
PAPER_DISTANCE_WIDTH = 3.0
PAPER_ANGLE_WIDTH = 10.0
N_RANDOM_VARS = 2
RANDOM_RANGE = 90.0


def _check_variant(variant: str) -> None:
    if variant not in VARIANTS:
        raise ValueError(f"unknown state variant {variant!r}; choose one of {', '.join(VARIANTS)}")


def _angle_between(vx: float, vy: float, ax: float, ay: float, bx: float, by: float) -> float:
    """Unsigned angle in degrees at vertex v between v->a and v->b, in [0, 180].

    Computed from directions (atan2) so a point on the vertex gives a finite value, as UvA's
    getAngleBetweenPoints does.
    """
    d = abs(math.atan2(ay - vy, ax - vx) - math.atan2(by - vy, bx - vx))
    return math.degrees(min(d, 2.0 * math.pi - d))


def state_vars(keepers_xy, takers_xy, center_xy=(0.0, 0.0), variant: str = "full",
               rng: np.random.Generator | None = None) -> np.ndarray:
    """State vector for the keeper deciding what K1 does.

    keepers_xy: (n, 2) positions, K1 first, the rest by increasing distance to K1.
    takers_xy: (m, 2) positions by increasing distance to K1. center_xy: the region's centre.
    rng: source of the plus-random variables (a fresh default generator if None).
    Plain floats rather than small-array numpy: this runs every decision cycle.
    """
    _check_variant(variant)
    k = np.asarray(keepers_xy, dtype=np.float64).reshape(-1, 2).tolist()
    t = np.asarray(takers_xy, dtype=np.float64).reshape(-1, 2).tolist()
    cx, cy = np.asarray(center_xy, dtype=np.float64).reshape(2).tolist()
    if len(k) < 2 or len(t) < 1:
        raise ValueError(f"need at least 2 keepers and 1 taker, got {len(k)} and {len(t)}")
    hypot = math.hypot
    (k1x, k1y), others = k[0], k[1:]
    full = [hypot(k1x - cx, k1y - cy)]
    full += [hypot(x - k1x, y - k1y) for x, y in others]
    full += [hypot(x - k1x, y - k1y) for x, y in t]
    full += [hypot(x - cx, y - cy) for x, y in others]
    full += [hypot(x - cx, y - cy) for x, y in t]
    full += [min(hypot(x - tx, y - ty) for tx, ty in t) for x, y in others]
    full += [min(_angle_between(k1x, k1y, x, y, tx, ty) for tx, ty in t) for x, y in others]
    return variant_from_full(np.array(full), len(k), len(t), variant, rng)


def variant_from_full(full: np.ndarray, n: int, m: int, variant: str = "full",
                      rng: np.random.Generator | None = None) -> np.ndarray:
    """The variant's state vector derived from the full one (policies get the full vector).

    ang(K1,C,Ki) follows from the triangle K1, C, Ki, whose three sides are full variables.
    """
    _check_variant(variant)
    full = np.asarray(full, dtype=np.float64)
    if variant == "full":
        return full
    if variant == "five":
        return np.concatenate((full[n:n + 1], full[-2 * (n - 1):]))
    if variant == "plus-random":
        rng = rng if rng is not None else np.random.default_rng()
        return np.concatenate((full, rng.uniform(-RANDOM_RANGE, RANDOM_RANGE, N_RANDOM_VARS)))
    a = full[0]                                   # dist(K1,C)
    b = full[n + m:2 * n + m - 1]                 # dist(Ki,C)
    c = full[1:n]                                 # dist(K1,Ki)
    denom = 2.0 * a * b
    cos = np.divide(a * a + b * b - c * c, denom, out=np.ones_like(b), where=denom > 1e-12)
    return np.concatenate((full, np.degrees(np.arccos(np.clip(cos, -1.0, 1.0)))))


def state_names(n: int, m: int, variant: str = "full") -> list[str]:
    """Human-readable names of the variables state_vars returns, in the same order."""
    _check_variant(variant)
    ks = range(2, n + 1)
    ts = range(1, m + 1)
    min_dist = [f"min_dist(K{i},T)" for i in ks]
    min_ang = [f"min_ang(K{i},K1,T)" for i in ks]
    if variant == "five":
        return ["dist(K1,T1)"] + min_dist + min_ang
    names = (["dist(K1,C)"] + [f"dist(K1,K{i})" for i in ks] + [f"dist(K1,T{j})" for j in ts]
             + [f"dist(K{i},C)" for i in ks] + [f"dist(T{j},C)" for j in ts] + min_dist + min_ang)
    if variant == "plus-angles":
        names += [f"ang(K1,C,K{i})" for i in ks]
    elif variant == "plus-random":
        names += [f"random{r}" for r in range(1, N_RANDOM_VARS + 1)]
    return names


def n_state_vars(n: int, m: int, variant: str = "full") -> int:
    """Length of the state vector for n keepers and m takers."""
    return len(state_names(n, m, variant))


def _cdiv(a: int, b: int) -> int:
    """C++ integer division (truncates toward zero), which the original widths formula uses."""
    q = abs(a) // abs(b)
    return q if (a >= 0) == (b > 0) else -q


def _code_widths_full(n: int, m: int) -> list[float]:
    """keeperStateRangesAndResolutions of the original code (keepaway 0.6
    ``WorldModelKeepaway.cc``)."""
    if n < 3 or m < 2:
        raise ValueError(f"the original code's tile widths need n >= 3 keepers and m >= 2 takers "
                         f"(got {n}v{m}); use --tile-widths paper")
    k_widths = [2.0 + _cdiv(i - 1, n - 2) for i in range(1, n)]
    t_widths = [3.0 + _cdiv(j - 1, m - 1) for j in range(m)]
    return ([2.0] + k_widths + t_widths + k_widths + [3.0] * m
            + [4.0] * (n - 1) + [10.0] * (n - 1))


def tile_widths(n: int, m: int, variant: str = "full", scheme: str = "paper") -> np.ndarray:
    """Tile width per state variable: paper (3 m / 10 degrees) or the original code's widths."""
    _check_variant(variant)
    if scheme not in TILE_WIDTH_SCHEMES:
        raise ValueError(f"unknown tile width scheme {scheme!r}; choose paper or code")
    if scheme == "paper":
        widths = [PAPER_ANGLE_WIDTH if ("ang" in name or "random" in name) else PAPER_DISTANCE_WIDTH
                  for name in state_names(n, m, variant)]
        return np.array(widths)
    full = _code_widths_full(n, m)
    if variant == "five":
        widths = [full[n]] + [4.0] * (n - 1) + [10.0] * (n - 1)
    else:
        extra = {"full": 0, "plus-angles": n - 1, "plus-random": N_RANDOM_VARS}[variant]
        widths = full + [10.0] * extra
    return np.array(widths)


def order_by_distance(points, origin) -> np.ndarray:
    """Indices of points sorted by increasing distance to origin (stable for ties)."""
    p = np.asarray(points, dtype=np.float64).reshape(-1, 2)
    d = np.hypot(p[:, 0] - origin[0], p[:, 1] - origin[1])
    return np.argsort(d, kind="stable")
