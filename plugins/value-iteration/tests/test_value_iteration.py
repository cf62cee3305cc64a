"""Value iteration: against pymdptoolbox, on the VIP escort, and its compiled episodes."""

from __future__ import annotations

import math
import warnings

import mdptoolbox.example
import mdptoolbox.mdp
import numpy as np
import pytest
from famsec_value_iteration import ValueIterationSolver, stopping_threshold
from hypothesis import given
from hypothesis import strategies as st

from famsec_core import ParameterError, TabularMDP, Task, create, get_registry


def _identity(i):
    return int(i)


def dense_mdp(P: np.ndarray, R: np.ndarray, discount: float) -> TabularMDP:
    """A TabularMDP from pymdptoolbox arrays: P (A, S, S), R (S, A) or (A, S, S)."""
    n_actions, n_states, _ = P.shape
    per_transition = np.broadcast_to(R.T[:, :, None], P.shape) if R.ndim == 2 else R
    rows = np.transpose(P, (1, 0, 2)).reshape(n_states * n_actions, n_states)
    rew = np.transpose(per_transition, (1, 0, 2)).reshape(n_states * n_actions, n_states)
    nz = rows > 0
    row_ptr = np.concatenate([[0], np.cumsum(nz.sum(axis=1))])
    return TabularMDP(n_states=n_states, n_actions=n_actions, row_ptr=row_ptr,
                      next_state=np.nonzero(nz)[1], prob=rows[nz], reward=rew[nz],
                      terminal=np.zeros(n_states, bool), initial_state=0, discount=discount,
                      decode=_identity, encode=_identity)


def toolbox_reference(P: np.ndarray, R: np.ndarray, discount: float
                      ) -> tuple[np.ndarray, np.ndarray]:
    """pymdptoolbox's ValueIteration run until discount**k < 1e-17 (a tight tolerance).

    Its own stopping rule (the span of successive values, which can stop while the values
    are still off by a constant) and its iteration bound are disabled, so it runs exactly
    ``max_iter`` sweeps.
    """
    class Unbounded(mdptoolbox.mdp.ValueIteration):
        def _boundIter(self, epsilon: float) -> None:
            """Skipped: replaced by max_iter below, and it fails (the log of a number <= 0)
            when every state's rows put all mass on one state, e.g. P = [[0, 1], [0, 1]]."""

    vi = Unbounded(P, R, discount)
    vi.thresh = -1.0  # a span is never negative
    vi.max_iter = math.ceil(math.log(1e-17) / math.log(discount)) + 10
    vi.run()
    return np.array(vi.V), np.array(vi.policy)


def expected_reward_matrix(P: np.ndarray, R: np.ndarray) -> np.ndarray:
    return R if R.ndim == 2 else np.einsum("ast,ast->sa", P, R)


def test_registered() -> None:
    assert get_registry().get("solver", "value-iteration") is ValueIterationSolver


@pytest.mark.parametrize(("S", "discount"), [(3, 0.9), (10, 0.95), (50, 0.8), (200, 0.96)])
def test_forest_matches_pymdptoolbox(S: int, discount: float) -> None:
    P, R = mdptoolbox.example.forest(S=S)
    ref_v, ref_pi = toolbox_reference(P, R, discount)
    pol = ValueIterationSolver(epsilon=1e-9).solve_mdp(dense_mdp(P, R, discount))
    scale = max(1.0, np.abs(ref_v).max())
    np.testing.assert_allclose(pol.values, ref_v, rtol=0, atol=1e-9 * scale)
    np.testing.assert_array_equal(pol.policy, ref_pi)
    assert pol.info()["converged"] and pol.info()["method"] == "csr"


@given(S=st.integers(2, 25), A=st.integers(2, 5), discount=st.floats(0.5, 0.97),
       seed=st.integers(0, 2**31 - 1), per_transition=st.booleans())
