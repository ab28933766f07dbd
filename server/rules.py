"""Rules profiles: which rcssserver the server plays as (``python -m server --rules NAME``).

``rcssserver19`` (the default) is rcssserver 19 as the rest of the server follows it.
``2005`` is rcssserver 9.4.5, the server the keepaway players were released for (the paper's
era): its default values of the parameters that keepaway touches and that changed since, its
keepaway referee (coach.rules.RULES_2005), negative dashes, no ball-stuck referee (9.4.5 has
none), and its noise shapes (drawn in a square, not in a disc).  Every value is read from 9.4.5's source; docs/rules-2005.md gives
each with its file.

The profile is our option, never a parameter: clients see only its parameter values, in
``server_param`` as rcssserver 9.4.5 would send its defaults.  The profile's values are applied
before the command line's ``server::`` overrides, which therefore still win.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from coach.rules import DEFAULT_PROFILE, PARTS_2005, KeepawayRules, keepaway_rules, rules_parts
from coach.rules import PROFILES as PROFILE_NAMES


@dataclass(frozen=True, slots=True)
class ServerRules:
    """One rules profile of the server."""

    name: str
    keepaway: KeepawayRules
    params: dict[str, str] = field(default_factory=dict)
    """``server::NAME`` / ``player::NAME`` values the profile sets (before the command line's)."""
    square_noise: bool = False
    """Movement and kick noise uniform in a square (9.4.5's ``MPObject::noise`` and
    ``Player::kick``, two independent ``drand(-r, r)``) instead of rcssserver 19's disc
    (``drand(0, r)`` at ``drand(-pi, pi)``) and its ball-dependent kick noise."""

    def overrides(self) -> list[str]:
        """The profile's parameters as ``MODULE::NAME=VALUE`` arguments."""
        return [f"{k}={v}" for k, v in self.params.items()]


PARAMS_2005 = {
    # src/param.h and src/player.cc of rcssserver 9.4.5: NormalizeDashPower clamps a dash to
    # [minpower, maxpower] = [-100, 100]
    "dash": {"server::min_dash_power": "-100"},
    # src/param.h and src/serverparam.C (setDefaults); the default type has no extra stamina
    # (src/hetroplayer.C: extra_stamina_delta_min, 0) and stamina no capacity (no such parameter)
    "defaults": {
        "server::ball_speed_max": "2.7", "server::player_speed_max": "1.2",
        "server::stamina_max": "4000", "server::kick_rand": "0", "server::catchable_area_l": "2",
        "server::drop_ball_time": "200", "server::extra_stamina": "0",
        "server::stamina_capacity": "-1",
        # src/playerparam.C: 7 heterogeneous types (an old client keeps at most 7) and their ranges
        "player::player_types": "7", "player::pt_max": "3",
        "player::player_decay_delta_min": "0", "player::player_decay_delta_max": "0.2",
        "player::kickable_margin_delta_min": "0", "player::kickable_margin_delta_max": "0.2",
        "player::kick_rand_delta_factor": "0.5", "player::extra_stamina_delta_max": "100",
        "player::effort_max_delta_factor": "-0.002", "player::effort_min_delta_factor": "-0.002",
        "player::new_dash_power_rate_delta_min": "0",
        "player::new_dash_power_rate_delta_max": "0.002",
        "player::new_stamina_inc_max_delta_factor": "-10000",
    },
    # no BallStuckRef: src/field.C registers the FreeKick, Touch, Catch, Keepaway and Penalty
    # referees only
    "ballstuck": {"server::ball_stuck_area": "0"},
}
"""The parameter values of each part of the 2005 profile (coach.rules.PARTS_2005)."""


def server_rules(name: str) -> ServerRules:
    """The profile a rules name selects (coach.rules.rules_parts); ValueError if none."""
    parts = rules_parts(name)
    params: dict[str, str] = {}
    for part in PARTS_2005:
        if part in parts:
            params.update(PARAMS_2005.get(part, {}))
    return ServerRules(name, keepaway_rules(name), params, square_noise="noise" in parts)


PROFILES: dict[str, ServerRules] = {name: server_rules(name) for name in PROFILE_NAMES}
"""The two whole profiles by name."""

DEFAULT = PROFILES[DEFAULT_PROFILE]
