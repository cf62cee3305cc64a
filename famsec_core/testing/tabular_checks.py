"""A task's tabular export against the task: shape, encoding, terminals, the sampling convention."""

from __future__ import annotations

import math
from collections.abc import Hashable
from typing import Any

import numpy as np

from ..components import Task
from ..errors import FamsecError
from ..tabular import TabularMDP
from .problems import Problems

__all__ = ["tabular_problems"]


def tabular_problems(task: Task, mdp: Any, traces: Any, p: Problems, *, seed: int, rows: int,
                     draws: int) -> None:
    """Add to ``p`` what is wrong with ``mdp = task.tabular()``.

    ``traces`` are random rollouts of the task (:func:`random_rollouts`); ``rows``
    state-action rows of visited states are each stepped for ``draws`` seeds and compared
    with :meth:`TabularMDP.sample` on the same seed, and ``sample_initial_state`` with
    :meth:`TabularMDP.sample_initial` for ``draws`` seeds.
    """
    if not p.expect(isinstance(mdp, TabularMDP), f"tabular() must return a TabularMDP or "
                    f"None; got {type(mdp).__name__}"):
        return
    try:
        mdp.check()
    except FamsecError as exc:
        p.add(f"tabular export fails TabularMDP.check(): {exc}")
        return
    p.expect(mdp.n_actions == task.n_actions,
             f"tabular n_actions {mdp.n_actions} != task n_actions {task.n_actions}")
    p.expect(math.isclose(mdp.discount, task.discount),
             f"tabular discount {mdp.discount} != task discount {task.discount}")
    s0 = task.initial_state()
    p.expect(mdp.decode(mdp.initial_state) == s0,
             f"tabular initial state decodes to {mdp.decode(mdp.initial_state)!r}, "
             f"task starts at {s0!r}")
    p.expect(mdp.encode(s0) == mdp.initial_state,
             f"encode(initial state) = {mdp.encode(s0)!r}; expected {mdp.initial_state}")
    for d in range(draws):
        got_rng = np.random.default_rng([seed, 3, d])
        ref_rng = np.random.default_rng([seed, 3, d])
        start = task.sample_initial_state(got_rng)
        ref = mdp.decode(mdp.sample_initial(ref_rng))
        if start != ref:
            p.add(f"sample_initial_state with rng seed [{seed}, 3, {d}] gives {start!r}; the "
                  f"export's initial distribution by the convention (one rng.random(), "
                  f"inverse CDF in state order) gives {ref!r}")
            break
        if got_rng.random() != ref_rng.random():
            p.add("sample_initial_state consumed other than exactly one rng.random() draw; "
                  "the convention is one draw, also for a fixed start")
            break
    for i in np.unique(np.linspace(0, mdp.n_states - 1, min(mdp.n_states, 64)).astype(int)):
        state = mdp.decode(int(i))
        if not p.expect(mdp.encode(state) == i, f"encode(decode({i})) = "
                        f"{mdp.encode(state)!r}; expected {i}"):
            break
        if not p.expect(bool(mdp.terminal[i]) == bool(task.is_terminal(state)),
                        f"tabular terminal[{i}] = {bool(mdp.terminal[i])} but "
                        f"is_terminal({state!r}) = {task.is_terminal(state)!r}"):
            break
    # The sampling convention, on rows of visited non-terminal states.
    pairs: list[tuple[Hashable, int]] = []
    seen: set[tuple[int, int]] = set()
    for trace in traces:
        for k, (s, *_rest) in enumerate(trace):
            a = k % task.n_actions
            key = (mdp.encode(s), a)
            if key not in seen:
                seen.add(key)
                pairs.append((s, a))
    for s, a in pairs[:rows]:
        for d in range(draws):
            got_rng = np.random.default_rng([seed, 2, d])
            ref_rng = np.random.default_rng([seed, 2, d])
            s2, r, term = task.step(s, a, got_rng)
            i, r_ref = mdp.sample(mdp.encode(s), a, ref_rng)
            s2_ref = mdp.decode(i)
            if s2 != s2_ref or not math.isclose(float(r), r_ref, rel_tol=1e-9, abs_tol=1e-9) \
                    or bool(term) != bool(mdp.terminal[i]):
                p.add(f"step({s!r}, {a}) with rng seed [{seed}, 2, {d}] gives "
                      f"({s2!r}, {r!r}, {term!r}); the tabular row sampled by the convention "
                      f"(one rng.random(), inverse CDF in stored order) gives "
                      f"({s2_ref!r}, {r_ref!r}, {bool(mdp.terminal[i])!r})")
                return
            if got_rng.random() != ref_rng.random():
                p.add(f"step({s!r}, {a}) consumed other than exactly one rng.random() draw; "
                      "the sampling convention is one draw per step")
                return
