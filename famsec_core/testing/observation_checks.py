"""A partially observed task's observations against the task and its exported model.

For a task with ``fully_observed`` False (:func:`observation_problems`, part of
:func:`~famsec_core.testing.check_task`): its observations are hashable, ``observe``
draws only from the rng it is given, and a pickled task observes alike. When its export
carries an observation model (a
:class:`~famsec_core.observation_model.SensorObservationModel` over a factored layout),
the observations are pairs ``(c, bits)``: ``c`` the controlled part, observed exactly (the
same controlled index always gives the same ``c``, different ones different ``c``, at
the start and after a step alike), ``bits`` one 0/1 per sensor in ascending sensor order
after a step (None or such bits at the start); ``observe`` follows the sensor sampling
convention (one ``rng.random()`` per sensor in ascending order, a detection iff the draw
is below that sensor's probability: :meth:`SensorObservationModel.sample`); and each
sensor's detection frequency over many draws lies within :data:`FREQUENCY_SE` standard
errors (plus ``1 / draws``) of the model's probability. When the export carries a dense
:class:`~famsec_core.tabular_observations.TabularObservationModel` (a task whose whole state
is hidden, like Tiger), ``observe`` returns the model's label of the observation drawn by
its sampling convention (one ``rng.random()``, inverse CDF over ``o`` ascending:
:meth:`TabularObservationModel.sample`), and each observation's frequency lies within the
same bound of ``O[a, s', o]``.
"""

from __future__ import annotations

import pickle
from collections.abc import Hashable
from typing import Any

import numpy as np

from ..components import Task
from ..errors import EvidenceError
from ..observation_model import SensorObservationModel
from ..tabular import TabularMDP
from ..tabular_observations import TabularObservationModel
from .problems import Problems, is_bool, is_int

__all__ = ["observation_problems", "FREQUENCY_SE", "FREQUENCY_DRAWS"]

#: Allowed distance of a sensor's detection frequency from the model's probability, in
#: standard errors sqrt(q (1 - q) / draws) (plus 1 / draws for q near 0 or 1). At 5
#: standard errors a correct task fails a given (state, sensor) check with probability
#: below 1e-6.
FREQUENCY_SE = 5.0
#: Observation draws per checked next state for the frequency check.
FREQUENCY_DRAWS = 2000
#: Distinct (action, next state) pairs whose observation frequencies a dense model's check
#: compares (an action-dependent model, like Tiger's, differs by action).
DENSE_PAIRS = 8

Transition = tuple[Any, int, Any, float, bool]


def observation_problems(task: Task, traces: list[list[Transition]], p: Problems, *,
                         seed: int, rows: int, draws: int,
                         frequency_draws: int = FREQUENCY_DRAWS) -> None:
    """Add to ``p`` what is wrong with a partially observed task's observations.

    ``traces`` are random rollouts (:func:`~famsec_core.testing.task_checks.random_rollouts`);
    the first ``rows`` steps that did not end the episode are observed ``draws`` times
    each for determinism and the sampling convention, and ``frequency_draws`` times for
    the frequency check (the module docstring lists the checks).
    """
    if not p.expect(is_bool(task.fully_observed), f"fully_observed must be a bool; got "
                    f"{task.fully_observed!r}") or task.fully_observed:
        return
    steps = [(s, a, s2) for trace in traces for (s, a, s2, _r, term) in trace if not term]
    steps = steps[:rows]
    starts = [task.initial_state()] + [trace[0][0] for trace in traces if trace]
    clone = pickle.loads(pickle.dumps(task))
    for s in starts[:1]:
        o = task.initial_observation(s)
        if not _hashable(o, f"initial_observation({s!r})", p):
            return
        p.expect(task.initial_observation(s) == o and clone.initial_observation(s) == o,
                 f"initial_observation({s!r}) differs between calls or after pickling")
    for s, a, s2 in steps:
        where = f"observe({s!r}, {a}, {s2!r}) with rng seeds [{seed}, 5, 0..{draws - 1}]"

        def observed(t: Task, s: Any = s, a: int = a, s2: Any = s2) -> list[Any]:
            return [t.observe(s, a, s2, np.random.default_rng([seed, 5, d]))
                    for d in range(draws)]

        first = observed(task)
        if not all(_hashable(o, where, p) for o in first):
            return
        if not p.expect(observed(task) == first, f"{where} gives other observations the "
                        "second time: observe must draw all its randomness from the rng "
                        "it is given"):
            return
        if not p.expect(observed(clone) == first,
                        f"{where}: a pickled and unpickled task observes otherwise"):
            return
    mdp = task.tabular()
    if isinstance(mdp, TabularMDP) and isinstance(mdp.observation_model,
                                                  TabularObservationModel):
        _dense_problems(task, mdp, mdp.observation_model, steps, p, seed=seed, draws=draws,
                        frequency_draws=frequency_draws)
    elif isinstance(mdp, TabularMDP) and isinstance(mdp.observation_model,
                                                    SensorObservationModel):
        _model_problems(task, mdp, mdp.observation_model, starts, steps, p, seed=seed,
                        draws=draws, frequency_draws=frequency_draws)


