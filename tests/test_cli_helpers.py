"""famsec_core.cli.helpers: what built-in and plugin subcommands parse and report with."""

from __future__ import annotations

import argparse
from pathlib import Path

import pytest

from famsec_core import FamsecError, ParameterError, ResultStore
from famsec_core.cli import helpers


def test_public_names() -> None:
    for name in helpers.__all__:
        assert callable(getattr(helpers, name)), name


def test_parse_int() -> None:
    assert helpers.parse_int(" 12 ", "--episodes", low=1) == 12
    with pytest.raises(ParameterError, match="--episodes 'x' is not an integer; expected an "
                                             "integer from 1 to 5"):
        helpers.parse_int("x", "--episodes", low=1, high=5)
    with pytest.raises(ParameterError, match="--seed -1 must be an integer >= 0"):
        helpers.parse_int("-1", "--seed")


def test_assignments() -> None:
    assert helpers.parse_assignments([" a = 1", "b=x=y", "a=2"], "--opt") == \
        {"a": "2", "b": "x=y"}
    with pytest.raises(ParameterError, match="--opt 'novalue': expected KEY=VALUE"):
        helpers.parse_assignments(["novalue"], "--opt")
    with pytest.raises(ParameterError, match="--opt '=1': expected KEY=VALUE"):
        helpers.parse_assignments(["=1"], "--opt")
    assert helpers.parse_number_assignments(["c=1e3"], "--solver-input") == {"c": 1000.0}
    with pytest.raises(ParameterError, match="--solver-input risk=high: 'high' is not a number"):
        helpers.parse_number_assignments(["risk=high"], "--solver-input")


def test_check_out_path(tmp_path: Path) -> None:
    assert helpers.check_out_path(str(tmp_path / "a.json")) == tmp_path / "a.json"
    with pytest.raises(FamsecError, match="is a folder"):
        helpers.check_out_path(str(tmp_path))
    with pytest.raises(FamsecError, match="--model .* does not exist"):
        helpers.check_out_path(str(tmp_path / "no" / "a.json"), "--model")


def test_component_and_store_arguments(tmp_path: Path) -> None:
    p = argparse.ArgumentParser()
    helpers.add_component_arguments(p)
    helpers.add_store_arguments(p)
    args = p.parse_args(["--task", "vip-escort", "-t", "p_trans=0.7", "--solver",
                         "value-iteration", "--store", str(tmp_path)])
    task = helpers.build_component("task", args.task, args.task_param)
    assert task.options["p_trans"] == 0.7
    store = helpers.result_store(args)
    assert isinstance(store, ResultStore) and Path(store.root) == tmp_path
    assert helpers.result_store(p.parse_args(["--task", "t", "--solver", "s",
                                              "--no-store"])) is None
    with pytest.raises(SystemExit):  # --store and --no-store exclude each other
        p.parse_args(["--task", "t", "--solver", "s", "--no-store", "--store", "x"])
