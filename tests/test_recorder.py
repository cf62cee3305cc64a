"""The recorder kind: the Recorder interface, its registration hook and check_recorder."""

from __future__ import annotations

import json
import os
import pickle
from pathlib import Path
from typing import Any

import pytest

import famsec_core as fc
from famsec_core import ParameterError, Recorder, hookimpl, load_registry
from famsec_core.recorder import check_file_path
from famsec_core.testing import ConformanceError, check_recorder


class JsonLinesRecorder(Recorder):
    """A reference recorder: one JSON line per call into ``<path>.part``, renamed on close."""

    name = "json-lines"
    summary = "every logged call as a JSON line (test only)"
    suffix = ".jsonl"

    def __init__(self, path: Any = None, **values: Any) -> None:
        super().__init__(path, **values)
        self.target = self.check_path(self.options["path"])
        self.part = self.target.with_name(self.target.name + ".part")
        self.lines: list[str] = []
        self.used: dict[str, str] = {}
        self.closed = False

    def _log(self, kind: str, entity: str, **data: Any) -> None:
        if self.closed:
            raise RuntimeError("closed")
        if not isinstance(entity, str) or not entity:
            raise ParameterError(f"entity {entity!r} must be a non-empty string")
        if self.used.get(entity, kind) != kind or (kind != "text" and entity in self.used):
            raise ParameterError(f"entity {entity!r} already holds a {self.used[entity]}")
        self.used[entity] = kind
        self.lines.append(json.dumps({"kind": kind, "entity": entity, **data}, default=repr))
        self.part.write_text("\n".join(self.lines))

    @classmethod
    def entities(cls, path):
        lines = Path(path).read_text().splitlines()
        return tuple(sorted({json.loads(line)["entity"] for line in lines}))

    def log_graph(self, entity, nodes, edges, positions, labels=None, *, colors=None):
        self._log("graph", entity, nodes=list(nodes), edges=[list(e) for e in edges])

    def log_episode(self, entity, episode, positions, state_to_agents, *, graph=None):
        agents = [dict(state_to_agents(s)) for s in episode.states]
        self._log("episode", entity, agents=agents, rewards=list(episode.rewards))

    def log_histogram(self, entity, samples, bins=20):
        dist = samples if isinstance(samples, fc.RewardDistribution) else \
            fc.RewardDistribution.from_samples(samples)
        if dist.samples is None:
            raise fc.EvidenceError("a histogram needs samples")
        self._log("histogram", entity, samples=dist.samples.tolist())

    def log_sweep(self, entity, xs, ys, label, *, timeline="depth"):
        xs, ys = list(xs), list(ys)
        if len(xs) != len(ys):
            raise ParameterError(f"{len(xs)} x values for {len(ys)} y values")
        self._log("sweep", entity, xs=xs, ys=ys, label=label)

    def log_text(self, entity, text, *, level="INFO"):
        self._log("text", entity, text=text)

    def log_document(self, entity, markdown):
        self._log("document", entity, markdown=markdown)

    def close(self):
        if self.closed:
            return
        self.closed = True
        self.part.write_text("\n".join(self.lines))
        os.replace(self.part, self.target)

    def abort(self):
        self.closed = True
        self.part.unlink(missing_ok=True)


def test_the_reference_recorder_conforms() -> None:
    check_recorder(JsonLinesRecorder)


class WritesEarly(JsonLinesRecorder):
    name = "writes-early"

    def _log(self, kind: str, entity: str, **data: Any) -> None:
        super()._log(kind, entity, **data)
        self.target.write_text("\n".join(self.lines))


class ReusesPaths(JsonLinesRecorder):
    name = "reuses-paths"

    def _log(self, kind: str, entity: str, **data: Any) -> None:
        self.used.pop(entity, None)
        super()._log(kind, entity, **data)


class ForgetsDocuments(JsonLinesRecorder):
    name = "forgets-documents"

    def log_document(self, entity, markdown):
        if self.closed:
            raise RuntimeError("closed")


