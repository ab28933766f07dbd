"""Rules profiles: which rcssserver the server plays as (``python -m server --rules NAME``).

``rcssserver19`` (the default) is rcssserver 19 as the rest of the server follows it.  ``2005``
is rcssserver 9.4.5, the server the keepaway paper's experiments ran on: its default values of
the parameters that keepaway touches and that changed since, its keepaway referee
(coach.rules.RULES_2005), no ball-stuck referee (9.4.5 has none), and its noise shapes (drawn
in a square, not in a disc).  Every value is read from 9.4.5's source; docs/rules-2005.md gives
each with its file.

The profile is our option, never a parameter: clients see only its parameter values, in
``server_param`` as rcssserver 9.4.5 would send its defaults.  The profile's values are applied
before the command line's ``server::`` overrides, which therefore still win.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from coach.rules import DEFAULT_PROFILE, KEEPAWAY_RULES, KeepawayRules


@dataclass(frozen=True, slots=True)
class ServerRules:
    """One rules profile of the server."""

    name: str
    keepaway: KeepawayRules
    params: dict[str, str] = field(default_factory=dict)
    """``server::`` parameter values the profile sets (before the command line's)."""
    square_noise: bool = False
    """Movement and kick noise uniform in a square (9.4.5's ``MPObject::noise`` and
    ``Player::kick``, two independent ``drand(-r, r)``) instead of rcssserver 19's disc
    (``drand(0, r)`` at ``drand(-pi, pi)``) and its ball-dependent kick noise."""

    def overrides(self) -> list[str]:
        """The profile's parameters as ``server::NAME=VALUE`` arguments."""
        return [f"server::{k}={v}" for k, v in self.params.items()]


PARAMS_2005 = {
    # src/param.h and src/serverparam.C (setDefaults) of rcssserver 9.4.5
    "ball_speed_max": "2.7",      # BALL_SPEED_MAX
    "player_speed_max": "1.2",    # PLAYER_SPEED_MAX
    "stamina_max": "4000",        # STAMINA_MAX
    "kick_rand": "0",             # KICK_RAND
    "catchable_area_l": "2",      # GOALIE_CATCHABLE_AREA_LENGTH
    "drop_ball_time": "200",      # DROP_TIME
    "min_dash_power": "-100",     # MINPOWER: NormalizeDashPower clamps to [minpower, maxpower]
    # no such parameter or rule in 9.4.5: the default type has no extra stamina
    # (hetroplayer.C: extra_stamina = extra_stamina_delta_min = 0), stamina has no capacity,
    # and there is no BallStuckRef (field.C registers FreeKick, Touch, Catch, Keepaway, Penalty)
    "extra_stamina": "0",
    "stamina_capacity": "-1",
    "ball_stuck_area": "0",
}

PROFILES: dict[str, ServerRules] = {
    "rcssserver19": ServerRules("rcssserver19", KEEPAWAY_RULES["rcssserver19"]),
    "2005": ServerRules("2005", KEEPAWAY_RULES["2005"], PARAMS_2005, square_noise=True),
}
"""Every profile by name; the names are coach.rules.PROFILES."""

DEFAULT = PROFILES[DEFAULT_PROFILE]
