"""Same messages in, same commands out: recorded games replayed through today's keeper and taker.

tests/data/player_replay.json.xz holds 1500 cycles of what keeper 1 and taker 1 received in a
3v2 game on our server (synchronous, coach referee) and the datagrams the players' code answered
them with when the recording was made (``bench/bench_player.py --write-fixture``).  A speed change
must leave every byte of them as it was; a change meant to alter behaviour regenerates the file.
"""

from __future__ import annotations

import json
import lzma
from pathlib import Path

import pytest

from player import replay as rp

FIXTURE = Path(__file__).resolve().parent / "data" / "player_replay.json.xz"


@pytest.fixture(scope="module")
def recorded() -> dict:
    with lzma.open(FIXTURE, "rt") as f:
        return json.load(f)


def _check(client: rp.ReplayClient, messages: list[str], expected: list[str]) -> None:
    got = rp.commands(client, messages)
    assert len(got) == len(expected)
    for i, (g, e) in enumerate(zip(got, expected)):
        assert g == e, f"datagram {i} differs: {g!r} != {e!r}"


@pytest.mark.timeout(60)
@pytest.mark.parametrize("policy", ["handcoded:None", "random:3"])
def test_keeper_answers_as_recorded(recorded, policy):
    name, _, seed = policy.partition(":")
    rec = recorded["keeper"]
    _check(rp.keeper(name, None if seed == "None" else int(seed)), rec["messages"],
           rec["commands"][policy])


@pytest.mark.timeout(60)
def test_taker_answers_as_recorded(recorded):
    rec = recorded["taker"]
    _check(rp.taker("handcoded"), rec["messages"], rec["commands"]["handcoded:None"])


def test_the_recording_exercises_every_skill(recorded):
    """The fixture is worth comparing only if it covers kicks, dashes, turns and neck turns."""
    for who, policy in (("keeper", "handcoded:None"), ("keeper", "random:3"),
                        ("taker", "handcoded:None")):
        cmds = recorded[who]["commands"][policy]
        assert len(cmds) >= 1500
        for verb in ("(kick ", "(dash ", "(turn ", "(turn_neck "):
            assert sum(verb in c for c in cmds) >= 20, (who, policy, verb)
