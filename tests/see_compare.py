"""Comparing our see messages with captured rcssserver ones, object by object.

rcssserver leaves some optional fields out at random (the change fields of moving objects and
the team or number of far players), so a captured object must equal ours with every optional
field kept (``KEEP``), ours with every optional field dropped (``DROP``), or, for a player, the
intermediate "team known, number unknown" form; everything else is compared byte for byte.
"""

from __future__ import annotations

import re


class ConstRng:
    """``random()`` always returns ``u``: 0.0 drops every optional field, ~1 keeps them all."""

    def __init__(self, u: float) -> None:
        self.u = u

    def random(self) -> float:
        return self.u

    def gauss(self, mu: float, sigma: float) -> float:
        return mu


KEEP = ConstRng(1.0 - 1e-12)
DROP = ConstRng(0.0)


def split_objects(see: str) -> list[str]:
    """Top-level object texts of a see message: ``((f c) 10 0 0 0)`` ..."""
    body = see.rstrip("\0")
    assert body.startswith("(see ") and body.endswith(")")
    inner = body[5:-1]
    objs, depth, start = [], 0, None
    for i, ch in enumerate(inner):
        if ch == "(":
            if depth == 0:
                start = i
            depth += 1
        elif ch == ")":
            depth -= 1
            if depth == 0:
                objs.append(inner[start:i + 1])
    return objs


_FULL = re.compile(r'^\(\(p "([^"]+)" \d+(?: goalie)?\) (.*)\)$')


def team_only(full: str) -> str | None:
    """The "(p TEAM)" form rcssserver sends when it drops a player's number."""
    m = _FULL.match(full)
    if not m:
        return None
    fields = m.group(2).split()
    keep = fields[:2] if len(fields) >= 6 else fields[:1]  # high: dist dir; low: dir
    return '((p "%s") %s)' % (m.group(1), " ".join(keep))


def object_errors(captured: str, keep: str, drop: str, where: str) -> tuple[bool, list[str]]:
    """(byte-identical with everything kept, mismatches) of one captured see against ours."""
    got, k_objs, d_objs = split_objects(captured), split_objects(keep), split_objects(drop)
    if len(got) != len(k_objs):
        return False, [f"{where}: {len(got)} objects captured, {len(k_objs)} ours:\n"
                       f"  theirs {captured}\n  ours   {keep}"]
    exact, errors = True, []
    for c, k, d in zip(got, k_objs, d_objs):
        if c == k:
            continue
        exact = False
        if c == d or (d.startswith("((p) ") and c == team_only(k)):
            continue
        errors.append(f"{where}: captured {c} ours {k} / {d}")
    return exact, errors
