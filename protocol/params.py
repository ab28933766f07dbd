"""rcssserver 19's parameters: ServerParam, PlayerParam, PlayerType.

Attribute names are exactly rcssserver's parameter names (``sp.ball_decay``,
``pt.player_speed_max``) and defaults are rcssserver 19's, so code written against the C++
server's names reads the same here.  The tables below are the single source of names, kinds,
defaults and the first client version that receives each parameter.

Formatting follows the server: v8+ clients get ``(server_param (name value)...)`` with the
parameters of version <= the client's, in byte-wise name order; v7 clients get rcssserver's
positional list; monitors and game logs use version 999 (every parameter).

Overrides use rcssserver's syntax, on the command line (``server::synch_mode=true``) or in a
``.conf`` file (``server::half_time = 300``, comments ``#``, ``//``, ``/* */``); an unknown
name or a value of the wrong kind raises :class:`ParamError`.

Heterogeneous player types are generated exactly as rcssserver does (std::mt19937 seeded with
``player::random_seed``, libstdc++'s uniform_real_distribution), so a given seed gives the same 18
types as the real server.  Type 0 is always the default type derived from the server parameters;
keepaway mode assigns type 0 to every player (rcssserver's keepaway kick-off skips type assignment).
"""

from __future__ import annotations

import functools
import math
import random
import re
from pathlib import Path
from typing import Any, Iterable

from protocol.landmarks import PITCH_LENGTH, PITCH_WIDTH
from protocol.sexp import ProtocolError, fmt_num, parse1

B, I, F, S = bool, int, float, str
"""Parameter kinds: rcssserver's bool, int, double and std::string."""

MONITOR_VERSION = 999
"""The version monitors and game logs get: every parameter, including the two never sent to clients."""

THINK_TIMEOUT = 1.25
"""rcssserver's synchronous-mode wait for every (done) of a cycle, in seconds (25 x 50 ms);
the server's and the launcher's ``--think-timeout`` default."""


def valid_think_timeout(seconds: float) -> bool:
    """A usable ``--think-timeout``: a positive, finite number of seconds."""
    return 0.0 < seconds < math.inf


class ParamError(ValueError):
    """An unknown parameter name or a value of the wrong kind."""


