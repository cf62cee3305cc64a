"""The tabular MDP export: layout validation, check(), expected rewards, scipy, sampling."""

from __future__ import annotations

from typing import Any

import attrs
import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from famsec_core import EvidenceError, TabularMDP
from famsec_core.tabular import FactoredLayout, readonly_array, sample_row

# States 0, 1 and the terminal 2; actions 0 and 1. Rows are s * 2 + a.
ROWS = [
    [(0, 0.5, -1.0), (1, 0.5, -1.0)],   # (0, 0)
    [(1, 0.2, 0.0), (2, 0.8, 10.0)],    # (0, 1)
    [(0, 1.0, -2.0)],                   # (1, 0)
    [(2, 0.3, 10.0), (1, 0.7, -1.0)],   # (1, 1)
    [(2, 1.0, 0.0)],                    # (2, 0) terminal self loop
    [(2, 1.0, 0.0)],                    # (2, 1)
]
NAMES = ("start", "middle", "goal")


def build(rows: list[list[tuple[int, float, float]]] = ROWS, **kw: Any) -> TabularMDP:
    ptr = np.cumsum([0] + [len(r) for r in rows])
    flat = [t for r in rows for t in r]
    args: dict[str, Any] = dict(
        n_states=3, n_actions=2, row_ptr=ptr, next_state=[t[0] for t in flat],
        prob=[t[1] for t in flat], reward=[t[2] for t in flat],
        terminal=[False, False, True], initial_state=0, discount=0.9,
        decode=NAMES.__getitem__, encode=NAMES.index)
    args.update(kw)
    return TabularMDP(**args)


def test_valid_mdp_passes_check() -> None:
    mdp = build()
    mdp.check()
    assert mdp.nnz == 9
    assert mdp.decode(mdp.initial_state) == "start" and mdp.encode("goal") == 2
    np.testing.assert_allclose(mdp.row_sums(), 1.0)


def test_arrays_are_read_only() -> None:
    mdp = build()
    for name in ("row_ptr", "next_state", "prob", "reward", "terminal"):
        with pytest.raises(ValueError):
            getattr(mdp, name)[0] = 0


def test_row() -> None:
    ns, p, r = build().row(0, 1)
    assert ns.tolist() == [1, 2] and p.tolist() == [0.2, 0.8] and r.tolist() == [0.0, 10.0]


def test_expected_reward() -> None:
    want = np.array([[-1.0, 8.0], [-2.0, 3.0 - 0.7], [0.0, 0.0]])
    np.testing.assert_allclose(build().expected_reward(), want)


def test_to_scipy_matches_dense() -> None:
    mats = build().to_scipy()
    assert len(mats) == 2
    dense = np.zeros((2, 3, 3))
    for s in range(3):
        for a in range(2):
            for ns, p, _ in ROWS[s * 2 + a]:
                dense[a, s, ns] += p
    for a in range(2):
        assert mats[a].shape == (3, 3)
        np.testing.assert_allclose(mats[a].toarray(), dense[a])


@pytest.mark.parametrize(("change", "match"), [
    ({1: [(1, 0.2, 0.0), (2, 0.7, 10.0)]}, r"row \(state 0, action 1\) sums to 0.9"),
    ({1: [(1, 1.5, 0.0), (2, -0.5, 10.0)]}, "probabilities must be >= 0"),
    ({2: [(3, 1.0, 0.0)]}, "next-state index is outside"),
    ({4: [(0, 1.0, 0.0)]}, "terminal state 2 does not absorb under action 0"),
    ({5: [(2, 1.0, 1.0)]}, "terminal state 2 does not absorb under action 1"),
    ({0: [(0, 0.5, np.nan), (1, 0.5, 0.0)]}, r"reward\[0\] is nan; expected a finite"),
    ({0: [(0, np.inf, 0.0), (1, 0.5, 0.0)]}, r"prob\[0\] is inf"),
])
def test_check_finds_defects(change: dict[int, list[tuple[int, float, float]]],
                             match: str) -> None:
    rows = [change.get(i, r) for i, r in enumerate(ROWS)]
    with pytest.raises(EvidenceError, match=match):
        build(rows).check()


@pytest.mark.parametrize("discount", [0.0, 1.0, 1.5, -0.1])
def test_check_rejects_discount_outside_unit_interval(discount: float) -> None:
    with pytest.raises(EvidenceError, match=r"discount .* must be in \(0, 1\)"):
        build(discount=discount).check()


