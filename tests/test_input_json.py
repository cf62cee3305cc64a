"""famsec_core.input_json: the format tag and version check shared by the files famsec
writes (datasets, surrogate model files)."""

from __future__ import annotations

import pytest

from famsec_core.input_errors import InputStoreError
from famsec_core.input_json import check_format_tag

TAG = dict(tag="famsec-thing", version=2, what="a thing (famsec thing --out)",
           remedy="rewrite the thing")


def test_a_matching_tag_and_version_pass() -> None:
    check_format_tag({"format": "famsec-thing", "format_version": 2}, "t.json", **TAG)


@pytest.mark.parametrize("doc, field, problem", [
    ({}, "format", "missing"),
    ({"format": "other", "format_version": 2}, "format", "\"other\" is not this format's tag"),
    ({"format": "famsec-thing"}, "format_version", "missing"),
    ({"format": "famsec-thing", "format_version": 3}, "format_version",
     "version 3 (written by another famsec)"),
    ({"format": "famsec-thing", "format_version": True}, "format_version",
     "version true (written by another famsec)"),
])
def test_a_wrong_tag_or_version_names_the_key(doc: dict, field: str, problem: str) -> None:
    with pytest.raises(InputStoreError) as info:
        check_format_tag(doc, "t.json", at="meta.", **TAG)
    err = info.value
    assert err.field == f"meta.{field}" and err.problem == problem
    if field == "format":
        assert err.expected == '"famsec-thing" (a thing (famsec thing --out))'
    else:
        assert err.expected == "2, the version this famsec reads (rewrite the thing)"
