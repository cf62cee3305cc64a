"""check_integer: one rule for integer arguments, and errors naming value and range."""

from __future__ import annotations

import numpy as np
import pytest

from famsec_core import EvidenceError, ParameterError
from famsec_core.integers import allowed_integers, check_integer


@pytest.mark.parametrize("value", [0, 7, np.int64(3), np.uint8(200), 2**70])
def test_integers_pass_as_int(value: object) -> None:
    got = check_integer(value, "seed")
    assert got == value and type(got) is int


@pytest.mark.parametrize(("value", "kw", "message"), [
    (-1, {}, "seed -1 must be an integer >= 0"),
    (True, {}, "seed True must be an integer >= 0"),
    (2.0, {}, "seed 2.0 must be an integer >= 0"),
    ("3", {}, "seed '3' must be an integer >= 0"),
    (None, {}, "seed None must be an integer >= 0"),
    (0, {"low": 1, "high": 9}, "seed 0 must be an integer from 1 to 9"),
    (10, {"low": 1, "high": 9}, "seed 10 must be an integer from 1 to 9"),
    (10, {"low": None, "high": 9}, "seed 10 must be an integer <= 9"),
    (1.5, {"low": None}, "seed 1.5 must be an integer$"),
    (1, {"low": 2, "reason": "a std needs two"},
     r"seed 1 must be an integer >= 2 \(a std needs two\)"),
])
def test_errors_name_the_value_and_what_is_allowed(value: object, kw: dict, message: str
                                                   ) -> None:
    with pytest.raises(ParameterError, match=message):
        check_integer(value, "seed", **kw)


def test_bounds_are_inclusive_and_the_error_class_is_chosen() -> None:
    assert check_integer(1, "n", 1, 1) == 1
    assert check_integer(-5, "offset", None) == -5
    with pytest.raises(EvidenceError, match="action 4 must be an integer from 0 to 3"):
        check_integer(4, "action", 0, 3, error=EvidenceError)


def test_allowed_integers_wording() -> None:
    assert [allowed_integers(), allowed_integers(1, 9), allowed_integers(None, 9),
            allowed_integers(None)] == ["an integer >= 0", "an integer from 1 to 9",
                                        "an integer <= 9", "an integer"]


def test_one_episode_bound_for_the_engine_and_adaptive_counts() -> None:
    from famsec_core import engine
    from famsec_core.assessment import AdaptiveEpisodes
    from famsec_core.integers import MAX_EPISODES

    assert engine.MAX_EPISODES is MAX_EPISODES == 10**9
    assert AdaptiveEpisodes(0.1, 2, MAX_EPISODES).cap == MAX_EPISODES
    with pytest.raises(ParameterError, match="adaptive cap 1000000001 must be an integer "
                                             "from 2 to 1000000000"):
        AdaptiveEpisodes(0.1, 2, MAX_EPISODES + 1)
    with pytest.raises(ParameterError, match="number of episodes 1000000001 must be an "
                                             "integer from 0 to 1000000000"):
        engine.episode_seeds(0, MAX_EPISODES + 1)
