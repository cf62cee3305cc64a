"""Properties of the reliability layer: the store entry checksum, the path check, the
evidence minimums and the machine's limits (issue 19)."""

from __future__ import annotations

import itertools
import json
import os
from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import famsec_core as fc
from famsec_core.cli.paths import NamedPath, PathClashError, check_distinct
from famsec_core.entry_checksum import ChecksumError, read_entry, seal, unseal
from famsec_core.errors import EvidenceError, ParameterError
from famsec_core.evidence_minimums import (
    MIN_SAMPLES,
    NO_SPREAD,
    RANGE_EXCLUDES_REWARDS,
)
from famsec_core.resources import check_workers, worker_limit
from famsec_core.testing.strategies import store_payloads

json_values = store_payloads(max_leaves=12)
HEADER = {"format": "famsec-store", "format_version": 2, "namespace": "ns", "key": "k"}


@given(payload=json_values)
def test_seal_then_unseal_gives_the_payload_back(payload: object) -> None:
    body = json.dumps(payload, separators=(",", ":")).encode()
    header, back = unseal(seal(HEADER, body))
    assert back == body and {k: header[k] for k in HEADER} == HEADER
    assert json.loads(seal(HEADER, body))["payload"] == payload  # still one JSON document


@given(payload=json_values, at=st.integers(0, 10**6), byte=st.integers(0, 255))
def test_any_changed_payload_byte_fails_the_checksum(payload: object, at: int,
                                                     byte: int) -> None:
    body = json.dumps(payload, separators=(",", ":")).encode()
    raw = bytearray(seal(HEADER, body))
    start = raw.index(b',"payload":') + len(b',"payload":')
    i = start + at % len(body)
    if raw[i] == byte:
        byte = (byte + 1) % 256
    raw[i] = byte
    with pytest.raises(ChecksumError):
        unseal(bytes(raw))


@given(cut=st.integers(1, 200))
def test_a_truncated_entry_fails(cut: int) -> None:
    raw = seal(HEADER, json.dumps(list(range(50))).encode())
    with pytest.raises(ChecksumError):
        unseal(raw[: max(0, len(raw) - cut)])


def test_same_file_by_link_or_hard_link_clashes(tmp_path: Path) -> None:
    a = tmp_path / "a.db"
    a.write_text("x")
    (tmp_path / "soft").symlink_to(a)
    os.link(a, tmp_path / "hard")
    for other in ("soft", "hard", "a.db", "./a.db"):
        with pytest.raises(PathClashError):
            check_distinct([NamedPath("--history", str(a), "update"),
                            NamedPath("--observations", str(tmp_path / other), "input")])
    check_distinct([NamedPath("--trusted", str(a), "input"),
                    NamedPath("--candidate", str(tmp_path / "soft"), "input")])
    check_distinct([NamedPath("--out", str(tmp_path / "x"), "output"),
                    NamedPath("--html", str(tmp_path / "y"), "output")])



@given(parts=st.lists(st.sampled_from(["a", "distributions", "..", ".", "..odd", "done"]),
                      max_size=4),
       role=st.sampled_from(["input", "output", "update"]), store_first=st.booleans())
@settings(max_examples=200)
def test_a_written_path_in_the_stores_folders_clashes(store_with_entries: Path,
                                                      parts: list[str], role: str,
                                                      store_first: bool) -> None:
    """Refused exactly when a written path (a file or a folder) names the store or lies in
    one of its own folders: ``distributions``, and ``done`` that holds an entry; never in
    the user's folder ``a`` beside them, nor outside the store, in either order."""
    root = store_with_entries
    target = os.path.join(str(root), *parts) if parts else str(root)
    real = Path(os.path.realpath(target))
    same = real == root
    inside = real.is_relative_to(root) and not same and \
        real.relative_to(root).parts[0] in {"distributions", "done"}
    paths = [NamedPath("--store", str(root), "update", managed=True),
             NamedPath("--out", target, role)]  # type: ignore[arg-type]
    if not store_first:
        paths.reverse()
    if same or (inside and role != "input"):
        with pytest.raises(PathClashError):
            check_distinct(paths)
    else:
        check_distinct(paths)


