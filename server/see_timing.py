"""View modes and when a player's ``see`` is due (``Player::change_view``, ``Player::synch_see``,
``src/stdtimer.cpp``, ``src/synctimer.cpp`` of rcssserver).

How the core uses this module:

* ``change_view(sp, player, width, quality)`` is the whole ``(change_view W [Q])`` command: it
  validates, sets ``view_width``/``view_quality``, bumps ``change_view_count`` and returns whether
  it was accepted (no reply either way).  It acts at once: a see sent later in the same cycle
  already uses the new cone.
* ``synch_see_on(player)`` is the ``(synch_see)`` command (and is applied automatically to v18+
  clients right after init); the core then replies ``(ok synch_see)``.
* Visual ticks.  rcssserver keeps one counter per player and runs ``visual_due`` on it:
  non-synch players on every visual tick of the timer (every ``send_step / 4`` = 37.5 ms of
  server time, on a 10 ms poll), synch-see players once per cycle right after sense_body
  (``synch_see_offset`` ms after the step).  ``visual_due`` says whether this tick sends a see;
  ``ticks_due`` runs several ticks at once, and ``sees_due`` does that for all the players of a
  cycle in one call (the synchronous server's hot path).  The counter (``Player.see_count``)
  starts at 0 when the client connects.
* ``cycle_schedule(sp)`` replays rcssserver's timer loop (10 ms poll, counters reset every
  ``lcm_step``) and returns, for each cycle of one lcm period, the events that follow the step in
  order, as ``(ms after the step, event)`` with events ``"tick"`` (non-synch visual tick),
  ``"synch_see"`` and, in synchronous mode, ``"think"`` (the moment the server sends think and
  waits for every done).  Entry ``i`` belongs to the ``i``-th step of the period, counting the
  steps the timer made since the server started (not ``World.time``, which stands still before
  kick-off): step number ``n`` (1-based) uses entry ``(n - 1) % len(schedule)``.
  ``first_schedule(sp)`` gives the events before the very first step.
  Default synchronous mode: ``[(0, synch_see), (20, tick), (50, tick), (60, think), (90, tick)]``,
  then ``[(0, synch_see), (30, tick), (60, think), (70, tick)]``, then
  ``[(0, tick), (0, synch_see), (40, tick), (60, think), (80, tick)]``: 8 ticks per 3 cycles, so
  a normal/high non-synch player sees in two cycles of every three.  In real-time mode the same
  offsets hold (without think) for an ideal 10 ms poll.
"""

from __future__ import annotations

import math
from typing import Any, Sequence

from server.see_math import DEG2RAD, RAD2DEG

WIDTHS = ("narrow", "normal", "wide")
QUALITIES = ("high", "low")

# width -> (factor of visible_angle, interval in visual ticks) for the 37.5 ms timer ...
_TIMER_MODE = {"narrow": (0.5, 2), "normal": (1.0, 4), "wide": (2.0, 8)}
# ... and for synch see (interval in cycles).  Factors as rcssserver writes them.
_SYNCH_MODE = {"narrow": (2.0 / 3.0, 1), "normal": (4.0 / 3.0, 2), "wide": (6.0 / 3.0, 3)}

TIMEDELTA = 10
"""rcssserver's timer poll interval (ms)."""


def view_angle(sp: Any, p: Any) -> float:
    """The player's full view cone in radians (``Player::visibleAngle``)."""
    factor = (_SYNCH_MODE if p.synch_see else _TIMER_MODE)[p.view_width][0]
    if factor == 0.5:
        return sp.visible_angle * DEG2RAD / 2.0
    return sp.visible_angle * DEG2RAD * factor


