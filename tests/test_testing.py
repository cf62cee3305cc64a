"""The conformance checkers pass conforming components and catch each kind of defect."""

from __future__ import annotations

import hashlib
import json
import pickle
import re
from collections.abc import Mapping, Sequence
from typing import Any, ClassVar

import numpy as np
import pytest

from famsec_core import (
    EpisodeRecord,
    EvidenceError,
    Factor,
    FactorResult,
    Features,
    OutcomeEvidence,
    Param,
    ParameterError,
    ParamSpec,
    Policy,
    Solver,
    Surrogate,
    SurrogatePrediction,
    Task,
)
from famsec_core.evidence import (
    GaussianPredictionEvidence,
    HistoryEvidence,
    InterpretationEvidence,
    ObservationEvidence,
    SolverQualityEvidence,
    TransitionEvidence,
)
from famsec_core.seeding import episode_streams
from famsec_core.testing import (
    EXAMPLE_OUTCOMES,
    ChainTask,
    ConformanceError,
    EpsilonPolicy,
    EpsilonSolver,
    check_component,
    check_factor,
    check_solver,
    check_surrogate,
    check_task,
    example_cases,
    example_evidence,
    python_episode,
)

# -- tasks: the kit's toy chain and defective variants of it --------------------------

Corridor = ChainTask


def problems(excinfo: pytest.ExceptionInfo[ConformanceError]) -> str:
    return "\n".join(excinfo.value.problems)


def test_conforming_task_passes() -> None:
    check_task(Corridor())
    check_task(Corridor(length=1, slip=0.0))


def test_conformance_error_is_importable_from_the_core() -> None:
    import famsec_core

    assert famsec_core.ConformanceError is ConformanceError


class UndeclaredOutcome(Corridor):
    name = "undeclared-outcome"

    def outcome(self, state: Any, steps: int) -> str:
        return "arrived" if self.is_terminal(state) else "timeout"


class DuplicateOutcomes(Corridor):
    name = "duplicate-outcomes"
    outcomes = ("goal", "goal", "timeout")


def test_declared_outcomes_are_checked() -> None:
    with pytest.raises(ConformanceError) as err:
        check_task(UndeclaredOutcome(slip=0.0, length=1))
    assert "outcome() returned 'arrived', which is not one of the declared outcomes" in \
        problems(err)
    with pytest.raises(ConformanceError) as err:
        check_task(DuplicateOutcomes())
    assert "outcomes lists a label twice" in problems(err)


def test_conformance_error_lists_every_problem() -> None:
    err = ConformanceError("task 'x'", ["first", "second"])
    assert isinstance(err, AssertionError)
    assert str(err) == "task 'x' fails 2 conformance checks:\n  - first\n  - second"


class GlobalRandom(Corridor):
    name = "global-random"

    def step(self, state: Any, action: int, rng: np.random.Generator) -> tuple[Any, float, bool]:
        return super().step(state, action, np.random.default_rng())


class TwoDraws(Corridor):
    name = "two-draws"

    def step(self, state: Any, action: int, rng: np.random.Generator) -> tuple[Any, float, bool]:
        rng.random()
        return super().step(state, action, rng)


class ReversedRow(Corridor):
    """Samples the row's transitions in the opposite order to the tabular export."""

    name = "reversed-row"

    def step(self, state: Any, action: int, rng: np.random.Generator) -> tuple[Any, float, bool]:
        ns, p, r = self.tabular().row(state, action)
        u = rng.random()
        i = len(p) - 1 if u < p[-1] else 0
        return int(ns[i]), float(r[i]), self.is_terminal(int(ns[i]))


class LyingTerminal(Corridor):
    name = "lying-terminal"

    def step(self, state: Any, action: int, rng: np.random.Generator) -> tuple[Any, float, bool]:
        s2, r, term = super().step(state, action, rng)
        return s2, r, not term


class BadTypes(Corridor):
    name = "bad-types"

    def step(self, state: Any, action: int, rng: np.random.Generator) -> tuple[Any, float, bool]:
        s2, r, t = super().step(state, action, rng)
        return [s2], r, t  # type: ignore[return-value]


class NanReward(Corridor):
    name = "nan-reward"

    def step(self, state: Any, action: int, rng: np.random.Generator) -> tuple[Any, float, bool]:
        s2, _, t = super().step(state, action, rng)
        return s2, float("nan"), t


class WrongTerminalMask(Corridor):
    name = "wrong-mask"

    def is_terminal(self, state: Any) -> bool:
        return state >= self.options["length"] - 1


