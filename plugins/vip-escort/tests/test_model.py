"""The VIP-escort MDP: transition rows, reward rules, terminal states, step vs. tabular."""

from __future__ import annotations

import pickle

import networkx as nx
import numpy as np
import pytest
from famsec_vip_escort import VipEscortTask
from hypothesis import assume, given
from hypothesis import strategies as st

from famsec_core import create
from famsec_core.tabular import FactoredLayout, sample_row


class FixedDraw:
    """A stand-in generator whose ``random()`` returns a given uniform."""

    def __init__(self, x: float) -> None:
        self.x, self.calls = x, 0

    def random(self) -> float:
        self.calls += 1
        return self.x


def path_graph(n: int) -> nx.Graph:
    return nx.path_graph(range(1, n + 1))


def transitions(task: VipEscortTask, state: tuple[int, int], action: int
                ) -> list[tuple[tuple[int, int], float, float]]:
    m = task.tabular()
    ns, p, r = m.row(m.encode(state), action)
    return [(m.decode(int(s)), float(q), float(x)) for s, q, x in zip(ns, p, r, strict=True)]


def assert_step_matches_rows(task: VipEscortTask, draws: np.ndarray) -> None:
    m = task.tabular()
    for s in range(m.n_states):
        state = m.decode(s)
        for a in range(m.n_actions):
            ns, p, r = m.row(s, a)
            for x in draws:
                i = sample_row(p, float(x))
                rng = FixedDraw(float(x))
                s2, reward, term = task.step(state, a, rng)
                assert m.encode(s2) == ns[i], (state, a, x)
                assert reward == r[i]
                assert term == bool(m.terminal[ns[i]]) == task.is_terminal(s2)
                assert rng.calls == (0 if m.terminal[s] else 1)


@pytest.mark.parametrize("kw", [
    {}, {"network": "medium"}, {"actions": "neighbours+stay", "p_trans": 0.3},
    {"swap_is_capture": True, "p_trans": 1.0}, {"p_trans": 0.0, "network": "medium"},
])
def test_rows_sum_to_one_and_terminals_absorb(kw: dict) -> None:
    task = create("task", "vip-escort", **kw)
    m = task.tabular()
    m.check()  # rows sum to 1, probabilities >= 0, terminal states absorb with reward 0
    np.testing.assert_allclose(m.row_sums(), 1.0, atol=1e-12)
    n = task.n_nodes
    for u in range(1, n + 1):
        for p in range(1, n + 1):
            assert bool(m.terminal[m.encode((u, p))]) == (u == task.exit or u == p)
    for s in np.flatnonzero(m.terminal):
        for a in range(m.n_actions):
            ns, p, r = m.row(int(s), a)
            assert ns.tolist() == [s] and p.tolist() == [1.0] and r.tolist() == [0.0]


def test_state_index_layout() -> None:
    task = create("task", "vip-escort")
    m = task.tabular()
    assert m.n_states == 169 and m.n_actions == 4
    assert m.encode((1, 4)) == 3 and m.decode(3) == (1, 4)
    assert m.encode((13, 13)) == 168 and m.initial_state == m.encode(task.initial_state())
    assert [m.decode(m.encode((u, p))) for u in (1, 7) for p in (2, 13)] == \
        [(1, 2), (1, 13), (7, 2), (7, 13)]