SERVER_PARAMS: tuple[tuple[str, type, Any, int], ...] = (
    ('audio_cut_dist', F, 50.0, 7),
    ('auto_mode', B, False, 9),
    ('back_dash_rate', F, 0.7, 13),
    ('back_passes', B, True, 8),
    ('ball_accel_max', F, 2.7, 7),
    ('ball_decay', F, 0.94, 7),
    ('ball_rand', F, 0.05, 7),
    ('ball_size', F, 0.085, 7),
    ('ball_speed_max', F, 3.0, 7),
    ('ball_stuck_area', F, 3.0, 11),
    ('ball_weight', F, 0.2, 7),
    ('catch_ban_cycle', I, 5, 7),
    ('catch_probability', F, 1.0, 7),
    ('catchable_area_l', F, 1.2, 7),
    ('catchable_area_w', F, 1.0, 7),
    ('ckick_margin', F, 1.0, 7),
    ('clang_advice_win', I, 1, 7),
    ('clang_define_win', I, 1, 7),
    ('clang_del_win', I, 1, 8),
    ('clang_info_win', I, 1, 7),
    ('clang_mess_delay', I, 50, 7),
    ('clang_mess_per_cycle', I, 1, 7),
    ('clang_meta_win', I, 1, 7),
    ('clang_rule_win', I, 1, 8),
    ('clang_win_size', I, 300, 7),
    ('coach', B, False, 7),
    ('coach_msg_file', S, '', 999),
    ('coach_port', I, 6001, 8),
    ('coach_w_referee', B, False, 7),
    ('connect_wait', I, 300, 9),
    ('control_radius', F, 2.0, 7),
    ('dash_angle_step', F, 1.0, 13),
    ('dash_power_rate', F, 0.006, 7),
    ('dist_noise_rate', F, 0.0125, 19),
    ('drop_ball_time', I, 100, 7),
    ('effort_dec', F, 0.005, 7),
    ('effort_dec_thr', F, 0.3, 7),
    ('effort_inc', F, 0.01, 7),
    ('effort_inc_thr', F, 0.6, 7),
    ('effort_init', F, 1.0, 7),
    ('effort_min', F, 0.6, 7),
    ('extra_half_time', I, 100, 13),
    ('extra_stamina', F, 50.0, 12),
    ('fixed_teamname_l', S, '', 16),
    ('fixed_teamname_r', S, '', 16),
    ('focus_dist_noise_rate', F, 0.0125, 19),
    ('forbid_kick_off_offside', B, True, 7),
    ('foul_cycles', I, 5, 14),
    ('foul_detect_probability', F, 0.5, 14),
    ('foul_exponent', F, 10.0, 14),
    ('free_kick_faults', B, True, 8),
    ('freeform_send_period', I, 20, 8),
    ('freeform_wait_period', I, 600, 8),
    ('fullstate_l', B, False, 7),
    ('fullstate_r', B, False, 7),
    ('game_log_compression', I, 0, 8),
    ('game_log_dated', B, True, 8),
    ('game_log_dir', S, './', 8),
    ('game_log_fixed', B, False, 8),
    ('game_log_fixed_name', S, 'rcssserver', 8),
    ('game_log_version', I, 6, 8),
    ('game_logging', B, True, 8),
    ('game_over_wait', I, 100, 9),
    ('goal_width', F, 14.02, 7),
    ('goalie_max_moves', I, 2, 7),
    ('golden_goal', B, False, 14),
    ('half_time', I, 300, 7),
    ('hear_decay', I, 1, 7),
    ('hear_inc', I, 1, 7),
    ('hear_max', I, 1, 7),
    ('illegal_defense_dist_x', F, 16.5, 16),
    ('illegal_defense_duration', I, 20, 16),
    ('illegal_defense_number', I, 0, 16),
    ('illegal_defense_width', F, 40.32, 16),
    ('inertia_moment', F, 5.0, 7),
    ('keepaway', B, False, 9),
    ('keepaway_length', F, 20.0, 9),
    ('keepaway_log_dated', B, True, 9),
    ('keepaway_log_dir', S, './', 9),
    ('keepaway_log_fixed', B, False, 9),
    ('keepaway_log_fixed_name', S, 'rcssserver', 9),
    ('keepaway_logging', B, True, 9),
    ('keepaway_start', I, -1, 9),
    ('keepaway_width', F, 20.0, 9),
    ('kick_off_wait', I, 100, 9),
    ('kick_power_rate', F, 0.027, 7),
    ('kick_rand', F, 0.1, 7),
    ('kick_rand_factor_l', F, 1.0, 7),
    ('kick_rand_factor_r', F, 1.0, 7),
    ('kickable_margin', F, 0.7, 7),
    ('land_dist_noise_rate', F, 0.00125, 19),
    ('land_focus_dist_noise_rate', F, 0.00125, 19),
    ('landmark_file', S, '~/.rcssserver-landmark.xml', 8),
    ('log_date_format', S, '%Y%m%d%H%M%S-', 8),
    ('log_times', B, False, 8),
    ('max_back_tackle_power', F, 0.0, 12),
    ('max_catch_angle', F, 90.0, 17),
    ('max_dash_angle', F, 180.0, 13),
    ('max_dash_power', F, 100.0, 13),
    ('max_goal_kicks', I, 3, 8),
    ('max_monitors', I, -1, 999),
    ('max_tackle_power', F, 100.0, 12),
    ('maxmoment', F, 180.0, 7),
    ('maxneckang', F, 90.0, 7),
    ('maxneckmoment', F, 180.0, 7),
    ('maxpower', F, 100.0, 7),
    ('min_catch_angle', F, -90.0, 17),
    ('min_dash_angle', F, -180.0, 13),
    ('min_dash_power', F, 0.0, 13),
    ('minmoment', F, -180.0, 7),
    ('minneckang', F, -90.0, 7),
    ('minneckmoment', F, -180.0, 7),
    ('minpower', F, -100.0, 7),
    ('nr_extra_halfs', I, 2, 9),
    ('nr_normal_halfs', I, 2, 9),
    ('offside_active_area_size', F, 2.5, 7),
    ('offside_kick_margin', F, 9.15, 7),
    ('olcoach_port', I, 6002, 8),
    ('old_coach_hear', B, False, 7),
    ('pen_allow_mult_kicks', B, True, 9),
    ('pen_before_setup_wait', I, 10, 9),
    ('pen_coach_moves_players', B, True, 9),
    ('pen_dist_x', F, 42.5, 9),
    ('pen_max_extra_kicks', I, 5, 9),
    ('pen_max_goalie_dist_x', F, 14.0, 9),
    ('pen_nr_kicks', I, 5, 9),
    ('pen_random_winner', B, False, 9),
    ('pen_ready_wait', I, 10, 9),
    ('pen_setup_wait', I, 70, 9),
    ('pen_taken_wait', I, 150, 9),
    ('penalty_shoot_outs', B, True, 9),
    ('player_accel_max', F, 1.0, 7),
    ('player_decay', F, 0.4, 7),
    ('player_rand', F, 0.1, 7),
    ('player_size', F, 0.3, 7),
    ('player_speed_max', F, 1.05, 7),
    ('player_speed_max_min', F, 0.75, 12),
    ('player_weight', F, 60.0, 7),
    ('point_to_ban', I, 5, 8),
    ('point_to_duration', I, 20, 8),
    ('port', I, 6000, 8),
    ('prand_factor_l', F, 1.0, 7),
    ('prand_factor_r', F, 1.0, 7),
    ('profile', B, False, 8),
    ('proper_goal_kicks', B, False, 8),
    ('quantize_step', F, 0.1, 7),
    ('quantize_step_l', F, 0.01, 7),
    ('record_messages', B, False, 8),
    ('recover_dec', F, 0.002, 7),
    ('recover_dec_thr', F, 0.3, 7),
    ('recover_init', F, 1.0, 9),
    ('recover_min', F, 0.5, 7),
    ('recv_step', I, 10, 7),
    ('red_card_probability', F, 0.0, 15),
    ('say_coach_cnt_max', I, 128, 7),
    ('say_coach_msg_size', I, 128, 7),
    ('say_msg_size', I, 10, 7),
    ('send_comms', B, False, 8),
    ('send_step', I, 150, 7),
    ('send_vi_step', I, 100, 7),
    ('sense_body_step', I, 100, 7),
    ('side_dash_rate', F, 0.4, 13),
    ('simulator_step', I, 100, 7),
    ('slow_down_factor', I, 1, 7),
    ('slowness_on_top_for_left_team', F, 1.0, 8),
    ('slowness_on_top_for_right_team', F, 1.0, 8),
    ('stamina_capacity', F, 130600.0, 13),
    ('stamina_inc_max', F, 45.0, 7),
    ('stamina_max', F, 8000.0, 7),
    ('start_goal_l', I, 0, 7),
    ('start_goal_r', I, 0, 7),
    ('stopped_ball_vel', F, 0.01, 8),
    ('synch_micro_sleep', I, 1, 8),
    ('synch_mode', B, False, 8),
    ('synch_offset', I, 60, 8),
    ('synch_see_offset', I, 0, 12),
    ('tackle_back_dist', F, 0.0, 8),
    ('tackle_cycles', I, 10, 8),
    ('tackle_dist', F, 2.0, 8),
    ('tackle_exponent', F, 6.0, 8),
    ('tackle_power_rate', F, 0.027, 8),
    ('tackle_rand_factor', F, 2.0, 14),
    ('tackle_width', F, 1.25, 8),
    ('team_actuator_noise', B, False, 7),
    ('team_l_start', S, '', 9),
    ('team_r_start', S, '', 9),
    ('text_log_compression', I, 0, 8),
    ('text_log_dated', B, True, 8),
    ('text_log_dir', S, './', 8),
    ('text_log_fixed', B, False, 8),
    ('text_log_fixed_name', S, 'rcssserver', 8),
    ('text_logging', B, True, 8),
    ('use_offside', B, True, 7),
    ('verbose', B, False, 8),
    ('visible_angle', F, 90.0, 7),
    ('visible_distance', F, 3.0, 7),
    ('wind_ang', F, 0.0, 7),
    ('wind_dir', F, 0.0, 7),
    ('wind_force', F, 0.0, 7),
    ('wind_none', B, False, 7),
    ('wind_rand', F, 0.0, 7),
    ('wind_random', B, False, 7),
)
"""(name, kind, rcssserver 19 default, first client version that receives it), in byte-wise name order."""