class BadProperties(Corridor):
    name = "bad-properties"
    discount = 1.0
    max_steps = 0


class NoSummary(Corridor):
    name = "no-summary"
    summary = ""


class BadFeatures(Corridor):
    name = "bad-features"

    def features(self) -> Features:
        return Features(("length",), [float("inf")])


@pytest.mark.parametrize(("cls", "expected"), [
    (GlobalRandom, "two rollouts with rng seed 0 differ"),
    (TwoDraws, "consumed other than exactly one rng.random() draw"),
    (ReversedRow, "the tabular row sampled by the convention"),
    (LyingTerminal, "returned terminal=True but is_terminal("),
    (BadTypes, "step(0, 1) returned an unhashable next state [0]"),
    (NanReward, "returned reward nan; expected a finite number"),
    (WrongTerminalMask, "tabular terminal[3] = False but is_terminal(3) = True"),
    (BadProperties, "discount must be a number in (0, 1); got 1.0"),
    (NoSummary, "class attribute 'summary' must be a non-empty string"),
    (BadFeatures, "features hold non-finite values"),
])
def test_task_defects_are_caught(cls: type[Task], expected: str) -> None:
    with pytest.raises(ConformanceError) as err:
        check_task(cls(slip=0.5))
    assert expected in problems(err)


def test_task_problems_name_the_component() -> None:
    with pytest.raises(ConformanceError, match=r"^task 'two-draws' fails 1 conformance check:"):
        check_task(TwoDraws(slip=0.5))


class Unpicklable(Corridor):
    name = "unpicklable"
    params = Corridor.params.extend(
        Param("hook", object, None, "a callback", nullable=True, encode=lambda v: "hook"))


class NonJsonConfig(Corridor):
    name = "non-json"
    params = Corridor.params.extend(
        Param("tags", object, None, "tags", nullable=True, encode=lambda v: {1, 2}))


def test_component_checks() -> None:
    check_component(Corridor())
    with pytest.raises(ConformanceError) as err:
        check_component(Unpicklable(hook=lambda: 1))
    assert "pickling raised" in problems(err)
    with pytest.raises(ConformanceError) as err:
        check_component(NonJsonConfig())
    assert "config() is not JSON-able" in problems(err)


# -- solvers -----------------------------------------------------------------------------

class Rightward(EpsilonSolver):
    """Epsilon-greedy towards action 1, with the kit's batch path."""

    name = "rightward"

    def __init__(self, **values: Any) -> None:
        super().__init__(**{"action": 1, "batch": True, **values})


_Greedy = EpsilonPolicy


class OutOfRange(Rightward):
    name = "out-of-range"

    def solve(self, task: Task, seed: int) -> Policy:
        class P(Policy):
            def act(self, state: Any, rng: np.random.Generator) -> int:
                return task.n_actions
        return P()


class FloatAction(Rightward):
    name = "float-action"

    def solve(self, task: Task, seed: int) -> Policy:
        class P(Policy):
            def act(self, state: Any, rng: np.random.Generator) -> int:
                return 1.0  # type: ignore[return-value]
        return P()


class Unseeded(Rightward):
    """Its policy ignores the rng it is given."""

    name = "unseeded"

    def solve(self, task: Task, seed: int) -> Policy:
        fresh = np.random.default_rng()

        class P(Policy):
            def act(self, state: Any, rng: np.random.Generator) -> int:
                return int(fresh.integers(task.n_actions))
        return P()


class BatchDiffers(Rightward):
    """A compiled path that draws environment before decision (the wrong order)."""

    name = "batch-differs"

    def run_episodes(self, task: Task, seeds: Sequence[np.random.SeedSequence],
                     max_steps: int, record: bool) -> Sequence[EpisodeRecord] | None:
        out = []
        for i, ss in enumerate(seeds):
            rng = np.random.default_rng(ss)
            s, total, steps = task.initial_state(), 0.0, 0
            while steps < max_steps and not task.is_terminal(s):
                s, r, _ = task.step(s, 1, rng)
                rng.random()
                total += r
                steps += 1
            out.append(EpisodeRecord(i, total, total, steps, task.outcome(s, steps)))
        return out


class BatchWrongIndex(Rightward):
    name = "batch-index"

    def run_episodes(self, task: Task, seeds: Sequence[np.random.SeedSequence],
                     max_steps: int, record: bool) -> Sequence[EpisodeRecord] | None:
        eps = super().run_episodes(task, seeds, max_steps, record)
        return [EpisodeRecord(e.index + 7, e.reward, e.discounted_return, e.steps, e.outcome,
                              e.states, e.actions, e.rewards, e.decisions) for e in eps or ()]


