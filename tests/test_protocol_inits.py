"""protocol.inits reads a client's first datagram as rcssserver 19 does and refuses a malformed
one with rcssserver's reply (the server's bad-input captures check the same through the server)."""

import pytest

from protocol import replies
from protocol.inits import (InitRefused, parse_coach_init, parse_player_init, parse_reconnect,
                            parse_trainer_init)


def test_player_init() -> None:
    assert parse_player_init("(init Keepers (version 15))") == ("Keepers", 15.0, False)
    assert parse_player_init("(init Takers (version 9.3) (goalie))") == ("Takers", 9.3, True)
    assert parse_player_init("(init T)") == ("T", 3.0, False)
    for text, reply in (("(init)", replies.ILLEGAL_TEAMNAME),
                        ("(init Averyveryverylongteam)", replies.ILLEGAL_TEAMNAME_OR_TOO_LONG),
                        ("(init T (version x))", replies.ILLEGAL_COMMAND_FORM),
                        ("(init T (colour red))", replies.ILLEGAL_COMMAND_FORM)):
        with pytest.raises(InitRefused) as e:
            parse_player_init(text)
        assert e.value.reply == reply and e.value.reply.format().endswith(b"\0"), text


def test_reconnect_trainer_and_coach_inits() -> None:
    assert parse_reconnect("(reconnect Keepers 2)") == ("Keepers", 2)
    with pytest.raises(InitRefused):
        parse_reconnect("(reconnect Keepers)")
    assert parse_trainer_init("(init (version 15))") == 15.0
    assert parse_trainer_init("(init)") == 3.0  # rcssserver's default when sscanf fails
    assert parse_coach_init("(init Keepers (version 15))") == ("Keepers", "", 15.0)
    assert parse_coach_init("(init Keepers Coach)") == ("Keepers", "Coach", None)
    with pytest.raises(InitRefused) as e:
        parse_coach_init("(init Keepers Coach% (version 15))")
    assert e.value.reply == replies.ILLEGAL_COACHNAME_OR_TOO_LONG
