"""Compare two keepaway run directories: are they the same game, and where do they part?

    .venv/bin/python tools/det_compare.py RUN_A RUN_B

Reads each run's ``keepaway.kwy`` and, when present, ``game.rcg`` (``--game-log``) and
``game.rcl`` (``--server-arg text_logging=true --server-arg text_log_dir=RUN
--server-arg text_log_fixed=true --server-arg text_log_fixed_name=game``).  Prints the first
differing episode, the first differing cycle of the game log (and which objects differ in it),
the start-up of each run from the text log (the stoppage step of each client's first datagram
and of the first play_on: time stands at 0 before kick-off, so these count the pre-kick-off
steps) and the first differing command.  Lines that name the run (ports, directories, the
result line's date) are left out of the comparison.  Exit status 0 if everything compared is
identical, 1 if not.
"""

from __future__ import annotations

import re
import sys
from pathlib import Path

from launch.kwy import read_kwy

_GAME = ("(show ", "(playmode ", "(team ")
_OBJ = re.compile(r"\(\((b|[lr] \d+)\)")


def episodes(path: Path) -> list[tuple]:
    """The ``.kwy`` episodes as (number, start, end, duration, code), by the project's reader."""
    k = read_kwy(path)
    return list(zip(k.numbers, k.starts, k.ends, k.durations, k.codes))


def kwy_diff(a: Path, b: Path) -> str:
    ea, eb = episodes(a), episodes(b)
    for i, (x, y) in enumerate(zip(ea, eb)):
        if x != y:
            return (f"kwy: episodes differ from episode {x[0]}: {x[1]}-{x[2]} {x[-1]} "
                    f"vs {y[1]}-{y[2]} {y[-1]} ({i} identical before)")
    n = min(len(ea), len(eb))
    return f"kwy: identical ({n} episodes compared; {len(ea)} vs {len(eb)} in the files)"


def _game_lines(path: Path) -> list[str]:
    with open(path, encoding="latin-1") as f:
        return [line.rstrip("\n") for line in f if line.startswith(_GAME)]


def _objects(show: str) -> dict[str, str]:
    """A show line's objects by name ('b', 'l 1', ...) -> their text."""
    marks = [(m.start(), m.group(1)) for m in _OBJ.finditer(show)]
    ends = [s for s, _ in marks[1:]] + [len(show)]
    return {name: show[s:e] for (s, name), e in zip(marks, ends)}


def _cycle(line: str) -> int:
    try:
        return int(line.split(" ", 2)[1])
    except (IndexError, ValueError):
        return -1


def rcg_diff(a: Path, b: Path) -> str:
    """The game lines of the cycles both logs hold in full (the shorter run's last cycle and
    the lines written at its shutdown are left out)."""
    la, lb = _game_lines(a), _game_lines(b)
    end = min(_cycle(la[-1]) if la else 0, _cycle(lb[-1]) if lb else 0)
    la = [x for x in la if _cycle(x) < end]
    lb = [x for x in lb if _cycle(x) < end]
    for x, y in zip(la, lb):
        if x != y:
            head = x.split(" ", 2)[:2]
            oa, ob = _objects(x), _objects(y)
            names = [k for k in oa if oa.get(k) != ob.get(k)]
            detail = "; ".join(f"{k}: {oa.get(k, '')[:120]} | {ob.get(k, '')[:120]}"
                               for k in names[:3])
            return f"rcg: first difference at {' '.join(head)}: {', '.join(names)}\n  {detail}"
    return f"rcg: identical ({min(len(la), len(lb))} lines compared; {len(la)} vs {len(lb)})"


def _rcl(path: Path) -> list[tuple[str, str]]:
    out = []
    with open(path, encoding="latin-1") as f:
        for line in f:
            stamp, _, msg = line.rstrip("\n").partition("\t")
            out.append((stamp, msg))
    return out


def startup(rcl: list[tuple[str, str]]) -> str:
    """Stoppage step (at time 0) of each client's first datagram and of the first play_on."""
    first: dict[str, str] = {}
    for stamp, msg in rcl:
        if not stamp.startswith("0,"):
            break
        who = msg.split(":", 1)[0].replace("Recv ", "") if msg.startswith("Recv ") else msg
        first.setdefault(who, stamp)
    return ", ".join(f"{k} {v}" for k, v in first.items())


def rcl_diff(a: Path, b: Path) -> str:
    ra, rb = _rcl(a), _rcl(b)
    lines = [f"start-up A: {startup(ra)}", f"start-up B: {startup(rb)}"]
    pa = [x for x in ra if not x[0].startswith("0,")]
    pb = [x for x in rb if not x[0].startswith("0,")]
    for x, y in zip(pa, pb):
        if x != y:
            lines.append(f"rcl: first differing command after kick-off: {x[0]} {x[1][:100]} | "
                         f"{y[0]} {y[1][:100]}")
            break
    else:
        lines.append(f"rcl: identical after kick-off ({min(len(pa), len(pb))} lines compared)")
    return "\n".join(lines)


def main(argv: list[str]) -> int:
    if len(argv) != 2:
        print(__doc__.split("\n\n")[1], file=sys.stderr)
        return 2
    a, b = Path(argv[0]), Path(argv[1])
    missing = [str(d / "keepaway.kwy") for d in (a, b) if not (d / "keepaway.kwy").is_file()]
    if missing:
        print(f"no episode log: {', '.join(missing)}", file=sys.stderr)
        return 2
    out = [kwy_diff(a / "keepaway.kwy", b / "keepaway.kwy")]
    if (a / "game.rcg").exists() and (b / "game.rcg").exists():
        out.append(rcg_diff(a / "game.rcg", b / "game.rcg"))
    if (a / "game.rcl").exists() and (b / "game.rcl").exists():
        out.append(rcl_diff(a / "game.rcl", b / "game.rcl"))
    text = "\n".join(out)
    print(text)
    verdicts = [line for line in text.splitlines() if line.startswith(("kwy", "rcg", "rcl"))]
    return 0 if all(": identical" in line for line in verdicts) else 1


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
