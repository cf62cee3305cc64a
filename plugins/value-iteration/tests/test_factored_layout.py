"""The factored fast path is chosen by the export's declared FactoredLayout, by type."""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest
from famsec_value_iteration import ValueIterationSolver

from famsec_core import Param, ParamSpec, TabularMDP, Task
from famsec_core.tabular import FactoredLayout


def _kernel(rng: np.random.Generator, rows: int, n_next: int) -> tuple[np.ndarray, ...]:
    """A random CSR kernel: each row reaches 1..3 distinct next indices."""
    ptr, nxt, prob = [0], [], []
    for _ in range(rows):
        k = int(rng.integers(1, min(3, n_next) + 1))
        nxt.extend(sorted(rng.choice(n_next, size=k, replace=False).tolist()))
        w = rng.random(k) + 0.1
        prob.extend((w / w.sum()).tolist())
        ptr.append(len(nxt))
    return np.array(ptr), np.array(nxt), np.array(prob)


def random_layout(seed: int, n_c: int, n_u: int, n_actions: int, swap: bool
                  ) -> FactoredLayout:
    rng = np.random.default_rng(seed)
    terminal = rng.random((n_c, n_u)) < 0.15
    terminal[0, 1] = False  # the initial state below
    return FactoredLayout(n_actions, *_kernel(rng, n_c * n_actions, n_c),
                          *_kernel(rng, n_u, n_u), rng.normal(0.0, 10.0, (n_c, n_u)),
                          terminal, swap_to_diagonal=swap)


def export(layout: FactoredLayout, with_layout: bool) -> TabularMDP:
    """The CSR rows of ``layout`` (its joint rows); the layout attached or not."""
    n = layout.n_controlled * layout.n_uncontrolled
    ptr, nxt, prob, rew = [0], [], [], []
    for s in range(n):
        for a in range(layout.n_actions):
            ns, p, r = layout.joint_row(s, a)
            nxt.extend(ns.tolist())
            prob.extend(p.tolist())
            rew.extend(r.tolist())
            ptr.append(len(nxt))
    return TabularMDP(n_states=n, n_actions=layout.n_actions, row_ptr=ptr, next_state=nxt,
                      prob=prob, reward=rew, terminal=layout.terminal.ravel(),
                      initial_state=1, discount=0.9, decode=int, encode=int,
                      factored=layout if with_layout else None)


class LayoutTask(Task):
    """A task-neutral MDP with a factored layout; ``with_layout`` says whether its export
    declares it."""

    name = "layout-test"
    summary = "random factored MDP"
    params = ParamSpec((Param("with_layout", bool, True, "attach the layout to the export"),
                        Param("swap", bool, False, "swap_to_diagonal")))
    version = "1"
    n_actions = 3
    discount = 0.9
    max_steps = 50

    def tabular(self) -> TabularMDP:
        n = 5 if self.options["swap"] else 4
        return export(random_layout(3, 5, n, 3, self.options["swap"]),
                      self.options["with_layout"])

    def initial_state(self) -> int:
        return 1

    def step(self, state: Any, action: int, rng: np.random.Generator) -> tuple[int, float, bool]:
        mdp = self.tabular()
        s, r = mdp.sample(int(state), action, rng)
        return s, r, bool(mdp.terminal[s])

    def is_terminal(self, state: Any) -> bool:
        return bool(self.tabular().terminal[int(state)])


@pytest.mark.parametrize("swap", [False, True])
def test_a_task_with_a_layout_gets_the_fast_path_with_the_csr_values(swap: bool) -> None:
    with_it = ValueIterationSolver().solve(LayoutTask(with_layout=True, swap=swap), 0)
    without = ValueIterationSolver().solve(LayoutTask(with_layout=False, swap=swap), 0)
    assert with_it.info()["method"] == "factored" and without.info()["method"] == "csr"
    np.testing.assert_allclose(with_it.values, without.values, rtol=0, atol=1e-9)
    np.testing.assert_array_equal(with_it.policy, without.policy)
    assert np.abs(without.values).max() > 1.0  # not a trivially zero MDP


@pytest.mark.parametrize("seed", range(6))
def test_layouts_of_other_shapes_agree_with_their_rows(seed: int) -> None:
    swap = seed % 2 == 1
    n_c, n_u = (4, 4) if swap else (3 + seed, 2 + seed // 2)
    layout = random_layout(seed, n_c, n_u, 2 + seed % 3, swap)
    fast, csr = export(layout, True), export(layout, False)
    fast.check()
    a = ValueIterationSolver(epsilon=1e-9).solve_mdp(fast)
    b = ValueIterationSolver(epsilon=1e-9).solve_mdp(csr)
    assert a.info()["method"] == "factored" and b.info()["method"] == "csr"
    np.testing.assert_allclose(a.values, b.values, rtol=0, atol=1e-8)
    np.testing.assert_array_equal(a.policy, b.policy)
