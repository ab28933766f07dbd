"""Protocol benchmark: typed see / sense_body parsing and see formatting, against a naive reference.

Run: .venv/bin/python bench/bench_protocol.py   (about 10 s)

The messages come from the real rcssserver 19 captures (the conformance directory beside the
repository): the largest captured see (a v15 player before kick-off), and a ~1.5 KB see assembled
from captured objects (every flag of that see, the ball and captured player entries: about what a
player sees of a full game): without players' marks, with ``k`` marks (kicked last cycle, common in
keepaway) and with ``t`` marks (tackling, rare: they take a second decoding pass).  The naive
reference is a plain regular-expression tokenizer building nested lists, measured in the same run.
Figures are the best of 7 repeats in CPU time of this process (``time.process_time``), which other
load on the shared cores affects much less than wall time; the load average is printed first.
"""

from __future__ import annotations

import os
import re
import sys
import time
import timeit
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from protocol.see import parse_see  # noqa: E402
from protocol.sense_body import format_sense_body, parse_sense_body  # noqa: E402
from protocol.sexp import parse  # noqa: E402
from tests.shared import CONFORMANCE as CONF  # noqa: E402


def captured(prefix: bytes) -> list[bytes]:
    out = []
    for path in sorted(CONF.glob("*.txt")):
        for line in path.read_text(encoding="latin-1").splitlines():
            parts = line.split(" ", 3)
            if len(parts) == 4 and parts[1] == "<":
                msg = parts[3]
                head, _, tail = msg.partition(" ")
                if head.endswith(":") and not head.startswith("("):
                    msg = tail
                if msg.startswith(prefix.decode()):
                    out.append(msg.encode("latin-1") + b"\0")
    return out


_TOKEN = re.compile(rb'\(|\)|"[^"]*"|[^\s()"]+')


def naive_parse(data: bytes) -> list:
    """Reference: regex tokens -> nested lists, numbers converted with int()/float()."""
    stack: list[list] = [[]]
    for tok in _TOKEN.findall(data.rstrip(b"\0")):
        if tok == b"(":
            stack.append([])
        elif tok == b")":
            done = stack.pop()
            stack[-1].append(done)
        else:
            try:
                stack[-1].append(int(tok))
            except ValueError:
                try:
                    stack[-1].append(float(tok))
                except ValueError:
                    stack[-1].append(tok.decode("latin-1"))
    return stack[0]


def compose(objects: list[bytes], players: list[bytes]) -> bytes:
    """A see of captured objects: the given ones, then captured player entries up to ~1.5 KB."""
    objects = list(objects)
    for p in players:
        objects.append(p)
        data = b"(see 0 " + b" ".join(objects + [b"((l r) 62.8 90)"]) + b")\0"
        if len(data) >= 1500:
            return data
    return data


def best_us(fn, arg, number: int) -> float:
    """Best of 7 repeats, in CPU microseconds of this process (time.process_time), so that other
    processes on the shared cores do not inflate the figure."""
    return min(timeit.repeat(lambda: fn(arg), number=number, repeat=7, timer=time.process_time)) / number * 1e6


def main() -> None:
    print(f"load average: {os.getloadavg()[0]:.2f} (2 cores shared; figures are provisional)")
    sees = captured(b"(see ")
    largest = max(sees, key=len)
    flags = re.findall(rb"\(\([fg][^()]*\)[^()]*\)", largest)
    ball = next(m for s in sees for m in re.findall(rb"\(\(b\)[^()]*\)", s))
    players = sorted({m for s in sees for m in re.findall(rb'\(\(p "[^"]*" \d+[^)]*\)[^()]*\)', s)})
    plain = [p for p in players if not p.endswith((b" t)", b" k)"))]
    kicked = [p for p in players if p.endswith(b" k)")]
    tackling = [p for p in players if p.endswith(b" t)")]
    full = compose(flags + [ball], plain)
    full_k = compose(flags + [ball], kicked + plain)
    full_t = compose(flags + [ball], tackling + plain)
    sense = max(captured(b"(sense_body "), key=len)

    rows = []
    for label, msg in ((f"see {len(largest) - 1} B (largest captured)", largest),
                       (f"see {len(full) - 1} B (captured objects)", full),
                       (f"see {len(full_k) - 1} B (captured, with k marks)", full_k),
                       (f"see {len(full_t) - 1} B (captured, with t marks)", full_t)):
        n_obj = len(parse_see(msg).objects)
        typed = best_us(parse_see, msg, 3000)
        naive = best_us(naive_parse, msg, 1000)
        rows.append((f"parse {label}, {n_obj} objects -> typed", typed, naive))
        if msg is full:
            rows.append(("  exact sexp.parse of the same (generic lists)", best_us(parse, msg, 300), naive))
    see = parse_see(full)
    rows.append((f"format see {len(full) - 1} B from typed objects", best_us(lambda s: s.format(), see, 3000), None))
    sb = parse_sense_body(sense)
    rows.append((f"parse sense_body {len(sense) - 1} B -> typed", best_us(parse_sense_body, sense, 5000),
                 best_us(naive_parse, sense, 3000)))
    rows.append(("format sense_body (v15 layout)", best_us(lambda b: format_sense_body(b, 15), sb, 5000), None))

    print(f"{'operation':62} {'us/msg':>8} {'naive us':>9} {'speed-up':>8}")
    for label, us, ref in rows:
        extra = f"{ref:9.1f} {ref / us:7.1f}x" if ref else ""
        print(f"{label:62} {us:8.1f} {extra}")
    label, target, ref = next(r for r in rows if "(captured objects)" in r[0])
    print(f"target: parse a ~1.5 KB see <= 15 us and >= 3x the naive reference: "
          f"{target:.1f} us, {ref / target:.1f}x -> {'MET' if target <= 15 and ref / target >= 3 else 'NOT MET'}")

if __name__ == "__main__":
    main()
