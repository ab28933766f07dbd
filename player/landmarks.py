"""Flag and line positions keyed by the name inside a see item, e.g. ``"f r t 10"``."""

from __future__ import annotations

from protocol.landmarks import FLAGS as _FLAGS, LINES as _LINES

FLAGS: dict[str, complex] = {}
"""Short (v6+) and long (v1-v5) names -> position."""
for _f in _FLAGS:
    FLAGS[_f.name] = FLAGS[_f.long_name] = complex(_f.x, _f.y)

LINES: dict[str, tuple[str, float]] = {}
"""``"l t"`` / ``"line t"`` -> (axis, value): the line is x = value or y = value."""
for _l in _LINES:
    LINES[_l.name] = LINES[_l.long_name] = (_l.axis, _l.value)