def _hashable(o: Any, where: str, p: Problems) -> bool:
    try:
        hash(o)
    except TypeError:
        p.add(f"{where} returned an unhashable observation {o!r}")
        return False
    return True


def _model_problems(task: Task, mdp: TabularMDP, model: SensorObservationModel,
                    starts: list[Any], steps: list[tuple[Any, int, Any]], p: Problems, *,
                    seed: int, draws: int, frequency_draws: int) -> None:
    layout = mdp.factored
    assert layout is not None  # TabularMDP refuses a model without a layout
    n_u = layout.n_uncontrolled
    controlled: dict[int, Hashable] = {}  # controlled index -> its observed part

    def exact(state: Any, part: Any, where: str) -> bool:
        i = int(mdp.encode(state)) // n_u
        known = controlled.setdefault(i, part)
        if known != part:
            p.add(f"{where}: the controlled part is observed as {part!r}, elsewhere as "
                  f"{known!r} for the same controlled index {i}; it must be observed exactly")
            return False
        others = [j for j, c in controlled.items() if c == part and j != i]
        if others:
            p.add(f"{where}: the controlled indices {i} and {others[0]} are both observed "
                  f"as {part!r}; the controlled part must be observed exactly")
            return False
        return True

    for s in starts:
        o: Any = task.initial_observation(s)
        where = f"initial_observation({s!r})"
        if not _pair(o, where, model, p, initial=True) or not exact(s, o[0], where):
            return
    for s, a, s2 in steps:
        o = task.observe(s, a, s2, np.random.default_rng([seed, 6]))
        where = f"observe({s!r}, {a}, {s2!r})"
        if not _pair(o, where, model, p, initial=False) or not exact(s2, o[0], where):
            return
    _frequency_problems(task, mdp, model, steps[:3], p, seed=seed, draws=frequency_draws)
    for s, a, s2 in steps:
        j = int(mdp.encode(s2)) % n_u
        for d in range(draws):
            got_rng = np.random.default_rng([seed, 6, d])
            ref_rng = np.random.default_rng([seed, 6, d])
            o = task.observe(s, a, s2, got_rng)
            where = f"observe({s!r}, {a}, {s2!r}) with rng seed [{seed}, 6, {d}]"
            if not _pair(o, where, model, p, initial=False):
                return
            ref = tuple(int(b) for b in model.sample(j, ref_rng))
            if tuple(int(b) for b in o[1]) != ref:
                p.add(f"{where} gives bits {tuple(o[1])!r}; the export's observation model "
                      f"by the sensor sampling convention (one rng.random() per sensor, "
                      f"ascending) gives {ref!r}")
                return
            if got_rng.random() != ref_rng.random():
                p.add(f"{where} consumed other than exactly one rng.random() draw per "
                      f"sensor ({model.n_sensors})")
                return


def _pair(o: Any, where: str, model: SensorObservationModel, p: Problems, *,
          initial: bool) -> bool:
    if not (isinstance(o, tuple) and len(o) == 2):
        p.add(f"{where} returned {o!r}; with an observation model in its export a task "
              "observes pairs (controlled part, sensor bits)")
        return False
    bits = o[1]
    if initial and bits is None:
        return True
    ok = isinstance(bits, tuple) and len(bits) == model.n_sensors and \
        all(is_int(b) and b in (0, 1) for b in bits)
    return p.expect(ok, f"{where} returned the bits {bits!r}; expected a tuple of "
                    f"{model.n_sensors} integers 0 or 1 (one per sensor, ascending)"
                    + (" or None" if initial else ""))