PLAYER_PARAMS: tuple[tuple[str, type, Any, int], ...] = (
    ('allow_mult_default_type', B, False, 12),
    ('catchable_area_l_stretch_max', F, 1.3, 14),
    ('catchable_area_l_stretch_min', F, 1.0, 14),
    ('dash_power_rate_delta_max', F, 0.0, 7),
    ('dash_power_rate_delta_min', F, 0.0, 7),
    ('effort_max_delta_factor', F, -0.004, 7),
    ('effort_min_delta_factor', F, -0.004, 7),
    ('extra_stamina_delta_max', F, 50.0, 7),
    ('extra_stamina_delta_min', F, 0.0, 7),
    ('foul_detect_probability_delta_factor', F, 0.0, 14),
    ('inertia_moment_delta_factor', F, 25.0, 7),
    ('kick_power_rate_delta_max', F, 0.0, 14),
    ('kick_power_rate_delta_min', F, 0.0, 14),
    ('kick_rand_delta_factor', F, 1.0, 7),
    ('kickable_margin_delta_max', F, 0.1, 7),
    ('kickable_margin_delta_min', F, -0.1, 7),
    ('new_dash_power_rate_delta_max', F, 0.0008, 8),
    ('new_dash_power_rate_delta_min', F, -0.0012, 8),
    ('new_stamina_inc_max_delta_factor', F, -6000.0, 8),
    ('player_decay_delta_max', F, 0.1, 7),
    ('player_decay_delta_min', F, -0.1, 7),
    ('player_size_delta_factor', F, -100.0, 7),
    ('player_speed_max_delta_max', F, 0.0, 7),
    ('player_speed_max_delta_min', F, 0.0, 7),
    ('player_types', I, 18, 7),
    ('pt_max', I, 1, 7),
    ('random_seed', I, -1, 8),
    ('stamina_inc_max_delta_factor', F, 0.0, 7),
    ('subs_max', I, 3, 7),
)
"""(name, kind, default, version) of the ``player::`` parameters, in byte-wise name order."""


def _coerce(module: str, name: str, kind: type, value: Any) -> Any:
    """Convert a parsed value to a parameter's kind as rcssserver's conf builder would, refusing lossy casts."""
    if kind is S:
        return value if isinstance(value, str) else fmt_num(value)
    if isinstance(value, str):
        raise ParamError(f"{module}::{name} expects a {kind.__name__}, got {value!r}")
    if kind is B:
        if isinstance(value, bool) or (isinstance(value, int) and value in (0, 1)):
            return bool(value)
        raise ParamError(f"{module}::{name} expects a bool (true/false/on/off/1/0), got {value!r}")
    if isinstance(value, bool):
        raise ParamError(f"{module}::{name} expects a {kind.__name__}, got the bool {value!r}")
    if kind is I:
        if isinstance(value, float):
            if not value.is_integer():
                raise ParamError(f"{module}::{name} expects an int, got {value!r}")
            return int(value)
        return value
    return float(value)