class LeavesPartOnAbort(JsonLinesRecorder):
    name = "leaves-part"

    def abort(self):
        self.closed = True


@pytest.mark.parametrize(("cls", "expected"), [
    (WritesEarly, "exists before close()"),
    (ReusesPaths, "a second graph on a used entity path must raise a FamsecError"),
    (LeavesPartOnAbort, "an aborted recording left files behind: ['aborted.jsonl.part']"),
    (ForgetsDocuments, "entities() of the recording lacks 'config'"),
])
def test_recorder_defects_are_caught(cls: type[Recorder], expected: str) -> None:
    with pytest.raises(ConformanceError) as err:
        check_recorder(cls)
    assert any(expected in problem for problem in err.value.problems), err.value.problems


def test_not_a_recorder_is_refused() -> None:
    with pytest.raises(ConformanceError, match="is not a Recorder subclass"):
        check_recorder(fc.Factor)  # type: ignore[arg-type]


def test_path_is_required_and_may_be_positional(tmp_path: Path) -> None:
    with pytest.raises(ParameterError, match="'path' is required"):
        JsonLinesRecorder()
    rec = JsonLinesRecorder(tmp_path / "a.jsonl")
    assert rec.options["path"] == str(tmp_path / "a.jsonl")
    assert rec.config()["params"] == {"path": str(tmp_path / "a.jsonl")}
    with pytest.raises(ParameterError, match="'path'"):
        JsonLinesRecorder(path=3)
    with pytest.raises(TypeError, match="cannot be pickled"):
        pickle.dumps(rec)


def test_a_with_block_closes_or_aborts(tmp_path: Path) -> None:
    with JsonLinesRecorder(tmp_path / "ok.jsonl") as rec:
        rec.log_text("notes", "hello")
    assert json.loads((tmp_path / "ok.jsonl").read_text())["text"] == "hello"
    with pytest.raises(ZeroDivisionError), JsonLinesRecorder(tmp_path / "no.jsonl") as rec:
        rec.log_text("notes", "hello")
        1 / 0  # noqa: B018
    assert sorted(p.name for p in tmp_path.iterdir()) == ["ok.jsonl"]


def test_check_file_path(tmp_path: Path) -> None:
    assert check_file_path(tmp_path / "t.jsonl", ".jsonl", "test") == tmp_path / "t.jsonl"
    assert check_file_path(str(tmp_path / "t.any"), "", "test") == tmp_path / "t.any"
    with pytest.raises(ParameterError, match="must end in .jsonl"):
        check_file_path(tmp_path / "t.txt", ".jsonl", "test")
    with pytest.raises(ParameterError, match="is a folder"):
        check_file_path(tmp_path, "", "test")
    with pytest.raises(ParameterError, match="does not exist"):
        check_file_path(tmp_path / "missing" / "t.jsonl", ".jsonl", "test")


def test_recorders_register_through_their_hook(tmp_path: Path) -> None:
    class Plugin:
        @staticmethod
        @hookimpl
        def famsec_register_recorders(registry: Any) -> None:
            registry.add(JsonLinesRecorder)

    reg = load_registry(entry_points=False, plugins=[("jsonl", Plugin)], warn=False)
    assert reg.failures == []
    entry = reg.entry("recorder", "json-lines")
    assert (entry.kind, entry.plugin) == ("recorder", "jsonl")
    with reg.create("recorder", "json-lines", path=tmp_path / "r.jsonl") as rec:
        rec.log_document("config", "# run")
    assert (tmp_path / "r.jsonl").is_file()


def test_a_recorder_added_in_another_hook_is_refused() -> None:
    class Plugin:
        @staticmethod
        @hookimpl
        def famsec_register_factors(registry: Any) -> None:
            registry.add(JsonLinesRecorder)

    reg = load_registry(entry_points=False, plugins=[("wrong", Plugin)], warn=False)
    (failure,) = reg.failures
    assert "has kind 'recorder' but was added in the factor hook" in failure.error
