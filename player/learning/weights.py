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

The original C++ learner's files (LinearSarsaAgent: 2^20 doubles, then tiles2's collision table;
16,777,252 bytes on x86-64) can be read and written too (load_weights detects them;
save_original_weights writes them). They record no configuration: the agent must use the
original representation (--tile-widths code, full state, 32 tilings, 2^20 memory) to make sense
of them, which our tiles2-exact hashing then reproduces slot for slot.
"""

from __future__ import annotations

import glob
import json
import os
import tempfile
import time
import zipfile

import numpy as np

from player.learning.sarsa import SmdpAgent

FORMAT = "keepaway-weights-1"
ORIGINAL_MEMORY = 1 << 20
# weights, then m (long), safe (int), calls, clearhits, collisions (long), data (m longs)
ORIGINAL_SIZE = ORIGINAL_MEMORY * 8 + 8 + 4 + 3 * 8 + ORIGINAL_MEMORY * 8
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
    counters = np.array([table.stored, table.displaced, table.probes, agent.episodes], np.int64)
    _atomic_write(path, lambda f: np.savez(
        f, config=np.array(json.dumps(config, sort_keys=True)), slots=slots,
        checks=table.data[slots], weights=agent.weights[slots], counters=counters))


def _atomic_write(path: str, write) -> None:
    """write(file) into a temporary file beside path, fsync, rename over path, fsync the directory."""
    directory = os.path.dirname(os.path.abspath(path))
    os.makedirs(directory, exist_ok=True)
    _remove_stale_temporaries(path)
    fd, tmp = tempfile.mkstemp(prefix=os.path.basename(path) + ".", suffix=".tmp", dir=directory)
    try:
        os.fchmod(fd, 0o644)
        with os.fdopen(fd, "wb") as f:
            write(f)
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


STALE_TMP_SECONDS = 60.0
"""A temporary of ours older than this was left by a process killed mid-save (saves take ms)."""


def _remove_stale_temporaries(path: str) -> None:
    cutoff = time.time() - STALE_TMP_SECONDS
    for tmp in glob.glob(glob.escape(path) + ".*.tmp"):
        try:
            if os.path.getmtime(tmp) < cutoff:
                os.unlink(tmp)
        except OSError:
            pass


def read_config(path: str) -> dict:
    """The configuration stored in a weights file, plus its episode count as "episodes"."""
    config, arrays = _read(path)
    return dict(config, episodes=int(arrays["counters"][3]))


def _read(path: str) -> tuple[dict, dict]:
    if _is_original(path):
        return _read_original(path)
    try:
        with np.load(path, allow_pickle=False) as z:
            arrays = {k: z[k] for k in ("config", "slots", "checks", "weights", "counters")}
        config = json.loads(str(arrays.pop("config")))
    except (OSError, ValueError, KeyError, EOFError, zipfile.BadZipFile) as e:
        raise WeightsError(f"{path}: not a readable keepaway weights file ({e})") from None
    if config.get("format") not in (FORMAT, "linear-sarsa-agent"):
        raise WeightsError(f"{path}: unknown weights format {config.get('format')!r}, expected {FORMAT}")
    return config, arrays


def _is_original(path: str) -> bool:
    try:
        if os.path.getsize(path) != ORIGINAL_SIZE:
            return False
        with open(path, "rb") as f:
            return f.read(2) != b"PK"
    except OSError:
        return False


def _read_original(path: str) -> tuple[dict, dict]:
    """An original LinearSarsaAgent weights file, as if it were ours (the representation is assumed)."""
    raw = np.fromfile(path, dtype=np.uint8)
    n = ORIGINAL_MEMORY
    weights = raw[:8 * n].view(np.float64)
    head = 8 * n
    m = int(raw[head:head + 8].view(np.int64)[0])
    calls, clearhits, collisions = raw[head + 12:head + 36].view(np.int64)
    data = raw[head + 36:].view(np.int64)
    if m != n or len(data) != n:
        raise WeightsError(f"{path}: not an original keepaway weights file (collision table size {m})")
    slots = np.flatnonzero(data != -1)
    config = {"format": "linear-sarsa-agent", "representation": {"memory_size": n, "tilings": 32,
                                                                  "hashing": "tiles2-unh-safe"},
              "learner": {}, "meta": {"original": {"calls": int(calls), "clearhits": int(clearhits),
                                                   "collisions": int(collisions)}}}
    counters = np.array([len(slots), 0, int(collisions), 0], dtype=np.int64)
    return config, {"slots": slots, "checks": data[slots], "weights": weights[slots],
                    "counters": counters}


def save_original_weights(path: str, agent: SmdpAgent) -> None:
    """Write the agent in the original LinearSarsaAgent layout (for the C++ keepaway players)."""
    table = agent.coder.table
    if table.size != ORIGINAL_MEMORY or len(agent.weights) != ORIGINAL_MEMORY:
        raise WeightsError(f"the original format needs --memory-size {ORIGINAL_MEMORY}")
    header = (np.array([table.size], np.int64).tobytes() + np.array([1], np.int32).tobytes()
              + np.array([table.stored, table.stored, table.probes], np.int64).tobytes())
    def write(f):
        f.write(agent.weights.tobytes())
        f.write(header)
        f.write(table.data.tobytes())
    _atomic_write(path, write)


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
    found = config.get("representation", {})
    original = config["format"] != FORMAT           # records only what its layout fixes
    problems = _differences(rep, found, [k for k in rep if k in found] if original else rep)
    meta = meta or {}
    if not original:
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
