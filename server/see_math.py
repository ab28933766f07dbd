"""rcssserver's numeric rules for sensors, in one place (``src/utility.h``, ``visualsenderplayer``).

The see, hear and fullstate senders must round exactly as the C++ server does, because clients
compare messages byte for byte and real world models are tuned to this quantisation:

* ``rint`` is C ``rint`` (round half to even) **keeping the sign of zero**: ``-0`` is a value the
  real server prints (e.g. ``DIST_CHG`` of a flag straight behind-left of a standing player).
* ``quantize(v, q) = rint(v / q) * q`` (``v`` unchanged when ``q < EPS``).
* ``normalize_angle`` maps to [-pi, pi] the way ``src/utility.h`` does (fmod only beyond 2 pi);
  it is ``protocol.angles``'.
* ``land_dist``/``obj_dist`` are ``QuantizeObservation::calcDistImpl``: the logarithmic
  quantisation of the true distance and of the distance from the focus point, averaged.
  When the focus point is the observer himself (every client before v18, and v18+ until
  ``change_focus``) the result depends only on ``rint(ln(d + EPS) / q)``, so it is memoised.
"""

from __future__ import annotations

import math

from protocol.angles import normalize_angle  # noqa: F401  (the senders import it from here)

EPS = 1e-10
RAD2DEG = 180.0 / math.pi
DEG2RAD = math.pi / 180.0
TWO_PI = 2.0 * math.pi
PI = math.pi

_log = math.log
_exp = math.exp
_copysign = math.copysign


def rint(x: float) -> float:
    """C ``rint``: nearest integer, ties to even, sign of zero kept (``rint(-0.3) == -0.0``)."""
    r = round(x)
    return float(r) if r else _copysign(0.0, x)


def quantize(v: float, q: float) -> float:
    """rcssserver's ``Quantize(v, q)``."""
    if q < EPS:
        return v
    r = round(v / q)
    return r * q if r else _copysign(0.0, v) * q


def rad2ideg_round(a: float) -> int:
    """``Rad2IDegRound``: directions for v7+ clients."""
    return round(a * RAD2DEG)


def rad2ideg(a: float) -> int:
    """``Rad2IDeg`` (truncation): directions for v1-v6 clients and hear directions."""
    return int(a * RAD2DEG)


def _qd(x: float, q: float) -> float:
    return _exp(quantize(_log(x + EPS), q))


def noisy_dist(d: float, f: float, q: float) -> float:
    """``calcDistImpl``: true distance ``d``, distance ``f`` from the focus point, step ``q``."""
    observed = d - ((f - _qd(f, q)) + (d - _qd(d, q))) / 2.0
    return quantize(observed if observed > 0.0 else 0.0, 0.1)


class SelfFocusDist:
    """Memoised ``noisy_dist(d, d, q)`` (focus point = observer) for one log step ``q``.

    With f == d, ``d - ((d - qd) + (d - qd)) / 2`` is exactly ``qd`` in IEEE arithmetic (the
    difference is exact by Sterbenz' lemma), so the result is a function of ``rint(ln(d+EPS)/q)``
    alone; ``get`` returns it together with its ``%g`` text, and ``cache`` maps that key to the
    pair for callers that already hold the key's inputs (the hot loops of ``server.see``).
    """

    __slots__ = ("q", "cache")

    def __init__(self, q: float) -> None:
        self.q = q
        self.cache: dict[int, tuple[float, str]] = {}

    def get(self, d: float) -> tuple[float, str]:
        if self.q < EPS:  # no quantisation (quantize_step 0: the paper's noise-free vision)
            v = quantize(_exp(_log(d + EPS)), 0.1)
            return v, "%g" % v
        k = round(_log(d + EPS) / self.q)
        hit = self.cache.get(k)
        if hit is None:
            v = quantize(_exp(k * self.q), 0.1)
            hit = (v, "%g" % v)
            self.cache[k] = hit
        return hit


INT_TEXT: tuple[str, ...] = tuple(str(i) for i in range(-360, 361))
"""``INT_TEXT[i + 360]`` is ``str(i)`` for every direction a see can carry."""


def itext(i: int) -> str:
    """Text of an integer direction, from the table when it is in range."""
    return INT_TEXT[i + 360] if -360 <= i <= 360 else str(i)
