"""Training data for surrogates: a design over task (and solver) parameters, simulated.

A :class:`Dataset` holds, for each design point, the surrogate's inputs (the task's
features plus any varied solver parameters), the trusted solver's per-episode rewards and
their mean and std, and the global reward range r_L, r_H = min and max of ALL trusted
episode rewards in the data (the paper's global reward range). It is built by :func:`build_dataset`:

1. the design (:mod:`famsec_core.designs`): ``points`` points over the varied parameters
   (:class:`~famsec_core.designs.Axis`), from a seeded scrambled Sobol or Halton sequence,
   a Latin hypercube, plain uniform draws, or a grid (``points`` per axis), on a linear or
   log scale per axis;
2. at each point the task and the trusted solver are built from the registry with the
   fixed parameters plus the point's values, and simulated for ``episodes`` episodes
   through :func:`famsec_core.engine.simulate` with the point's own seed (derived from the
   dataset's seed), so a result store reuses every point already simulated;
3. the inputs are computed by :class:`~famsec_core.surrogates.SurrogateInputs`, which is
   stored with the dataset
   and with every surrogate fitted on it, so a new task's inputs are computed the same way.

Datasets are saved as one NPZ file (numeric arrays plus a JSON metadata string; loaded
with ``allow_pickle=False``).
"""

from __future__ import annotations

import io
import json
import os
import zipfile
from collections.abc import Callable, Iterable, Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any, TypeVar, cast

import attrs
import numpy as np

from .atomic_files import atomic_write_bytes
from .components import Component, Solver, Task
from .converters import str_tuple
from .designs import Axis, design_points
from .errors import EvidenceError, FamsecError, ParameterError, StoreError
from .input_errors import InputStoreError, shown
from .input_json import check_format_tag, json_kind
from .integers import check_integer
from .params import suggest
from .resources import check_fits
from .store import ResultStore
from .surrogates.inputs import SurrogateInputs
from .surrogates.metadata import package_versions
from .values import RewardDistribution, RewardRange, to_jsonable

if TYPE_CHECKING:
    from .registry import Registry

__all__ = [
    "DATASET_FORMAT",
    "DATASET_FORMAT_VERSION",
    "Dataset",
    "point_seed",
    "build_dataset",
]

#: The ``format`` recorded in a training-data NPZ file.
DATASET_FORMAT = "famsec-dataset"
#: The version of that format; a file of another version is refused.
DATASET_FORMAT_VERSION = 1

C = TypeVar("C", bound=Component)


def point_seed(seed: int, index: int) -> int:
    """The simulation seed of design point ``index`` of a dataset with seed ``seed``."""
    state = np.random.SeedSequence(seed, spawn_key=(index,)).generate_state(1, np.uint32)
    return int(state[0])


# --------------------------------------------------------------------------- dataset

def _axis_tuple(axes: Iterable[Axis]) -> tuple[Axis, ...]:
    return tuple(axes)


_ARRAYS = ("X", "samples", "mean", "std", "design", "seeds", "outcome_counts")


