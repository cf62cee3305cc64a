"""Read a recording back with rerun's own reader: which entities hold which components."""

from __future__ import annotations

import os
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import attrs

from famsec_core.errors import ParameterError
from famsec_core.values import FrozenMapping

__all__ = ["RecordingContents", "read_recording", "component_rows"]


@attrs.frozen
class RecordingContents:
    """What a ``.rrd`` file holds: entity path -> component names, timelines, blueprint."""

    application_id: str
    entities: Mapping[str, tuple[str, ...]] = attrs.field(converter=FrozenMapping)
    timelines: tuple[str, ...]
    has_blueprint: bool

    def components(self, entity: str) -> tuple[str, ...]:
        """Component names (e.g. ``"GraphNodes:positions"``) at ``entity`` (``"/a/b"``)."""
        return self.entities.get(entity, ())


def _reader(path: str | os.PathLike[str]) -> Any:
    from rerun.chunk import RrdReader

    p = Path(path)
    if not p.is_file():
        raise ParameterError(f"rerun recording {str(path)!r} does not exist or is not a file")
    return RrdReader(p)


def read_recording(path: str | os.PathLike[str]) -> RecordingContents:
    """Open ``path`` with ``rerun.chunk.RrdReader`` and list its entities and timelines."""
    reader = _reader(path)
    recordings = reader.recordings()
    if not recordings:
        raise ParameterError(f"{str(path)!r} holds no rerun recording")
    schema = reader.store(store=recordings[0]).schema()
    entities: dict[str, list[str]] = {}
    for col in schema.component_columns():
        if col.is_property:
            continue
        entities.setdefault(col.entity_path, []).append(col.component)
    return RecordingContents(
        application_id=recordings[0].application_id,
        entities={e: tuple(sorted(set(c))) for e, c in sorted(entities.items())},
        timelines=tuple(sorted(i.name for i in schema.index_columns())),
        has_blueprint=bool(reader.blueprints()))


def component_rows(path: str | os.PathLike[str], entity: str, component: str,
                   timeline: str | None = None) -> list[tuple[int | None, Any]]:
    """Every logged value of one component: ``(time on timeline or None, value)`` in order.

    ``value`` is the Arrow value as Python lists/dicts (a batch per row). With no timeline,
    static rows come back with time None.
    """
    rows: list[tuple[int | None, Any]] = []
    for chunk in _reader(path).stream():
        if chunk.entity_path != entity:
            continue
        batch = chunk.to_record_batch()
        if component not in batch.schema.names:
            continue
        values = batch.column(component).to_pylist()
        if timeline is not None and timeline in batch.schema.names:
            times = batch.column(timeline).cast("int64").to_pylist()
        elif timeline is None or chunk.is_static:
            times = [None] * len(values)
        else:
            continue
        rows.extend(zip(times, values, strict=True))
    rows.sort(key=lambda r: (r[0] is not None, r[0] if r[0] is not None else 0))
    return rows
