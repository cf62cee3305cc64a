"""famsec_core.json_arrays: JSON written in pieces, numeric arrays as base64, read back
bit for bit without a Python object per value."""

from __future__ import annotations

import json

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

from famsec_core.json_arrays import ARRAY_DTYPES, CHUNK, ArraySplitter, iter_json, loads
from famsec_core.testing.strategies import store_payloads

json_values = store_payloads()

numeric_dtypes = st.sampled_from([np.dtype(d) for d in ARRAY_DTYPES] +
                                 [np.dtype(">f8"), np.dtype(">i4")])


def _read(text: str, piece: int) -> object:
    """``text`` through an ArraySplitter fed ``piece`` bytes at a time, then loads."""
    data = text.encode("utf-8")
    splitter = ArraySplitter()
    for i in range(0, len(data), piece):
        splitter.feed(data[i:i + piece])
    return loads(*splitter.finish())


def _same_bits(a: np.ndarray, b: np.ndarray) -> bool:
    return a.shape == b.shape and a.dtype.newbyteorder("<") == b.dtype.newbyteorder("<") \
        and a.astype(b.dtype).tobytes() == b.tobytes()


@given(value=json_values, indent=st.sampled_from([None, 1, 2]),
       ascii_only=st.booleans())
def test_plain_values_are_written_as_json_dumps_writes_them(value, indent, ascii_only):
    seps = (",", ":") if indent is None else (",", ": ")
    want = json.dumps(value, indent=indent, ensure_ascii=ascii_only, separators=seps)
    for mode in ("list", "base64"):
        text = "".join(iter_json(value, indent=indent, ensure_ascii=ascii_only, arrays=mode))
        assert text == want
        assert _read(text, 7) == value


@given(arr=hnp.arrays(numeric_dtypes, hnp.array_shapes(min_dims=1, max_dims=2, min_side=0,
                                                         max_side=9),
                      elements={"allow_nan": False}),
       piece=st.integers(1, 300))
def test_arrays_come_back_bit_for_bit(arr, piece):
    doc = {"a": arr, "x": [arr[:0], 1.5], "z": "base64 as a value"}
    text = "".join(iter_json(doc, arrays="base64"))
    back = _read(text, piece)
    assert _same_bits(arr, back["a"]) and not back["a"].flags.writeable
    assert back["x"][0].size == 0 and back["x"][1] == 1.5
    assert back["z"] == "base64 as a value"
    if arr.dtype.kind == "f" and arr.ndim == 1 and np.isfinite(arr).all():
        # list mode: the text json.dumps writes for tolist(), at any indent
        for indent in (None, 2):
            seps = (",", ":") if indent is None else (",", ": ")
            assert "".join(iter_json(doc["a"], indent=indent)) == json.dumps(
                arr.tolist(), indent=indent, separators=seps)


def test_special_floats_and_long_arrays_are_exact():
    special = np.array([-0.0, 0.0, 5e-324, -2.2250738585072014e-308, 1.7976931348623157e308,
                        -1.7976931348623157e308, np.inf, -np.inf, np.nan])
    big = np.random.default_rng(1).normal(size=CHUNK * 2 + 5) * 1e300  # several chunks
    text = "".join(iter_json({"s": special, "b": big, "i": np.arange(CHUNK + 1)},
                             arrays="base64"))
    back = _read(text, 4096)
    assert back["s"].tobytes() == special.tobytes()  # -0.0 and NaN's bits too
    assert back["b"].tobytes() == big.tobytes()
    assert np.array_equal(back["i"], np.arange(CHUNK + 1))
    assert json.loads(text)["b"]["n"] == big.size  # one JSON document for any reader
    with pytest.raises(ValueError, match="not JSON compliant"):
        "".join(iter_json(special))  # lists refuse NaN and infinities, as json.dumps


def test_object_columns_stay_lists():
    col = np.empty(2, dtype=object)
    col[0], col[1] = (1, 2), {"q": [0.5]}
    text = "".join(iter_json({"c": col}, arrays="base64"))
    assert json.loads(text) == {"c": [[1, 2], {"q": [0.5]}]}


def test_the_base64_key_is_reserved_in_base64_mode():
    with pytest.raises(ValueError, match="reserved"):
        "".join(iter_json({"m": {"base64": "x"}}, arrays="base64"))
    assert "".join(iter_json({"base64": "x"})) == '{"base64":"x"}'


@pytest.mark.parametrize(("edit", "message"), [
    (lambda d: d.replace('"n":3', '"n":4'), "holds 24 bytes; expected 32"),
    (lambda d: d.replace('"<f8"', '"<c16"'), "dtype '<c16' is not one of"),
    (lambda d: d.replace('"<f8"', '"object"'), "dtype 'object' is not one of"),
    (lambda d: d.replace('"n":3', '"n":3,"extra":1'), "members"),
    (lambda d: d.replace('"n":3', '"n":3,"shape":[2,2]'), "does not hold n=3"),
    (lambda d: d.replace('AAAA', 'AA=A', 1), "padding"),
    (lambda d: d.replace('"}', '', 1), "ends inside a base64 text"),
])
def test_malformed_array_objects_are_refused(edit, message):
    text = "".join(iter_json({"v": np.array([1.0, 2.0, 3.0])}, arrays="base64"))
    with pytest.raises(ValueError, match=message):
        _read(edit(text), 5)


def test_an_unsplit_document_reads_too():
    text = "".join(iter_json({"v": np.array([1, 2], dtype=np.int32)}, arrays="base64"))
    back = loads(text.encode())
    assert back["v"].dtype == np.int32 and back["v"].tolist() == [1, 2]
    with pytest.raises(ValueError, match="out of place"):
        loads(b'{"v":{"dtype":"<i4","n":0,"base64":"#0"}}', [])


def test_a_long_array_is_written_in_pieces():
    arr = np.linspace(0.0, 1.0, CHUNK * 3 + 1)
    for mode, bound in (("base64", 4 * CHUNK * 8 // 3 + 4), ("list", 25 * CHUNK)):
        pieces = list(iter_json({"a": arr, "b": [1, 2]}, arrays=mode))
        assert len(pieces) > 4 and max(map(len, pieces)) <= bound
        assert np.array_equal(np.asarray(_read("".join(pieces), 1 << 16)["a"]), arr)
