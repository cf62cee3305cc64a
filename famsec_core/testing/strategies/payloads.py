"""Hypothesis strategy for the JSON values a result-store entry can hold."""

from __future__ import annotations

from typing import Any

from hypothesis import strategies as st

__all__ = ["store_payloads"]


def store_payloads(max_text: int = 8, max_leaves: int = 20) -> st.SearchStrategy[Any]:
    """Finite JSON values, nested lists and objects of them, with no ``"base64"`` key.

    That key is the store's marker for a packed numeric array, so a payload holding it
    does not read back as written; every other finite JSON value does.
    """
    scalars = (st.none() | st.booleans() | st.integers(-2**60, 2**60)
               | st.floats(allow_nan=False, allow_infinity=False) | st.text(max_size=max_text))
    keys = st.text(max_size=8).filter(lambda k: k != "base64")
    return st.recursive(
        scalars, lambda inner: st.lists(inner, max_size=4)
        | st.dictionaries(keys, inner, max_size=4), max_leaves=max_leaves)