def _value_text(kind: type, value: Any) -> str:
    if kind is S:
        return '"' + value + '"'
    if kind is B:
        return "1" if value else "0"
    if kind is I:
        return str(value)
    return "%g" % value


def _protocol_errors(read):
    """Make a message reader raise only ProtocolError, whatever the values in the message."""
    @functools.wraps(read)
    def wrapper(*args, **kwargs):
        try:
            return read(*args, **kwargs)
        except ProtocolError:
            raise
        except (ValueError, ArithmeticError, TypeError) as e:
            raise ProtocolError(f"bad parameter message: {e}", 0) from None
    return wrapper


class _ParamSet:
    """A mutable set of named parameters driven by a (name, kind, default, version) table."""

    MODULE = ""
    TABLE: tuple = ()
    KINDS: dict[str, type] = {}

    def __init__(self, **values: Any) -> None:
        for name, _kind, default, _ver in self.TABLE:
            setattr(self, name, default)
        for name, value in values.items():
            self.set(name, value)

    def set(self, name: str, value: Any) -> None:
        """Set one parameter, converting ``value`` to its kind; :class:`ParamError` if impossible."""
        kind = self.KINDS.get(name)
        if kind is None:
            raise ParamError(f"'{self.MODULE}' has no parameter called '{name}'")
        setattr(self, name, _coerce(self.MODULE, name, kind, value))

    def as_dict(self) -> dict[str, Any]:
        """Every parameter by name (for config dumps and copies)."""
        return {name: getattr(self, name) for name, _k, _d, _v in self.TABLE}

    def copy(self):
        return type(self)(**self.as_dict())

    def __eq__(self, other: object) -> bool:
        return type(other) is type(self) and self.as_dict() == other.as_dict()

    def _named(self, head: str, version: int) -> str:
        items = "".join(
            f"({name} {_value_text(kind, getattr(self, name))})"
            for name, kind, _d, ver in self.TABLE
            if ver <= version
        )
        return f"({head} {items})"

    def _update_named(self, expr: list) -> None:
        for item in expr[1:]:
            if isinstance(item, list) and len(item) == 2 and isinstance(item[0], str):
                name, value = item
                if name in self.KINDS:  # names from newer servers are ignored
                    self.set(name, value)


class ServerParam(_ParamSet):
    """rcssserver's ``server::`` parameters; derived values are properties, as in the C++ server."""

    MODULE = "server"
    TABLE = SERVER_PARAMS
    KINDS = {name: kind for name, kind, _d, _v in SERVER_PARAMS}

    @property
    def kickable_area(self) -> float:
        return self.player_size + self.kickable_margin + self.ball_size

    @property
    def control_radius_width(self) -> float:
        return self.control_radius - self.player_size

    @property
    def half_time_cycles(self) -> int:
        """Half length in cycles (``half_time`` is seconds); <= 0 disables time-up."""
        return int(self.half_time * self._half_time_scaler() + 0.5)

    @property
    def extra_half_time_cycles(self) -> int:
        return int(max(self.extra_half_time, 0) * self._half_time_scaler() + 0.5)

    def _half_time_scaler(self) -> float:
        step = self.simulator_step / self.slow_down_factor if self.slow_down_factor else 0.0
        return 1000.0 / step if step else 1e-10

    @property
    def lcm_step(self) -> int:
        """Least common multiple of all timer steps (ms), as the v7 server_param reports it."""
        steps = (self.simulator_step, self.send_step, self.recv_step, self.sense_body_step,
                 self.send_vi_step, max(self.synch_see_offset, 1),
                 self.synch_offset if self.synch_mode else 1)
        return math.lcm(*steps)

    def format(self, version: int = MONITOR_VERSION, nul: bool = True) -> bytes:
        """The ``server_param`` message for a client of ``version`` (>= 7)."""
        if version < 7:
            raise ValueError(f"clients of version {version} get no server_param")
        if version >= 8:
            text = self._named("server_param", version)
        else:
            text = "(server_param " + " ".join(map(fmt_num, self._v7_values())) + ")"
        return text.encode("latin-1") + (b"\0" if nul else b"")

    def _v7_values(self) -> list:
        values: list = []
        for name in _SERVER_V7_ORDER:
            if name == _V7_QSTEP:
                values.extend((-1,) * 7)
            else:
                v = getattr(self, name)
                values.append(int(v) if isinstance(v, bool) else v)
        return values

    @classmethod
    @_protocol_errors
    def from_message(cls, data: bytes | list) -> "ServerParam":
        """Read a ``server_param`` message (named or v7 positional) as a client receives it."""
        sp = cls()
        expr = parse1(data) if isinstance(data, (bytes, str)) else data
        _expect_head(expr, "server_param")
        if len(expr) > 1 and isinstance(expr[1], list):
            sp._update_named(expr)
        else:
            names = [n for n in _SERVER_V7_ORDER if n != _V7_QSTEP]
            q = _SERVER_V7_ORDER.index(_V7_QSTEP)
            values = expr[1:q + 1] + expr[q + 8:]
            if len(expr) - 1 != len(names) + 7:
                raise ProtocolError(f"v7 server_param needs {len(names) + 7} values", 0)
            fields = dict(zip(names, values))
            for name, value in fields.items():
                if name not in _SERVER_V7_DERIVED:
                    sp.set(name, value)
            sp.half_time = _half_time_of(sp, int(_number(fields["half_time_cycles"])))
        return sp