@attrs.frozen(eq=False)
class Dataset:
    """Trusted-solver reward samples over a design, with inputs and provenance."""

    feature_names: tuple[str, ...] = attrs.field(converter=str_tuple)
    X: np.ndarray
    samples: np.ndarray
    design: np.ndarray
    seeds: np.ndarray
    axes: tuple[Axis, ...] = attrs.field(converter=_axis_tuple)
    inputs: SurrogateInputs
    task: Mapping[str, Any]
    solver: Mapping[str, Any]
    outcome_labels: tuple[str, ...] = attrs.field(converter=str_tuple, default=())
    outcome_counts: np.ndarray | None = None
    provenance: Mapping[str, Any] = attrs.field(factory=dict)

    def __attrs_post_init__(self) -> None:
        n = self.X.shape[0]
        if self.X.shape != (n, len(self.feature_names)) or self.samples.ndim != 2 \
                or self.samples.shape[0] != n or self.design.shape != (n, len(self.axes)):
            raise EvidenceError(f"inconsistent dataset arrays: X {self.X.shape}, samples "
                                f"{self.samples.shape}, design {self.design.shape} for "
                                f"{len(self.feature_names)} features and {len(self.axes)} axes")

    @property
    def n(self) -> int:
        return int(self.X.shape[0])

    @property
    def episodes(self) -> int:
        return int(self.samples.shape[1])

    @property
    def mean(self) -> np.ndarray:
        return self.samples.mean(axis=1)

    @property
    def std(self) -> np.ndarray:
        """Per-task sample std with ``n - 1`` (as RewardDistribution)."""
        if self.episodes < 2:
            return np.zeros(self.n)
        return self.samples.std(axis=1, ddof=1)

    @property
    def reward_range(self) -> RewardRange:
        """r_L, r_H: min and max of all trusted episode rewards in the data."""
        return RewardRange(float(self.samples.min()), float(self.samples.max()),
                           source="min/max of all trusted-solver episode rewards in the "
                                  "surrogate's training data")

    def surrogate_metadata(self, path: str | os.PathLike[str] | None = None) -> dict[str, Any]:
        """What :meth:`Surrogate.fit` should record about this data."""
        prov = {k: self.provenance.get(k) for k in ("seed", "design", "points", "episodes",
                                                    "versions")}
        prov["n"] = self.n
        prov["axes"] = [a.to_json() for a in self.axes]
        if path is not None:
            prov["path"] = str(path)
        return {"reward_range": self.reward_range, "trusted_solver": dict(self.solver),
                "task": dict(self.task), "inputs": self.inputs.to_json(), "dataset": prov}

    def fit(self, surrogate: Any, path: str | os.PathLike[str] | None = None) -> Any:
        """Fit ``surrogate`` on this data (per-task means and stds), with its metadata."""
        return surrogate.fit(self.X, self.mean, self.std, self.feature_names,
                             metadata=self.surrogate_metadata(path))

    def subset(self, rows: Sequence[int] | np.ndarray) -> Dataset:
        """The dataset restricted to ``rows`` (e.g. a train / held-out split)."""
        idx = np.asarray(rows, dtype=int)
        counts = None if self.outcome_counts is None else self.outcome_counts[idx]
        return attrs.evolve(self, X=self.X[idx], samples=self.samples[idx],
                            design=self.design[idx], seeds=self.seeds[idx],
                            outcome_counts=counts)

    # -- file ------------------------------------------------------------------------------
    def metadata_json(self) -> dict[str, Any]:
        return {"format": DATASET_FORMAT, "format_version": DATASET_FORMAT_VERSION,
                "feature_names": list(self.feature_names),
                "axes": [a.to_json() for a in self.axes], "inputs": self.inputs.to_json(),
                "task": to_jsonable(self.task), "solver": to_jsonable(self.solver),
                "outcome_labels": list(self.outcome_labels),
                "reward_range": self.reward_range.to_json(),
                "provenance": to_jsonable(self.provenance)}

    def save(self, path: str | os.PathLike[str]) -> Path:
        """Write one NPZ file: the arrays and a ``metadata`` JSON string. No pickle."""
        arrays: dict[str, Any] = {"X": self.X, "samples": self.samples, "mean": self.mean,
                                  "std": self.std, "design": self.design,
                                  "seeds": self.seeds.astype(np.uint64)}
        if self.outcome_counts is not None:
            arrays["outcome_counts"] = self.outcome_counts
        meta = json.dumps(self.metadata_json(), allow_nan=False, sort_keys=True)
        buf = io.BytesIO()
        np.savez_compressed(buf, metadata=np.array(meta), **arrays)
        return atomic_write_bytes(path, buf.getvalue())

    @classmethod
    def load(cls, path: str | os.PathLike[str]) -> Dataset:
        """Read a file written by :meth:`save`; refuse other files and format versions.

        Whatever is wrong with the file (not an NPZ archive, an ``.npy`` array, truncated,
        arrays missing or of the wrong shape or type, metadata missing or malformed), the
        refusal is one :class:`~famsec_core.input_errors.InputStoreError` naming the file
        and, where there is one, the array or metadata key (a missing file or a folder: a
        StoreError)."""
        p = Path(path)
        if p.is_dir():
            raise StoreError(f"dataset file {str(p)!r} is a folder; expected a dataset file "
                             "(famsec surrogate dataset --out)")
        if not p.is_file():
            raise StoreError(f"dataset file {str(p)!r} does not exist")
        try:
            return cls._load(p)
        except FamsecError:
            raise
        except (OSError, EOFError, ValueError, KeyError, TypeError, AttributeError,
                IndexError, zipfile.BadZipFile) as exc:
            raise InputStoreError(p, f"not an NPZ archive, or damaged ({type(exc).__name__}: "
                                  f"{exc})", expected=_DATASET) from None

    @classmethod
    def _load(cls, p: Path) -> Dataset:
        with p.open("rb") as f:
            head = f.read(len(_NPY_MAGIC))
        if head.startswith(_NPY_MAGIC):
            raise InputStoreError(p, "a single numpy array (.npy)", expected=_DATASET)
        if not head.startswith(_ZIP_MAGIC):
            raise InputStoreError(p, "not an NPZ archive (it does not start as a ZIP file "
                                  "does)" if head else "empty", expected=_DATASET)
        loaded = np.load(p, allow_pickle=False)
        if not isinstance(loaded, np.lib.npyio.NpzFile):
            raise InputStoreError(p, "a single numpy array (.npy)", expected=_DATASET)
        with loaded as z:
            data = {k: z[k] for k in z.files}
        if "metadata" not in data:
            raise InputStoreError(p, "missing", field="metadata", expected=_DATASET)
        try:
            meta = json.loads(str(data["metadata"]))
        except json.JSONDecodeError as exc:
            raise InputStoreError(p, f"not JSON ({exc.msg})", field="metadata",
                                  expected=_DATASET) from None
        if not isinstance(meta, dict):
            raise InputStoreError(p, f"got {json_kind(meta)}", field="metadata",
                                  expected=f"a JSON object with \"format\": "
                                  f"\"{DATASET_FORMAT}\" ({_DATASET})")
        check_format_tag(meta, p, tag=DATASET_FORMAT, version=DATASET_FORMAT_VERSION,
                         what=_DATASET, remedy="rebuild the dataset", at="metadata.")
        return _DatasetFile(p, meta, data).read()

    def summary(self) -> str:
        rr = self.reward_range
        axes = ", ".join(f"{a.label} in [{a.low:g}, {a.high:g}]" for a in self.axes)
        return (f"{self.n} tasks x {self.episodes} episodes of {self.solver.get('name')} on "
                f"{self.task.get('name')} ({axes}); means [{self.mean.min():.4g}, "
                f"{self.mean.max():.4g}], stds [{self.std.min():.4g}, {self.std.max():.4g}], "
                f"reward range r_L = {rr.low:g}, r_H = {rr.high:g}")