class NumpyInfo(Rightward):
    name = "numpy-info"

    def solve(self, task: Task, seed: int) -> Policy:
        class P(_Greedy):
            def info(self) -> Mapping[str, Any]:
                return {"value": object()}
        return P(task.n_actions, 1, self.options["epsilon"])


class Picky(Rightward):
    name = "picky"

    def supports(self, task: Task) -> bool:
        return False


class Refuses(Rightward):
    """Supports no task, and refuses it correctly."""

    name = "refuses"

    def supports(self, task: Task) -> bool:
        return False

    def solve(self, task: Task, seed: int) -> Policy:
        raise ParameterError(f"{self.label()} cannot solve {task.label()}")


def test_conforming_solver_passes() -> None:
    check_solver(Rightward(), Corridor(slip=0.4), episodes=4)


def test_a_correct_refusal_of_an_unsupported_task_passes() -> None:
    check_solver(Refuses(), Corridor())  # no ConformanceError, and solve() is not retried


@pytest.mark.parametrize(("cls", "expected"), [
    (OutOfRange, "act(0) returned 2; expected an integer in [0, 2)"),
    (FloatAction, "act(0) returned 1.0; expected an integer"),
    (Unseeded, "solving twice with the same seed gives another episode"),
    (BatchDiffers, "differs from stepping the policy in Python with the same seed"),
    (BatchWrongIndex, "run_episodes(record=False)[0] has index 7; expected 0"),
    (NumpyInfo, "info() is not JSON-able"),
    (Picky, "supports() is False but solve() did not raise a FamsecError"),
])
def test_solver_defects_are_caught(cls: type[Solver], expected: str) -> None:
    with pytest.raises(ConformanceError) as err:
        check_solver(cls(), Corridor(slip=0.4))
    assert expected in problems(err)


def test_python_episode_follows_the_engine_contract() -> None:
    task, policy = Corridor(slip=0.5), _Greedy(2, 1, 0.3)
    ss = np.random.SeedSequence(5).spawn(1)[0]
    ep = python_episode(task, policy, ss, 0, 100, record=True)
    streams = episode_streams(ss)
    s, total, disc, k = task.sample_initial_state(streams.world), 0.0, 0.0, 0
    while not task.is_terminal(s):
        a = policy.act(s, streams.policy)           # the decision from the policy stream,
        s, r, _ = task.step(s, a, streams.environment)  # the step from the environment's
        total += r
        disc += 0.9 ** k * r
        k += 1
    assert (ep.reward, ep.steps, ep.outcome) == (total, k, "goal")
    assert ep.discounted_return == pytest.approx(disc)
    assert len(ep.actions) == k and len(ep.states) == k + 1 and len(ep.decisions) == k
    short = python_episode(task, policy, ss, 3, 2)
    assert short.steps <= 2 and short.index == 3 and short.actions is None


# -- surrogates --------------------------------------------------------------------------

class LinearSurrogate(Surrogate):
    """Least squares for mean and std; JSON file with a sha256 digest."""

    name = "linear"
    summary = "least-squares surrogate"
    save_format: ClassVar[str] = "json"
    flag_domain: ClassVar[bool] = True
    verify: ClassVar[bool] = True

    def __init__(self, **values: Any) -> None:
        super().__init__(**values)
        self.state: dict[str, Any] | None = None

    def fit(self, X: np.ndarray, mean: np.ndarray, std: np.ndarray,
            feature_names: Sequence[str], metadata: Mapping[str, Any] | None = None
            ) -> Surrogate:
        A = np.column_stack([X, np.ones(len(X))])
        cm = np.linalg.lstsq(A, mean, rcond=None)[0]
        cs = np.linalg.lstsq(A, std, rcond=None)[0]
        self.state = {"cm": cm.tolist(), "cs": cs.tolist(), "lo": X.min(0).tolist(),
                      "hi": X.max(0).tolist(), "names": list(feature_names)}
        return self

    def predict(self, X: np.ndarray) -> SurrogatePrediction:
        if self.state is None:
            raise EvidenceError("linear surrogate is not fitted")
        A = np.column_stack([X, np.ones(len(X))])
        inside = np.all((np.array(self.state["lo"]) - 1e-9 <= X)
                        & (np.array(self.state["hi"]) + 1e-9 >= X), axis=1)
        if not self.flag_domain:
            inside = np.ones(len(X), bool)
        m = A @ np.array(self.state["cm"])
        s = np.maximum(A @ np.array(self.state["cs"]), 0.0)
        return SurrogatePrediction(m, s, np.full(len(X), 0.1), np.full(len(X), 0.1), inside)

    def save(self, path: str) -> None:
        assert self.state is not None
        if self.save_format == "pickle":
            with open(path, "wb") as fh:
                pickle.dump(self.state, fh)
            return
        body = json.dumps(self.state, sort_keys=True)
        digest = hashlib.sha256(body.encode()).hexdigest()
        with open(path, "w") as fh:
            json.dump({"format": "linear-1", "body": body, "sha256": digest}, fh)

    @classmethod
    def load(cls, path: str) -> Surrogate:
        with open(path, "rb") as fh:
            raw = fh.read()
        if cls.save_format == "pickle":
            state = pickle.loads(raw)
        else:
            doc = json.loads(raw)
            if not isinstance(doc, dict) or doc.get("format") != "linear-1":
                raise EvidenceError(f"{path} is not a linear surrogate file")
            if cls.verify and hashlib.sha256(doc["body"].encode()).hexdigest() != doc["sha256"]:
                raise EvidenceError(f"{path} was modified after it was saved")
            state = json.loads(doc["body"])
        out = cls()
        out.state = state
        return out