def _half_time_of(sp: ServerParam, cycles: int) -> int:
    """The half_time (s) that gives ``cycles`` (the v7 message carries only the cycles): the
    nearest whole second whose forward rounding lands on them, the plain estimate otherwise."""
    scaler = sp._half_time_scaler()
    guess = int(round(cycles / scaler))
    reach = min(int(2.0 / abs(scaler)) + 2, 10_000)  # seconds per cycle, and then some
    for d in range(reach + 1):
        for h in (guess - d, guess + d):
            if int(h * scaler + 0.5) == cycles:
                return h
    return guess


_V7_QSTEP = "<7 quantize placeholders>"
_SERVER_V7_DERIVED = frozenset(("kickable_area", "control_radius_width", "lcm_step", "half_time_cycles"))
_SERVER_V7_ORDER = (
    "goal_width inertia_moment player_size player_decay player_rand player_weight player_speed_max "
    "player_accel_max stamina_max stamina_inc_max recover_init recover_dec_thr recover_min recover_dec "
    "effort_init effort_dec_thr effort_min effort_dec effort_inc_thr effort_inc kick_rand "
    "team_actuator_noise prand_factor_l prand_factor_r kick_rand_factor_l kick_rand_factor_r ball_size "
    "ball_decay ball_rand ball_weight ball_speed_max ball_accel_max dash_power_rate kick_power_rate "
    "kickable_margin control_radius control_radius_width maxpower minpower maxmoment minmoment "
    "maxneckmoment minneckmoment maxneckang minneckang visible_angle visible_distance wind_dir wind_force "
    "wind_ang wind_rand kickable_area catchable_area_l catchable_area_w catch_probability goalie_max_moves "
    "ckick_margin offside_active_area_size wind_none wind_random say_coach_cnt_max say_coach_msg_size "
    "clang_win_size clang_define_win clang_meta_win clang_advice_win clang_info_win clang_mess_delay "
    "clang_mess_per_cycle half_time_cycles simulator_step send_step recv_step sense_body_step lcm_step "
    "say_msg_size hear_max hear_inc hear_decay catch_ban_cycle slow_down_factor use_offside "
    "forbid_kick_off_offside offside_kick_margin audio_cut_dist quantize_step quantize_step_l"
).split() + [_V7_QSTEP] + (
    "coach coach_w_referee old_coach_hear send_vi_step start_goal_l start_goal_r fullstate_l "
    "fullstate_r drop_ball_time"
).split()
"""rcssserver's InitSenderCommonV7::sendServerParams order; the placeholder stands for seven ``-1``."""


class PlayerParam(_ParamSet):
    """rcssserver's ``player::`` parameters (heterogeneous player generation ranges).

    ``random_seed`` -1 means "pick one"; the server prints the seed actually used, so set it
    (see :func:`generate_player_types`) before formatting.
    """

    MODULE = "player"
    TABLE = PLAYER_PARAMS
    KINDS = {name: kind for name, kind, _d, _v in PLAYER_PARAMS}

    def format(self, version: int = MONITOR_VERSION, nul: bool = True) -> bytes:
        """The ``player_param`` message for a client of ``version`` (>= 7)."""
        if version < 7:
            raise ValueError(f"clients of version {version} get no player_param")
        if version >= 8:
            text = self._named("player_param", version)
        else:
            text = "(player_param " + " ".join(
                _value_text(self.KINDS[n], getattr(self, n)) for n in _PLAYER_V7_ORDER) + ")"
        return text.encode("latin-1") + (b"\0" if nul else b"")

    @classmethod
    @_protocol_errors
    def from_message(cls, data: bytes | list) -> "PlayerParam":
        """Read a ``player_param`` message (named or v7 positional)."""
        pp = cls()
        expr = parse1(data) if isinstance(data, (bytes, str)) else data
        _expect_head(expr, "player_param")
        if len(expr) > 1 and isinstance(expr[1], list):
            pp._update_named(expr)
        else:
            if len(expr) - 1 != len(_PLAYER_V7_ORDER):
                raise ProtocolError(f"v7 player_param needs {len(_PLAYER_V7_ORDER)} values", 0)
            for name, value in zip(_PLAYER_V7_ORDER, expr[1:]):
                pp.set(name, value)
        return pp


_PLAYER_V7_ORDER = (
    "player_types subs_max pt_max player_speed_max_delta_min player_speed_max_delta_max "
    "stamina_inc_max_delta_factor player_decay_delta_min player_decay_delta_max "
    "inertia_moment_delta_factor dash_power_rate_delta_min dash_power_rate_delta_max "
    "player_size_delta_factor kickable_margin_delta_min kickable_margin_delta_max kick_rand_delta_factor "
    "extra_stamina_delta_min extra_stamina_delta_max effort_max_delta_factor effort_min_delta_factor"
).split()