#: How an NPZ archive (a ZIP file: a local file header or an empty archive's end record)
#: and a ``.npy`` array start; any other file is refused before numpy reads it, whose
#: errors for text would advise loading it as a pickle.
_ZIP_MAGIC = (b"PK\x03\x04", b"PK\x05\x06")
_NPY_MAGIC = b"\x93NUMPY"

#: What a dataset file is, for error messages.
_DATASET = "a famsec dataset: an NPZ archive from famsec surrogate dataset --out"


class _DatasetFile:
    """Checks a dataset file's metadata and arrays against their schema, whole, before a
    :class:`Dataset` is built: each error names the file and the field."""

    def __init__(self, path: Path, meta: dict[str, Any], data: Mapping[str, np.ndarray]
                 ) -> None:
        self.path, self.meta, self.data = path, meta, data

    def fail(self, field: str, problem: str, expected: str) -> InputStoreError:
        return InputStoreError(self.path, problem, field=field,
                               expected=f"{expected} (rebuild the dataset with famsec "
                                        "surrogate dataset)")

    def key(self, name: str, kind: type, what: str) -> Any:
        value = self.meta.get(name)
        if not isinstance(value, kind) or isinstance(value, bool):
            raise self.fail(f"metadata.{name}", "missing" if value is None else
                            f"got {json.dumps(value)[:40]}", what)
        return value

    def component(self, name: str) -> dict[str, Any]:
        value = self.key(name, dict, "a component configuration {\"name\": ..., "
                                     "\"params\": {...}}")
        if not isinstance(value.get("name"), str) or not isinstance(value.get("params", {}),
                                                                     dict):
            raise self.fail(f"metadata.{name}", f"got {json.dumps(value)[:60]}",
                            "a component configuration with a 'name' string and a "
                            "'params' object")
        return value

    def array(self, name: str, shape: tuple[int | None, ...], *, integer: bool = False
              ) -> np.ndarray:
        if name not in self.data:
            raise self.fail(name, "missing", f"an array of shape {_shape(shape)}")
        a = self.data[name]
        want = "integer" if integer else "number"
        if not (np.issubdtype(a.dtype, np.integer) if integer else
                np.issubdtype(a.dtype, np.number) and not np.issubdtype(a.dtype,
                                                                        np.complexfloating)):
            raise self.fail(name, f"an array of {a.dtype}", f"an array of {want}s")
        if a.ndim != len(shape) or any(w is not None and w != g
                                       for w, g in zip(shape, a.shape, strict=False)):
            raise self.fail(name, f"shape {tuple(a.shape)}", f"shape {_shape(shape)}")
        if not integer and not np.isfinite(a).all():
            bad = tuple(int(i) for i in np.argwhere(~np.isfinite(a))[0])
            raise self.fail(f"{name}{list(bad)}", f"{shown(a[bad])} is not finite",
                            "finite numbers")
        return a

    def read(self) -> Dataset:
        names = self.key("feature_names", list, "a list of feature names")
        if not all(isinstance(n, str) and n for n in names) or len(set(names)) != len(names):
            raise self.fail("metadata.feature_names", f"got {json.dumps(names)[:60]}",
                            "unique non-empty strings")
        axes_json = self.key("axes", list, "a list of axes")
        axes = []
        for i, ax in enumerate(axes_json):
            try:
                axes.append(Axis.from_json(ax))
            except (KeyError, TypeError, ValueError) as exc:
                detail = f"lacks {exc}" if isinstance(exc, KeyError) else str(exc)
                raise self.fail(f"metadata.axes[{i}]", detail, "an axis {\"target\", "
                                "\"name\", \"low\", \"high\", \"log\"}") from None
        try:
            inputs = SurrogateInputs.from_json(self.key("inputs", dict, "the inputs' "
                                                                        "description"))
        except (KeyError, TypeError, ValueError) as exc:
            if isinstance(exc, InputStoreError):
                raise
            raise self.fail("metadata.inputs", str(exc), "the inputs' description") from None
        task, solver = self.component("task"), self.component("solver")
        labels = self.meta.get("outcome_labels", [])
        if not isinstance(labels, list) or not all(isinstance(v, str) for v in labels):
            raise self.fail("metadata.outcome_labels", f"got {json.dumps(labels)[:60]}",
                            "a list of outcome labels")
        provenance = self.meta.get("provenance", {})
        if not isinstance(provenance, dict):
            raise self.fail("metadata.provenance", f"got {json.dumps(provenance)[:40]}",
                            "an object")
        X = self.array("X", (None, len(names)))
        n = X.shape[0]
        if n < 1:
            raise self.fail("X", "no design points", "at least one row")
        samples = self.array("samples", (n, None))
        if samples.shape[1] < 1:
            raise self.fail("samples", "no episodes", "at least one column")
        design = self.array("design", (n, len(axes)))
        seeds = self.array("seeds", (n,), integer=True)
        counts = None
        if "outcome_counts" in self.data:
            counts = self.array("outcome_counts", (n, len(labels)), integer=True)
            wrong = np.flatnonzero((counts < 0).any(axis=1)
                                   | (counts.sum(axis=1) != samples.shape[1]))
            if wrong.size:
                raise self.fail(f"outcome_counts[{int(wrong[0])}]",
                                f"{counts[wrong[0]].tolist()}", f"counts >= 0 summing to "
                                f"the {samples.shape[1]} episodes of each point")
        for name, derived in (("mean", samples.mean(axis=1)),
                              ("std", samples.std(axis=1, ddof=1) if samples.shape[1] > 1
                               else np.zeros(n))):
            if name in self.data:
                stored = self.array(name, (n,))
                if not np.allclose(stored, derived, rtol=1e-9, atol=1e-9):
                    i = int(np.flatnonzero(~np.isclose(stored, derived, rtol=1e-9,
                                                       atol=1e-9))[0])
                    raise self.fail(f"{name}[{i}]", f"{shown(stored[i])}, but the samples "
                                    f"give {shown(derived[i])}", f"the {name} of each point's "
                                    "samples (a file whose samples were edited is refused)")
        return Dataset(feature_names=names, X=X.astype(float), samples=samples.astype(float),
                       design=design.astype(float), seeds=seeds.astype(np.uint64), axes=axes,
                       inputs=inputs, task=task, solver=solver, outcome_labels=labels,
                       outcome_counts=counts, provenance=provenance)


