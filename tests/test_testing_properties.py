"""The kit's property suites pass conforming components and name each property that fails."""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from famsec_core import (
    Component,
    EvidenceError,
    Factor,
    FactorResult,
    OutcomeEvidence,
    Param,
    ParameterError,
    ParamSpec,
    Policy,
    SolverQualityEvidence,
    Task,
)
from famsec_core.testing import (
    ChainTask,
    CoinTask,
    ConformanceError,
    EpsilonSolver,
    RandomMDPTask,
    check_factor_properties,
    check_param_properties,
    check_solver_properties,
    check_task_properties,
    factor_suite,
    param_suite,
)
from famsec_core.testing.properties import exact_distribution
from famsec_core.testing.strategies import (
    invalid_params,
    param_coverage,
    reward_samples,
    valid_params,
)

EXAMPLES = 15  # per property: enough to find each defect below, quick at any profile


def failed(err: pytest.ExceptionInfo[ConformanceError]) -> list[str]:
    return [p.split(":", 1)[0] for p in err.value.problems]


# -- factors ------------------------------------------------------------------------------

class MeanSign(Factor):
    name = "mean-sign-test"
    summary = "sign of the mean"
    factor_kind = "x_O"
    evidence = OutcomeEvidence

    def compute(self, evidence: Any) -> FactorResult:
        v = float(np.sign(evidence.outcomes.mean))
        return FactorResult(self.name, "x_O", v, "sign")


class FirstSample(MeanSign):
    name = "first-sample"

    def compute(self, evidence: Any) -> FactorResult:
        v = float(np.sign(evidence.outcomes.samples[0]))
        return FactorResult(self.name, "x_O", v, "sign")


class Doubled(MeanSign):
    name = "doubled"

    def compute(self, evidence: Any) -> FactorResult:
        return FactorResult(self.name, "x_O", 2.0 * np.sign(evidence.outcomes.mean) or 1.0,
                            "sign")


class Jittery(MeanSign):
    name = "jittery"

    def compute(self, evidence: Any) -> FactorResult:
        return FactorResult(self.name, "x_O", float(np.random.default_rng().uniform(-1, 1)),
                            "noise")


def _gaussian_xq(mu_t: float, s_t: float, mu_c: float, s_c: float, r: float, k: float
                 ) -> float:
    s_t, s_c = max(s_t, 1e-6 * r), max(s_c, 1e-6 * r)
    h2 = 1 - np.sqrt(2 * s_t * s_c / (s_t**2 + s_c**2)) * np.exp(
        -(mu_c - mu_t) ** 2 / (4 * (s_t**2 + s_c**2)))
    q = np.sign(mu_c - mu_t) * np.sqrt(abs(mu_c - mu_t) / r) * np.sqrt(h2)
    return float(2 / (1 + np.exp(-k * q)))


class GaussianXQ(Factor):
    """The paper's x_Q written out (k a parameter), to check the suites themselves."""

    name = "gaussian-xq-test"
    summary = "x_Q, Gaussian"
    factor_kind = "x_Q"
    evidence = SolverQualityEvidence
    params = ParamSpec((Param("k", float, 5.0, "slope", low=0, low_open=True),))

    def compute(self, ev: Any) -> FactorResult:
        v = _gaussian_xq(ev.trusted.mean, ev.trusted.std, ev.candidate.mean, ev.candidate.std,
                         ev.reward_range.width, self.options["k"])
        return FactorResult(self.name, "x_Q", min(max(v, 1e-300), 2 - 1e-16), "x_Q")


class Unscaled(GaussianXQ):
    """Uses the mean difference without dividing by the range: not scale invariant."""

    name = "unscaled"

    def compute(self, ev: Any) -> FactorResult:
        d = ev.candidate.mean - ev.trusted.mean
        v = 2 / (1 + np.exp(-np.clip(d, -50, 50)))
        return FactorResult(self.name, "x_Q", float(min(max(v, 1e-300), 2 - 1e-16)), "x_Q")


class Biased(GaussianXQ):
    """x_Q(S, S) = 1.2."""

    name = "biased"

    def compute(self, ev: Any) -> FactorResult:
        r = super().compute(ev)
        return FactorResult(r.factor, r.kind, min(r.value * 1.2, 1.99), r.label)


