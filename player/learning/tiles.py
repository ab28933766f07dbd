"""One-dimensional tile coding hashed into a fixed memory (paper section 4.2; Sutton's tiles2).

Every state variable v gets `tilings` one-dimensional tilings of width widths[v], tiling j offset
by j/tilings of a width; each (action a, variable v) pair indexes its tilings differently, so an
action's feature set F_a holds n_vars * tilings active tiles (416 for 3v2).

Hashing reproduces tiles2 exactly (Sutton's ``tiles2.cc`` in the UT keepaway learning code):
quantise q = floor(x * T) with x = float32(s / width); tiling j's coordinate is q - ((q - j) mod T);
the coordinates [c, j, a, v] are hashed by UNH with a table of 2048 words drawn from glibc rand()
after srand(0); a "safe" collision table (check values, double-hash probing) gives each distinct
tile its own slot, so distinct tiles never share a weight while the memory is not full. Original
tiles2 weight files therefore map to the same slots.

Speed: a tile's slot never changes once claimed, so the slots of one (variable, q) pair for all
actions are memoised; a decision costs one quantisation and one gather, and the UNH hash runs
(vectorised) only for values not seen before.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

UNH_SIZE = 2048
MAX_LONG_INT = 2147483647          # tiles2's MaxLONGINT: modulus of the check values
SLOT_INCREMENT = 449               # hash_UNH increment for the slot (tiles2)
CHECK_INCREMENT = 457              # and for the check value
DEFAULT_TILINGS = 32               # paper: 32 tilings per variable
DEFAULT_MEMORY = 1 << 20           # the original RL_MEMORY_SIZE; 3v2 uses about 1.5 % of it
_MEMO_LIMIT = 1 << 18              # (variable, q) entries memoised before the memo is reset
_BIG = 1e9                         # |s / width| is clipped to this for non-finite or absurd input
MAX_PROBES = 1024                  # a table this crowded is full: the tile shares its home slot


def glibc_rand(seed: int, count: int) -> list[int]:
    """The first `count` values of glibc rand() after srand(seed) (TYPE_3 additive generator)."""
    r = [0] * (344 + count)
    r[0] = seed if seed != 0 else 1
    for i in range(1, 31):
        r[i] = (16807 * r[i - 1]) % 2147483647
    for i in range(31, 34):
        r[i] = r[i - 31]
    for i in range(34, 344 + count):
        r[i] = (r[i - 31] + r[i - 3]) & 0xFFFFFFFF
    return [v >> 1 for v in r[344:]]


def unh_table() -> np.ndarray:
    """tiles2's rndseq: 2048 words of four rand() & 0xff bytes each (first byte most significant)."""
    if _UNH[0] is None:
        b = np.array(glibc_rand(0, 4 * UNH_SIZE), dtype=np.int64).reshape(UNH_SIZE, 4) & 0xFF
        _UNH[0] = (b[:, 0] << 24) | (b[:, 1] << 16) | (b[:, 2] << 8) | b[:, 3]
    return _UNH[0]


_UNH: list[np.ndarray | None] = [None]


@dataclass
class CollisionStats:
    """Counts of the collision table. A collision here is a tile that could not take its home slot."""
    stored: int          # distinct tiles holding a slot
    displaced: int       # of those, tiles placed by probing (their home slot was taken)
    probes: int          # probe steps spent placing them
    memory: int          # slots in the table
    shared: int = 0      # tile look-ups that found the table full and shared their home slot

    @property
    def collision_rate(self) -> float:
        return self.displaced / self.stored if self.stored else 0.0

    @property
    def load(self) -> float:
        return self.stored / self.memory


