"""Parameter declarations: validation, CLI parsing, errors, docs and canonical JSON."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from famsec_core import ParameterError
from famsec_core.params import Param, ParamSpec, suggest


def spec() -> ParamSpec:
    return ParamSpec((
        Param("episodes", int, 250, "episodes per setting", low=1),
        Param("theta", float, 0.0, "minimally acceptable reward"),
        Param("p", float, 0.5, "a probability", low=0.0, high=1.0),
        Param("discount", float, 0.9, "discount", low=0.0, high=1.0, low_open=True,
              high_open=True),
        Param("network", str, "original", "road network", choices=("original", "medium")),
        Param("reuse_tree", bool, False, "keep the tree across decisions"),
        Param("seed", int, None, "an optional seed", nullable=True),
        Param("label", str, None, "a required label"),
    ))


# -- types and coercion ------------------------------------------------------------------

def test_resolve_fills_defaults_and_rejects_missing_required() -> None:
    with pytest.raises(ParameterError, match=r"parameter 'label' is required; expected a string"):
        spec().resolve({})
    out = spec().resolve({"label": "x"})
    assert dict(out) == {"episodes": 250, "theta": 0.0, "p": 0.5, "discount": 0.9,
                         "network": "original", "reuse_tree": False, "seed": None,
                         "label": "x"}


def test_int_coercion() -> None:
    p = Param("n", int, 1, "n")
    assert p.validate(3.0) == 3 and type(p.validate(3.0)) is int
    assert p.validate(np.int64(7)) == 7 and type(p.validate(np.int64(7))) is int
    for bad in (2.5, True, "3", [1]):
        with pytest.raises(ParameterError, match="parameter 'n': got"):
            p.validate(bad)


def test_float_coercion_and_non_finite_rejected() -> None:
    p = Param("x", float, 0.0, "x")
    assert p.validate(2) == 2.0 and type(p.validate(2)) is float
    assert p.validate(np.float32(0.5)) == 0.5
    for bad in (math.nan, math.inf, -math.inf, np.nan):
        with pytest.raises(ParameterError, match="expected a finite number"):
            p.validate(bad)
    for bad in (True, "1.0", None):
        with pytest.raises(ParameterError):
            p.validate(bad)


def test_bool_and_str_coercion() -> None:
    b = Param("flag", bool, False, "flag")
    assert b.validate(True) is True
    assert b.validate(" Yes ") is True and b.validate("off") is False
    with pytest.raises(ParameterError, match="expected true or false"):
        b.validate(1)
    s = Param("name", str, "a", "name")
    assert s.validate("b") == "b"
    with pytest.raises(ParameterError, match=r"got 3 \(int\); expected a string"):
        s.validate(3)


def test_object_param_uses_validator_and_encoder() -> None:
    def positive_pair(v: object) -> tuple[float, float]:
        a, b = v  # type: ignore[misc]
        if a <= 0 or b <= 0:
            raise ValueError(f"both entries must be > 0; got {v!r}")
        return (float(a), float(b))

    p = Param("pair", object, (1, 2), "two positives", validator=positive_pair, encode=list)
    assert p.validate([3, 4]) == (3.0, 4.0)
    assert p.to_json((3.0, 4.0)) == [3.0, 4.0]
    with pytest.raises(ParameterError, match=r"parameter 'pair': both entries must be > 0"):
        p.validate((1, -1))


# -- bounds ------------------------------------------------------------------------------

@pytest.mark.parametrize(("low_open", "high_open", "ok", "bad", "text"), [
    (False, False, [0.0, 0.5, 1.0], [-0.01, 1.01], "in [0, 1]"),
    (True, False, [0.5, 1.0], [0.0], "in (0, 1]"),
    (False, True, [0.0, 0.5], [1.0], "in [0, 1)"),
    (True, True, [1e-9, 0.5], [0.0, 1.0], "in (0, 1)"),
])
def test_bounds_open_and_closed(low_open: bool, high_open: bool, ok: list[float],
                                bad: list[float], text: str) -> None:
    p = Param("x", float, 0.5, "x", low=0.0, high=1.0, low_open=low_open, high_open=high_open)
    assert text in p.allowed()
    for v in ok:
        assert p.validate(v) == v
    for v in bad:
        with pytest.raises(ParameterError, match=rf"got {v!r}; expected a finite number"):
            p.validate(v)


def test_one_sided_bounds_text() -> None:
    assert Param("n", int, 1, "n", low=1).allowed() == "an integer >= 1"
    assert Param("n", int, 1, "n", low=0, low_open=True).allowed() == "an integer > 0"
    assert Param("x", float, 0.0, "x", high=1.0, high_open=True).allowed() == \
        "a finite number < 1"
    assert Param("x", float, 0.0, "x", high=2.5).allowed() == "a finite number <= 2.5"


@given(st.floats(allow_nan=False, allow_infinity=False, min_value=-1e6, max_value=1e6),
       st.floats(min_value=0.0, max_value=1e6), st.booleans(), st.booleans(),
       st.floats(allow_nan=False, allow_infinity=False, min_value=-2e6, max_value=2e6))
def test_bounds_property(low: float, width: float, lo_open: bool, hi_open: bool,
                         x: float) -> None:
    high = low + width
    default = (low + high) / 2
    if (lo_open or hi_open) and not (low < default < high):
        return  # an empty open range cannot hold a default
    p = Param("x", float, default, "x", low=low, high=high, low_open=lo_open,
              high_open=hi_open)
    inside = (x > low if lo_open else x >= low) and (x < high if hi_open else x <= high)
    if inside:
        assert p.validate(x) == x
    else:
        with pytest.raises(ParameterError):
            p.validate(x)


# -- choices, nullable -------------------------------------------------------------------

def test_choices_with_did_you_mean() -> None:
    p = spec()["network"]
    assert p.validate("medium") == "medium"
    with pytest.raises(ParameterError) as err:
        p.validate("orignal")
    msg = str(err.value)
    assert "got 'orignal'; expected one of 'original', 'medium'" in msg
    assert msg.endswith("did you mean 'original'?")
    with pytest.raises(ParameterError, match=r"got 'zzz'; expected one of 'original', 'medium'$"):
        p.validate("zzz")


def test_int_choices_parse() -> None:
    p = Param("k", int, 2, "k", choices=(1, 2, 4))
    assert p.parse("4") == 4
    with pytest.raises(ParameterError, match="one of 1, 2, 4"):
        p.parse("3")


def test_nullable() -> None:
    p = spec()["seed"]
    assert p.validate(None) is None
    assert p.parse("none") is None and p.parse("NULL") is None
    assert p.parse("5") == 5
    assert p.allowed() == "an integer or none"
    with pytest.raises(ParameterError, match="got None; expected an integer"):
        spec()["episodes"].validate(None)


# -- parsing -----------------------------------------------------------------------------

@pytest.mark.parametrize(("text", "value"), [
    ("true", True), ("TRUE", True), ("yes", True), ("1", True), ("on", True),
    ("false", False), ("No", False), ("0", False), ("off", False),
])
def test_parse_bool(text: str, value: bool) -> None:
    assert spec()["reuse_tree"].parse(text) is value


@pytest.mark.parametrize("text", ["maybe", "2", "", "t"])
def test_parse_bool_rejects(text: str) -> None:
    with pytest.raises(ParameterError, match=rf"cannot parse {text!r}; expected true or false"):
        spec()["reuse_tree"].parse(text)


def test_parse_int_and_float() -> None:
    s = spec()
    assert s["episodes"].parse(" 17 ") == 17
    assert s["theta"].parse("-1.5e3") == -1500.0
    with pytest.raises(ParameterError, match=r"cannot parse '2.5'; expected an integer >= 1"):
        s["episodes"].parse("2.5")
    with pytest.raises(ParameterError, match=r"got 0; expected an integer >= 1"):
        s["episodes"].parse("0")
    with pytest.raises(ParameterError, match="cannot parse 'abc'"):
        s["theta"].parse("abc")


@pytest.mark.parametrize("text", ["nan", "NaN", "inf", "-inf", "Infinity"])
def test_parse_rejects_non_finite(text: str) -> None:
    with pytest.raises(ParameterError, match="expected a finite number"):
        spec()["theta"].parse(text)


@given(st.integers(min_value=1, max_value=10**12))
def test_parse_int_round_trip(n: int) -> None:
    assert spec()["episodes"].parse(str(n)) == n


@given(st.floats(allow_nan=False, allow_infinity=False))
def test_parse_float_round_trip(x: float) -> None:
    assert spec()["theta"].parse(repr(x)) == x


def test_parse_assignments() -> None:
    s = spec()
    out = s.parse_assignments(["episodes=10", "network = medium", "seed=none"], owner="task 't'")
    assert out == {"episodes": 10, "network": "medium", "seed": None}
    with pytest.raises(ParameterError, match=r"task 't' has no parameter 'epsiodes'; did you "
                                             r"mean 'episodes'\? \(parameters: episodes, "):
        s.parse_assignments(["epsiodes=3"], owner="task 't'")
    with pytest.raises(ParameterError, match=r"cannot read 'episodes'; expected KEY=VALUE"):
        s.parse_assignments(["episodes"])
    with pytest.raises(ParameterError, match=r"cannot read '=3'"):
        s.parse_assignments(["=3"])
    with pytest.raises(ParameterError, match="'episodes' is given twice"):
        s.parse_assignments(["episodes=3", "episodes=4"])


def test_resolve_unknown_name_did_you_mean() -> None:
    with pytest.raises(ParameterError, match=r"solver 'x' has no parameter 'thetta'; did you "
                                             r"mean 'theta'\?"):
        spec().resolve({"thetta": 1.0, "label": "a"}, owner="solver 'x'")


def test_suggest() -> None:
    assert suggest("x_q", ["x_Q", "x_P"]) == "; did you mean 'x_Q'?"  # exact names, close
    assert suggest("valu-iteration", ["value-iteration", "mcts"]) == \
        "; did you mean 'value-iteration'?"
    assert suggest("zzzz", ["value-iteration"]) == ""


# -- declarations ------------------------------------------------------------------------

def test_bad_declarations_fail_at_definition() -> None:
    with pytest.raises(ValueError, match="parameters declared twice: a"):
        ParamSpec((Param("a", int, 1, "a"), Param("a", int, 2, "a")))
    with pytest.raises(ValueError, match="default is not allowed"):
        Param("p", float, 2.0, "p", low=0.0, high=1.0)
    with pytest.raises(ValueError, match="default is not allowed"):
        Param("net", str, "big", "net", choices=("small",))
    with pytest.raises(ValueError, match="must be a Python identifier"):
        Param("two words", int, 1, "x")
    with pytest.raises(ValueError, match="needs a one-line doc"):
        Param("x", int, 1, " ")
    with pytest.raises(ValueError, match="low 2.0 is above high 1.0"):
        Param("x", float, None, "x", low=2.0, high=1.0)
    with pytest.raises(ValueError, match="has type"):
        Param("x", list, None, "x")


def test_spec_container_and_extend() -> None:
    s = spec()
    assert len(s) == 8 and "theta" in s and "nope" not in s
    assert s.names[0] == "episodes"
    with pytest.raises(KeyError):
        s["nope"]
    t = s.extend(Param("extra", int, 1, "extra"))
    assert t.names[-1] == "extra" and len(s) == 8
    assert s.defaults()["p"] == 0.5


def test_to_json_is_canonical() -> None:
    s = spec()
    resolved = s.resolve({"label": "z", "network": "medium"})
    js = s.to_json(resolved)
    assert list(js) == list(s.names)
    assert js["network"] == "medium" and js["seed"] is None
    assert s.to_json(s.resolve({"network": "medium", "label": "z"})) == js


def test_markdown_table() -> None:
    md = spec().markdown().splitlines()
    assert md[0] == "| parameter | type | default | allowed | meaning |"
    assert md[1] == "|---|---|---|---|---|"
    assert len(md) == 2 + 8
    rows = {line.split(" | ")[0].strip("| `"): line for line in md[2:]}
    assert rows["episodes"] == ("| `episodes` | int | `250` | an integer >= 1 "
                                "| episodes per setting |")
    assert "| `discount` | float | `0.9` | a finite number in (0, 1) | discount |" in md
    assert "| `seed` | int | `none` | an integer or none |" in rows["seed"]
    assert "| `label` | str | required | a string |" in rows["label"]
    assert "one of 'original', 'medium'" in rows["network"]
    piped = ParamSpec((Param("a", str, "x", "a | b"),)).markdown().splitlines()[2]
    assert piped.endswith("| a \\| b |")
