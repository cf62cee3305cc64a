"""The plugin API version: a plugin written for another major (or a newer minor) is refused."""

from __future__ import annotations

import types

import pytest

from famsec_core import PLUGIN_API_VERSION, Registrar, hookimpl, load_registry
from famsec_core.compat import check_plugin_api, parse_api_version
from famsec_core.errors import PluginError
from famsec_core.testing import ChainTask


def _plugin(api: str | None) -> types.ModuleType:
    mod = types.ModuleType("fake_versioned")

    @hookimpl
    def famsec_register_tasks(registry: Registrar) -> None:
        registry.add(ChainTask)

    mod.famsec_register_tasks = famsec_register_tasks  # type: ignore[attr-defined]
    if api is not None:
        mod.FAMSEC_PLUGIN_API = api  # type: ignore[attr-defined]
    return mod


def test_this_famsec_provides_plugin_api_1_3() -> None:
    # 1.1 added the recorder kind (famsec_register_recorders); 1.2 the per-episode
    # streams (Task.sample_initial_state, TabularMDP.initial_distribution); 1.3 partial
    # observability (Task.fully_observed / initial_observation / observe, Solver.acts_on,
    # Policy.start / belief, TabularMDP.observation_model / agent_prior)
    assert PLUGIN_API_VERSION == "1.3"
    assert parse_api_version(PLUGIN_API_VERSION) == (1, 3)


@pytest.mark.parametrize("api", [None, "1.0", "1.1", "1.2", "1.3"])
def test_a_plugin_for_this_api_loads(api: str | None) -> None:
    registry = load_registry(entry_points=False, plugins=[("versioned", _plugin(api))],
                             warn=False)
    assert registry.failures == []
    assert registry.entry("task", "toy-chain").plugin == "versioned"


@pytest.mark.parametrize(("api", "advice"), [("2.0", "upgrade famsec"),
                                             ("1.7", "upgrade famsec"),
                                             ("0.9", "use a release of the plugin for it")])
def test_a_plugin_for_another_api_is_named_and_isolated(api: str, advice: str) -> None:
    registry = load_registry(entry_points=False, plugins=[("versioned", _plugin(api))],
                             warn=False)
    (failure,) = registry.failures
    assert failure.plugin == "versioned"
    assert f"was written for famsec plugin API {api}; this famsec provides 1.3 ({advice})" \
        in failure.error
    assert "toy-chain" not in registry.names("task")


@pytest.mark.parametrize("bad", ["1", "v1.0", "1.0.0", 1.0, ""])
def test_a_malformed_api_version_is_refused(bad: object) -> None:
    with pytest.raises(PluginError, match="is not a plugin API version; expected 'MAJOR.MINOR'"):
        check_plugin_api(bad)
