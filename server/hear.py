"""The aural sensor: what each player hears (rcssserver ``src/audio.cpp``).

How the core uses it:

* ``referee(world, msg)`` -> ``[(player, datagram)]``: a referee message (play-mode change,
  ``goal_l_1``, ``training Keepaway 1`` ...) for every enabled player, to send at once:
  ``(hear T referee MSG)`` in every version.
* ``deliver(world)`` -> ``[(player, datagram)]``: call once per cycle right after the
  sense_bodies (rcssserver's ``Listener::newCycle`` in ``Stadium::doSendSenseBody``).  It takes
  the say events queued during the previous cycle, ``world.says`` (speaker, text) and
  ``world.coach_says`` (name, text) with name ``"referee"`` for the trainer and
  ``online_coach_left/right`` for online coaches, empties both queues and returns every hear
  datagram, stamped with the current cycle.  The hear capacities (``hear_cap_our/opp``) must
  already have been raised by this cycle's step (``hear_inc``, up to ``hear_max``).

Rules, per listener (v8+, rcssserver's ``AudioSenderPlayerv8``):

* coach messages first (trainer: ``(hear T coach "MSG")``; online coach CLang only to its own
  side), then the listener's own says ``(hear T self "MSG")``;
* other players' says are heard within ``audio_cut_dist`` (50 m); a side whose ``ear`` is off
  for both complete and partial messages is not heard at all;
* the messages are drawn one by one in random order (``world.rng_hear``), messages of the
  ``attentionto`` target first; a message is heard in full while the capacity for the speaker's
  team is >= ``hear_decay`` (each full message costs ``hear_decay``; with the defaults one full
  message per team per cycle), otherwise in the short form when partial hearing is on:
  teammate ``(hear T DIR our UNUM "MSG")`` / ``(hear T our UNUM)``, opponent
  ``(hear T DIR opp "MSG")`` / ``(hear T opp)``; DIR is the speaker's direction relative to the
  listener's **body**, truncated to whole degrees.

Clients before v8 get the old forms (v7 ``(hear T DIR "MSG")`` with rounded DIR, v1-v6
``(hear T DIR MSG)``, ``referee``/``online_coach_*`` instead of ``coach``) with the capacity
checked per message in arrival order.  rcssserver sends those immediately at say time with the
say's cycle; here they come with the next cycle's messages (a documented simplification: the
keepaway players are v12).  Distances are taken at delivery, after the step (rcssserver checks
them at say time, one step earlier).
"""

from __future__ import annotations

import math
from typing import Any

from protocol.messages import hear_text
from server.see_math import DEG2RAD, normalize_angle, rad2ideg, rad2ideg_round

_COACH_NAMES = {"online_coach_left": "l", "online_coach_right": "r"}


def _dgram(text: str) -> bytes:
    return (text + "\0").encode("latin-1", "replace")


def referee(world: Any, msg: str) -> list[tuple[Any, bytes]]:
    """``(hear T referee MSG)`` for every enabled player."""
    data = _dgram(hear_text("named", time=world.time, sender="referee", message=msg))
    return [(p, data) for p in world.players if p.enabled]


def _direction(listener: Any, speaker: Any) -> float:
    """Speaker direction relative to the listener's body (``angleFromBody``), radians."""
    dx = speaker.x - listener.x
    dy = speaker.y - listener.y
    th = math.atan2(dy, dx) if (dx != 0.0 or dy != 0.0) else 0.0
    return normalize_angle(th - listener.angle_body)


def _coach_lines(world: Any, p: Any) -> list[str]:
    out = []
    t = world.time
    for name, text in world.coach_says:
        side = _COACH_NAMES.get(name)
        if side is not None and text.startswith("("):
            if side == p.side:  # CLang goes to the coach's own team only
                out.append(hear_text("named", time=t, sender=name, message=text))
        elif p.version >= 7.0:
            out.append(hear_text("named_quoted", time=t, sender="coach" if side is None else name,
                                 message=text))
        else:
            out.append(hear_text("named", time=t, sender="referee" if side is None else name,
                                 message=text))
    return out