def _frequency_problems(task: Task, mdp: TabularMDP, model: SensorObservationModel,
                        steps: list[tuple[Any, int, Any]], p: Problems, *, seed: int,
                        draws: int) -> None:
    """Each sensor's detection frequency against the model, on a few next states."""
    assert mdp.factored is not None
    n_u = mdp.factored.n_uncontrolled
    for s, a, s2 in steps:
        j = int(mdp.encode(s2)) % n_u
        rng = np.random.default_rng([seed, 7])
        hits = np.zeros(model.n_sensors)
        for _ in range(draws):
            bits: Any = task.observe(s, a, s2, rng)
            hits += np.asarray(bits[1], dtype=np.float64)
        q = model.detection_probabilities(j)
        freq = hits / draws
        off = _first_off(freq, q, draws)
        if off is not None:
            k, slack = off
            p.add(f"observe({s!r}, {a}, {s2!r}): sensor {model.sensors[k]} detected in "
                  f"{freq[k]:.4f} of {draws} draws; the export's observation model says "
                  f"{q[k]:.4f} (allowed: within {slack:.4f}, {FREQUENCY_SE:g} standard "
                  "errors)")
            return


def _first_off(freq: np.ndarray, q: np.ndarray, draws: int) -> tuple[int, float] | None:
    """The first entry whose frequency ``freq`` over ``draws`` draws is off its
    probability ``q`` by more than :data:`FREQUENCY_SE` standard errors plus one draw,
    with that allowance; None when every entry is within it."""
    slack = FREQUENCY_SE * np.sqrt(q * (1 - q) / draws) + 1.0 / draws
    bad = np.flatnonzero(np.abs(freq - q) > slack)
    return None if bad.size == 0 else (int(bad[0]), float(slack[int(bad[0])]))


def _dense_problems(task: Task, mdp: TabularMDP, model: TabularObservationModel,
                    steps: list[tuple[Any, int, Any]], p: Problems, *, seed: int,
                    draws: int, frequency_draws: int) -> None:
    """``observe`` against a dense ``O[a, s', o]``: the frequencies (on up to
    :data:`DENSE_PAIRS` distinct (action, next state) pairs), then the convention."""
    pairs: dict[tuple[int, int], tuple[Any, int, Any]] = {}
    for s, a, s2 in steps:
        pairs.setdefault((int(a), int(mdp.encode(s2))), (s, a, s2))
    for s, a, s2 in list(pairs.values())[:DENSE_PAIRS]:
        j = int(mdp.encode(s2))
        rng = np.random.default_rng([seed, 7])
        counts = np.zeros(model.n_observations)
        for _ in range(frequency_draws):
            o = task.observe(s, a, s2, rng)
            try:
                counts[model.index(o)] += 1
            except EvidenceError:
                p.add(f"observe({s!r}, {a}, {s2!r}) returned {o!r}, not one of the export's "
                      f"observations {list(model.labels)!r}")
                return
        q = model.probabilities[int(a), j]
        freq = counts / frequency_draws
        off = _first_off(freq, q, frequency_draws)
        if off is not None:
            k, slack = off
            p.add(f"observe({s!r}, {a}, {s2!r}) gave {model.labels[k]!r} in {freq[k]:.4f} of "
                  f"{frequency_draws} draws; the export's observation model says {q[k]:.4f} "
                  f"(allowed: within {slack:.4f}, {FREQUENCY_SE:g} standard errors)")
            return
    for s, a, s2 in steps:
        j = int(mdp.encode(s2))
        for d in range(draws):
            got_rng = np.random.default_rng([seed, 6, d])
            ref_rng = np.random.default_rng([seed, 6, d])
            o = task.observe(s, a, s2, got_rng)
            ref = model.label(model.sample(int(a), j, ref_rng))
            where = f"observe({s!r}, {a}, {s2!r}) with rng seed [{seed}, 6, {d}]"
            if o != ref:
                p.add(f"{where} gives {o!r}; the export's observation model by its sampling "
                      f"convention (one rng.random(), inverse CDF over o ascending) gives "
                      f"{ref!r}")
                return
            if got_rng.random() != ref_rng.random():
                p.add(f"{where} consumed other than exactly one rng.random() draw")
                return
