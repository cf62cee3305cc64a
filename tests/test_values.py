"""Value objects: reward distributions, ranges, verbal scales, factor results, reports."""

from __future__ import annotations

import json
import math
import pickle

import attrs
import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from famsec_core import EvidenceError, FamsecError
from famsec_core.values import (
    FACTOR_KINDS,
    FACTOR_RANGES,
    OUT_OF_DOMAIN,
    EpisodeRecord,
    FactorResult,
    Flag,
    FrozenMapping,
    Interval,
    RewardDistribution,
    RewardRange,
    SelfConfidenceReport,
    SurrogateEstimate,
    VerbalScale,
    to_jsonable,
)

finite = st.floats(allow_nan=False, allow_infinity=False, min_value=-1e9, max_value=1e9)
samples = st.lists(finite, min_size=1, max_size=60)


# -- RewardDistribution ------------------------------------------------------------------

def test_std_uses_n_minus_one() -> None:
    d = RewardDistribution.from_samples([1.0, 2.0, 3.0, 4.0])
    assert d.mean == 2.5
    assert d.std == pytest.approx(math.sqrt(5 / 3))  # sum of squares 5, over n - 1 = 3
    assert d.n == 4
    assert RewardDistribution.from_samples([7.0]).std is None  # one sample has none


@given(samples)
def test_from_samples_matches_numpy(xs: list[float]) -> None:
    d = RewardDistribution.from_samples(xs)
    arr = np.asarray(xs)
    assert d.mean == pytest.approx(arr.mean(), rel=1e-12, abs=1e-6)
    if len(xs) > 1:
        assert d.std == pytest.approx(arr.std(ddof=1), rel=1e-9, abs=1e-6)
    else:
        assert d.std is None  # a single sample has no sample standard deviation
    assert d.samples is not None and not d.samples.flags.writeable


@pytest.mark.parametrize(("bad", "match"), [
    ([], "reward samples are empty"),
    ([1.0, math.nan], "reward sample 1 is nan; rewards must be finite"),
    ([math.inf], "reward sample 0 is inf"),
    (np.array([0.0, -np.inf]), "reward sample 1 is -inf"),
])
def test_bad_samples_rejected(bad: object, match: str) -> None:
    with pytest.raises(EvidenceError, match=match):
        RewardDistribution.from_samples(bad)  # type: ignore[arg-type]


@pytest.mark.parametrize(("mean", "std", "match"), [
    (0.0, -1.0, r"std -1.0 must be a finite number >= 0"),
    (0.0, math.nan, "std nan"),
    (0.0, math.inf, "std inf"),
    (math.nan, 1.0, "mean nan must be a finite number"),
    (-math.inf, 1.0, "mean -inf"),
])
def test_bad_gaussian_rejected(mean: float, std: float, match: str) -> None:
    with pytest.raises(EvidenceError, match=match):
        RewardDistribution.gaussian(mean, std)


def _episodes() -> tuple[EpisodeRecord, ...]:
    return (
        EpisodeRecord(0, 10.0, 9.0, 2, "exit", states=((1, 2), (2, 3), (3, 3)),
                      actions=(0, 1), rewards=(5.0, 5.0),
                      decisions=({"q": [1.0, 2.0]}, {"q": [0.5, 2.5]})),
        EpisodeRecord(1, -4.0, -3.5, 1, "timeout", states=((1, 2), (1, 3)), actions=(2,),
                      rewards=(-4.0,), decisions=({"q": [0.0, 0.0]},)),
    )


def test_json_round_trip_with_episodes() -> None:
    d = RewardDistribution.from_samples([10.0, -4.0], provenance={"seed": 3, "v": (1, 2)},
                                        episodes=_episodes())
    data = json.loads(json.dumps(d.to_json(episodes=True), allow_nan=False))
    assert data["outcomes"] == {"exit": 1, "timeout": 1}
    back = RewardDistribution.from_json(data)
    assert back == d
    assert back.episodes == d.episodes
    assert dict(back.provenance) == {"seed": 3, "v": [1, 2]}


def test_json_round_trip_gaussian() -> None:
    d = RewardDistribution.gaussian(1.5, 0.25, provenance={"surrogate": True})
    data = json.loads(json.dumps(d.to_json()))
    assert data["samples"] is None and data["n"] == 0 and "prediction" not in data
    assert RewardDistribution.from_json(data) == d