def _ear(p: Any, speaker: Any) -> tuple[bool, bool]:
    """(complete, partial) hearing switches of ``p`` for the speaker's side."""
    if speaker.side == p.side:
        return p.ear_our_full, p.ear_our_part
    return p.ear_opp_full, p.ear_opp_part


def _in_range(p: Any, speaker: Any, cut2: float) -> bool:
    dx = speaker.x - p.x
    dy = speaker.y - p.y
    return dx * dx + dy * dy <= cut2


def _take(pending: list[tuple[Any, str]], p: Any, rng: Any) -> tuple[Any, str]:
    """rcssserver's getMsg: the attentionto target's messages first, then any, at random."""
    if p.attention_side is not None:
        mine = [i for i, (s, _t) in enumerate(pending)
                if s.side == p.attention_side and s.unum == p.attention_unum]
        if mine:
            return pending.pop(mine[0] if len(mine) == 1 else mine[rng.randrange(len(mine))])
    return pending.pop(0 if len(pending) == 1 else rng.randrange(len(pending)))


def _listen_v8(world: Any, p: Any, heard: list[tuple[Any, str]], out: list[str]) -> None:
    t = world.time
    decay = world.sp.hear_decay
    rng = world.rng_hear
    while heard:
        s, text = _take(heard, p, rng)
        ours = s.team == p.team
        full_on, part_on = _ear(p, s)
        if (p.hear_cap_our if ours else p.hear_cap_opp) >= int(decay):
            if full_on:
                d = rad2ideg(_direction(p, s))
                if ours:
                    out.append(hear_text("our", time=t, dir=d, unum=s.unum, message=text))
                    p.hear_cap_our -= decay
                else:
                    out.append(hear_text("opp", time=t, dir=d, message=text))
                    p.hear_cap_opp -= decay
        elif part_on:
            out.append(hear_text("our_short", time=t, unum=s.unum) if ours
                       else hear_text("opp_short", time=t))


def _listen_old(world: Any, p: Any, heard: list[tuple[Any, str]], out: list[str]) -> None:
    t = world.time
    decay = world.sp.hear_decay
    for s, text in heard:
        ours = s.team == p.team
        if (p.hear_cap_our if ours else p.hear_cap_opp) < int(decay):
            continue
        a = _direction(p, s)
        if p.version >= 7.0:
            out.append(hear_text("player_quoted", time=t, dir=rad2ideg_round(a), message=text))
        else:
            out.append(hear_text("player", time=t, dir=rad2ideg(a), message=text))
        if ours:
            p.hear_cap_our -= decay
        else:
            p.hear_cap_opp -= decay


def deliver(world: Any) -> list[tuple[Any, bytes]]:
    """Every hear datagram of this cycle (see the module docstring); empties the queues."""
    says = world.says
    coach = world.coach_says
    if not says and not coach:
        return []
    cut = world.sp.audio_cut_dist
    cut2 = cut * cut
    result: list[tuple[Any, bytes]] = []
    for p in world.players:
        if not p.enabled:
            continue
        lines = _coach_lines(world, p) if coach else []
        new = p.version >= 7.0
        for s, text in says:
            if s is p:
                lines.append(hear_text("named_quoted" if new else "named", time=world.time,
                                       sender="self", message=text))
        heard = []
        for s, text in says:
            if s is p or not s.enabled or not _in_range(p, s, cut2):
                continue
            full_on, part_on = _ear(p, s)
            if p.version >= 8.0 and not full_on and not part_on:
                continue
            heard.append((s, text))
        if heard:
            (_listen_v8 if p.version >= 8.0 else _listen_old)(world, p, heard, lines)
        result.extend((p, _dgram(line)) for line in lines)
    says.clear()
    coach.clear()
    return result
