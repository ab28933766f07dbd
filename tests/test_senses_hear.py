"""hear: the says of see_scene_v15.txt against rcssserver's hear messages, and the rules."""

from __future__ import annotations

import random
import re

from server.hear import deliver, referee
from tests.test_senses_see_conformance import CAPTURE, PLACEMENT, build_world


def captured_hears() -> dict[str, dict[str, str]]:
    """say text -> {client: hear message} for the three says of the scene (players only)."""
    out: dict[str, dict[str, str]] = {}
    for line in CAPTURE.read_text().splitlines():
        if line.startswith("#"):
            continue
        parts = line.split(" ", 4)
        if len(parts) == 5 and parts[1] == "<" and parts[4].startswith("(hear "):
            client = parts[3].rstrip(":")
            m = re.search(r'"([^"]*)"\)$', parts[4])
            if client in PLACEMENT and m:
                out.setdefault(m.group(1), {})[client] = parts[4]
    return out


def _ready(w):
    for p in w.players:
        p.hear_cap_our = p.hear_cap_opp = w.sp.hear_max


def test_scene_says_match_rcssserver():
    captured = captured_hears()
    assert set(captured) == {"hello", "takers1", "oldtaker"}
    speakers = {"hello": "K2", "takers1": "T1", "oldtaker": "T3"}
    for text, speaker in speakers.items():
        w, players = build_world()
        _ready(w)
        w.says.append((players[speaker], text))
        by_client = {c: p for c, p in players.items()}
        ours = {next(c for c, q in by_client.items() if q is p): data.decode().rstrip("\0")
                for p, data in deliver(w)}
        assert ours == captured[text], text
        assert not w.says


def test_one_full_message_per_team_then_short_forms():
    w, players = build_world()
    _ready(w)
    k1, k2, k3, t1 = players["K1"], players["K2"], players["K3"], players["T1"]
    w.says += [(k2, "a"), (k3, "b"), (t1, "c")]
    heard = [d.decode().rstrip("\0") for p, d in deliver(w) if p is k1]
    full_ours = [h for h in heard if re.fullmatch(r'\(hear 0 -?\d+ our [23] "[ab]"\)', h)]
    short_ours = [h for h in heard if re.fullmatch(r"\(hear 0 our [23]\)", h)]
    opp = [h for h in heard if " opp" in h]
    assert len(full_ours) == 1 and len(short_ours) == 1
    assert opp == ['(hear 0 15 opp "c")']
    assert k1.hear_cap_our == 0 and k1.hear_cap_opp == 0


def test_the_message_heard_in_full_is_random_unless_attention_is_set():
    seen = set()
    for seed in range(30):
        w, players = build_world()
        w.rng_hear = random.Random(seed)
        _ready(w)
        w.says += [(players["K2"], "a"), (players["K3"], "b")]
        for p, d in deliver(w):
            if p is players["K1"] and b'"' in d:
                seen.add(d)
    assert len(seen) == 2
    for seed in range(10):
        w, players = build_world()
        w.rng_hear = random.Random(seed)
        _ready(w)
        players["K1"].attention_side, players["K1"].attention_unum = "l", 3
        w.says += [(players["K2"], "a"), (players["K3"], "b")]
        full = [d for p, d in deliver(w) if p is players["K1"] and b'"' in d]
        assert full == [b'(hear 0 -19 our 3 "b")\0']


def test_ear_off_and_audio_cut_dist():
    w, players = build_world()
    _ready(w)
    k1 = players["K1"]
    k1.ear_opp_full = k1.ear_opp_part = False
    k1.ear_our_full = False
    w.says += [(players["K2"], "x"), (players["T1"], "y")]
    # rcssserver's quirk: with capacity left but complete hearing off, nothing at all arrives
    assert not [d for p, d in deliver(w) if p is k1]
    k1.hear_cap_our = 0
    w.says += [(players["K2"], "x"), (players["T1"], "y")]
    assert {d for p, d in deliver(w) if p is k1} == {b"(hear 0 our 2)\0"}
    w, players = build_world()
    _ready(w)
    w.says.append((players["T3"], "far"))  # K1 at (-10, 0) is 60.2 m from T3 at (50, 5)
    assert all(p is not players["K1"] for p, _d in deliver(w))


def test_old_versions_and_coach_and_referee():
    w, players = build_world()
    _ready(w)
    k4 = players["K4"]
    k4.version = 7.0
    w.says.append((players["K2"], "hi"))
    w.coach_says.append(("referee", "go"))
    w.coach_says.append(("online_coach_right", '(freeform "t")'))
    got = {p: [] for p in players.values()}
    for p, d in deliver(w):
        got[p].append(d.decode().rstrip("\0"))
    assert got[k4] == ['(hear 0 coach "go")', '(hear 0 54 "hi")']
    assert got[players["T1"]][:2] == ['(hear 0 coach "go")', '(hear 0 online_coach_right (freeform "t"))']
    assert '(hear 0 online_coach_right (freeform "t"))' not in got[players["K1"]]
    assert got[players["K2"]] == ['(hear 0 coach "go")', '(hear 0 self "hi")']
    k4.version = 5.0
    _ready(w)
    w.says.append((players["K2"], "hi"))
    assert [d for p, d in deliver(w) if p is k4] == [b"(hear 0 54 hi)\0"]
    msgs = referee(w, "training Keepaway 1")
    assert len(msgs) == 7 and {d for _p, d in msgs} == {b"(hear 0 referee training Keepaway 1)\0"}