def test_predicted_distribution_carries_a_typed_estimate() -> None:
    est = SurrogateEstimate(60, 30.0, in_domain=False, reasons="p beyond 1", surrogate="gp")
    d = RewardDistribution.gaussian(1.5, 0.25, prediction=est)
    assert (d.prediction.mean_sd, d.prediction.std_sd) == (60.0, 30.0)
    back = RewardDistribution.from_json(json.loads(json.dumps(d.to_json())))
    assert back == d and back.prediction == est
    assert back != RewardDistribution.gaussian(1.5, 0.25)
    for bad in (-1.0, math.nan, math.inf, "sixty", None):
        with pytest.raises(EvidenceError, match="surrogate estimate mean_sd"):
            SurrogateEstimate(bad, 0.0)  # type: ignore[arg-type]
    with pytest.raises(EvidenceError, match="must be a SurrogateEstimate"):
        RewardDistribution.gaussian(0.0, 1.0, prediction={"mean_sd": 1.0})  # type: ignore[arg-type]


@given(samples)
def test_json_round_trip_property(xs: list[float]) -> None:
    d = RewardDistribution.from_samples(xs)
    back = RewardDistribution.from_json(json.loads(json.dumps(d.to_json())))
    assert back == d and back.std == d.std


def test_pickle_round_trip() -> None:
    d = RewardDistribution.from_samples([10.0, -4.0], provenance={"a": 1},
                                        episodes=_episodes())
    back = pickle.loads(pickle.dumps(d))
    assert back == d and back.episodes == d.episodes and dict(back.provenance) == {"a": 1}
    assert not back.samples.flags.writeable or back.samples is not d.samples


def test_quantiles_and_summary() -> None:
    d = RewardDistribution.from_samples(np.arange(101.0))
    assert d.quantiles((0.05, 0.5)) == {0.05: 5.0, 0.5: 50.0}
    s = d.summary()
    assert (s["min"], s["max"], s["n"]) == (0.0, 100.0, 101)
    with pytest.raises(EvidenceError, match="quantiles need samples"):
        RewardDistribution.gaussian(0, 1).quantiles()


def test_distribution_is_frozen() -> None:
    d = RewardDistribution.from_samples([1.0, 2.0])
    with pytest.raises(attrs.exceptions.FrozenInstanceError):
        d.mean = 3.0  # type: ignore[misc]
    with pytest.raises(ValueError):
        d.samples[0] = 9.0  # type: ignore[index]
    with pytest.raises(TypeError):
        d.provenance["x"] = 1  # type: ignore[index]


# -- RewardRange, Interval, FrozenMapping ------------------------------------------------

@pytest.mark.parametrize(("lo", "hi"), [(1.0, 1.0), (2.0, -2.0)])
def test_reward_range_lo_must_be_below_hi(lo: float, hi: float) -> None:
    with pytest.raises(EvidenceError, match=r"must be below high .* \(LO < HI\)"):
        RewardRange(lo, hi)


def test_reward_range_non_finite_and_spanning() -> None:
    with pytest.raises(EvidenceError, match="must be finite"):
        RewardRange(-math.inf, 0)
    with pytest.raises(EvidenceError, match="must be finite"):
        RewardRange(0, math.nan)
    a = RewardDistribution.from_samples([-3.0, 4.0])
    b = RewardDistribution.from_samples([10.0])
    r = RewardRange.spanning(a, b)
    assert (r.low, r.high, r.width, r.source) == (-3.0, 10.0, 13.0, "sweep")
    assert r.to_json() == {"low": -3.0, "high": 10.0, "source": "sweep"}
    with pytest.raises(EvidenceError, match="needs distributions with samples"):
        RewardRange.spanning(RewardDistribution.gaussian(0, 1))


def test_interval() -> None:
    iv = Interval(0.2, 0.4)
    assert 0.3 in iv and 0.5 not in iv
    assert iv.to_json() == {"low": 0.2, "high": 0.4, "level": 0.95, "method": "bootstrap"}
    with pytest.raises(EvidenceError, match="above high"):
        Interval(0.5, 0.4)
    with pytest.raises(EvidenceError, match="level"):
        Interval(0.1, 0.4, level=1.0)


def test_frozen_mapping() -> None:
    m = FrozenMapping({"a": 1})
    assert m == {"a": 1} and len(m) == 1 and list(m) == ["a"]
    assert pickle.loads(pickle.dumps(m)) == m
    with pytest.raises(TypeError):
        m["b"] = 2  # type: ignore[index]


def test_to_jsonable() -> None:
    out = to_jsonable({"a": np.float64(1.5), "b": (np.int32(2), [math.inf, -math.inf]),
                       "c": np.arange(2), 3: math.nan, "r": RewardRange(0, 1)})
    assert out == {"a": 1.5, "b": [2, ["inf", "-inf"]], "c": [0, 1], "3": None,
                   "r": {"low": 0.0, "high": 1.0, "source": "given"}}
    json.dumps(out, allow_nan=False)


