"""What identifies a simulation: its spec (configuration, seed, sizes, code versions) and
the result-store key made from it."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from .components import Solver, Task
from .keys import canonical_json, make_key
from .values import EpisodeStart
from .versions import code_versions

__all__ = ["simulation_spec", "simulation_key", "key_is_stable", "expected_provenance"]

#: Spec entries present only when they differ from a plain run's.
OPTIONAL_SPEC_KEYS = ("first_episode", "begin")


def simulation_spec(task: Task, solver: Solver, *, seed: int, episodes: int,
                    record: bool = False, first_episode: int = 0,
                    begin: EpisodeStart | None = None) -> dict[str, Any]:
    """Everything that determines a simulation's result (what its store key hashes).

    A run of episodes ``first_episode ..`` (a batch of a longer run) names its first
    episode; a run from episode 0 does not, so its key is the same as before batches
    existed. Likewise a run whose episodes begin from an :class:`EpisodeStart` names it
    (``begin``: state, steps, belief); a run from drawn initial states does not.
    """
    spec = {"kind": "simulation", "task": task.config(), "solver": solver.config(),
            "seed": int(seed), "episodes": int(episodes), "max_steps": int(task.max_steps),
            "record": bool(record), "versions": code_versions(task=task, solver=solver)}
    if first_episode:
        spec["first_episode"] = int(first_episode)
    if begin is not None:
        spec["begin"] = begin.to_json()
    return spec


def simulation_key(task: Task, solver: Solver, *, seed: int, episodes: int,
                   record: bool = False, first_episode: int = 0,
                   begin: EpisodeStart | None = None) -> str:
    """The result-store key of a simulation: sha256 of its canonical :func:`simulation_spec`."""
    return make_key(simulation_spec(task, solver, seed=seed, episodes=episodes, record=record,
                                    first_episode=first_episode, begin=begin))


def key_is_stable(spec: Mapping[str, Any]) -> bool:
    """Whether ``spec`` keys the same run in every process.

    A parameter without a canonical encoding (the repr of an object: ``... at 0x7f...``)
    would give a different key in every process; such runs are not stored.
    """
    return " at 0x" not in canonical_json(spec)


def expected_provenance(spec: Mapping[str, Any]) -> dict[str, Any]:
    """What a stored run of ``spec`` must record in its provenance: every spec entry, and
    no optional one the spec leaves out (None), so an entry filed under the key of
    ``spec`` is that run's (:meth:`~famsec_core.store.ResultStore.get_distribution`)."""
    return {**dict.fromkeys(OPTIONAL_SPEC_KEYS), **spec}
