"""Adaptive episode counts: the stop rule's invariants, bad values refused before any work,
the count reached independent of workers, finished batches served from the store, and
the result of an adaptive run equal to the fixed-count run it stopped at."""

from __future__ import annotations

import concurrent.futures as cf
import itertools
import json
import math
from typing import Any

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from famsec_core import engine
from famsec_core.assessment import (
    AdaptiveEpisodes,
    AdaptiveOutcome,
    Assessment,
    Candidate,
    ComponentChoice,
    FactorChoice,
    SimulatedTrusted,
)
from famsec_core.assessment.adaptive import EPISODE_CAP, join_batches, run_batches
from famsec_core.assessment.result import AssessmentResult
from famsec_core.cli import main
from famsec_core.errors import ParameterError
from famsec_core.reports import assessment_page

TASK = ComponentChoice("vip-escort", {"network": "original", "p_trans": 0.8,
                                      "discount": 0.95, "rwd_sense": -100.0})
MCTS = {"iterations": 40, "exploration": 2000.0, "depth": 3}


def _assessment(**changes: Any) -> Assessment:
    fields = dict(task=TASK, candidates=(Candidate("depth 3", "mcts", MCTS),),
                  trusted=SimulatedTrusted("value-iteration", label="vi"), episodes=7, seed=4,
                  factors={"x_Q": FactorChoice(None, {"resamples": 200}),
                           "x_O": FactorChoice(None, {"resamples": 0})})
    return Assessment(**{**fields, **changes})


# -- the stop rule ----------------------------------------------------------------------------

rules = st.integers(2, 50).flatmap(
    lambda b: st.builds(AdaptiveEpisodes, target=st.floats(1e-3, 1.0), batch=st.just(b),
                        cap=st.integers(b, 400)))
widths = st.one_of(st.none(), st.floats(0.0, 2.0))


@given(rule=rules)
def test_batches_are_consecutive_from_zero_and_end_at_the_cap(rule: AdaptiveEpisodes) -> None:
    batches = list(rule.batches())
    assert batches[0][0] == 0
    for (first, size), (nxt, _) in itertools.pairwise(batches):
        assert nxt == first + size
    assert all(size == rule.batch for _, size in batches[:-1])
    assert 0 < batches[-1][1] <= rule.batch
    assert sum(size for _, size in batches) == rule.cap


@given(rule=rules, ws=st.lists(widths, min_size=1, max_size=6), episodes=st.integers(1, 500))
def test_decide_stops_on_the_target_or_the_cap(rule: AdaptiveEpisodes, ws: list[float | None],
                                               episodes: int) -> None:
    met = all(w is not None and w <= rule.target for w in ws)
    decision = rule.decide(episodes, ws)
    assert decision == ("target" if met else "cap" if episodes >= rule.cap else None)


@given(rule=rules, data=st.data())
def test_run_batches_stops_at_the_first_batch_that_meets_the_target(
        rule: AdaptiveEpisodes, data: st.DataObject) -> None:
    n_batches = len(list(rule.batches()))
    seq = data.draw(st.lists(st.lists(widths, min_size=2, max_size=2), min_size=n_batches,
                             max_size=n_batches))
    calls: list[tuple[int, int]] = []

    def simulate_batch(first: int, size: int) -> list[float | None]:
        calls.append((first, size))
        return seq[len(calls) - 1]

    checks, stopped = run_batches(rule, simulate_batch)
    met = [all(w is not None and w <= rule.target for w in ws) for ws in seq]
    expected = met.index(True) + 1 if any(met) else n_batches
    assert len(checks) == len(calls) == expected
    assert calls == list(rule.batches())[:expected]
    assert stopped == ("target" if any(met) else "cap")
    assert checks[-1].episodes == sum(size for _, size in calls)
    assert [c.half_widths for c in checks] == [tuple(ws) for ws in seq[:expected]]
    # A larger target never needs more batches.
    looser = AdaptiveEpisodes(rule.target * 2, rule.batch, rule.cap)
    calls.clear()
    assert len(run_batches(looser, simulate_batch)[0]) <= expected


