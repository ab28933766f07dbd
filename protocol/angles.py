"""Angle normalisation: one definition of each rule the project uses.

* :func:`normalize_angle` is rcssserver's ``normalize_angle`` (``src/utility.h``), radians into
  [-pi, pi], ``fmod`` only beyond a full turn; :func:`normalize_deg` is the same rule in degrees.
  Everything the server computes or prints uses these.
* :func:`wrap_deg` folds degrees into (-180, 180] (``fmod`` always): the players' rule.  It
  differs from :func:`normalize_deg` at -180 (it gives 180) and in the sign of a zero result
  (``wrap_deg(-360.0)`` is ``-0.0``), so the two are kept apart, each where its results are
  relied upon bit for bit.
"""

from __future__ import annotations

from math import fmod, pi

__all__ = ["normalize_angle", "normalize_deg", "wrap_deg"]

_PI = pi
_TWO_PI = 2.0 * pi


def normalize_angle(a: float) -> float:
    """rcssserver's ``normalize_angle``: radians into [-pi, pi]."""
    if a > _TWO_PI or a < -_TWO_PI:
        a = fmod(a, _TWO_PI)
    if a < -_PI:
        a += _TWO_PI
    if a > _PI:
        a -= _TWO_PI
    return a


def normalize_deg(a: float) -> float:
    """rcssserver's ``normalize_angle`` on degrees: into [-180, 180]."""
    if a > 360.0 or a < -360.0:
        a = fmod(a, 360.0)
    if a < -180.0:
        a += 360.0
    elif a > 180.0:
        a -= 360.0
    return a


def wrap_deg(a: float) -> float:
    """Degrees folded into (-180, 180]."""
    a = fmod(a, 360.0)
    if a > 180.0:
        a -= 360.0
    elif a <= -180.0:
        a += 360.0
    return a