def test_capture_is_checked_before_exit() -> None:
    # Path 1-2-3 with the exit at 3 and the pursuer on it; UGV at 2 heads for node 3.
    task = VipEscortTask(network=path_graph(3), ugv_start=2, pursuer_start=3, exit=3,
                         p_trans=0.8)
    rows = transitions(task, (2, 3), 1)  # neighbours of 2 are [1, 3]: action 1 -> node 3
    # Stored pursuer outer (it moves to 2 or stays at 3), UGV inner (1 or 3).
    expected = [((1, 2), 0.5 * 0.2, -100.0), ((3, 2), 0.5 * 0.8, 2000.0),
                ((1, 3), 0.5 * 0.2, -100.0), ((3, 3), 0.5 * 0.8, -2000.0)]
    assert [(s, r) for s, _, r in rows] == [(s, r) for s, _, r in expected]
    np.testing.assert_allclose([q for _, q, _ in rows], [q for _, q, _ in expected])
    assert task.outcome((3, 3), 1) == "caught" and task.outcome((3, 2), 1) == "exit"
    assert task.outcome((2, 1), 100) == "timeout"


def test_stay_action_beyond_degree() -> None:
    # Original network: max degree 4; node 1 has neighbours [2, 10], so actions 2, 3 stay.
    task = create("task", "vip-escort", p_trans=0.8)
    assert task.neighbours(1) == [2, 10]
    for a in (2, 3):
        rows = transitions(task, (1, 4), a)
        assert {s[0] for s, _, _ in rows} == {1}
        # the pursuer at 4 (neighbours 3, 5, 7) moves uniformly over {3, 4, 5, 7}
        assert [s for s, _, _ in rows] == [(1, 3), (1, 4), (1, 5), (1, 7)]
        np.testing.assert_allclose([q for _, q, _ in rows], 0.25)
        assert all(r == -100.0 for _, _, r in rows)
    rows = transitions(task, (1, 4), 1)  # heads for node 10
    by_ugv: dict[int, float] = {}
    for (u, _), q, _ in rows:
        by_ugv[u] = by_ugv.get(u, 0.0) + q
    assert by_ugv == pytest.approx({2: 0.2, 10: 0.8})


def test_neighbours_plus_stay_encoding() -> None:
    task = create("task", "vip-escort", actions="neighbours+stay", p_trans=0.9)
    assert task.n_actions == 5
    assert {s[0] for s, _, _ in transitions(task, (1, 4), 0)} == {1}  # 0 = stay
    for a, target in ((1, 2), (2, 10)):
        mass = sum(q for (u, _), q, _ in transitions(task, (1, 4), a) if u == target)
        assert mass == pytest.approx(0.9)
    assert {s[0] for s, _, _ in transitions(task, (1, 4), 3)} == {1}  # beyond deg(1): stay


def test_degree_one_node_goes_to_its_neighbour() -> None:
    g = path_graph(4)  # node 1 has the single neighbour 2
    for p_trans in (0.0, 0.5, 1.0):
        task = VipEscortTask(network=g, ugv_start=1, pursuer_start=4, exit=3, p_trans=p_trans)
        rows = transitions(task, (1, 4), 0)
        assert [s for s, _, _ in rows] == [(2, 3), (2, 4)]
        np.testing.assert_allclose([q for _, q, _ in rows], 0.5)


def test_swap_option() -> None:
    g = path_graph(4)
    kw = dict(network=g, ugv_start=2, pursuer_start=3, exit=4, p_trans=1.0)
    plain = VipEscortTask(**kw)
    swap = VipEscortTask(**kw, swap_is_capture=True)
    # UGV at 2 heads for 3 (action 1), the pursuer at 3 moves to 2, 3 or 4.
    assert transitions(plain, (2, 3), 1) == [((3, 2), 1 / 3, -100.0),
                                            ((3, 3), 1 / 3, -2000.0),
                                            ((3, 4), 1 / 3, -100.0)]
    assert transitions(swap, (2, 3), 1) == [((3, 3), 1 / 3, -2000.0),
                                           ((3, 3), 1 / 3, -2000.0),
                                           ((3, 4), 1 / 3, -100.0)]
    state, reward, term = swap.step((2, 3), 1, FixedDraw(0.1))
    assert (state, reward, term) == ((3, 3), -2000.0, True)
    assert swap.outcome(state, 1) == "caught"
    assert plain.step((2, 3), 1, FixedDraw(0.1)) == ((3, 2), -100.0, False)