class CollisionTable:
    """tiles2's safe collision table: slot -> check value of the tile owning it (-1 when free)."""

    def __init__(self, memory_size: int = DEFAULT_MEMORY):
        if memory_size < 2 or memory_size & (memory_size - 1):
            raise ValueError(f"memory size must be a power of two, got {memory_size}")
        self.size = memory_size
        self.mask = memory_size - 1
        self.data = np.full(memory_size, -1, dtype=np.int64)
        self.stored = 0
        self.displaced = 0
        self.probes = 0
        self.shared = 0

    def place(self, home: np.ndarray, check: np.ndarray, slot_sum: np.ndarray) -> np.ndarray:
        """Slots for tiles given their home slots, check values and UNH slot sums, in order.

        Tiles already present resolve in a few vector operations; new tiles claim slots one by
        one in the given order, exactly as tiles2 does. Where tiles2 would abort ("Out of
        Memory"), a tile that finds no place within MAX_PROBES probes shares its home slot.
        """
        data = self.data
        slots = home.copy()
        todo = np.flatnonzero(data[slots] != check)
        if todo.size == 0:
            return slots
        step = 1 + 2 * (slot_sum[todo] % (MAX_LONG_INT // 4))
        pos = slots[todo]
        chk = check[todo]
        probes = np.zeros(todo.size, dtype=np.int64)
        # Walk every unresolved tile along its probe sequence until it meets its own check value
        # (present) or a free slot (new); slots claimed in this call are handled sequentially below.
        live = np.arange(todo.size)
        while live.size:
            d = data[pos[live]]
            moving = (d != chk[live]) & (d != -1)
            live = live[moving]
            pos[live] = (pos[live] + step[live]) & self.mask
            probes[live] += 1
            live = live[probes[live] < MAX_PROBES]
        for k in range(todo.size):
            p = int(pos[k])
            c = int(chk[k])
            n = int(probes[k])
            while data[p] != c:
                if n >= MAX_PROBES:
                    p = int(home[todo[k]])
                    self.shared += 1
                    break
                if data[p] == -1:
                    data[p] = c
                    self.stored += 1
                    self.displaced += n > 0
                    self.probes += n
                    break
                p = (p + int(step[k])) & self.mask
                n += 1
            slots[todo[k]] = p
        return slots

    def stats(self) -> CollisionStats:
        return CollisionStats(self.stored, self.displaced, self.probes, self.size, self.shared)


class TileCoder:
    """Active tiles of every action for a state vector, as an (n_vars, n_actions * tilings) block."""

    def __init__(self, widths, n_actions: int, tilings: int = DEFAULT_TILINGS,
                 table: CollisionTable | None = None):
        self.widths = np.asarray(widths, dtype=np.float64).copy()
        self.n_vars = len(self.widths)
        self.n_actions = n_actions
        self.tilings = tilings
        self.table = table if table is not None else CollisionTable()
        self.tiles_per_action = self.n_vars * tilings
        t = unh_table()
        j = np.arange(tilings)
        v = np.arange(self.n_vars)
        a = np.arange(n_actions)
        # UNH sum = T[c] + T[j + inc] + T[a + 2 inc] + T[v + 3 inc]: all but the first term are fixed.
        def const(inc):
            return (t[(j[None, None, :] + inc) % UNH_SIZE] + t[(a[None, :, None] + 2 * inc) % UNH_SIZE]
                    + t[(v[:, None, None] + 3 * inc) % UNH_SIZE])
        self._slot_const = const(SLOT_INCREMENT)       # (n_vars, n_actions, tilings)
        self._check_const = const(CHECK_INCREMENT)
        self._unh = t
        self._j = j
        self._memo: dict[int, int] = {}            # (q * n_vars + v) -> row of _slab
        self._slab = np.empty((1024, n_actions * tilings), dtype=np.int64)

    def quantise(self, state) -> list[int]:
        """q = floor(float32(s / width) * tilings) per variable, as tiles2 does."""
        x = (np.asarray(state, dtype=np.float64) / self.widths).astype(np.float32).tolist()
        n = self.tilings
        try:
            return [math.floor(xi * n) for xi in x]
        except (ValueError, OverflowError):     # NaN or inf from a broken state: clip, don't crash
            return [math.floor(min(max(xi, -_BIG), _BIG) * n) if xi == xi else 0 for xi in x]

    def _hash_variable(self, v: int, q: int) -> np.ndarray:
        """Slots of all actions' tilings of variable v at quantised value q, claiming new tiles."""
        c = q - ((q - self._j) % self.tilings)
        tc = self._unh[c % UNH_SIZE][None, :]
        slot_sum = tc + self._slot_const[v]
        check = (tc + self._check_const[v]) % MAX_LONG_INT
        home = slot_sum & self.table.mask
        return self.table.place(home.ravel(), check.ravel(), slot_sum.ravel())

    def _memo_row(self, key: int, v: int, q: int) -> int:
        if len(self._memo) >= _MEMO_LIMIT:
            self.reset_memo()
        n = len(self._memo)
        if n == len(self._slab):
            self._slab = np.concatenate((self._slab, np.empty_like(self._slab)))
        self._slab[n] = self._hash_variable(v, q)
        self._memo[key] = n
        return n

    def tiles(self, state) -> np.ndarray:
        """Slot block (n_vars, n_actions * tilings): row v holds action 0's tilings of variable v,
        then action 1's, ...; an action's feature set F_a is the column band a."""
        memo = self._memo
        nv = self.n_vars
        rows = []
        for v, q in enumerate(self.quantise(state)):
            key = q * nv + v
            row = memo.get(key)
            rows.append(self._memo_row(key, v, q) if row is None else row)
        return self._slab.take(rows, axis=0)

    def reset_memo(self) -> None:
        """Forget memoised slots (needed after the collision table is replaced)."""
        self._memo.clear()