@pytest.mark.parametrize(("args", "message"), [
    ((0.0,), "adaptive target 0.0 must be a finite number > 0"),
    ((-0.05,), "adaptive target -0.05 must be a finite number > 0"),
    ((math.nan,), "adaptive target nan must be a finite number > 0"),
    ((math.inf,), "adaptive target inf must be a finite number > 0"),
    ((True,), "adaptive target True must be a finite number > 0"),
    (("0.05",), "adaptive target '0.05' must be a finite number > 0"),
    ((0.05, 1), "adaptive batch 1 must be an integer from 2 to 1000000000 (episodes per batch"),
    ((0.05, 10.0), "adaptive batch 10.0 must be an integer"),
    ((0.05, 100, 50), "adaptive cap 50 must be an integer from 100 to 1000000000 (the most "
                      "episodes per run: at least one batch of 100)"),
])
def test_bad_rules_are_refused_with_one_line(args: tuple[Any, ...], message: str) -> None:
    with pytest.raises(ParameterError) as err:
        AdaptiveEpisodes(*args)
    assert str(err.value).startswith(message) and "\n" not in str(err.value)


def test_rule_and_outcome_round_trip_json() -> None:
    rule = AdaptiveEpisodes(0.05, 20, 90)
    assert list(rule.batches())[-1] == (80, 10)
    assert AdaptiveEpisodes.from_json(json.loads(json.dumps(rule.to_json()))) == rule
    assert AdaptiveEpisodes(1, 2, 2).target == 1.0


def test_join_batches_refuses_gaps() -> None:
    from famsec_core.testing import ChainTask, EpsilonSolver

    t, s = ChainTask(), EpsilonSolver()
    a = engine.simulate(t, s, episodes=3, seed=1, workers=1)
    c = engine.simulate(t, s, episodes=3, seed=1, workers=1, first_episode=4)
    with pytest.raises(ParameterError, match="batch starting at episode 4 does not follow "
                                             "episode 2"):
        join_batches([a, c])
    b = engine.simulate(t, s, episodes=1, seed=1, workers=1, first_episode=3)
    whole = engine.simulate(t, s, episodes=7, seed=1, workers=1)
    joined = join_batches([a, b, c])
    assert joined == whole
    assert [e.to_json() for e in joined.episodes] == [e.to_json() for e in whole.episodes]
    assert joined.provenance["episodes"] == 7
    assert [b["first_episode"] for b in joined.provenance["batches"]] == [0, 3, 4]


_BATCH_ONLY = ("first_episode", "episodes", "wall_time_s", "store", "chunks", "batches")


@settings(max_examples=25, deadline=None)
@given(sizes=st.lists(st.integers(1, 5), min_size=1, max_size=8), seed=st.integers(0, 2**32),
       record=st.booleans())
def test_joining_k_batches_equals_the_one_run_of_those_episodes(sizes: list[int], seed: int,
                                                                record: bool) -> None:
    """join_batches' contract: consecutive batches from episode 0 joined give the samples,
    the episode table and the summary of one run of as many episodes, with the first
    batch's provenance, the total episodes, the summed wall time and every batch listed."""
    from famsec_core.testing import ChainTask, EpsilonSolver

    t, s = ChainTask(), EpsilonSolver()
    firsts = list(itertools.accumulate([0, *sizes[:-1]]))
    parts = [engine.simulate(t, s, episodes=n, seed=seed, workers=1, record=record,
                             first_episode=f) for f, n in zip(firsts, sizes, strict=True)]
    whole = engine.simulate(t, s, episodes=sum(sizes), seed=seed, workers=1, record=record)
    joined = join_batches(parts)
    assert joined.samples.tobytes() == whole.samples.tobytes()
    assert (joined.mean, joined.std) == (whole.mean, whole.std)
    assert joined.table.to_json() == whole.table.to_json()
    head = {k: v for k, v in parts[0].provenance.items() if k not in _BATCH_ONLY}
    assert {k: v for k, v in joined.provenance.items() if k not in _BATCH_ONLY} == head
    assert joined.provenance["episodes"] == sum(sizes) == joined.n
    assert joined.provenance["wall_time_s"] == round(
        sum(p.provenance["wall_time_s"] for p in parts), 6)
    assert joined.provenance["batches"] == [
        {"first_episode": f, "episodes": n, "store_hit": False}
        for f, n in zip(firsts, sizes, strict=True)]


# -- running an assessment adaptively ----------------------------------------------------------