def _shape(shape: tuple[int | None, ...]) -> str:
    return "(" + ", ".join("any" if w is None else str(w) for w in shape) + \
        ("," if len(shape) == 1 else "") + ")"


# --------------------------------------------------------------------------- building


def _component_class(registry: Registry, kind: str, component: str | type[C]) -> type[C]:
    if isinstance(component, type):
        return component
    return cast("type[C]", registry.get(kind, component))


def _check_axes(axes: Sequence[Axis], task_cls: type[Task], solver_cls: type[Solver],
                fixed: Mapping[str, Mapping[str, Any]]) -> list[bool]:
    integer = []
    seen = set()
    for ax in axes:
        cls = task_cls if ax.target == "task" else solver_cls
        if ax.label in seen:
            raise ParameterError(f"axis {ax.label} is given twice")
        seen.add(ax.label)
        if ax.name not in cls.params:
            raise ParameterError(f"{cls.label()} has no parameter {ax.name!r} to vary "
                                 f"(parameters: {', '.join(cls.params.names)})"
                                 f"{suggest(ax.name, cls.params.names)}")
        if ax.name in fixed[ax.target]:
            raise ParameterError(f"{ax.label} is both varied and fixed; give it once")
        param = cls.params[ax.name]
        if param.type not in (int, float):
            raise ParameterError(f"{cls.label()} parameter {ax.name!r} is a {param.type.__name__}"
                                 "; only int and float parameters can be varied")
        for end in (ax.low, ax.high):
            param.validate(round(end) if param.type is int else end, cls.label())
        integer.append(param.type is int)
    return integer


