"""famsec_core.keys: canonical JSON and the sha256 keys made from it."""

from __future__ import annotations

import json

import numpy as np

from famsec_core.keys import canonical_json, make_key


def test_keys_are_canonical():
    a = {"x": 1, "y": [1.5, {"b": 2, "a": 1}]}
    b = {"y": [1.5, {"a": 1, "b": 2}], "x": 1}
    assert canonical_json(a) == canonical_json(b)
    assert make_key(a) == make_key(b) and len(make_key(a)) == 64
    assert make_key(a) != make_key({**a, "x": 2})
    assert make_key({"v": 1}) != make_key({"v": 1.0000001})



def test_canonical_json_ascii_flag():
    obj = {"b": (1, np.float64(0.5)), "a": "p\u2265 0.5", "c": np.arange(2)}
    text = canonical_json(obj)
    assert text == '{"a":"p\u2265 0.5","b":[1,0.5],"c":[0,1]}'
    assert canonical_json(obj, ascii=True) == '{"a":"p\\u2265 0.5","b":[1,0.5],"c":[0,1]}'
    # ascii=True is exactly the text the surrogate model files have always hashed
    plain = json.loads(text)
    assert canonical_json(plain, ascii=True) == json.dumps(
        plain, sort_keys=True, separators=(",", ":"), ensure_ascii=True, allow_nan=False)