def test_conforming_factors_pass() -> None:
    report = check_factor_properties(MeanSign(), examples=EXAMPLES)
    assert {r.property for r in report.results} == {"range", "determinism", "sample order"}
    report = check_factor_properties(GaussianXQ(), reference=("gaussian-x_Q",),
                                     examples=EXAMPLES)
    assert "the hand-computed value" in {r.property for r in report.results}


@pytest.mark.parametrize(("factor", "prop"), [
    (FirstSample(), "sample order"),
    (Doubled(), "range"),
    (Jittery(), "determinism"),
    (Unscaled(), "scale invariance"),
    (Biased(), "x_Q(S, S) = 1"),
])
def test_each_defect_fails_its_property(factor: Factor, prop: str) -> None:
    with pytest.raises(ConformanceError) as err:
        check_factor_properties(factor, examples=EXAMPLES)
    assert f"property '{prop}'" in failed(err)
    assert f"{factor.label()} fails" in str(err.value)
    assert "example=" in str(err.value)  # hypothesis's falsifying example


def test_reference_properties_are_opt_in() -> None:
    wrong_k = GaussianXQ(k=0.2)  # the paper's text ("divide by 5"), not the authors' code
    assert factor_suite(wrong_k, examples=EXAMPLES).ok
    with pytest.raises(ConformanceError) as err:
        check_factor_properties(wrong_k, reference=("gaussian-x_Q",), examples=EXAMPLES)
    assert "property 'the hand-computed value'" in failed(err)
    with pytest.raises(ValueError, match="no reference suite 'nope'"):
        factor_suite(MeanSign(), reference=("nope",))


def test_exact_distribution() -> None:
    d = exact_distribution(3.0, 2.0)
    assert d.mean == pytest.approx(3.0) and d.std == pytest.approx(2.0)


def test_a_factor_refusing_everything_is_unsatisfiable() -> None:
    class Refuses(MeanSign):
        name = "refuses"

        def compute(self, evidence: Any) -> FactorResult:
            raise EvidenceError("no")

    report = factor_suite(Refuses(), examples=5)
    assert {r.property for r in report.failures} == {"range", "determinism", "sample order"}


# -- tasks and solvers ------------------------------------------------------------------

class TwoDraws(ChainTask):
    name = "two-draws"

    def step(self, state: Any, action: int, rng: np.random.Generator) -> Any:
        rng.random()
        return super().step(state, action, rng)


class Undeclared(ChainTask):
    name = "undeclared"

    def outcome(self, state: Any, steps: int) -> str:
        return "arrived" if self.is_terminal(state) else "timeout"


class Unseeded(ChainTask):
    name = "unseeded"

    def step(self, state: Any, action: int, rng: np.random.Generator) -> Any:
        return super().step(state, action, np.random.default_rng())


@pytest.mark.parametrize("task", [ChainTask(), CoinTask(p=0.3), RandomMDPTask(mdp_seed=4)])
def test_toy_tasks_pass(task: Task) -> None:
    check_task_properties(task, examples=EXAMPLES)
    check_solver_properties(EpsilonSolver(epsilon=0.5, batch=True), task, examples=EXAMPLES)


@pytest.mark.parametrize(("task", "prop"), [
    (TwoDraws(slip=0.5), "sampling convention"),
    (Undeclared(slip=0.0, length=1), "declared outcomes"),
    (Unseeded(slip=0.5), "determinism per seed"),
])
def test_task_defects_fail_their_property(task: Task, prop: str) -> None:
    with pytest.raises(ConformanceError) as err:
        check_task_properties(task, examples=EXAMPLES)
    assert f"property '{prop}'" in failed(err)


class WrongBatch(EpsilonSolver):
    """A batch path that steps the environment before deciding."""

    name = "wrong-batch"

    def run_episodes(self, task: Any, seeds: Any, max_steps: int, record: bool) -> Any:
        eps = super().run_episodes(task, list(reversed(seeds)), max_steps, record)
        return [type(e)(i, *[getattr(e, f) for f in ("reward", "discounted_return", "steps",
                                                        "outcome", "states", "actions",
                                                        "rewards", "decisions")])
                for i, e in enumerate(eps or ())]