def _varied_config(config: Mapping[str, Any], axes: Sequence[Axis], target: str
                   ) -> dict[str, Any]:
    out = json.loads(json.dumps(to_jsonable(config)))
    for ax in axes:
        if ax.target == target:
            out["params"][ax.name] = {"varied": [ax.low, ax.high], "log": ax.log}
    return out


def build_dataset(task: str | type[Task], solver: str | type[Solver],
                  axes: Sequence[Axis | str], *, points: int, episodes: int, seed: int = 0,
                  method: str = "sobol", task_params: Mapping[str, Any] | None = None,
                  solver_params: Mapping[str, Any] | None = None,
                  store: ResultStore | str | os.PathLike[str] | None = None,
                  workers: int | None = None, scheduler: Any = None,
                  progress: Callable[[int, int], Any] | bool | None = None,
                  registry: Registry | None = None) -> Dataset:
    """Simulate the trusted ``solver`` at every point of a design over ``axes``.

    ``task_params`` and ``solver_params`` are the fixed parameters; each axis varies one
    more. Point ``i`` is simulated with seed :func:`point_seed` ``(seed, i)``. Every
    parameter is checked, and the first point's components are built, before any
    simulation starts. ``workers`` (local processes per simulation) or ``scheduler`` (a
    dask ``distributed.Client``, an address or ``local:N``: every point is then built
    first and the design runs at once on the cluster) say where; the numbers are the
    same. ``progress`` counts finished points.
    """
    from .engine import SimulationRequest, simulate, simulate_many
    from .plugins import get_registry
    from .progress import Progress
    from .scheduler import check_scheduler

    reg = registry or get_registry()
    seed = check_integer(seed, "seed")
    check_integer(episodes, "episodes", 2, reason="a std needs two episodes")
    check_integer(points, "points", None)
    varied = tuple(a if isinstance(a, Axis) else Axis.parse(a) for a in axes)
    if not varied:
        raise ParameterError("a dataset needs at least one varied parameter (axis)")
    rows = int(points) ** len(varied) if method == "grid" else int(points)
    check_fits(rows * (8.0 * episodes + 8.0 * (2 * len(varied) + 4)),
               f"a dataset of {rows} design points x {episodes} episodes")
    task_cls: type[Task] = _component_class(reg, "task", task)
    solver_cls: type[Solver] = _component_class(reg, "solver", solver)
    fixed = {"task": dict(task_params or {}), "solver": dict(solver_params or {})}
    integer = _check_axes(varied, task_cls, solver_cls, fixed)
    design = design_points(varied, method, int(points), seed, integer)

    def components(row: np.ndarray) -> tuple[Task, Solver]:
        values: dict[str, dict[str, Any]] = {"task": dict(fixed["task"]),
                                             "solver": dict(fixed["solver"])}
        for ax, v, is_int in zip(varied, row, integer, strict=True):
            values[ax.target][ax.name] = int(v) if is_int else float(v)
        return task_cls(**values["task"]), solver_cls(**values["solver"])

    first_task, first_solver = components(design[0])
    inputs = SurrogateInputs.for_design(first_task, varied)
    labels = tuple(getattr(first_task, "outcomes", ()) or ())
    n = design.shape[0]
    X = np.empty((n, len(inputs.names)))
    samples = np.empty((n, int(episodes)))
    seeds = np.array([point_seed(seed, i) for i in range(n)], dtype=np.uint64)
    counts: list[dict[str, int]] = []
    keys: list[str | None] = []
    cluster = check_scheduler(scheduler)
    if cluster is not None and workers is not None:
        raise ParameterError("scheduler goes without workers: the cluster's workers run the "
                             "simulations")

    def features(i: int, t: Task, s: Solver) -> None:
        solver_values = {ax.name: s.options[ax.name] for ax in varied
                         if ax.target == "solver"}
        X[i] = inputs.features(t, solver_values).values

    dists: list[RewardDistribution] = []
    with Progress(n, progress, desc=f"dataset: {solver_cls.name} on {task_cls.name}",
                  unit="task") as bar:
        if cluster is None:
            for i, row in enumerate(design):
                t, s = (first_task, first_solver) if i == 0 else components(row)
                features(i, t, s)
                dists.append(simulate(t, s, episodes=int(episodes), seed=int(seeds[i]),
                                      workers=workers, store=store, progress=False))
                bar.update(1)
        else:
            requests = []
            for i, row in enumerate(design):
                t, s = (first_task, first_solver) if i == 0 else components(row)
                features(i, t, s)
                requests.append(SimulationRequest(t, s, int(episodes), int(seeds[i])))
            dists = simulate_many(requests, scheduler=cluster, store=store, progress=False,
                                  on_result=lambda _i, _d: bar.update(1))
    for i, dist in enumerate(dists):
        samples[i] = dist.samples
        counts.append(dist.outcome_counts())
        keys.append((dist.provenance.get("store") or {}).get("key"))
    labels = labels + tuple(sorted({k for c in counts for k in c} - set(labels)))
    outcome_counts = np.array([[c.get(k, 0) for k in labels] for c in counts], dtype=np.int64)
    provenance = {"seed": seed, "design": method, "points": int(points), "episodes":
                  int(episodes), "fixed_task_params": to_jsonable(fixed["task"]),
                  "fixed_solver_params": to_jsonable(fixed["solver"]),
                  "versions": package_versions(), "store_keys": keys,
                  "point_seeds": "SeedSequence(seed, spawn_key=(i,)).generate_state(1)[0]"}
    return Dataset(
        feature_names=inputs.names, X=X, samples=samples, design=design, seeds=seeds,
        axes=varied, inputs=inputs,
        task=_varied_config(first_task.config(), varied, "task"),
        solver=_varied_config(first_solver.config(), varied, "solver"), outcome_labels=labels,
        outcome_counts=outcome_counts, provenance=provenance)
