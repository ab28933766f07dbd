"""The landmark table against rcssserver's ``src/landmarkreader.cpp`` defaults and the captured see
messages."""

import re
from pathlib import Path

from protocol.landmarks import BY_NAME, FLAGS, GOALS, LINES
from tests.shared import CONFORMANCE

TABLE = Path(__file__).resolve().parent / "data" / "landmarks_rcssserver19.tsv"


def test_flags_match_rcssserver_table_in_order() -> None:
    rows = [line.split("\t") for line in TABLE.read_text().splitlines() if not line.startswith("#")]
    assert len(rows) == 55
    got = [(f.name, f.long_name, f.x, f.y, f.version) for f in FLAGS]
    assert got == [(s, l, float(x), float(y), int(v)) for _n, s, l, x, y, v in rows]


def test_lookup_lines_goals() -> None:
    assert BY_NAME["f c t"] is BY_NAME["flag c t"]
    assert BY_NAME["l b"].value == 34.0 and BY_NAME["line l"].axis == "x"
    assert [g.name for g in GOALS] == ["g r", "g l"]
    assert [ln.name for ln in LINES] == ["l l", "l r", "l t", "l b"]


def test_every_captured_flag_name_is_known() -> None:
    names = set()
    for path in CONFORMANCE.glob("*.txt"):
        for line in path.read_text(encoding="latin-1").splitlines():
            if "(see " in line:
                for m in re.finditer(r"\(\((f|g|l)( [a-z0-9 ]+)?\)", line):
                    names.add(m.group(1) + (m.group(2) or ""))
    names.discard("f")  # close flags without name: (F), handled by the see parser
    assert names and names <= set(BY_NAME)