@pytest.mark.parametrize("kw", [
    {}, {"network": "medium", "swap_is_capture": True, "p_trans": 0.35},
    {"actions": "neighbours+stay", "p_trans": 1.0},
])
def test_step_agrees_with_tabular_row(kw: dict) -> None:
    task = create("task", "vip-escort", **kw)
    assert_step_matches_rows(task, np.array([0.0, 0.049, 0.5, 0.77, 1 - 2**-53]))


def test_step_with_a_numpy_generator_matches_inverse_cdf() -> None:
    task = create("task", "vip-escort", network="medium")
    m = task.tabular()
    rng, twin = np.random.default_rng(7), np.random.default_rng(7)
    state = task.initial_state()
    for _ in range(200):
        if task.is_terminal(state):
            state = task.initial_state()
        a = int(twin.integers(task.n_actions))
        assert int(rng.integers(task.n_actions)) == a
        ns, p, _ = m.row(m.encode(state), a)
        expected = m.decode(int(ns[sample_row(p, twin.random())]))
        state, _, _ = task.step(state, a, rng)
        assert state == expected


def test_terminal_state_absorbs_in_step() -> None:
    task = create("task", "vip-escort")
    rng = FixedDraw(0.3)
    assert task.step((13, 2), 0, rng) == ((13, 2), 0.0, True)
    assert task.step((5, 5), 3, rng) == ((5, 5), 0.0, True)
    assert rng.calls == 0


def test_factored_structure_reproduces_rows() -> None:
    task = create("task", "vip-escort", network="medium", p_trans=0.6)
    f = task.factored()
    assert f.n_nodes == 45 and f.exit == 31
    k = f.kernels
    m = task.tabular()
    for (u, p) in [(1, 4), (26, 2), (32, 1), (9, 9)]:
        for a in range(k.n_actions):
            ns, q, _ = m.row(m.encode((u, p)), a)
            if f.terminal[u - 1, p - 1]:
                continue
            un, uq = k.ugv_row(u - 1, a)
            pn, pq = k.pursuer_row(p - 1)
            # Stored pursuer outer, UGV inner.
            np.testing.assert_array_equal(ns, (un[None, :] * 45 + pn[:, None]).ravel())
            np.testing.assert_array_equal(q, (pq[:, None] * uq[None, :]).ravel())


@pytest.mark.parametrize("swap", [False, True])
def test_export_carries_the_layout_in_stored_order(swap: bool) -> None:
    task = create("task", "vip-escort", network="medium", p_trans=0.6, swap_is_capture=swap)
    m = task.tabular()
    layout = m.factored
    assert isinstance(layout, FactoredLayout) and layout.swap_to_diagonal is swap
    assert (layout.n_controlled, layout.n_uncontrolled, layout.n_actions) == \
        (45, 45, m.n_actions)
    m.check()  # the layout's rows give the CSR rows' distributions and rewards
    # The layout lists a row UGV (controlled) outer, the export pursuer outer: the same
    # outcomes, in another order.
    for s in range(0, m.n_states, 7):
        for a in range(m.n_actions):
            got, want = layout.joint_row(s, a), m.row(s, a)
            order_got, order_want = np.lexsort(got[::-1]), np.lexsort(want[::-1])
            for g, w in zip(got, want, strict=True):
                np.testing.assert_array_equal(g[order_got], w[order_want])


@given(st.sampled_from(["original", "medium"]), st.floats(0.0, 1.0), st.integers(0, 10**6),
       st.floats(0.0, 1.0, exclude_max=True))
