"""The `remote` keeper policy: the keeper's SMDP decisions answered by another process.

The keeper stays its own process, talking UDP to the server and running its own skills; only its
decision points go out over a local (AF_UNIX stream) socket, one JSON line each, and it waits for
the answer before it acts (in synchronous mode the server waits for its ``(done)`` meanwhile, so
the game is the one an in-process policy would play). This module is the one place of that
format; ``keepaway_env`` (the Gymnasium and PettingZoo environments) is its other end.

Keeper -> environment, one line per call of the KeeperPolicy protocol:
  ``Decision(episode, cycle, reward, state, n_actions)``  start_episode (``reward`` null) or step
  ``Decision(episode, cycle, reward, None, 0)``           end_episode (no state: it is over)
``episode`` counts the episode resets the keeper has seen (the same count in every keeper of a
game), so the environment tells a teammate's first decision of the next episode from one in the
current episode whatever order their messages arrive in.
Environment -> keeper, after each decision with a state: ``Answer(action)``.
``reward`` is in cycles since the keeper's previous decision (paper section 4, r_i = t_i - t_{i-1}).
"""

from __future__ import annotations

import argparse
import socket

import msgspec
import numpy as np


class Decision(msgspec.Struct, array_like=True):
    episode: int
    cycle: int
    reward: float | None
    state: list[float] | None
    n_actions: int

    @property
    def end(self) -> bool:
        """The episode ended; no answer is expected."""
        return self.state is None


class Answer(msgspec.Struct, array_like=True):
    action: int


_encode = msgspec.json.Encoder().encode
decode_decision = msgspec.json.Decoder(Decision).decode
decode_answer = msgspec.json.Decoder(Answer).decode


def encode(msg: Decision | Answer) -> bytes:
    """One message as a line."""
    return _encode(msg) + b"\n"


class LineSocket:
    """Newline-delimited messages over a connected stream socket (both ends use it)."""

    def __init__(self, sock: socket.socket) -> None:
        self.sock = sock
        self.buf = b""

    def send(self, msg: Decision | Answer) -> None:
        self.sock.sendall(encode(msg))

    def lines(self) -> list[bytes]:
        """Complete lines already received, without waiting (b"" chunk = peer closed: EOFError)."""
        data = self.sock.recv(1 << 16)
        if not data:
            raise EOFError("peer closed the connection")
        self.buf += data
        *out, self.buf = self.buf.split(b"\n")
        return out

    def read_line(self) -> bytes:
        """The next line, waiting for it."""
        while b"\n" not in self.buf:
            data = self.sock.recv(1 << 16)
            if not data:
                raise EOFError("peer closed the connection")
            self.buf += data
        line, _, self.buf = self.buf.partition(b"\n")
        return line

    def close(self) -> None:
        self.sock.close()


class RemotePolicy:
    """KeeperPolicy whose choices come from the process listening at ``--remote PATH``.

    A lost connection ends the keeper (SystemExit): its decisions have no one to make them.
    """

    def __init__(self, args: argparse.Namespace) -> None:
        path = getattr(args, "remote", None)
        if not path:
            raise SystemExit("keeper: --policy remote needs --remote PATH (the environment's socket)")
        s = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
        try:
            s.connect(path)
        except OSError as e:
            raise SystemExit(f"keeper: cannot reach the environment at {path}: {e}") from None
        self.conn = LineSocket(s)
        self.agent = None

    def attach(self, agent) -> None:
        """The keeper's KeeperAgent, read for the episode count and the cycle of each message."""
        self.agent = agent

    def _where(self) -> tuple[int, int]:
        a = self.agent
        return (a.episodes, a.wm.time) if a is not None else (0, 0)

    def _ask(self, reward: float | None, state: np.ndarray, n_actions: int) -> int:
        try:
            self.conn.send(Decision(*self._where(), reward, state.tolist(), n_actions))
            return decode_answer(self.conn.read_line()).action
        except (OSError, EOFError, msgspec.DecodeError) as e:
            raise SystemExit(f"keeper: the environment went away ({e})") from None

    def start_episode(self, state: np.ndarray, n_actions: int) -> int:
        return self._ask(None, state, n_actions)

    def step(self, reward: float, state: np.ndarray, n_actions: int) -> int:
        return self._ask(reward, state, n_actions)

    def end_episode(self, reward: float) -> None:
        try:
            self.conn.send(Decision(*self._where(), reward, None, 0))
        except OSError as e:
            raise SystemExit(f"keeper: the environment went away ({e})") from None

    def close(self) -> None:
        self.conn.close()


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument_group("remote policy").add_argument(
        "--remote", metavar="PATH", default=None,
        help="--policy remote: the environment's AF_UNIX socket that answers the decisions")
