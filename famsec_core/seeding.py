"""Per-episode random streams: numpy's ``SeedSequence`` spawn tree, computed in bulk.

Episode ``i`` of a run with seed ``seed`` owns the seed sequence
``c_i = SeedSequence(seed).spawn(n)[i]``, which spawns three PCG64 generators, always in
this order (:data:`STREAMS`, :func:`episode_streams`): the *environment* stream (every
transition draw), the *world* stream (what the world draws hidden from the agent: a
random initial state, observations) and the *policy* stream (the solver's own
randomness: exploration, rollouts, planning simulations). Samples are therefore
independent of the number of workers and of batching, and two runs with the same seed
face the same environment and world draws whatever their policies do (a paired design:
common random numbers).

Building those objects costs about 30 microseconds per generator in Python, which is
more than a whole compiled episode of a small task, so this module also computes the
generators' initial PCG64 states for many episodes at once with numpy array operations
(:meth:`EpisodeSeeds.stream_states`, and :meth:`EpisodeSeeds.pcg64_states` for
``default_rng(c_i)`` itself), bit for bit what numpy computes one at a time. A compiled
episode runner steps them with :mod:`famsec_core.pcg64_numba`; the draws equal
``Generator.random()`` on the corresponding numpy generator.

State layout: one row of four ``uint64`` words per generator, ``(state_hi, state_lo,
inc_hi, inc_lo)``: PCG64's 128-bit LCG state and increment.
"""

from __future__ import annotations

import functools
from collections.abc import Iterator, Sequence
from typing import overload

import attrs
import numpy as np

from .errors import ParameterError
from .integers import check_integer

__all__ = ["EpisodeSeeds", "EpisodeStreams", "STREAMS", "episode_seed", "episode_streams",
           "stream_seeds", "pcg64_states", "stream_states"]

#: The three generators of an episode, in the order they are spawned from its seed
#: sequence: every transition draw, what the world draws hidden from the agent (a random
#: initial state, observations), and the solver's own randomness.
STREAMS = ("environment", "world", "policy")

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


def stream_seeds(seed_seq: np.random.SeedSequence) -> tuple[np.random.SeedSequence, ...]:
    """The seed sequences of an episode's three streams (:data:`STREAMS` order).

    They equal the first ``seed_seq.spawn(3)`` of a fresh ``seed_seq``, but are built
    from its spawn key, so asking twice (or after other spawns) gives the same three.
    """
    key = tuple(seed_seq.spawn_key)
    return tuple(np.random.SeedSequence(seed_seq.entropy, spawn_key=(*key, k),
                                        pool_size=seed_seq.pool_size)
                 for k in range(len(STREAMS)))


@attrs.frozen(eq=False)
class EpisodeStreams:
    """An episode's three generators: ``environment`` (transitions), ``world`` (hidden
    draws: a random initial state, observations) and ``policy`` (the solver's own)."""

    environment: np.random.Generator
    world: np.random.Generator
    policy: np.random.Generator


def episode_streams(seed_seq: np.random.SeedSequence) -> EpisodeStreams:
    """The three generators of the episode that owns ``seed_seq`` (see :data:`STREAMS`).

    Two runs with the same run seed give episode ``i`` the same environment and world
    streams whatever their policies draw, a paired design (common random numbers).
    """
    env, world, policy = (np.random.default_rng(s) for s in stream_seeds(seed_seq))
    return EpisodeStreams(env, world, policy)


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


def _states_small(seed: int, indices: Sequence[int], tail: Sequence[int] = ()) -> np.ndarray:
    """Python-int path (cheaper than array operations for a handful of episodes).

    ``tail`` are further spawn-key words after the episode index (a stream's child index).
    """
    prefix, const0 = _prefix(seed)
    lo64 = (1 << 64) - 1
    lo128 = (1 << 128) - 1
    rows = []
    for index in indices:
        const = const0
        pool = list(prefix)
        for word in (index, *tail):
            for dst in range(_POOL_SIZE):
                value, const = _hashmix32(word, const)
                pool[dst] = _mix32(pool[dst], value)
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