def test_random_mdps_match_pymdptoolbox(S: int, A: int, discount: float, seed: int,
                                        per_transition: bool) -> None:
    np.random.seed(seed % 2**32)  # pymdptoolbox draws from numpy's global stream
    P, R = mdptoolbox.example.rand(S, A)
    if not per_transition:
        R = expected_reward_matrix(P, R)
    ref_v, ref_pi = toolbox_reference(P, R, discount)
    pol = ValueIterationSolver(epsilon=1e-10).solve_mdp(dense_mdp(P, R, discount))
    np.testing.assert_allclose(pol.values, ref_v, rtol=0, atol=1e-8)
    # The policies agree wherever the reference's choice is not a near-tie.
    q = expected_reward_matrix(P, R) + discount * np.einsum("ast,t->sa", P, ref_v)
    gap = np.sort(q, axis=1)
    clear = gap[:, -1] - gap[:, -2] > 1e-6
    np.testing.assert_array_equal(pol.policy[clear], ref_pi[clear])


def test_stopping_rule_gives_epsilon_optimal_values() -> None:
    P, R = mdptoolbox.example.forest(S=30)
    ref_v, _ = toolbox_reference(P, R, 0.95)
    for eps in (1.0, 1e-2, 1e-4):
        pol = ValueIterationSolver(epsilon=eps).solve_mdp(dense_mdp(P, R, 0.95))
        info = pol.info()
        assert info["residual"] < stopping_threshold(eps, 0.95) == info["threshold"]
        assert np.abs(pol.values - ref_v).max() < eps / 2
        # one sweep fewer would not have met the rule: the count is minimal
        if info["sweeps"] > 1:
            short = ValueIterationSolver(epsilon=eps, max_iterations=info["sweeps"] - 1)
            with pytest.warns(RuntimeWarning, match="not certified"):
                assert not short.solve_mdp(dense_mdp(P, R, 0.95)).info()["converged"]


def test_straight_to_the_exit_with_certain_moves_and_a_far_pursuer() -> None:
    # Original network, p_trans = 1, pursuer at node 3: it cannot reach 10, 12 or 13 in
    # time, so the optimal route is the shortest one, 1 -> 10 -> 12 -> 13.
    task = create("task", "vip-escort", p_trans=1.0, pursuer_start=3)
    pol = ValueIterationSolver().solve(task, 0)
    assert pol.info()["value_at_start"] == pytest.approx(-100 - 0.95 * 100 + 0.95**2 * 2000,
                                                         abs=1e-6)
    rng = np.random.default_rng(0)
    for _ in range(20):
        s, path, total = task.initial_state(), [task.start], 0.0
        while not task.is_terminal(s):
            s, r, _ = task.step(s, pol.act(s, rng), rng)
            path.append(s[0])
            total += r
        assert path == [1, 10, 12, 13] and total == 1800.0


@pytest.mark.parametrize("kw", [
    {}, {"network": "medium", "p_trans": 0.6}, {"swap_is_capture": True, "p_trans": 0.4},
    {"network": "medium", "actions": "neighbours+stay", "swap_is_capture": True},
])
def test_factored_and_csr_paths_agree(kw: dict) -> None:
    task = create("task", "vip-escort", **kw)
    csr = ValueIterationSolver(method="csr").solve(task, 0)
    fac = ValueIterationSolver(method="factored").solve(task, 0)
    assert fac.info()["method"] == "factored" and csr.info()["method"] == "csr"
    np.testing.assert_allclose(fac.values, csr.values, rtol=0, atol=1e-9)
    np.testing.assert_array_equal(fac.policy, csr.policy)
    assert ValueIterationSolver().solve(task, 0).info()["method"] == "factored"  # auto


def test_policy_ties_go_to_the_lowest_action() -> None:
    # Original network: node 1 has two neighbours, so actions 2 and 3 both stay.
    pol = ValueIterationSolver().solve(create("task", "vip-escort", p_trans=0.5), 0)
    assert pol.policy.max() <= 3
    task = create("task", "vip-escort", p_trans=0.5)
    m = task.tabular()
    for s in np.flatnonzero(m.terminal):
        assert pol.policy[s] == 0 and pol.values[s] == 0.0


def test_info_fields() -> None:
    info = ValueIterationSolver().solve(create("task", "vip-escort"), 0).info()
    for key in ("value_at_start", "sweeps", "residual", "solve_time_s"):
        assert key in info
    assert info["converged"] and info["sweeps"] > 1 and info["n_states"] == 169