@pytest.fixture(scope="module")
def store_with_entries(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A store root holding the user's folder ``a`` and a namespace ``done`` with an entry."""
    root = Path(os.path.realpath(tmp_path_factory.mktemp("store")))
    (root / "a" / "b").mkdir(parents=True)
    (root / "a" / "b" / "notes.txt").write_text("the user's")
    (root / "done" / "ab").mkdir(parents=True)
    (root / "done" / "ab" / "abc.json.gz").write_bytes(b"")
    return root


@given(n=st.integers(1, MIN_SAMPLES - 1 + 3), m=st.integers(MIN_SAMPLES, 6))
def test_x_q_refuses_exactly_below_the_minimum(n: int, m: int) -> None:
    t = fc.RewardDistribution.from_samples([float(i) for i in range(n)])
    c = fc.RewardDistribution.from_samples([float(i) + 0.5 for i in range(m)])
    ev = fc.SolverQualityEvidence(c, t, fc.RewardRange(-1.0, 10.0))
    factor = fc.create("factor", "x_Q", resamples=0)
    if n < MIN_SAMPLES:
        with pytest.raises(EvidenceError, match=f"which has {n}"):
            factor.assess(ev)
    else:
        assert 0.0 < factor.assess(ev).value < 2.0


@given(shift=st.floats(20.0, 1e6))
def test_a_range_excluding_every_reward_is_always_flagged(shift: float) -> None:
    t = fc.RewardDistribution.from_samples([1.0, 2.0, 3.0])
    ev = fc.SolverQualityEvidence(t, t, fc.RewardRange(shift, shift + 5.0))
    for name in ("solver-quality", "solver-quality-empirical"):
        assert fc.create("factor", name, resamples=0).assess(ev).has_flag(
            RANGE_EXCLUDES_REWARDS)


@given(values=st.lists(st.sampled_from([-3.0, 0.0, 2.5, 1e6]), min_size=1, max_size=6))
def test_no_spread_is_flagged_exactly_when_samples_are_equal(values: list[float]) -> None:
    """The no-spread rule: 2 or more samples, all equal (x_O: its outcomes; x_Q: either
    solver's rewards), for every implementation."""
    d = fc.RewardDistribution.from_samples(values)
    equal = len(values) >= MIN_SAMPLES and len(set(values)) == 1
    for name in ("upm-lpm", "goa"):
        result = fc.create("factor", name, resamples=50).assess(fc.OutcomeEvidence(d))
        assert result.has_flag(NO_SPREAD) == equal, (name, values)
    if len(values) >= MIN_SAMPLES:
        other = fc.RewardDistribution.from_samples([1.0, 2.0, 4.0])
        ev = fc.SolverQualityEvidence(other, d, fc.RewardRange(-10.0, 1e6 + 1))
        for name in ("solver-quality", "solver-quality-empirical"):
            result = fc.create("factor", name, resamples=0).assess(ev)
            assert result.has_flag(NO_SPREAD) == equal, (name, values)


@given(x=st.floats(-1e9, 1e9), more=st.lists(st.floats(-1e9, 1e9), min_size=1, max_size=5))
def test_one_sample_has_no_std(x: float, more: list[float]) -> None:
    """One sample: std None (JSON null), read back as None; two or more: numpy's ddof-1
    std, unchanged, and the JSON of either reads back equal."""
    import numpy as np

    one = fc.RewardDistribution.from_samples([x])
    assert one.std is None and one.summary()["std"] is None
    assert fc.RewardDistribution.from_json(json.loads(json.dumps(one.to_json()))) == one
    many = fc.RewardDistribution.from_samples([x, *more])
    assert many.std == float(np.std([x, *more], ddof=1))
    assert fc.RewardDistribution.from_json(json.loads(json.dumps(many.to_json()))) == many
    old = {**one.to_json(), "std": 0.0}  # written before std was None for one sample
    assert fc.RewardDistribution.from_json(old).std is None
    with pytest.raises(EvidenceError):
        fc.RewardDistribution(x, None)  # a summary without samples needs its std


def test_worker_limit_is_one_line_naming_the_limit() -> None:
    limit, why = worker_limit()
    assert limit >= 1 and why
    assert check_workers(limit) == limit
    with pytest.raises(ParameterError, match=f"at most {limit} worker"):
        check_workers(limit + 1)


@given(lo=st.integers(0, 10**6), n=st.integers(1, 10**7), parts=st.integers(1, 64),
       cap=st.integers(1, 10**6))
def test_chunks_cover_the_run_in_order_and_never_exceed_the_cap(lo: int, n: int, parts: int,
                                                                cap: int) -> None:
    import famsec_core.chunk_runner as cr

    old = cr.MAX_CHUNK_EPISODES
    cr.MAX_CHUNK_EPISODES = cap
    try:
        ranges = cr._split(lo, lo + n, parts)
    finally:
        cr.MAX_CHUNK_EPISODES = old
    assert ranges[0][0] == lo and ranges[-1][1] == lo + n
    assert all(a[1] == b[0] for a, b in itertools.pairwise(ranges))
    assert all(0 < hi - lo_ <= cap for lo_, hi in ranges)
    assert len(ranges) >= min(parts, n)
    sizes = [hi - lo_ for lo_, hi in ranges]
    assert max(sizes) - min(sizes) <= 1  # near-equal


@pytest.mark.parametrize("workers", [1, 2])
def test_a_run_cut_into_many_chunks_gives_the_same_numbers(workers: int,
                                                           monkeypatch: pytest.MonkeyPatch
                                                           ) -> None:
    """The chunk cap bounds memory only: cut into chunks of 7 episodes, a run is the
    same, with and without its per-step record."""
    import famsec_core.chunk_runner as cr

    task = fc.create("task", "vip-escort")
    solver = fc.create("solver", "value-iteration")
    whole = fc.simulate(task, solver, episodes=300, seed=4, workers=workers, record=True)
    monkeypatch.setattr(cr, "MAX_CHUNK_EPISODES", 7)
    cut = fc.simulate(task, solver, episodes=300, seed=4, workers=workers, record=True)
    assert sum(cut.provenance["chunks"].values()) >= 300 // 7
    assert cut.samples.tolist() == whole.samples.tolist()
    assert cut.table.to_json() == whole.table.to_json()


def test_a_recorded_run_is_estimated_to_need_more_memory(monkeypatch) -> None:
    from famsec_core import resources

    episodes = 10_000
    monkeypatch.setattr(resources, "available_memory",
                        lambda: (resources.EPISODE_BYTES + resources.RECORD_EPISODE_BYTES)
                        * episodes // 2)
    task, solver = fc.create("task", "vip-escort"), fc.create("solver", "value-iteration")
    with pytest.raises(ParameterError, match="episodes=10000 with record needs about"):
        fc.simulate(task, solver, episodes=episodes, seed=1, record=True, progress=False)
    assert fc.simulate(task, solver, episodes=episodes, seed=1, progress=False).n == episodes


class _Trickle:
    """A stream that returns at most ``k`` bytes per read (as a pipe or gzip might)."""

    def __init__(self, data: bytes, k: int) -> None:
        self.data, self.k, self.at = data, k, 0

    def read(self, n: int = -1) -> bytes:
        piece = self.data[self.at:self.at + min(self.k, n if n >= 0 else self.k)]
        self.at += len(piece)
        return piece


@given(payload=json_values, k=st.integers(1, 200))
def test_a_streamed_entry_reads_back_whatever_the_read_sizes(payload: object, k: int) -> None:
    body = json.dumps(payload, separators=(",", ":")).encode()
    pieces: list[bytes] = []
    header = read_entry(_Trickle(seal(HEADER, body), k), lambda _h: pieces.append)
    assert b"".join(pieces) == body and {n: header[n] for n in HEADER} == HEADER
    damaged = seal(HEADER, body)[:-3] + b"0\"}"  # the trailer's last hex digit changed
    if damaged != seal(HEADER, body):
        with pytest.raises(ChecksumError):
            read_entry(_Trickle(damaged, k), lambda _h: pieces.append)


@given(runs=st.lists(st.tuples(st.integers(1, 10**9), st.booleans()), min_size=1, max_size=6))
def test_a_batch_needs_its_kept_tables_and_its_largest_peak(runs: list[tuple[int, bool]]
                                                             ) -> None:
    from famsec_core import resources as r

    need = r.batch_bytes(runs)
    peak = [n * (r.RECORD_EPISODE_BYTES if rec else r.EPISODE_BYTES) for n, rec in runs]
    kept = [n * (r.RECORD_KEPT_EPISODE_BYTES if rec else r.KEPT_EPISODE_BYTES)
            for n, rec in runs]
    assert need >= max(peak) and need >= sum(kept) and need <= sum(peak)
    if len(runs) == 1:
        assert need == peak[0]


def test_a_batch_that_fits_run_by_run_but_not_whole_is_refused_first(monkeypatch) -> None:
    """Two runs that each fit, but not with the first one's table kept: one line before any
    episode, naming the batch."""
    from famsec_core import engine, resources
    from famsec_core.testing import ChainTask, EpsilonSolver

    n = 10**6
    room = int(resources.batch_bytes([(n, False)]) * 1.2)  # one run fits, two do not
    assert resources.batch_bytes([(n, False)] * 2) > room
    monkeypatch.setattr(resources, "available_memory", lambda: room)
    ran: list[int] = []
    monkeypatch.setattr(engine, "simulate", lambda *a, **k: ran.append(1))
    requests = [engine.SimulationRequest(ChainTask(), EpsilonSolver(), n, seed)
                for seed in (0, 1)]
    with pytest.raises(ParameterError, match="a batch of 2 runs of 2000000 episodes"):
        engine.simulate_many(requests)
    assert not ran
    engine.check_fits(n * resources.EPISODE_BYTES, "one run")  # alone, each fits
