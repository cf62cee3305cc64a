"""Per-episode random streams: numpy's ``SeedSequence`` spawn tree, computed in bulk.

Episode ``i`` of a run with seed ``seed`` draws everything from
``numpy.random.default_rng(SeedSequence(seed).spawn(n)[i])``, a PCG64 generator. That is
what makes samples independent of the number of workers and of batching. Building those
objects costs about 30 microseconds per episode in Python, which is more than a whole
compiled episode of a small task, so this module also computes the generators' initial
PCG64 states for many episodes at once with numpy array operations
(:meth:`EpisodeSeeds.pcg64_states`), bit for bit what numpy computes one at a time.
A compiled episode runner steps them with :mod:`famsec_core.pcg64_numba`; the draws equal
``Generator.random()`` on the corresponding numpy generator.

State layout: one row of four ``uint64`` words per episode, ``(state_hi, state_lo,
inc_hi, inc_lo)``: PCG64's 128-bit LCG state and increment.
"""

from __future__ import annotations

import functools
from collections.abc import Iterator, Sequence
from typing import overload

import numpy as np

from .errors import ParameterError
from .integers import check_integer

__all__ = ["EpisodeSeeds", "episode_seed", "pcg64_states"]

# Constants of numpy's SeedSequence (numpy/random/bit_generator.pyx) and PCG64.
_INIT_A = 0x43B0D7E5
_MULT_A = 0x931E8875
_INIT_B = 0x8B51F9DD
_MULT_B = 0x58F38DED
_MIX_MULT_L = 0xCA01F9DD
_MIX_MULT_R = 0x4973F715
_MASK32 = 0xFFFFFFFF
_POOL_SIZE = 4
_PCG_MULT = 0x2360ED051FC65DA44385DF649FCCF645
_U32 = np.uint32
_U64 = np.uint64


def episode_seed(seed: int, index: int) -> np.random.SeedSequence:
    """``SeedSequence(seed).spawn(n)[index]`` for any ``n > index``, without spawning."""
    return np.random.SeedSequence(seed, spawn_key=(index,))


def _words(value: int) -> list[int]:
    """numpy's little-endian uint32 words of a non-negative int (0 -> [0])."""
    out = [value & _MASK32]
    value >>= 32
    while value:
        out.append(value & _MASK32)
        value >>= 32
    return out


def _hashmix32(value: int, const: int) -> tuple[int, int]:
    """SeedSequence's hashmix on Python ints: (mixed value, next hash constant)."""
    value ^= const
    const = (const * _MULT_A) & _MASK32
    value = (value * const) & _MASK32
    return value ^ (value >> 16), const


def _mix32(x: int, y: int) -> int:
    result = (_MIX_MULT_L * x - _MIX_MULT_R * y) & _MASK32
    return result ^ (result >> 16)


@functools.lru_cache(maxsize=64)
def _prefix(seed: int) -> tuple[tuple[int, ...], int]:
    """The pool after mixing everything but the spawn index, and the hash constant then.

    For ``SeedSequence(seed, spawn_key=(i,))`` the entropy is the seed's words (padded to
    the pool size) followed by ``i``; all but the last word are common to every episode.
    """
    run = _words(seed)
    run += [0] * (_POOL_SIZE - len(run))
    const = _INIT_A
    mixer = []
    for i in range(_POOL_SIZE):
        value, const = _hashmix32(run[i], const)
        mixer.append(value)
    for src in range(_POOL_SIZE):
        for dst in range(_POOL_SIZE):
            if src != dst:
                value, const = _hashmix32(mixer[src], const)
                mixer[dst] = _mix32(mixer[dst], value)
    for word in run[_POOL_SIZE:]:
        for dst in range(_POOL_SIZE):
            value, const = _hashmix32(word, const)
            mixer[dst] = _mix32(mixer[dst], value)
    return tuple(mixer), const


