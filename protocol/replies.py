"""The fixed replies the server sends (rcssserver ``src/player.cpp``, ``src/coach.cpp``,
``src/monitor.cpp``, ``src/stadium.cpp``, ``src/remoteclient.cpp``): one definition of each
``(error ...)``, ``(warning ...)`` and argument-less ``(ok ...)``.

Each is a :class:`~protocol.messages.Error`, :class:`~protocol.messages.Warning` or
:class:`~protocol.messages.Ok`: ``.format()`` gives the NUL-terminated datagram, ``.text()`` the
text (for a monitor's board message or a reply chosen before it is sent).  Replies with
arguments are built from those classes where they are sent.
"""

from __future__ import annotations

from protocol.messages import Error, Ok, Warning

# errors: the command or the client is refused
ILLEGAL_COMMAND_FORM = Error("illegal_command_form")
ILLEGAL_OBJECT_FORM = Error("illegal_object_form")
ILLEGAL_MODE = Error("illegal_mode")
ILLEGAL_CLIENT_VERSION = Error("illegal_client_version")
UNKNOWN_COMMAND = Error("unknown_command")
ONLY_INIT_ALLOWED = Error("only_init_allowed_on_init_port")
TOO_MANY_CLIENTS_PER_ADDRESS = Error("too_many_clients_per_address")
TOO_MANY_MOVES = Error("too_many_moves")
OUT_OF_RANGE_PLAYER_TYPE = Error("out_of_range_player_type")
ILLEGAL_TEAMNAME = Error("illegal_teamname")
ILLEGAL_TEAMNAME_OR_TOO_LONG = Error("illegal_teamname_or_too_long_teamname")
ILLEGAL_COACHNAME_OR_TOO_LONG = Error("illegal_coachname_or_too_long_coachname")
CONFLICT_WITH_FIXED_TEAMNAME = Error("conflict_with_fixed_teamname")
NO_MORE_TEAM = Error("no_more_team")
NO_MORE_PLAYER = Error("no_more_player_or_goalie_or_illegal_client_version")
NO_MORE_MONITOR = Error("no_more_monitor")
NO_SUCH_TEAM = Error("no_such_team")
NO_SUCH_TEAM_OR_PLAYER = Error("no_such_team_or_player")
RED_CARDED_PLAYER = Error("red_carded_player")
CANNOT_RECONNECT_WHILE_PLAYON = Error("cannot_reconnect_while_playon")
OFFLINE_COACH_WITHOUT_COACH_MODE = Error("connected_offline_coach_without_coach_mode")
ALREADY_HAVE_OFFLINE_COACH = Error("already_have_offline_coach")
ALREADY_HAVE_COACH = Error("already_have_coach")
COULD_NOT_PARSE_SAY = Error("could_not_parse_say")
CANNOT_SAY_FREEFORM_WHILE_PLAYON = Error("cannot_say_freeform_while_playon")
SAID_TOO_MANY_FREEFORM = Error("said_too_many_freeform_messages")

# warnings: the command is accepted but has no (full) effect
NOT_NULL_TERMINATED = Warning("message_not_null_terminated")
COMPRESSION_UNSUPPORTED = Warning("compression_unsupported")
MOVING_TO_OPPONENT_FIELD = Warning("moving_to_opponent_field")
NO_SUCH_PLAYER = Warning("no_such_player")
NO_TEAM_FOUND = Warning("no_team_found")
CANNOT_SUB_WHILE_PLAYON = Warning("cannot_sub_while_playon")
CANNOT_SAY_WHILE_PLAYON = Warning("cannot_say_while_playon")
TEAM_GRAPHIC_UNSUPPORTED = Warning("team_graphic_unsupported")

# acknowledgements without arguments
OK_START = Ok("start")
OK_MOVE = Ok("move")
OK_SAY = Ok("say")
OK_CHANGE_MODE = Ok("change_mode")
OK_RECOVER = Ok("recover")
OK_RECOVER_TRAINER = Ok("recover", newline=True)
"""The trainer's ``(ok recover)`` ends with a newline (the monitor's does not)."""
OK_SYNCH_SEE = Ok("synch_see")
OK_GAUSSIAN_SEE = Ok("gaussian_see")