def test_one_draw_moves_the_pursuer_alike_under_every_action(network: str, p_trans: float,
                                                            state_pick: int, u: float) -> None:
    # The stored order (pursuer outer) gives each pursuer move a block of the row whose
    # probability does not depend on the action, so two solvers that act differently but
    # share the environment stream face the same pursuer (common random numbers).
    task = create("task", "vip-escort", network=network, p_trans=p_trans)
    m = task.tabular()
    live = np.flatnonzero(~m.terminal)
    s = int(live[state_pick % live.size])
    _, pq = task.kernels.pursuer_row(m.decode(s)[1] - 1)
    # Off the blocks' edges: there the UGV's probabilities, summed in floating point,
    # may put the boundary an ulp to either side.
    assume(float(np.min(np.abs(np.cumsum(pq) - u))) > 1e-9)
    moves = set()
    for a in range(m.n_actions):
        ns, q, _ = m.row(s, a)
        moves.add(m.decode(int(ns[sample_row(q, u)]))[1])
        moves.add(task.step(m.decode(s), a, _Fixed(u))[0][1])  # type: ignore[arg-type]
    assert len(moves) == 1, (s, u, moves)


class _Fixed:
    """A stand-in generator whose random() is one given number."""

    def __init__(self, u: float) -> None:
        self.u = u

    def random(self) -> float:
        return self.u


def test_task_pickles_and_rebuilds() -> None:
    task = create("task", "vip-escort", network="medium", p_trans=0.55, swap_is_capture=True)
    clone = pickle.loads(pickle.dumps(task))
    assert clone.config() == task.config()
    m1, m2 = task.tabular(), clone.tabular()
    np.testing.assert_array_equal(m1.prob, m2.prob)
    np.testing.assert_array_equal(m1.next_state, m2.next_state)


# -- hypothesis: random connected graphs and parameters --------------------------------

@st.composite
def connected_graphs(draw: st.DrawFn) -> nx.Graph:
    n = draw(st.integers(2, 9))
    g = nx.Graph()
    g.add_nodes_from(range(1, n + 1))
    for v in range(2, n + 1):  # a random spanning tree ...
        g.add_edge(v, draw(st.integers(1, v - 1)))
    pairs = [(a, b) for a in range(1, n + 1) for b in range(a + 1, n + 1)]
    extra = draw(st.lists(st.sampled_from(pairs), max_size=n)) if pairs else []
    g.add_edges_from(extra)  # ... plus a few extra edges
    return g


@given(g=connected_graphs(), p_trans=st.floats(0.0, 1.0), swap=st.booleans(),
       mode=st.sampled_from(["authors", "neighbours+stay"]),
       discount=st.floats(0.01, 0.999), draws=st.lists(st.floats(0.0, 1.0, exclude_max=True),
                                                        min_size=1, max_size=3))
def test_random_graphs(g: nx.Graph, p_trans: float, swap: bool, mode: str, discount: float,
                       draws: list[float]) -> None:
    task = VipEscortTask(network=g, p_trans=p_trans, swap_is_capture=swap, actions=mode,
                         discount=discount)
    m = task.tabular()
    m.check(atol=1e-12)
    assert m.n_states == g.number_of_nodes() ** 2
    assert m.n_actions == max(d for _, d in g.degree()) + (mode == "neighbours+stay")
    assert_step_matches_rows(task, np.array(draws))
    feats = task.features()
    assert np.all(np.isfinite(feats.values)) and len(feats.names) == feats.values.size
    assert not task.is_terminal(task.initial_state())


def test_export_of_a_200_node_network_is_array_built() -> None:
    task = create("task", "vip-escort", network="random", n_nodes=200, net_seed=1)
    m = task.tabular()
    assert m.n_states == 40_000
    m.check()


@pytest.mark.slow
def test_export_of_a_500_node_network_takes_seconds() -> None:
    import time

    task = create("task", "vip-escort", network="random", n_nodes=500, net_seed=0)
    t0 = time.perf_counter()
    m = task.tabular()
    assert time.perf_counter() - t0 < 20
    assert m.n_states == 250_000
    np.testing.assert_allclose(m.row_sums(), 1.0, atol=1e-12)
