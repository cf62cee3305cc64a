"""Bar charts as one column batch: many float vectors in one ``send_columns`` call.

``rr.BarChart(...)`` converts each vector to a rerun tensor in Python, about 1 ms each, and
an episode has two per step. Here the tensors for all steps are built as one Arrow array
in rerun's ``TensorData`` layout (taken from rerun itself, not written down here), which
is some 20 times faster. If that layout ever cannot be built, :func:`bar_chart_column`
returns None and the caller logs row by row.
"""

from __future__ import annotations

from collections.abc import Sequence
from functools import cache
from typing import Any

import numpy as np
import pyarrow as pa
import rerun as rr

__all__ = ["bar_chart_column"]


class _ArrowBatch:
    """A ready Arrow array posing as a rerun component batch."""

    def __init__(self, array: pa.Array) -> None:
        self._array = array

    def as_arrow_array(self) -> pa.Array:
        return self._array


@cache
def _tensor_type() -> pa.StructType:
    arr = rr.BarChart(np.zeros(1)).as_component_batches()
    for batch in arr:
        if batch.component_descriptor() == rr.BarChart.descriptor_values():
            return batch.as_arrow_array().type
    raise LookupError("BarChart has no values component")


def _tensors(rows: Sequence[np.ndarray]) -> pa.Array:
    typ = _tensor_type()
    n = len(rows)
    lengths = np.array([r.size for r in rows], dtype=np.int64)
    offsets = pa.array(np.concatenate(([0], np.cumsum(lengths))).astype(np.int32))
    shape_t = typ.field("shape").type
    shape = pa.ListArray.from_arrays(pa.array(np.arange(n + 1, dtype=np.int32)),
                                     pa.array(lengths.astype(np.uint64))).cast(shape_t)
    buf_t = typ.field("buffer").type
    f64 = next(i for i in range(buf_t.num_fields) if buf_t.field(i).name == "F64")
    flat = pa.array(np.concatenate(rows).astype(np.float64) if n else np.zeros(0))
    children = [pa.ListArray.from_arrays(offsets, flat).cast(buf_t.field(i).type) if i == f64
                else pa.array([], type=buf_t.field(i).type) for i in range(buf_t.num_fields)]
    codes = np.full(n, buf_t.type_codes[f64], dtype=np.int8)
    buffer = pa.Array.from_buffers(
        buf_t, n, [None, pa.py_buffer(codes), pa.py_buffer(np.arange(n, dtype=np.int32))],
        children=children)
    names = pa.nulls(n, type=typ.field("names").type)
    out = pa.StructArray.from_arrays([shape, names, buffer],
                                     fields=[typ.field(i) for i in range(typ.num_fields)])
    out.validate(full=True)
    return out


def bar_chart_column(rows: Sequence[np.ndarray]) -> Any | None:
    """A ``BarChart:values`` column with one bar chart per row, or None if it cannot be built."""
    try:
        array = _tensors(rows)
    except (pa.ArrowException, LookupError, KeyError, TypeError, ValueError):
        return None
    return rr.ComponentColumn(rr.BarChart.descriptor_values(), _ArrowBatch(array),
                              lengths=np.ones(len(rows), dtype=np.int32))