def _states_small(seed: int, indices: Sequence[int]) -> np.ndarray:
    """Python-int path (cheaper than array operations for a handful of episodes)."""
    prefix, const0 = _prefix(seed)
    lo64 = (1 << 64) - 1
    lo128 = (1 << 128) - 1
    rows = []
    for index in indices:
        const = const0
        pool = []
        for dst in range(_POOL_SIZE):
            value, const = _hashmix32(index, const)
            pool.append(_mix32(prefix[dst], value))
        const = _INIT_B
        words = []
        for k in range(8):
            value = pool[k % _POOL_SIZE] ^ const
            const = (const * _MULT_B) & _MASK32
            value = (value * const) & _MASK32
            words.append(value ^ (value >> 16))
        v = [words[2 * k] | (words[2 * k + 1] << 32) for k in range(4)]
        initstate, initseq = (v[0] << 64) | v[1], (v[2] << 64) | v[3]
        inc = ((initseq << 1) | 1) & lo128
        state = (inc + initstate) & lo128  # step from 0 gives inc
        state = (state * _PCG_MULT + inc) & lo128
        rows.append([state >> 64, state & lo64, inc >> 64, inc & lo64])
    return np.array(rows, dtype=_U64).reshape(-1, 4)


def _hashmix_arr(value: np.ndarray, const: int) -> tuple[np.ndarray, int]:
    value = value ^ _U32(const)
    const = (const * _MULT_A) & _MASK32
    value = value * _U32(const)
    return value ^ (value >> _U32(16)), const


def _mix_arr(x: int, y: np.ndarray) -> np.ndarray:
    result = _U32((_MIX_MULT_L * x) & _MASK32) - _U32(_MIX_MULT_R) * y
    return result ^ (result >> _U32(16))


def _mulhi64(a: np.ndarray, b: int) -> np.ndarray:
    m = _U64(_MASK32)
    a_lo, a_hi = a & m, a >> _U64(32)
    b_lo, b_hi = _U64(b & _MASK32), _U64(b >> 32)
    p0, p1, p2, p3 = a_lo * b_lo, a_lo * b_hi, a_hi * b_lo, a_hi * b_hi
    mid = (p0 >> _U64(32)) + (p1 & m) + (p2 & m)
    return p3 + (p1 >> _U64(32)) + (p2 >> _U64(32)) + (mid >> _U64(32))


def _step(hi: np.ndarray, lo: np.ndarray, inc_hi: np.ndarray, inc_lo: np.ndarray
          ) -> tuple[np.ndarray, np.ndarray]:
    """One PCG64 LCG step, state * MULT + inc modulo 2**128, on (hi, lo) word arrays."""
    m_hi, m_lo = _PCG_MULT >> 64, _PCG_MULT & ((1 << 64) - 1)
    new_lo = lo * _U64(m_lo)
    new_hi = _mulhi64(lo, m_lo) + hi * _U64(m_lo) + lo * _U64(m_hi)
    out_lo = new_lo + inc_lo
    carry = (out_lo < new_lo).astype(_U64)
    return new_hi + inc_hi + carry, out_lo


#: Below this many episodes the Python-int path is faster than array operations.
_SMALL = 16


def _states_for(seed: int, indices: np.ndarray) -> np.ndarray:
    if indices.size and int(indices.max()) > _MASK32:
        return np.array([_state_of(episode_seed(seed, int(i))) for i in indices],
                        dtype=_U64).reshape(-1, 4)
    if indices.size <= _SMALL:
        return _states_small(seed, indices.tolist())
    prefix, const = _prefix(seed)
    spawn = indices.astype(_U32)
    pool = []
    for dst in range(_POOL_SIZE):
        value, const = _hashmix_arr(spawn, const)
        pool.append(_mix_arr(prefix[dst], value))
    # generate_state(4, uint64): 8 uint32 words from the pool, as little-endian pairs.
    const = _INIT_B
    words = []
    for k in range(8):
        value = pool[k % _POOL_SIZE] ^ _U32(const)
        const = (const * _MULT_B) & _MASK32
        value = value * _U32(const)
        words.append((value ^ (value >> _U32(16))).astype(_U64))
    seed_hi, seed_lo, init_hi, init_lo = (words[2 * k] | (words[2 * k + 1] << _U64(32))
                                          for k in range(4))
    # pcg64_set_seed -> pcg_setseq_128_srandom_r: inc = (initseq << 1) | 1; state = 0;
    # step (state = inc); state += initstate; step.
    inc_hi = (init_hi << _U64(1)) | (init_lo >> _U64(63))
    inc_lo = (init_lo << _U64(1)) | _U64(1)
    lo = inc_lo + seed_lo
    hi = inc_hi + seed_hi + (lo < inc_lo).astype(_U64)
    hi, lo = _step(hi, lo, inc_hi, inc_lo)
    return np.stack([hi, lo, inc_hi, inc_lo], axis=1)