_INTERVAL = {(synch, width, quality): (_SYNCH_MODE[width][1] if synch
                                       else n // 2 if quality == "low" else n)
             for synch in (False, True) for width, (_f, n) in _TIMER_MODE.items()
             for quality in QUALITIES}
"""(synch_see, width, quality) -> visual ticks (timer mode) or cycles (synch see) between two
sees: low quality halves a timer-mode interval."""


def see_interval(p: Any) -> int:
    """Visual ticks (timer mode) or cycles (synch see) between two sees."""
    return _INTERVAL[p.synch_see, p.view_width, p.view_quality]


def change_view(sp: Any, p: Any, width: str, quality: str | None = None) -> bool:
    """``(change_view WIDTH [QUALITY])``; False (and nothing changes) when refused.

    Low quality is refused to synch-see players.  The one-argument form also sets high quality
    and keeps the focus direction inside the new cone, as rcssserver's overload does.
    """
    if width not in _TIMER_MODE:
        return False
    if quality is None:
        p.view_width = width
        p.view_quality = "high"
        half = view_angle(sp, p) * RAD2DEG * 0.5
        p.focus_dir = min(max(p.focus_dir, -half), half)
    else:
        if quality not in QUALITIES or (p.synch_see and quality != "high"):
            return False
        p.view_width = width
        p.view_quality = quality
    p.change_view_count += 1
    return True


def synch_see_on(p: Any) -> None:
    """``(synch_see)``: once per cycle, high quality only, wider cones."""
    p.synch_see = True
    p.view_quality = "high"


def visual_due(p: Any) -> bool:
    """One visual tick for ``p``: True when its see is to be sent now (counter reset)."""
    return ticks_due(p, 1) == 1


def ticks_due(p: Any, n: int) -> int:
    """``n`` visual ticks for ``p`` at once: how many sees they bring, the counter left as
    ``n`` calls of ``visual_due`` leave it (a counter at or above the interval, after a
    narrower view, sees at its next tick).  A player off the pitch gets none."""
    return sees_due((p,), n, n)[0]


def sees_due(players: Sequence[Any], ticks: int, synch_ticks: int) -> list[int]:
    """``ticks_due`` for each player of a cycle at once (one call a cycle, not two a player):
    ``ticks`` visual ticks for the timer's players, ``synch_ticks`` for the synch-see ones;
    0 for a player off the pitch, whose counter stays as it is."""
    out = []
    for p in players:
        synch = p.synch_see
        n = synch_ticks if synch else ticks
        if n <= 0 or not p.enabled:
            out.append(0)
            continue
        interval = _INTERVAL[synch, p.view_width, p.view_quality]
        c = p.see_count
        if c > interval - 1:
            c = interval - 1
        c += n
        p.see_count = c % interval
        out.append(c // interval)
    return out


def sees_of_event(ev: str, sessions: Sequence[Any], players: Sequence[Any],
                   coaches: Sequence[Any]) -> list[tuple[Any, bool]]:
    """Who is sent what at one visual event (a ``"tick"`` or ``"synch_see"``): (session, True)
    for a player's see, (session, False) for an eye-on coach's see_global (at synch see only),
    in sending order; ``sessions`` are the players' sessions, ``players`` their players, whose
    see counters move on (``sees_due``)."""
    synch = ev == "synch_see"
    due = sees_due(players, 0 if synch else 1, 1 if synch else 0)
    out = [(s, True) for s, n in zip(sessions, due) if n]
    if synch:
        out += [(s, False) for s in coaches]
    return out


def _timer_events(sp: Any, periods: int) -> list[tuple[float, str]]:
    """rcssserver's SyncTimer/StandardTimer loop for ``periods`` lcm periods, as (abs ms, event)."""
    sim = sp.simulator_step
    vis = sp.send_step * 0.25
    lcm = sp.lcm_step
    q_simt = lcm // sim
    q_sent = lcm // sp.send_step * 4
    synch = bool(sp.synch_mode)
    c_simt = c_sent = c_synch = c_synch_see = 1
    sent_synch_see = False
    out: list[tuple[float, str]] = []
    base = 0.0
    for _ in range(periods):
        lcmt = 0.0
        while True:
            lcmt += TIMEDELTA
            if lcmt >= sim * c_simt:
                out.append((base + lcmt, "step"))
                c_simt = 1 if q_simt <= c_simt else c_simt + 1
                sent_synch_see = False
            if lcmt >= vis * c_sent:
                out.append((base + lcmt, "tick"))
                c_sent = int(math.floor(lcmt / vis))
                c_sent = 1 if q_sent <= c_sent else c_sent + 1
            if not sent_synch_see and lcmt >= sim * (c_synch_see - 1) + sp.synch_see_offset:
                out.append((base + lcmt, "synch_see"))
                c_synch_see += 1
                sent_synch_see = True
            if synch and lcmt >= sim * (c_synch - 1) + sp.synch_offset:
                out.append((base + lcmt, "think"))
                c_synch += 1
            if lcmt >= lcm:
                c_synch = c_synch_see = 1
                break
        base += lcm
    return out


Events = list[tuple[int, str]]


def _segments(events: list[tuple[float, str]]) -> tuple[Events, list[Events]]:
    head: Events = []
    segs: list[Events] = []
    t0 = 0.0
    for t, ev in events:
        if ev == "step":
            segs.append([])
            t0 = t
        elif segs:
            segs[-1].append((round(t - t0), ev))
        else:
            head.append((round(t), ev))
    return head, segs


def cycle_schedule(sp: Any) -> list[Events]:
    """Events after each step of one lcm period, in steady state (see the module docstring)."""
    per = sp.lcm_step // sp.simulator_step
    _head, segs = _segments(_timer_events(sp, 3))
    return segs[per:2 * per]


def connection_counters(schedule: list[Events], interval: int) -> list[int]:
    """For each cycle of ``schedule``: the see counter at the start of the schedule of a player
    taken on in that cycle's think phase, with ``interval`` ticks between its sees.

    A synchronous rcssserver reads client datagrams only while it waits for the (done)s, and a
    new client's counter starts at 0, so a player's see phase is set by the cycle of the lcm
    period its init landed in: the ticks after that think phase count towards its first see.
    With the launcher's ``synch_offset`` 80, no player ever gets the phase whose sees are one
    before and one after a think phase.  Empty without think phases (real-time mode: an init is
    read at any poll)."""
    if not any(ev == "think" for cyc in schedule for _ms, ev in cyc):
        return []
    out = []
    for k, cyc in enumerate(schedule):
        evs = [ev for _ms, ev in cyc]
        ticks = evs[evs.index("think"):].count("tick") if "think" in evs else 0
        ticks += sum(ev == "tick" for later in schedule[k + 1:] for _ms, ev in later)
        out.append(ticks % interval)
    return out


def first_schedule(sp: Any) -> Events:
    """Events between server start and the first step."""
    return _segments(_timer_events(sp, 1))[0]