PLAYER_TYPE_FIELDS: tuple[tuple[str, int], ...] = tuple(
    (name, ver)
    for ver, names in (
        (8, "player_speed_max stamina_inc_max player_decay inertia_moment dash_power_rate player_size "
            "kickable_margin kick_rand extra_stamina effort_max effort_min"),
        (14, "kick_power_rate foul_detect_probability catchable_area_l_stretch"),
        (18, "unum_far_length unum_too_far_length team_far_length team_too_far_length "
             "player_max_observation_length ball_vel_far_length ball_vel_too_far_length "
             "ball_max_observation_length flag_chg_far_length flag_chg_too_far_length "
             "flag_max_observation_length"),
        (19, "dist_noise_rate focus_dist_noise_rate land_dist_noise_rate land_focus_dist_noise_rate"),
    )
    for name in names.split()
)
"""player_type fields in rcssserver's fixed print order, each with the first version that gets it."""

_PT_NAMES = tuple(n for n, _v in PLAYER_TYPE_FIELDS)
_PT_V7 = _PT_NAMES[:11]


class PlayerType:
    """One heterogeneous player type; ``id`` 0 is the default type."""

    __slots__ = ("id",) + _PT_NAMES

    def __init__(self, id: int, **fields: float) -> None:
        self.id = id
        for name in _PT_NAMES:
            setattr(self, name, float(fields.pop(name)))
        if fields:
            raise ParamError(f"unknown player_type fields {sorted(fields)}")

    @classmethod
    def default(cls, sp: ServerParam, id: int = 0) -> "PlayerType":
        """The default type: every value taken from the server parameters."""
        return cls(id, **_default_type_fields(sp))

    def kickable_area(self, sp: ServerParam) -> float:
        return self.player_size + self.kickable_margin + sp.ball_size

    def real_speed_max(self, sp: ServerParam) -> float:
        """Top speed reachable by dashing at full effort (the generation acceptance criterion)."""
        return (sp.maxpower * self.dash_power_rate * self.effort_max) / (1.0 - self.player_decay)

    def as_dict(self) -> dict[str, float]:
        return {name: getattr(self, name) for name in _PT_NAMES}

    def __eq__(self, other: object) -> bool:
        return isinstance(other, PlayerType) and self.id == other.id and self.as_dict() == other.as_dict()

    def __repr__(self) -> str:
        return f"PlayerType(id={self.id}, player_speed_max={self.player_speed_max:g}, ...)"

    def format(self, version: int = MONITOR_VERSION, nul: bool = True) -> bytes:
        """The ``player_type`` message for a client of ``version`` (>= 7)."""
        if version < 7:
            raise ValueError(f"clients of version {version} get no player_type")
        if version >= 8:
            items = "".join(f"({name} {getattr(self, name):g})"
                            for name, ver in PLAYER_TYPE_FIELDS if ver <= version)
            text = f"(player_type (id {self.id}){items})"
        else:
            text = f"(player_type {self.id} " + " ".join("%g" % getattr(self, n) for n in _PT_V7) + ")"
        return text.encode("latin-1") + (b"\0" if nul else b"")

    @classmethod
    @_protocol_errors
    def from_message(cls, data: bytes | list, sp: ServerParam | None = None) -> "PlayerType":
        """Read a ``player_type`` message; fields an older version does not send come from ``sp``'s defaults."""
        expr = parse1(data) if isinstance(data, (bytes, str)) else data
        _expect_head(expr, "player_type")
        fields = _default_type_fields(sp or ServerParam())
        if len(expr) > 1 and isinstance(expr[1], list):
            tid = None
            for item in expr[1:]:
                if not (isinstance(item, list) and len(item) == 2 and isinstance(item[0], str)):
                    raise ProtocolError("malformed player_type item", 0)
                name, value = item
                if name == "id":
                    tid = value
                elif name in fields:
                    fields[name] = _number(value)
        else:
            if len(expr) != 2 + len(_PT_V7):
                raise ProtocolError(f"v7 player_type needs {1 + len(_PT_V7)} values", 0)
            tid = expr[1]
            for name, value in zip(_PT_V7, expr[2:]):
                fields[name] = _number(value)
        if not isinstance(tid, int) or isinstance(tid, bool):
            raise ProtocolError("player_type without an integer id", 0)
        return cls(tid, **fields)


def _number(value: Any) -> float:
    if isinstance(value, (int, float)) and not isinstance(value, bool):
        return float(value)
    raise ProtocolError(f"expected a number, got {value!r}", 0)


def _expect_head(expr: Any, head: str) -> None:
    if not isinstance(expr, list) or not expr or expr[0] != head:
        raise ProtocolError(f"expected a ({head} ...) message", 0)