def _states_for(seed: int, indices: np.ndarray, tail: Sequence[int] = ()) -> np.ndarray:
    """Initial PCG64 states of ``SeedSequence(seed, spawn_key=(i, *tail))`` for each ``i``."""
    return _children_states(seed, indices, (tuple(tail),))[:, 0]


def _children_states(seed: int, indices: np.ndarray, tails: Sequence[tuple[int, ...]]
                     ) -> np.ndarray:
    """States of ``SeedSequence(seed, spawn_key=(i, *t))`` for each ``i`` and tail ``t``,
    shape ``(len(indices), len(tails), 4)``; the mixing of ``i`` is shared by the tails."""
    n = indices.size
    if n and int(indices.max()) > _MASK32:
        return np.array([[_state_of(np.random.SeedSequence(seed, spawn_key=(int(i), *t)))
                          for t in tails] for i in indices], dtype=_U64).reshape(n, -1, 4)
    if n <= _SMALL:
        return np.stack([_states_small(seed, indices.tolist(), t) for t in tails], axis=1)
    prefix, const0 = _prefix(seed)
    spawn = indices.astype(_U32)
    base: list[np.ndarray] = []
    for dst in range(_POOL_SIZE):
        value, const0 = _hashmix_arr(spawn, const0)
        base.append(_mix_arr(prefix[dst], value))
    out = np.empty((n, len(tails), 4), dtype=_U64)
    for k, tail in enumerate(tails):
        pool, const = list(base), const0
        for word in tail:
            for dst in range(_POOL_SIZE):
                mixed, const = _hashmix32(word, const)
                result = _U32(_MIX_MULT_L) * pool[dst] - _U32((_MIX_MULT_R * mixed) & _MASK32)
                pool[dst] = result ^ (result >> _U32(16))
        out[:, k] = _generate(pool)
    return out


def _generate(pool: list[np.ndarray]) -> np.ndarray:
    """PCG64's initial state from mixed pools: ``generate_state(4, uint64)`` (8 uint32
    words as little-endian pairs), then PCG64's seeding; shape ``(n, 4)``."""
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

    def stream_states(self, streams: Sequence[str] = STREAMS) -> np.ndarray:
        """Initial PCG64 states of every episode's streams, shape
        ``(len(self), len(streams), 4)`` uint64: ``[:, k]`` is stream ``streams[k]`` (by
        default all three, in :data:`STREAMS` order; a runner that never draws from one,
        e.g. a deterministic policy's, may leave it out)."""
        idx = np.arange(self.start, self.stop, dtype=np.int64)
        return _children_states(self.seed, idx, [(_stream_index(k),) for k in streams])


def pcg64_states(seeds: Sequence[np.random.SeedSequence]) -> np.ndarray:
    """Initial PCG64 states of ``default_rng(s)`` for each seed, shape ``(len(seeds), 4)``.

    Computed in bulk for :class:`EpisodeSeeds`; one at a time through numpy otherwise.
    The rows are writable: a runner steps them in place.
    """
    if isinstance(seeds, EpisodeSeeds):
        return seeds.pcg64_states()
    return np.array([_state_of(s) for s in seeds], dtype=_U64).reshape(-1, 4)


def stream_states(seeds: Sequence[np.random.SeedSequence],
                  streams: Sequence[str] = STREAMS) -> np.ndarray:
    """Initial PCG64 states of each episode's streams (:func:`episode_streams`), shape
    ``(len(seeds), len(streams), 4)`` uint64, ``[:, k]`` for stream ``streams[k]`` (by
    default all three, in :data:`STREAMS` order).

    Computed in bulk for :class:`EpisodeSeeds`; one at a time through numpy otherwise.
    The rows are writable: a compiled runner steps them in place.
    """
    if isinstance(seeds, EpisodeSeeds):
        return seeds.stream_states(streams)
    which = [_stream_index(k) for k in streams]
    rows = [[_state_of(stream_seeds(seq)[k]) for k in which] for seq in seeds]
    return np.array(rows, dtype=_U64).reshape(-1, len(which), 4)


def _stream_index(name: str) -> int:
    if name not in STREAMS:
        raise ParameterError(f"stream {name!r} is not one of {', '.join(STREAMS)}")
    return STREAMS.index(name)