@pytest.mark.parametrize(("kw", "match"), [
    ({"row_ptr": [0, 2, 4, 5, 7, 8]}, r"row_ptr has shape \(6,\); expected \(7,\)"),
    ({"prob": [0.5] * 8}, "prob has 8 entries; row_ptr says 9"),
    ({"terminal": [False, True]}, r"terminal mask has shape \(2,\)"),
    ({"initial_state": 3}, r"initial state index 3 is not in \[0, 3\)"),
])
def test_layout_validated_at_construction(kw: dict[str, Any], match: str) -> None:
    with pytest.raises(EvidenceError, match=match):
        build(**kw)


def test_sample_row_inverse_cdf() -> None:
    p = np.array([0.25, 0.5, 0.25])
    assert [sample_row(p, u) for u in (0.0, 0.2499, 0.25, 0.7499, 0.75, 0.9999)] == \
        [0, 0, 1, 1, 2, 2]
    # rounding slack (probabilities summing to slightly under 1) falls on the last entry
    assert sample_row(np.array([0.3, 0.3, 0.3999999]), 0.99999999) == 2
    # a zero-probability entry is never picked
    assert sample_row(np.array([0.0, 1.0, 0.0]), 0.0) == 1


@given(st.integers(min_value=0, max_value=2**32 - 1), st.integers(0, 1), st.integers(0, 1))
def test_sample_uses_one_uniform_draw(seed: int, s: int, a: int) -> None:
    mdp = build()
    rng = np.random.default_rng(seed)
    ref = np.random.default_rng(seed)
    got = mdp.sample(s, a, rng)
    u = ref.random()
    ns, p, r = mdp.row(s, a)
    i = sample_row(p, u)
    assert got == (int(ns[i]), float(r[i]))
    assert rng.random() == ref.random()  # exactly one draw consumed


def test_sample_frequencies_follow_the_row() -> None:
    mdp = build()
    rng = np.random.default_rng(0)
    draws = [mdp.sample(0, 1, rng)[0] for _ in range(20_000)]
    assert np.mean(np.array(draws) == 2) == pytest.approx(0.8, abs=0.01)


def test_readonly_array_is_contiguous_read_only_and_does_not_copy_a_fitting_array() -> None:
    convert = readonly_array(np.int64)
    strided = np.arange(10, dtype=np.int32)[::2]
    arr = convert(strided)
    assert arr.dtype == np.int64 and arr.flags.c_contiguous and not arr.flags.writeable
    assert arr.tolist() == [0, 2, 4, 6, 8] and strided.flags.writeable
    fitting = np.arange(3, dtype=np.int64)
    assert convert(fitting) is fitting and not fitting.flags.writeable
    with pytest.raises(ValueError, match="read-only"):
        build().prob[0] = 1.0


def test_sample_row_reads_any_iterable_up_to_the_pick() -> None:
    seen: list[float] = []

    def probs() -> Any:
        for p in (0.5, 0.25, 0.25):
            seen.append(p)
            yield p

    assert sample_row(probs(), 0.6) == 1 and seen == [0.5, 0.25]
    with pytest.raises(EvidenceError, match="empty row"):
        sample_row([], 0.5)


# -- the factored layout: 2 controlled x 2 uncontrolled states, 2 actions ----------------

def layout(**kw: Any) -> FactoredLayout:
    args: dict[str, Any] = dict(
        n_actions=2,
        controlled_ptr=[0, 1, 3, 4, 5], controlled_next=[0, 0, 1, 1, 0],
        controlled_prob=[1.0, 0.5, 0.5, 1.0, 1.0],
        uncontrolled_ptr=[0, 2, 3], uncontrolled_next=[0, 1, 1], uncontrolled_prob=[0.5, 0.5, 1.0],
        arrival_reward=[[-10.0, 1.0], [5.0, -10.0]], terminal=[[True, False], [False, True]])
    args.update(kw)
    return FactoredLayout(**args)


def export_of(f: FactoredLayout) -> TabularMDP:
    rows = [f.joint_row(s, a) for s in range(4) for a in range(2)]
    ptr = np.cumsum([0] + [r[0].size for r in rows])
    return TabularMDP(n_states=4, n_actions=2, row_ptr=ptr,
                      next_state=np.concatenate([r[0] for r in rows]),
                      prob=np.concatenate([r[1] for r in rows]),
                      reward=np.concatenate([r[2] for r in rows]),
                      terminal=f.terminal.ravel(), initial_state=1, discount=0.9,
                      decode=int, encode=int, factored=f)