class NoTableTask(Task):
    name = "no-table"
    n_actions = 1
    discount = 0.9
    max_steps = 3

    def initial_state(self):
        return 0

    def step(self, state, action, rng):
        return 0, 0.0, True

    def is_terminal(self, state):
        return False


def test_task_without_tabular_export() -> None:
    solver = ValueIterationSolver()
    assert not solver.supports(NoTableTask())
    with pytest.raises(ParameterError, match="task 'no-table' has none"):
        solver.solve(NoTableTask(), 0)
    assert solver.run_episodes(NoTableTask(), [np.random.SeedSequence(0)], 3, False) is None


@pytest.mark.parametrize(("kw", "needle"), [
    ({"epsilon": 0.0}, "'epsilon'"), ({"epsilon": float("nan")}, "'epsilon'"),
    ({"max_iterations": 0}, "'max_iterations'"), ({"method": "fact"}, "'factored'"),
])
def test_bad_parameters(kw: dict, needle: str) -> None:
    with pytest.raises(ParameterError) as err:
        ValueIterationSolver(**kw)
    assert needle in str(err.value)


def test_factored_method_needs_the_structure() -> None:
    P, R = mdptoolbox.example.forest(S=4)
    with pytest.raises(ParameterError, match="'factored' needs"):
        ValueIterationSolver(method="factored").solve_mdp(dense_mdp(P, R, 0.9))


def test_max_iterations_warns() -> None:
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        info = ValueIterationSolver(max_iterations=3).solve(create("task", "vip-escort"),
                                                            0).info()
    assert info["sweeps"] == 3 and not info["converged"]
    assert any(issubclass(w.category, RuntimeWarning) for w in caught)


def test_solution_is_memoised_per_task_configuration() -> None:
    solver = ValueIterationSolver()
    a = solver.solve(create("task", "vip-escort"), 0)
    assert solver.solve(create("task", "vip-escort"), 1) is a
    assert solver.solve(create("task", "vip-escort", p_trans=0.5), 0) is not a



def test_docs_table_matches_the_declared_parameters() -> None:
    from pathlib import Path

    root = Path(__file__).resolve().parents[3]
    if not ((root / "docs").is_dir() and (root / "plugins").is_dir()):
        pytest.skip("not a source checkout: no docs folder beside the plugins folder")
    doc = root / "docs" / "value-iteration.md"
    assert doc.is_file(), f"{doc} is missing"
    assert ValueIterationSolver.params.markdown() in doc.read_text(encoding="utf-8")


def test_sweep_limit_warning_names_the_callers_line() -> None:
    # The warning points at the user's call (this file), not a line inside the solver,
    # and has its own category (a RuntimeWarning).
    from famsec_value_iteration import NotConvergedWarning

    with pytest.warns(NotConvergedWarning, match="not certified") as caught:
        ValueIterationSolver(max_iterations=3).solve(create("task", "vip-escort"), 0)
    assert issubclass(NotConvergedWarning, RuntimeWarning)
    assert [w.filename for w in caught] == [__file__]


class SlowExportTask(Task):
    """A one-state task whose tabular export takes 50 ms once, then is cached."""

    name = "slow-export"
    n_actions = 1
    discount = 0.9
    max_steps = 3
    BUILD_S = 0.05

    def __init__(self, **values) -> None:
        super().__init__(**values)
        self._mdp: TabularMDP | None = None

    def initial_state(self):
        return 0

    def step(self, state, action, rng):
        return 0, 0.0, False

    def is_terminal(self, state):
        return False

    def tabular(self) -> TabularMDP:
        if self._mdp is None:
            import time

            time.sleep(self.BUILD_S)
            self._mdp = dense_mdp(np.ones((1, 1, 1)), np.zeros((1, 1)), self.discount)
        return self._mdp


@pytest.mark.parametrize("supports_first", [True, False])
def test_export_time_is_the_first_build(supports_first: bool) -> None:
    # supports() builds the (cached) export first; the reported time is still that build.
    task, solver = SlowExportTask(), ValueIterationSolver()
    if supports_first:
        assert solver.supports(task)
    info = solver.solve(task, 0).info()
    assert SlowExportTask.BUILD_S <= info["export_time_s"] < 10 * SlowExportTask.BUILD_S