@pytest.fixture(scope="module")
def adaptive_runs() -> dict[str, Any]:
    pytest.importorskip("famsec_mcts")
    # A target no run meets shows the half-width after every batch up to the cap ...
    capped = _assessment().run(workers=1, store=None, progress=False,
                               adaptive=AdaptiveEpisodes(1e-4, batch=10, cap=60))
    seen = [c.half_widths[0] for c in capped.adaptive.checks]
    # ... so a target one of them meets must stop at the first batch that meets it (the
    # narrowest before the cap's batch: with this seed, several batches in).
    rule = AdaptiveEpisodes(min(seen[:-1]), batch=10, cap=60)
    one = _assessment().run(workers=1, store=None, progress=False, adaptive=rule)
    two = _assessment().run(workers=2, store=None, progress=False, adaptive=rule)
    with cf.ThreadPoolExecutor(2) as ex:
        threaded = _assessment().run(executor=ex, store=None, progress=False, adaptive=rule)
    return {"rule": rule, "seen": seen, "capped": capped, "one": one, "two": two,
            "threaded": threaded}


def test_the_count_reached_is_the_first_batch_that_meets_the_target(
        adaptive_runs: dict[str, Any]) -> None:
    seen, rule = adaptive_runs["seen"], adaptive_runs["rule"]
    first = next(i for i, w in enumerate(seen) if w <= rule.target)
    outcome = adaptive_runs["one"].adaptive
    assert (outcome.episodes, outcome.stopped_by) == (10 * (first + 1), "target")
    assert [c.half_widths[0] for c in outcome.checks] == seen[:first + 1]
    assert adaptive_runs["capped"].adaptive.stopped_by == "cap"


def test_the_count_reached_does_not_depend_on_workers_or_executor(
        adaptive_runs: dict[str, Any]) -> None:
    one = adaptive_runs["one"]
    for other in (adaptive_runs["two"], adaptive_runs["threaded"]):
        assert one.adaptive == other.adaptive
        assert one.candidates[0].run == other.candidates[0].run
        assert one["depth 3"]["x_Q"] == other["depth 3"]["x_Q"]


def test_an_adaptive_result_equals_the_fixed_count_run_it_stopped_at(
        adaptive_runs: dict[str, Any]) -> None:
    result = adaptive_runs["one"]
    outcome = result.adaptive
    assert isinstance(outcome, AdaptiveOutcome)
    n = outcome.episodes
    assert n % 10 == 0 and 10 <= n <= 60
    assert [c.episodes for c in outcome.checks] == list(range(10, n + 1, 10))
    fixed = _assessment(episodes=n).run(workers=1, store=None, progress=False)
    assert result.candidates[0].run == fixed.candidates[0].run
    assert result.trusted[0].run == fixed.trusted[0].run
    assert result.reward_range == fixed.reward_range
    a, f = result["depth 3"]["x_Q"], fixed["depth 3"]["x_Q"]
    assert (a.value, a.interval) == (f.value, f.interval)
    assert result["depth 3"]["x_O"] == fixed["depth 3"]["x_O"]
    # The stop rule saw exactly this x_Q's interval after the last batch.
    p = outcome.precisions[0]
    assert p.half_width == pytest.approx((a.interval.high - a.interval.low) / 2, abs=0)
    assert p.reached == (outcome.stopped_by == "target")
    assert a.inputs["adaptive"]["episodes"] == n
    assert a.has_flag(EPISODE_CAP) == (not p.reached)


def test_the_report_says_episodes_and_why_it_stopped(adaptive_runs: dict[str, Any]) -> None:
    result = adaptive_runs["one"]
    p = result.adaptive.precisions[0]
    table = result.table()
    assert "x_Q episodes" in table
    assert f"{p.episodes}, +-{p.half_width:.3f}, {'target' if p.reached else 'cap'}" in table
    assert "adaptive episode counts (batches of 10 episodes until every x_Q interval's " \
           f"half-width is at most {adaptive_runs['rule'].target:g}, at most 60 episodes per " \
           "run)" in table
    data = json.loads(result.dumps())
    assert data["adaptive"]["precisions"][0]["episodes"] == p.episodes
    back = AssessmentResult.from_json(data)
    assert back.adaptive == result.adaptive
    html = assessment_page(result)
    assert "x_Q episodes" in html and "adaptive episode counts" in html


def test_the_cap_stops_a_count_that_cannot_meet_the_target() -> None:
    pytest.importorskip("famsec_mcts")
    result = _assessment().run(workers=1, store=None, progress=False,
                               adaptive=AdaptiveEpisodes(1e-4, batch=5, cap=12))
    outcome = result.adaptive
    assert (outcome.episodes, outcome.stopped_by) == (12, "cap")
    assert [c.episodes for c in outcome.checks] == [5, 10, 12]
    xq = result["depth 3"]["x_Q"]
    assert xq.has_flag(EPISODE_CAP) and not outcome.precisions[0].reached
    assert "12, +-" in result.table() and ", cap" in result.table()
    html = assessment_page(result)
    assert "cap" in html
    assert result.candidates[0].run.n == result.trusted[0].run.n == 12


