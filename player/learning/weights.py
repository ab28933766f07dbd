"""Weights files: weights + hashing state + configuration, written atomically.

Format: an uncompressed .npz (numpy zip) holding
  config    JSON text: {"format": ..., "representation": {...}, "learner": {...}, "meta": {...}}
  slots     int64, the collision-table slots in use
  checks    int64, the check value stored in each of those slots
  weights   float64, the weight of each of those slots
  counters  int64 [stored, displaced, probes, episodes]
Only used slots are stored (a weight is only ever updated at a claimed slot), so a 3v2 file is a
few hundred kilobytes instead of the 16 MB of the original dense format.

Saving writes a temporary file in the same directory, fsyncs it, renames it over the target and
fsyncs the directory: a process killed at any moment leaves either the old file or the new one.
Loading refuses a file whose representation (variables, actions, tilings, widths, memory size,
hashing, and the keepaway setup recorded in meta) differs from the agent's, naming the fields.
"""

from __future__ import annotations

import json
import os
import tempfile
import zipfile

import numpy as np

from player.learning.sarsa import SmdpAgent

FORMAT = "keepaway-weights-1"
# meta fields that change what the state variables mean; other meta (field size, seed) is informative.
STRICT_META = ("keepers", "takers", "state_vars", "tile_widths_scheme")


class WeightsError(ValueError):
    """A weights file that cannot be loaded into this agent (corrupt, foreign or mismatched)."""


def save_weights(path: str, agent: SmdpAgent, meta: dict | None = None) -> None:
    """Atomically write the agent's weights, collision table and configuration to path."""
    table = agent.coder.table
    slots = np.flatnonzero(table.data != -1)
    config = {"format": FORMAT, "representation": agent.representation(),
              "learner": agent.config.as_dict(), "meta": meta or {}}
    directory = os.path.dirname(os.path.abspath(path))
    os.makedirs(directory, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=os.path.basename(path) + ".", suffix=".tmp", dir=directory)
    try:
        os.fchmod(fd, 0o644)
        with os.fdopen(fd, "wb") as f:
            np.savez(f, config=np.array(json.dumps(config, sort_keys=True)), slots=slots,
                     checks=table.data[slots], weights=agent.weights[slots],
                     counters=np.array([table.stored, table.displaced, table.probes,
                                        agent.episodes], dtype=np.int64))
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except BaseException:
        try:
            os.unlink(tmp)
        except OSError:
            pass
        raise
    try:
        dfd = os.open(directory, os.O_RDONLY)
        try:
            os.fsync(dfd)
        finally:
            os.close(dfd)
    except OSError:
        pass


def read_config(path: str) -> dict:
    """The configuration stored in a weights file."""
    return _read(path)[0]


def _read(path: str) -> tuple[dict, dict]:
    try:
        with np.load(path, allow_pickle=False) as z:
            arrays = {k: z[k] for k in ("config", "slots", "checks", "weights", "counters")}
        config = json.loads(str(arrays.pop("config")))
    except (OSError, ValueError, KeyError, EOFError, zipfile.BadZipFile) as e:
        raise WeightsError(f"{path}: not a readable keepaway weights file ({e})") from None
    if config.get("format") != FORMAT:
        raise WeightsError(f"{path}: unknown weights format {config.get('format')!r}, expected {FORMAT}")
    return config, arrays


def _differences(expected: dict, found: dict, keys) -> list[str]:
    return [f"{k}: file has {found.get(k)!r}, this keeper uses {expected.get(k)!r}"
            for k in keys if found.get(k) != expected.get(k)]


def load_weights(path: str, agent: SmdpAgent, meta: dict | None = None) -> dict:
    """Load path into agent (weights, collision table, episode count); return the file's config.

    Raises WeightsError, naming every mismatched field, if the file was written for another
    representation; the agent is left untouched in that case.
    """
    config, arrays = _read(path)
    rep = agent.representation()
    problems = _differences(rep, config.get("representation", {}), rep.keys())
    meta = meta or {}
    problems += _differences(meta, config.get("meta", {}), [k for k in STRICT_META if k in meta])
    if problems:
        raise WeightsError(f"{path} was written for another configuration:\n  " + "\n  ".join(problems))
    slots, checks, weights, counters = (arrays[k] for k in ("slots", "checks", "weights", "counters"))
    size = agent.coder.table.size
    if not (len(slots) == len(checks) == len(weights) and counters.shape == (4,)
            and (len(slots) == 0 or (slots.min() >= 0 and slots.max() < size))):
        raise WeightsError(f"{path}: inconsistent arrays (corrupt file)")
    table = agent.coder.table
    table.data.fill(-1)
    table.data[slots] = checks
    agent.weights.fill(agent.config.initial_weight)
    agent.weights[slots] = weights
    table.stored, table.displaced, table.probes, agent.episodes = (int(c) for c in counters)
    agent.coder.reset_memo()
    return config