class Forgetful(EpsilonSolver):
    """Its policy draws from its own unseeded generator."""

    name = "forgetful"

    def solve(self, task: Task, seed: int) -> Policy:
        fresh = np.random.default_rng()

        class P(Policy):
            def act(self, state: Any, rng: np.random.Generator) -> int:
                return int(fresh.integers(task.n_actions))
        return P()


@pytest.mark.parametrize(("solver", "prop"), [
    (WrongBatch(batch=True, epsilon=0.5), "batch equals Python"),
    (Forgetful(), "determinism"),
])
def test_solver_defects_fail_their_property(solver: Any, prop: str) -> None:
    with pytest.raises(ConformanceError) as err:
        check_solver_properties(solver, ChainTask(slip=0.5), examples=EXAMPLES)
    assert f"property '{prop}'" in failed(err)


def test_an_unsupported_task_skips_the_solver_suite() -> None:
    report = check_solver_properties(EpsilonSolver(action=5), ChainTask(), examples=EXAMPLES)
    assert {r.status for r in report.results} == {"skipped"}


# -- parameters -------------------------------------------------------------------------

class Knobs(Component):
    kind = "task"
    name = "knobs"
    summary = "parameters of every kind"
    params = ParamSpec((
        Param("n", int, 3, "a count", low=1, high=10),
        Param("p", float, 0.5, "a probability", low=0.0, high=1.0, high_open=True),
        Param("flag", bool, False, "a switch"),
        Param("mode", str, "a", "a mode", choices=("a", "b")),
        Param("label", str, None, "a required label"),
        Param("maybe", int, None, "optional", nullable=True, low=0),
        Param("thing", object, "x", "anything", validator=lambda v: v),
    ))


class SwallowsErrors(Knobs):
    """Turns every ParameterError into a bare ValueError that names nothing."""

    name = "swallows"

    def __init__(self, **values: Any) -> None:
        try:
            super().__init__(**values)
        except ParameterError:
            raise ValueError("bad input") from None


class Lenient(Knobs):
    """Accepts anything: catches the ParameterError and carries on with defaults."""

    name = "lenient"

    def __init__(self, **values: Any) -> None:
        try:
            super().__init__(**values)
        except ParameterError:
            super().__init__(label="x")


def test_a_well_declared_component_passes_and_reports_what_it_cannot_generate() -> None:
    report = check_param_properties(Knobs, {"label": st.sampled_from(["x", "y"])},
                                    examples=40)
    skipped = {r.property: r.detail for r in report.results if r.status == "skipped"}
    assert set(skipped) == {"generating 'thing'"}
    assert "an object" in skipped["generating 'thing'"]
    unsupplied = param_suite(Knobs, examples=10)
    skipped = {r.property: r.detail for r in unsupplied.results if r.status == "skipped"}
    assert "free-form string" in skipped["generating 'label'"]
    assert "required parameter 'label'" in skipped["invalid values refused"]
    assert unsupplied.ok


@pytest.mark.parametrize("cls", [SwallowsErrors, Lenient])
def test_parameter_defects_fail(cls: type[Component]) -> None:
    with pytest.raises(ConformanceError) as err:
        check_param_properties(cls, {"label": st.just("x")}, examples=40)
    assert "property 'invalid values refused'" in failed(err)


@settings(max_examples=60)
@given(data=st.data())
def test_param_strategies_agree_with_the_declaration(data: st.DataObject) -> None:
    values = data.draw(valid_params(Knobs, {"label": st.just("x")}))
    Knobs.params.resolve(values)
    bad = data.draw(invalid_params(Knobs, {"label": st.just("x")}))
    with pytest.raises(ParameterError, match=repr(bad.param)):
        Knobs.params.resolve(bad.values)


def test_param_coverage_of_a_component_strategy() -> None:
    class Supplies(Knobs):
        name = "supplies"

        @classmethod
        def param_strategies(cls) -> dict[str, Any]:
            return {"thing": st.integers()}

    status = {c.param: c.status for c in param_coverage(Supplies)}
    assert status["thing"] == "supplied" and status["n"] == "generated"
    assert status["label"] == "default only"


@settings(max_examples=100)
@given(samples=reward_samples())
def test_reward_samples_are_finite_and_non_empty(samples: np.ndarray) -> None:
    assert samples.ndim == 1 and samples.size >= 1 and np.all(np.isfinite(samples))