def test_finished_batches_are_served_from_the_store(tmp_path: Any) -> None:
    pytest.importorskip("famsec_mcts")
    store = tmp_path / "store"
    # An "interrupted" run: the cap stops it after two batches.
    first = _assessment().run(workers=1, store=store, progress=False,
                              adaptive=AdaptiveEpisodes(1e-4, batch=5, cap=10))
    assert [b["store_hit"] for b in first.candidates[0].run.provenance["batches"]] == \
        [False, False]
    again = _assessment().run(workers=1, store=store, progress=False,
                              adaptive=AdaptiveEpisodes(1e-4, batch=5, cap=15))
    for run in (again.candidates[0].run, again.trusted[0].run):
        assert [b["store_hit"] for b in run.provenance["batches"]] == [True, True, False]
    fresh = _assessment().run(workers=1, store=None, progress=False,
                              adaptive=AdaptiveEpisodes(1e-4, batch=5, cap=15))
    assert again.candidates[0].run == fresh.candidates[0].run
    assert again["depth 3"]["x_Q"] == fresh["depth 3"]["x_Q"]


def test_an_assessment_without_x_q_intervals_is_refused_before_any_work(
        monkeypatch: pytest.MonkeyPatch) -> None:
    def no_simulation(*args: Any, **kwargs: Any) -> None:
        raise AssertionError("simulated before refusing")

    # (The engine's own module global: patching engine.simulate would leak into modules
    # that import it while the patch is on.)
    monkeypatch.setattr(engine, "run_chunks", no_simulation)
    rule = AdaptiveEpisodes(0.05)
    with pytest.raises(ParameterError, match="no trusted reference, so it has no x_Q"):
        _assessment(trusted=None, factors={}).run(store=None, progress=False, adaptive=rule)
    with pytest.raises(ParameterError, match="the x_Q factor 'solver-quality' as declared "
                                             "gives none"):
        _assessment(factors={"x_Q": FactorChoice(None, {"resamples": 0})}).run(
            store=None, progress=False, adaptive=rule)
    with pytest.raises(ParameterError, match="adaptive 0.05 must be an AdaptiveEpisodes"):
        _assessment().run(store=None, progress=False, adaptive=0.05)


# -- the command line ---------------------------------------------------------------------------

@pytest.fixture
def toml_file(tmp_path: Any) -> Any:
    path = tmp_path / "a.toml"
    path.write_text(_assessment().to_toml(), encoding="utf-8")
    return path


@pytest.mark.parametrize(("options", "message"), [
    (["--adaptive", "0"], "--adaptive 0.0 must be a finite number > 0"),
    (["--adaptive", "abc"], "--adaptive 'abc' is not a number"),
    (["--adaptive", "0.05", "--batch", "1"], "--batch 1 must be an integer from 2"),
    (["--adaptive", "0.05", "--batch", "100", "--cap", "50"],
     "--cap 50 must be an integer from 100"),
    (["--batch", "20"], "--batch '20' needs --adaptive HALF_WIDTH"),
    (["--cap", "20"], "--cap '20' needs --adaptive HALF_WIDTH"),
])
def test_cli_refuses_bad_adaptive_options_in_one_line(
        toml_file: Any, options: list[str], message: str, capsys: pytest.CaptureFixture[str],
        monkeypatch: pytest.MonkeyPatch) -> None:
    def no_simulation(*args: Any, **kwargs: Any) -> None:
        raise AssertionError("simulated before refusing")

    monkeypatch.setattr(engine, "run_chunks", no_simulation)
    assert main(["run", str(toml_file), "--no-store", "--quiet", *options]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith(f"famsec: error: {message}") and "\n" not in err


def test_cli_runs_adaptively(toml_file: Any, capsys: pytest.CaptureFixture[str]) -> None:
    pytest.importorskip("famsec_mcts")
    assert main(["run", str(toml_file), "--no-store", "--quiet", "--workers", "1",
                 "--adaptive", "0.0001", "--batch", "4", "--cap", "8", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["adaptive"]["episodes"] == 8 and data["adaptive"]["stopped_by"] == "cap"
    assert data["adaptive"]["rule"] == {"target": 0.0001, "batch": 4, "cap": 8}
    assert main(["run", str(toml_file), "--check", "--adaptive", "0.05"]) == 0
    assert "adaptive episode counts: batches of 100 episodes" in capsys.readouterr().out