def _default_type_fields(sp: ServerParam) -> dict[str, float]:
    diag = math.sqrt(PITCH_LENGTH ** 2 + PITCH_WIDTH ** 2)
    return {
        "player_speed_max": sp.player_speed_max, "stamina_inc_max": sp.stamina_inc_max,
        "player_decay": sp.player_decay, "inertia_moment": sp.inertia_moment,
        "dash_power_rate": sp.dash_power_rate, "player_size": sp.player_size,
        "kickable_margin": sp.kickable_margin, "kick_rand": sp.kick_rand,
        "extra_stamina": sp.extra_stamina, "effort_max": sp.effort_init, "effort_min": sp.effort_min,
        "kick_power_rate": sp.kick_power_rate, "foul_detect_probability": sp.foul_detect_probability,
        "catchable_area_l_stretch": 1.0,
        "unum_far_length": 20.0, "unum_too_far_length": 40.0, "team_far_length": diag,
        "team_too_far_length": diag, "player_max_observation_length": diag,
        "ball_vel_far_length": 20.0, "ball_vel_too_far_length": 40.0, "ball_max_observation_length": diag,
        "flag_chg_far_length": 20.0, "flag_chg_too_far_length": 40.0, "flag_max_observation_length": diag,
        "dist_noise_rate": sp.dist_noise_rate, "focus_dist_noise_rate": sp.focus_dist_noise_rate,
        "land_dist_noise_rate": sp.land_dist_noise_rate,
        "land_focus_dist_noise_rate": sp.land_focus_dist_noise_rate,
    }


# ---------------------------------------------------------------- heterogeneous types

def _mt19937(seed: int) -> random.Random:
    """A generator whose getrandbits(32) is C++ std::mt19937(seed)'s output sequence."""
    state = [seed & 0xFFFFFFFF]
    for i in range(1, 624):
        prev = state[-1]
        state.append((1812433253 * (prev ^ (prev >> 30)) + i) & 0xFFFFFFFF)
    rng = random.Random()
    rng.setstate((3, tuple(state) + (624,), None))
    return rng


def _uniform(rng: random.Random, lo: float, hi: float) -> float:
    """rcssserver's HeteroPlayer::delta: libstdc++ uniform_real_distribution over two 32-bit draws."""
    if lo == hi:
        return lo
    if lo > hi:
        lo, hi = hi, lo
    x = (rng.getrandbits(32) + rng.getrandbits(32) * 4294967296.0) / 18446744073709551616.0
    if x >= 1.0:
        x = 1.0 - 2.0 ** -53
    return x * (hi - lo) + lo


def _random_type(tid: int, sp: ServerParam, pp: PlayerParam, rng: random.Random) -> PlayerType:
    """One HeteroPlayer(): up to 1000 trials, each trade-off drawn in rcssserver's order."""
    base = _default_type_fields(sp)
    for _trial in range(1000):
        f = dict(base)
        d = _uniform(rng, pp.player_speed_max_delta_min, pp.player_speed_max_delta_max)
        f["player_speed_max"] = sp.player_speed_max + d
        if f["player_speed_max"] <= 0.0:
            continue
        f["stamina_inc_max"] = sp.stamina_inc_max + d * pp.stamina_inc_max_delta_factor
        if f["stamina_inc_max"] <= 0.0:
            continue
        d = _uniform(rng, pp.player_decay_delta_min, pp.player_decay_delta_max)
        f["player_decay"] = sp.player_decay + d
        if f["player_decay"] <= 0.0:
            continue
        f["inertia_moment"] = sp.inertia_moment + d * pp.inertia_moment_delta_factor
        if f["inertia_moment"] < 0.0:
            continue
        d = _uniform(rng, pp.dash_power_rate_delta_min, pp.dash_power_rate_delta_max)
        f["dash_power_rate"] = sp.dash_power_rate + d
        if f["dash_power_rate"] <= 0.0:
            continue
        f["player_size"] = sp.player_size + d * pp.player_size_delta_factor
        if f["player_size"] <= 0.0:
            continue
        d = _uniform(rng, pp.new_dash_power_rate_delta_min, pp.new_dash_power_rate_delta_max)
        f["dash_power_rate"] = sp.dash_power_rate + d
        if f["dash_power_rate"] <= 0.0:
            continue
        f["stamina_inc_max"] = sp.stamina_inc_max + d * pp.new_stamina_inc_max_delta_factor
        if f["stamina_inc_max"] <= 0.0:
            continue
        d = _uniform(rng, pp.kickable_margin_delta_min, pp.kickable_margin_delta_max)
        f["kickable_margin"] = sp.kickable_margin + d
        if f["kickable_margin"] <= 0.0:
            continue
        f["kick_rand"] = sp.kick_rand + d * pp.kick_rand_delta_factor
        if f["kick_rand"] < 0.0:
            continue
        d = _uniform(rng, pp.extra_stamina_delta_min, pp.extra_stamina_delta_max)
        f["extra_stamina"] = sp.extra_stamina + d
        if f["extra_stamina"] < 0.0:
            continue
        f["effort_max"] = sp.effort_init + d * pp.effort_max_delta_factor
        f["effort_min"] = sp.effort_min + d * pp.effort_min_delta_factor
        if f["effort_max"] <= 0.0 or f["effort_min"] <= 0.0:
            continue
        d = _uniform(rng, pp.kick_power_rate_delta_min, pp.kick_power_rate_delta_max)
        f["kick_power_rate"] = sp.kick_power_rate + d
        f["foul_detect_probability"] = sp.foul_detect_probability + d * pp.foul_detect_probability_delta_factor
        f["catchable_area_l_stretch"] = _uniform(rng, pp.catchable_area_l_stretch_min,
                                                 pp.catchable_area_l_stretch_max)
        pt = PlayerType(tid, **f)
        if sp.player_speed_max_min - 1e-10 < pt.real_speed_max(sp) < pt.player_speed_max + 1e-10:
            return pt
    return PlayerType.default(sp, tid)


