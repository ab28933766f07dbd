"""Plane geometry on complex numbers (x + iy): fast in CPython and free of allocation-heavy arrays.

Angles are in degrees, 0 = +x, positive towards +y, as in rcssserver.
"""

from __future__ import annotations

import math

from protocol.angles import wrap_deg

DEG = math.pi / 180.0
RAD = 180.0 / math.pi


def polar(r: float, deg: float) -> complex:
    """The vector of length ``r`` in direction ``deg``."""
    a = deg * DEG
    return complex(r * math.cos(a), r * math.sin(a))


def angle_of(z: complex) -> float:
    """Direction of ``z`` in degrees, in (-180, 180]."""
    return math.atan2(z.imag, z.real) * RAD


norm_angle = wrap_deg
"""``a`` folded into (-180, 180] (``protocol.angles.wrap_deg``, the players' rule)."""


def angle_at(vertex: complex, a: complex, b: complex) -> float:
    """Unsigned angle a-vertex-b in degrees, [0, 180] (arccos of the normalised dot product)."""
    u = a - vertex
    v = b - vertex
    nu = abs(u) * abs(v)
    if nu == 0.0:
        return 0.0
    c = (u.real * v.real + u.imag * v.imag) / nu
    return math.acos(max(-1.0, min(1.0, c))) * RAD


def in_cone(origin: complex, target: complex, p: complex, ratio: float) -> bool:
    """Whether ``p`` lies in the cone from ``origin`` to ``target`` (keepaway's pass-lane test).

    ``p`` counts when its projection on origin->target lies between them, it is nearer to the
    origin than the target is, and its perpendicular distance is below ``ratio`` times the
    projection's distance from the origin.
    """
    w = p - origin
    return any_in_cone(origin, target, ((w, abs(w)),), ratio)


def any_in_cone(origin: complex, target: complex, offsets, ratio: float) -> bool:
    """:func:`in_cone` for several points at once, given as ``(p - origin, abs(p - origin))``
    pairs: GetOpen tests the same takers against 25 targets and computes their offsets once."""
    d = target - origin
    ld = abs(d)
    if ld == 0.0:
        return False
    u = d / ld
    ux, uy = u.real, u.imag
    for w, lw in offsets:
        along = w.real * ux + w.imag * uy
        if 0.0 < along < ld and lw < ld and abs(w.imag * ux - w.real * uy) < ratio * along:
            return True
    return False
