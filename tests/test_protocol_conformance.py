"""Conformance: every capture from the real rcssserver 19 parses and re-encodes; shared capture readers."""

from __future__ import annotations

from pathlib import Path
from typing import Iterator, NamedTuple
from tests.shared import CONFORMANCE

CONF = CONFORMANCE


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


# ---------------------------------------------------------------- tests

import pytest  # noqa: E402

from protocol.messages import Hear, parse_server_message  # noqa: E402
from protocol.params import PlayerParam, PlayerType, ServerParam  # noqa: E402
from protocol.see import See, SeeGlobal, _parse_exact, parse_see, parse_see_global  # noqa: E402
from protocol.sense_body import SenseBody, format_sense_body, parse_sense_body  # noqa: E402
from protocol.sexp import encode, parse  # noqa: E402
from tests.test_protocol_see import unsigned_zero  # noqa: E402

_TEXT = [f for f in capture_files()]


def _server_lines():
    for f in _TEXT:
        for line in read_capture(f):
            if line.direction == "<" and not abbreviated(line) and line.message.startswith(b"("):
                yield line


def test_every_captured_datagram_parses_and_reencodes() -> None:
    """Every text datagram in every capture parses; exact re-encoding is checked on the typed forms below."""
    n = 0
    for f in _TEXT:
        for line in read_capture(f):
            if abbreviated(line) or not line.message.strip():
                continue
            if not line.message.lstrip().startswith(b"("):
                continue  # deliberately malformed client input, tested in test_protocol_commands
            try:
                exprs = parse(line.message)
            except Exception:
                if line.direction == "<":
                    raise
                continue  # malformed client input is meant to fail (with ProtocolError, see the fuzz test)
            if line.direction == "<":
                assert parse(encode(*exprs)) == exprs, line  # the generic codec loses nothing
            n += 1
    assert n > 5000


def test_every_server_message_has_its_typed_form() -> None:
    kinds: dict[str, int] = {}
    for line in _server_lines():
        msg = parse_server_message(line.message)
        name = type(msg).__name__
        kinds[name] = kinds.get(name, 0) + 1
        if isinstance(msg, (See, SeeGlobal)):
            exact = (parse_see if isinstance(msg, See) else parse_see_global)(line.message, exact=True)
            assert exact.format(nul=False) == line.message, line
            assert msg.format(nul=False) == unsigned_zero(line.message), line
        elif isinstance(msg, Hear) or hasattr(msg, "text"):
            assert msg.format(nul=False) == line.message, line
        if isinstance(msg, SenseBody):
            for v in range(1, 20):
                try:
                    if format_sense_body(parse_sense_body(line.message, v), v, nul=False) == line.message:
                        break
                except Exception:
                    continue
            else:
                pytest.fail(f"no version re-encodes {line}")
    for kind in ("See", "SeeGlobal", "SenseBody", "Hear", "FullState", "Think", "Ok", "Error", "Warning", "InitReply",
                 "Reconnect", "ScoreReply", "ServerParam", "PlayerParam", "PlayerType"):
        assert kinds.get(kind, 0) > 0, kind


def test_fast_see_path_equals_exact_path_on_captures() -> None:
    n = 0
    for line in _server_lines():
        if line.message.startswith(b"(see "):
            assert parse_see(line.message) == _parse_exact(line.message, See, False)
            n += 1
    assert n > 900


def test_captured_params_round_trip_through_typed_messages() -> None:
    """Each captured parameter message is what our formatter prints for some client version."""
    versions = (999,) + tuple(range(19, 6, -1))
    n = 0
    for line in _server_lines():
        m = line.message
        for head, cls in ((b"(server_param", ServerParam), (b"(player_param", PlayerParam),
                          (b"(player_type", PlayerType)):
            if m.startswith(head):
                msg = cls.from_message(m)
                assert any(msg.format(v, nul=False) == m for v in versions), line
                n += 1
    assert n > 300
