"""Conformance: every capture from the real rcssserver 19 parses and re-encodes; shared capture readers."""

from __future__ import annotations

from pathlib import Path
from typing import Iterator, NamedTuple

CONF = Path("/work/shared/conformance")


class Line(NamedTuple):
    file: str
    lineno: int
    direction: str  # "<" server to client, ">" client to server
    port: int
    client: str | None
    message: bytes  # unescaped, without the stripped NUL
    flags: str  # "<SENT-WITHOUT-NUL>" or ""


def capture_files() -> list[Path]:
    return sorted(CONF.glob("*.txt"))


def read_capture(path: Path) -> Iterator[Line]:
    """Message lines of one capture: ``<t_ms> <dir> <port> [<client>:] <message>``."""
    for lineno, raw in enumerate(path.read_text(encoding="latin-1").splitlines(), 1):
        parts = raw.split(" ", 3)
        if len(parts) < 3 or parts[1] not in ("<", ">"):
            continue
        rest = parts[3] if len(parts) > 3 else ""
        client = None
        head, _, tail = rest.partition(" ")
        if head.endswith(":") and not head.startswith("("):
            client, rest = head[:-1], tail
        flags = ""
        for mark in ("<SENT-WITHOUT-NUL>", "<NO-NUL>"):
            if rest.endswith(" " + mark):
                rest, flags = rest[: -len(mark) - 1], mark
        yield Line(path.name, lineno, parts[1], int(parts[2]), client,
                   rest.replace("\\n", "\n").encode("latin-1"), flags)


def abbreviated(line: Line) -> bool:
    """The capture script shortened some long messages; those are not the real bytes."""
    return b"...<" in line.message and line.message.endswith(b">")