def generate_player_types(sp: ServerParam, pp: PlayerParam, seed: int | None = None) -> list[PlayerType]:
    """Types 0 .. player_types-1 as rcssserver builds them.

    The seed is ``seed`` if given, else ``pp.random_seed`` if >= 0, else a fresh random one;
    the seed used is stored in ``pp.random_seed`` (the server prints it in player_param).
    """
    if seed is None:
        seed = pp.random_seed if pp.random_seed >= 0 else random.SystemRandom().randrange(2 ** 31)
    pp.random_seed = seed
    rng = _mt19937(seed)
    types = [PlayerType.default(sp, 0)]
    for tid in range(1, pp.player_types):
        types.append(_random_type(tid, sp, pp, rng))
    return types


# ---------------------------------------------------------------- overrides and .conf files

_CONF_TOKEN = re.compile(
    r"""\s*(?:(?P<comment>\#[^\n]*|//[^\n]*|/\*.*?\*/)"""
    r"""|(?P<name>[A-Za-z_][\w]*(?:::[A-Za-z_]\w*)+)\s*=\s*"""
    r"""(?P<value>"(?:\\"|[^"])*"|'(?:\\'|[^'])*'|[^\s"'=]+))""",
    re.S,
)
_STRICT_REAL = re.compile(r"[+-]?(?:\d+\.\d*|\.\d+|\d+(?=[eE]))(?:[eE][+-]?\d+)?\Z")
_INT = re.compile(r"[+-]?\d+\Z")


def _conf_value(text: str) -> Any:
    """Classify a conf value as rcssserver's parser does: bool word, strict real, int, else string."""
    low = text.lower()
    if low in ("on", "true"):
        return True
    if low in ("off", "false"):
        return False
    if _STRICT_REAL.match(text):
        return float(text)
    if _INT.match(text):
        return int(text)
    if len(text) >= 2 and text[0] == text[-1] and text[0] in "\"'":
        q = text[0]
        return text[1:-1].replace("\\" + q, q)
    return text


def apply_conf_text(text: str, sp: ServerParam, pp: PlayerParam, origin: str = "command line") -> None:
    """Apply ``module::name = value`` settings (command line or .conf text) to ``sp`` and ``pp``."""
    modules = {"server": sp, "player": pp}
    pos, n = 0, len(text)
    while pos < n:
        m = _CONF_TOKEN.match(text, pos)
        if m is None:
            rest = text[pos:].strip()
            if not rest:
                break
            line = text.count("\n", 0, pos) + 1
            raise ParamError(f"{origin}:{line}: expected 'module::name=value' at {rest[:30]!r}")
        pos = m.end()
        if m.group("comment") is not None:
            continue
        module, _, name = m.group("name").rpartition("::")
        target = modules.get(module)
        if target is None:
            raise ParamError(f"{origin}: unknown module '{module}' in '{m.group('name')}'")
        if name != "version":  # rcssserver's conf files record the server version; not a parameter
            target.set(name, _conf_value(m.group("value")))


def format_conf(params: ServerParam | PlayerParam, version: str = "19.0.0") -> str:
    """A ``.conf`` file as rcssserver writes it (ints, bools, doubles, strings, each by name)."""
    out = [f"/* {params.MODULE} Configuration file */\n\n",
           f"# {params.MODULE}::version\n{params.MODULE}::version = '{version}'\n\n"]
    for kind in (I, B, F, S):
        for name, k, _d, _v in params.TABLE:
            if k is kind:
                v = getattr(params, name)
                text = ("true" if v else "false") if k is B else f"'{v}'" if k is S else _value_text(k, v)
                out.append(f"# {params.MODULE}::{name}\n{params.MODULE}::{name} = {text}\n\n")
    return "".join(out)


def apply_overrides(args: Iterable[str], sp: ServerParam | None = None,
                    pp: PlayerParam | None = None) -> tuple[ServerParam, PlayerParam]:
    """Apply rcssserver-style overrides (``["server::synch_mode=true", "player::player_types=1"]``).

    Creates default parameter sets when none are given; returns ``(sp, pp)``.
    """
    sp = ServerParam() if sp is None else sp
    pp = PlayerParam() if pp is None else pp
    apply_conf_text(" ".join(args), sp, pp)
    return sp, pp


def read_conf(path: str | Path, sp: ServerParam | None = None,
              pp: PlayerParam | None = None) -> tuple[ServerParam, PlayerParam]:
    """Read an rcssserver ``server.conf`` / ``player.conf`` file into ``(sp, pp)``."""
    sp = ServerParam() if sp is None else sp
    pp = PlayerParam() if pp is None else pp
    apply_conf_text(Path(path).read_text(encoding="latin-1"), sp, pp, origin=str(path))
    return sp, pp