class PickleSurrogate(LinearSurrogate):
    name = "pickled"
    save_format = "pickle"


class BlindSurrogate(LinearSurrogate):
    name = "blind"
    flag_domain = False


class TrustingSurrogate(LinearSurrogate):
    name = "trusting"
    verify = False


class ConstantSurrogate(LinearSurrogate):
    name = "constant"

    def predict(self, X: np.ndarray) -> SurrogatePrediction:
        pred = super().predict(X)
        return SurrogatePrediction(np.zeros(len(X)), pred.std, pred.mean_sd, pred.std_sd,
                                   pred.in_domain)


def test_conforming_surrogate_passes() -> None:
    check_surrogate(LinearSurrogate)


@pytest.mark.parametrize(("cls", "expected"), [
    (PickleSurrogate, "save() wrote a pickle"),
    (BlindSurrogate, "far outside the training domain is not flagged"),
    (TrustingSurrogate, "load() accepted a tampered file"),
    (ConstantSurrogate, "fitted mean reaches R^2 = "),
])
def test_surrogate_defects_are_caught(cls: type[Surrogate], expected: str) -> None:
    with pytest.raises(ConformanceError) as err:
        check_surrogate(cls)
    assert expected in problems(err)


# -- factors -----------------------------------------------------------------------------

class UpmLpm(Factor):
    """x_O by UPM/LPM (Aitken et al. 2016), the plain formula, for checking the checker."""

    name = "test-upm-lpm"
    summary = "x_O from UPM/LPM"
    factor_kind = "x_O"
    evidence = OutcomeEvidence
    params = ParamSpec((Param("theta", float, 0.0, "minimally acceptable reward"),))

    def value(self, x: np.ndarray) -> float:
        theta = self.options["theta"]
        upm = float(np.mean(np.maximum(x - theta, 0)))
        lpm = float(np.mean(np.maximum(theta - x, 0)))
        if lpm == 0:
            return 1.0
        if upm == 0:
            return -1.0
        rho = upm / lpm
        return (rho - 1) / (rho + 1)

    def compute(self, evidence: Any) -> FactorResult:
        v = self.value(evidence.outcomes.samples)
        return FactorResult(self.name, "x_O", v, "favourable" if v > 0 else "not favourable",
                            inputs={"n": evidence.outcomes.n})


class OutOfRangeFactor(UpmLpm):
    name = "out-of-range"

    def compute(self, evidence: Any) -> FactorResult:
        r = super().compute(evidence)
        return FactorResult(r.factor, r.kind, 2 * r.value, r.label)


class EmptyLabel(UpmLpm):
    name = "empty-label"

    def compute(self, evidence: Any) -> FactorResult:
        r = super().compute(evidence)
        return FactorResult(r.factor, r.kind, r.value, "")


class WrongName(UpmLpm):
    name = "wrong-name"

    def compute(self, evidence: Any) -> FactorResult:
        r = super().compute(evidence)
        return FactorResult("x_O", "x_P", r.value, r.label)


class Noisy(UpmLpm):
    name = "noisy"

    def compute(self, evidence: Any) -> FactorResult:
        r = super().compute(evidence)
        return FactorResult(r.factor, r.kind, float(np.random.default_rng().uniform(-1, 1)),
                            r.label)