def _state_of(seq: np.random.SeedSequence) -> list[int]:
    st = np.random.PCG64(seq).state["state"]
    s, inc = int(st["state"]), int(st["inc"])
    lo64 = (1 << 64) - 1
    return [s >> 64, s & lo64, inc >> 64, inc & lo64]


class EpisodeSeeds(Sequence[np.random.SeedSequence]):
    """The seed sequences of episodes ``start .. stop - 1`` of a run seeded with ``seed``.

    Item ``k`` equals ``SeedSequence(seed).spawn(n)[start + k]`` (for any ``n >= stop``);
    items are built on demand. :meth:`pcg64_states` gives every episode's initial PCG64
    state at once for compiled runners.
    """

    __slots__ = ("seed", "start", "stop")

    def __init__(self, seed: int, start: int, stop: int) -> None:
        self.seed = check_integer(seed, "seed")
        if not 0 <= start <= stop:
            raise ParameterError(f"episode range [{start}, {stop}) must have 0 <= start <= stop")
        self.start, self.stop = int(start), int(stop)

    def __len__(self) -> int:
        return self.stop - self.start

    @overload
    def __getitem__(self, i: int) -> np.random.SeedSequence: ...
    @overload
    def __getitem__(self, i: slice) -> EpisodeSeeds: ...

    def __getitem__(self, i: int | slice) -> np.random.SeedSequence | EpisodeSeeds:
        if isinstance(i, slice):
            lo, hi, step = i.indices(len(self))
            if step != 1:
                raise ValueError("EpisodeSeeds slices must be contiguous")
            return EpisodeSeeds(self.seed, self.start + lo, self.start + max(lo, hi))
        n = len(self)
        if i < 0:
            i += n
        if not 0 <= i < n:
            raise IndexError(f"episode {i} is outside [0, {n})")
        return episode_seed(self.seed, self.start + i)

    def __iter__(self) -> Iterator[np.random.SeedSequence]:
        return (episode_seed(self.seed, j) for j in range(self.start, self.stop))

    def __repr__(self) -> str:
        return f"EpisodeSeeds(seed={self.seed}, start={self.start}, stop={self.stop})"

    def __eq__(self, other: object) -> bool:
        return (isinstance(other, EpisodeSeeds) and
                (self.seed, self.start, self.stop) == (other.seed, other.start, other.stop))

    __hash__ = None  # type: ignore[assignment]

    def __reduce__(self) -> tuple[object, ...]:
        return (EpisodeSeeds, (self.seed, self.start, self.stop))

    @property
    def indices(self) -> range:
        """The episode indices within the run."""
        return range(self.start, self.stop)

    def pcg64_states(self) -> np.ndarray:
        """Initial PCG64 states, shape ``(len(self), 4)`` uint64 (see the module docstring)."""
        return _states_for(self.seed, np.arange(self.start, self.stop, dtype=np.int64))


def pcg64_states(seeds: Sequence[np.random.SeedSequence]) -> np.ndarray:
    """Initial PCG64 states of ``default_rng(s)`` for each seed, shape ``(len(seeds), 4)``.

    Computed in bulk for :class:`EpisodeSeeds`; one at a time through numpy otherwise.
    The rows are writable: a runner steps them in place.
    """
    if isinstance(seeds, EpisodeSeeds):
        return seeds.pcg64_states()
    return np.array([_state_of(s) for s in seeds], dtype=_U64).reshape(-1, 4)