# -- VerbalScale -------------------------------------------------------------------------

#: The x_Q verbal scale (docs/solver-quality.md).
XQ = VerbalScale((0.25, 0.6, 0.95, 1.05, 1.4, 1.75),
                 ("much less capable", "moderately less capable", "slightly less capable",
                  "about as capable", "slightly more capable", "moderately more capable"),
                 "much more capable", strict=(True, True, True, False, False, False))
#: The x_O verbal scale (docs/outcome-assessment.md), written as ascending upper bounds.
XO = VerbalScale((-0.5, -0.1, 0.1, 0.5),
                 ("very unfavourable", "unfavourable", "even", "favourable"),
                 "very favourable", strict=(True, True, False, False))


@pytest.mark.parametrize(("x", "label"), [
    (0.0, "much less capable"), (0.2499, "much less capable"),
    (0.25, "moderately less capable"), (0.6, "slightly less capable"),
    (0.95, "about as capable"), (1.0, "about as capable"), (1.05, "about as capable"),
    (1.0501, "slightly more capable"), (1.4, "slightly more capable"),
    (1.75, "moderately more capable"), (1.76, "much more capable"),
    (math.nan, "undefined"),
])
def test_xq_scale_edges(x: float, label: str) -> None:
    assert XQ.label(x) == label


@pytest.mark.parametrize(("x", "label"), [
    (-1.0, "very unfavourable"), (-0.5, "unfavourable"), (-0.1, "even"), (0.1, "even"),
    (0.1001, "favourable"), (0.5, "favourable"), (0.5001, "very favourable"),
])
def test_xo_scale_edges(x: float, label: str) -> None:
    assert XO.label(x) == label


def test_verbal_scale_validation_and_json() -> None:
    with pytest.raises(ValueError, match="one label per bound"):
        VerbalScale((0.0,), (), "top")
    with pytest.raises(ValueError, match="must ascend"):
        VerbalScale((1.0, 0.0), ("a", "b"), "top")
    with pytest.raises(ValueError, match="one entry per bound"):
        VerbalScale((0.0, 1.0), ("a", "b"), "top", strict=(True,))
    with pytest.raises(ValueError, match="non-empty"):
        VerbalScale((0.0,), ("",), "top")
    assert VerbalScale.from_json(json.loads(json.dumps(XQ.to_json()))) == XQ


@given(st.floats(min_value=-2, max_value=3), st.floats(min_value=-2, max_value=3))
def test_verbal_scale_is_monotone(a: float, b: float) -> None:
    order = [*XQ.labels, XQ.top]
    lo, hi = sorted((a, b))
    assert order.index(XQ.label(lo)) <= order.index(XQ.label(hi))


# -- FactorResult and SelfConfidenceReport -----------------------------------------------

def _xq_result() -> FactorResult:
    return FactorResult(
        factor="hellinger", kind="x_Q", value=1.4041, label="moderately more capable",
        inputs={"mu_t": 0.0, "s_t": 1.0, "mu_c": np.float64(1.0), "s_c": 1.0,
                "H2": 1 - math.exp(-1 / 8), "f": 0.25, "q": 0.1714, "range": (0.0, 4.0)},
        params={"alpha": 0.5, "L": 2.0, "k": 5.0}, interval=Interval(1.2, 1.6),
        flags=(Flag(OUT_OF_DOMAIN, "surrogate outside its domain"),))


def test_factor_result_json_round_trip() -> None:
    r = _xq_result()
    data = json.loads(json.dumps(r.to_json(), allow_nan=False))
    assert set(data) >= {"factor", "kind", "value", "label", "inputs", "interval"}
    back = FactorResult.from_json(data)
    assert back.to_json() == data
    assert (back.factor, back.kind, back.value, back.label) == (r.factor, r.kind, r.value,
                                                                r.label)
    assert back.interval == r.interval and back.flags == r.flags
    assert data["flags"] == [{"code": "out-of-domain", "message": "surrogate outside its domain"}]
    assert back.inputs["range"] == [0.0, 4.0]
    assert back.has_flag(OUT_OF_DOMAIN) and not back.has_flag("timeouts")


def test_flag_codes_and_messages_are_checked() -> None:
    assert str(Flag("no-solver", "no solver given")) == "no solver given"
    for code in ("Out-of-domain", "out of domain", "-x", "x-", "", "x--y", None):
        with pytest.raises(ValueError, match="flag code"):
            Flag(code, "message")  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="flag message"):
        Flag("x", "")
    with pytest.raises(TypeError, match="flags are famsec_core.values.Flag"):
        FactorResult("x", "x_O", 0.0, "x", flags=("a plain string",))  # type: ignore[arg-type]
    with pytest.raises(FamsecError, match="must be an object with a 'code'"):
        Flag.from_json("surrogate outside its domain")
    assert Flag.from_json({"code": "x", "message": "y"}) == Flag("x", "y")