def test_layout_joint_rows() -> None:
    f = layout()
    ns, p, r = f.joint_row(1, 1)  # (0, 1) under action 1: controlled to 0 or 1, free stays 1
    assert ns.tolist() == [1, 3] and p.tolist() == [0.5, 0.5] and r.tolist() == [1.0, -10.0]
    ns, p, r = f.joint_row(0, 0)  # terminal: a self loop
    assert (ns.tolist(), p.tolist(), r.tolist()) == ([0], [1.0], [0.0])
    export_of(f).check()
    # From (1, 0) under action 1 the parts reach (0, 0) or (0, 1); the latter is a swap,
    # which swap_to_diagonal lands on (0, 0) instead.
    assert layout().joint_row(2, 1)[0].tolist() == [0, 1]
    swapped = layout(swap_to_diagonal=True)
    ns, p, r = swapped.joint_row(2, 1)
    assert ns.tolist() == [0, 0] and p.tolist() == [0.5, 0.5] and r.tolist() == [-10.0, -10.0]
    assert swapped.joint_row(1, 1)[0].tolist() == [1, 3]  # no swap from (0, 1)
    export_of(swapped).check()


@pytest.mark.parametrize(("kw", "match"), [
    ({"terminal": [[True, False]]}, "must be one 2-d shape"),
    ({"controlled_ptr": [0, 1, 3, 4]}, "controlled kernel needs 5 row pointers"),
    ({"uncontrolled_next": [0, 2, 1]}, r"uncontrolled next index is outside \[0, 2\)"),
    ({"arrival_reward": np.zeros((2, 3)), "terminal": np.zeros((2, 3), bool),
      "uncontrolled_ptr": [0, 1, 2, 3], "uncontrolled_next": [0, 1, 2],
      "uncontrolled_prob": [1.0, 1.0, 1.0], "swap_to_diagonal": True}, "one space"),
])
def test_factored_layout_validated_at_construction(kw: dict[str, Any], match: str) -> None:
    with pytest.raises(EvidenceError, match=match):
        layout(**kw)


def test_export_checks_its_layout() -> None:
    mdp = export_of(layout())
    with pytest.raises(TypeError):
        attrs.evolve(mdp, factored=object())
    with pytest.raises(EvidenceError, match="terminal mask differs"):
        attrs.evolve(mdp, factored=layout(terminal=[[True, False], [False, False]]))
    with pytest.raises(EvidenceError, match="the export has 3 states and 2 actions"):
        attrs.evolve(build(), factored=layout())
    wrong = attrs.evolve(mdp, factored=layout(arrival_reward=[[-10.0, 2.0], [5.0, -10.0]]))
    with pytest.raises(EvidenceError, match="disagrees with the transition row"):
        wrong.check()
    moved = attrs.evolve(mdp, factored=layout(uncontrolled_prob=[0.4, 0.6, 1.0]))
    with pytest.raises(EvidenceError, match=r"row \(state 2, action 0\)"):
        moved.check()


# -- the initial distribution --------------------------------------------------------------

def test_without_a_distribution_every_episode_starts_in_the_initial_state() -> None:
    m = build()
    states, p = m.initial_support()
    assert states.tolist() == [0] and p.tolist() == [1.0]
    rng, ref = np.random.default_rng(3), np.random.default_rng(3)
    assert m.sample_initial(rng) == 0
    ref.random()                                   # the draw is made for a fixed start too
    assert rng.random() == ref.random()


@given(st.floats(0.0, 1.0, exclude_max=True))
def test_initial_state_is_drawn_by_inverse_cdf_in_state_order(u: float) -> None:
    m = build(initial_distribution=[0.25, 0.75, 0.0])
    states, cdf = m.initial_cdf()
    assert states.tolist() == [0, 1] and cdf.tolist() == [0.25, 1.0]
    want = 0 if u < 0.25 else 1

    class Fixed:
        def random(self) -> float:
            return u

    assert m.sample_initial(Fixed()) == want  # type: ignore[arg-type]


def test_initial_state_frequencies_follow_the_distribution() -> None:
    m = build(initial_distribution=[0.3, 0.7, 0.0])
    rng = np.random.default_rng(0)
    draws = np.array([m.sample_initial(rng) for _ in range(4000)])
    assert abs((draws == 0).mean() - 0.3) < 0.03 and set(draws.tolist()) == {0, 1}


@pytest.mark.parametrize(("dist", "match"), [
    ([0.5, 0.5], r"initial distribution has shape \(2,\); expected \(3,\)"),
    ([0.5, 0.6, 0.0], "sum to 1; they sum to 1.1"),
    ([1.5, -0.5, 0.0], "finite probabilities >= 0"),
    ([0.0, 1.0, 0.0], "initial state 0 has probability 0"),
])
def test_initial_distribution_validated(dist: list[float], match: str) -> None:
    with pytest.raises(EvidenceError, match=match):
        build(initial_distribution=dist)
