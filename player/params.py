"""The parameters a player plans with: the server's, with its own player type laid over them.

Read from the server_param / player_type messages by protocol.params (rcssserver's names and
defaults); flattened into one namespace because the skills read them on every cycle.
"""

from __future__ import annotations

from types import SimpleNamespace

from protocol.params import PlayerType, ServerParam


class Params(SimpleNamespace):
    """Server parameters merged with the client's own player type (type 0 in keepaway)."""

    def __init__(self, sp: ServerParam | None = None) -> None:
        super().__init__()
        self.server = sp or ServerParam()
        self.set_server(self.server)

    def set_server(self, sp: ServerParam) -> None:
        self.server = sp
        self.__dict__.update(sp.as_dict())
        self.set_type(PlayerType.default(sp))

    def set_type(self, pt: PlayerType) -> None:
        """Use ``pt``'s values (only type 0 is used in keepaway)."""
        self.__dict__.update(pt.as_dict())
        self.kickable_area = self.player_size + self.ball_size + self.kickable_margin