def test_factor_result_nan_value_round_trip() -> None:
    r = FactorResult("upm-lpm", "x_O", math.nan, "undefined")
    data = json.loads(json.dumps(r.to_json(), allow_nan=False))
    assert data["value"] is None
    assert math.isnan(FactorResult.from_json(data).value)


def test_factor_result_kind_and_range() -> None:
    with pytest.raises(ValueError, match="is not one of"):
        FactorResult("x", "x_Z", 0.0, "x")
    assert _xq_result().in_range
    assert not FactorResult("x", "x_Q", 2.0, "x").in_range
    assert not FactorResult("x", "x_Q", 0.0, "x").in_range
    assert FactorResult("x", "x_O", -1.0, "x").in_range
    assert not FactorResult("x", "x_O", 1.0001, "x").in_range
    assert not FactorResult("x", "x_O", math.nan, "x").in_range


def test_factor_ranges_cover_every_kind() -> None:
    assert set(FACTOR_RANGES) == set(FACTOR_KINDS)
    assert str(FACTOR_RANGES["x_Q"]) == "(0, 2)"
    assert str(FACTOR_RANGES["x_O"]) == "[-1, 1]"
    assert True not in FACTOR_RANGES["x_O"]  # a bool is not a factor value


def _report() -> SelfConfidenceReport:
    xo = FactorResult("upm-lpm", "x_O", 0.5, "favourable", inputs={"UPM": 3.0, "LPM": 1.0})
    return SelfConfidenceReport(task={"name": "vip-escort", "params": {"p_trans": 0.8}},
                                solver={"name": "mcts", "params": {"depth": 3}},
                                factors=[xo, _xq_result()], notes=("reward range: sweep",),
                                flags=(Flag(OUT_OF_DOMAIN, "the task is outside the domain"),))


def test_report_json_round_trip_and_lookup() -> None:
    rep = _report()
    data = json.loads(rep.dumps())
    back = SelfConfidenceReport.from_json(data)
    assert back.to_json() == data
    assert back["x_Q"].value == 1.4041 and back["upm-lpm"].kind == "x_O"
    assert "x_O" in back and "x_M" not in back
    assert back.flags == rep.flags and back.has_flag(OUT_OF_DOMAIN)
    assert not attrs.evolve(back, flags=(), factors=[back["x_O"]]).has_flag(OUT_OF_DOMAIN)
    with pytest.raises(KeyError, match="no factor 'x_M' in this report; it has x_O, x_Q"):
        back["x_M"]


def test_report_table() -> None:
    lines = _report().table().splitlines()
    assert lines[0] == "task: vip-escort   solver: mcts"
    assert lines[1].split() == ["factor", "implementation", "value", "95%", "interval",
                                "label"]
    assert set(lines[2]) == {"-"}
    # rows follow the canonical kind order (x_Q before x_O), whatever the input order
    assert lines[3].split()[:3] == ["x_Q", "hellinger", "1.404"]
    assert "[1.200, 1.600]" in lines[3] and "(surrogate outside its domain)" in lines[3]
    assert lines[4].split()[:4] == ["x_O", "upm-lpm", "0.500", "-"]
    assert lines[-2:] == ["reward range: sweep", "warning: the task is outside the domain"]
    assert str(_report()) == _report().table()


def test_report_table_names_the_interval_levels_present() -> None:
    xo = FactorResult("upm-lpm", "x_O", 0.5, "favourable", interval=Interval(0.4, 0.6, 0.9))
    one = attrs.evolve(_report(), factors=[xo])
    assert one.table().splitlines()[1].split()[3:5] == ["90%", "interval"]
    mixed = attrs.evolve(_report(), factors=[xo, _xq_result()]).table().splitlines()
    assert mixed[1].split() == ["factor", "implementation", "value", "interval", "label"]
    assert "95% [1.200, 1.600]" in mixed[3] and "90% [0.400, 0.600]" in mixed[4]
    none = attrs.evolve(_report(), factors=[attrs.evolve(xo, interval=None)]).table()
    assert none.splitlines()[1].split()[3] == "interval"


def test_episode_record_json_round_trip() -> None:
    for ep in _episodes():
        assert EpisodeRecord.from_json(json.loads(json.dumps(ep.to_json()))) == ep