class SwallowsEvidence(UpmLpm):
    name = "swallows"

    def assess(self, evidence: Any) -> FactorResult:
        return FactorResult(self.name, "x_O", 0.0, "even")


class OpaqueInputs(UpmLpm):
    name = "opaque"

    def compute(self, evidence: Any) -> FactorResult:
        r = super().compute(evidence)
        return FactorResult(r.factor, r.kind, r.value, r.label, inputs={"obj": object()})


def test_conforming_factor_passes() -> None:
    check_factor(UpmLpm())
    check_factor(UpmLpm(theta=3.0), example_evidence(OutcomeEvidence, seed=4))


@pytest.mark.parametrize(("cls", "expected"), [
    (OutOfRangeFactor, "is not a finite number in [-1, 1]"),
    (EmptyLabel, "label must be a non-empty string"),
    (WrongName, "result.factor 'x_O' is not the factor's name 'wrong-name'"),
    (Noisy, "assessing the same evidence twice gives different results"),
    (SwallowsEvidence, "assess() accepted evidence of the wrong type"),
    (OpaqueInputs, "is not strict JSON"),
])
def test_factor_defects_are_caught(cls: type[Factor], expected: str) -> None:
    with pytest.raises(ConformanceError) as err:
        check_factor(cls())
    assert expected in problems(err)


def test_wrong_evidence_given_explicitly() -> None:
    (ev,) = example_evidence(SolverQualityEvidence)[:1]
    with pytest.raises(ConformanceError, match="is not OutcomeEvidence"):
        check_factor(UpmLpm(), ev)


@pytest.mark.parametrize("cls", [SolverQualityEvidence, OutcomeEvidence, TransitionEvidence,
                                 GaussianPredictionEvidence, HistoryEvidence,
                                 InterpretationEvidence, ObservationEvidence])
def test_example_evidence_for_every_builtin_class(cls: type) -> None:
    cases = example_evidence(cls)
    assert len(cases) >= 2 and all(type(c) is cls for c in cases)
    again = example_evidence(cls)
    def text(c: object) -> str:  # repr without object addresses
        return re.sub(r" at 0x[0-9a-f]+", "", repr(c))

    assert [text(c) for c in cases] == [text(c) for c in again]  # deterministic


def test_example_evidence_unknown_class() -> None:
    class Custom(OutcomeEvidence):
        pass

    with pytest.raises(TypeError, match="no example evidence for Custom; pass evidence="):
        example_evidence(Custom)


class GoalRate(Factor):
    """x_O = 2 P(goal) - 1 from the episodes' outcome labels; refuses unlabelled rewards."""

    name = "test-goal-rate"
    summary = "goal rate"
    factor_kind = "x_O"
    evidence = OutcomeEvidence

    def compute(self, evidence: Any) -> FactorResult:
        episodes = evidence.outcomes.episodes
        if not episodes:
            raise EvidenceError("needs outcome labels")
        value = 2 * sum(e.outcome == "goal" for e in episodes) / len(episodes) - 1
        return FactorResult(self.name, "x_O", value, "rate")


class RefusesEverything(GoalRate):
    name = "refuses-everything"

    def compute(self, evidence: Any) -> FactorResult:
        raise EvidenceError("never")


def test_outcome_examples_carry_labels() -> None:
    cases = example_cases(OutcomeEvidence)
    labelled = [c for c in cases if c.evidence.outcomes.episodes]
    assert len(labelled) == len(cases) - 1 and cases[-1].name == "unlabelled"
    for case in labelled:
        counts = case.evidence.outcomes.outcome_counts()
        assert set(counts) <= set(EXAMPLE_OUTCOMES)
        assert sum(counts.values()) == case.evidence.outcomes.n
    assert {o for c in labelled for o in c.evidence.outcomes.outcome_counts()} == \
        set(EXAMPLE_OUTCOMES)


def test_a_factor_that_reads_labels_is_exercised() -> None:
    check_factor(GoalRate())  # the unlabelled example is a legitimate refusal
    with pytest.raises(ConformanceError) as err:
        check_factor(RefusesEverything())
    assert "every one of the 9 example cases was refused" in problems(err)
    with pytest.raises(ConformanceError) as err:  # explicit evidence must be assessed
        check_factor(GoalRate(), example_evidence(OutcomeEvidence)[-1])
    assert "raised EvidenceError: needs outcome labels" in problems(err)


def test_failures_name_the_example_case() -> None:
    with pytest.raises(ConformanceError) as err:
        check_factor(OutOfRangeFactor())
    assert "evidence #0 'mixed' (OutcomeEvidence)" in problems(err)
