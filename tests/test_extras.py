"""famsec's extras: detected without importing them, and one line naming a missing one."""

from __future__ import annotations

import subprocess
import sys

import pytest

from famsec_core import extras
from famsec_core.errors import FamsecError
from famsec_core.extras import EXTRAS, MissingExtraError, has_extra, require_extra


def test_every_extra_of_the_test_environment_is_installed() -> None:
    # dev.py installs famsec[all]: every extra's modules are importable here.
    for extra in EXTRAS:
        assert has_extra(extra), extra


def test_a_missing_module_makes_its_extra_missing(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setitem(sys.modules, "matplotlib", None)  # import matplotlib now fails
    assert not has_extra("figures")
    assert extras.missing_modules("figures") == ("matplotlib",)
    with pytest.raises(MissingExtraError) as info:
        require_extra("figures", "drawing figures")
    assert str(info.value) == ("drawing figures needs famsec's 'figures' extra (matplotlib "
                               "not installed): pip install 'famsec[figures]'")
    assert isinstance(info.value, FamsecError)
    assert (info.value.extra, info.value.missing) == ("figures", ("matplotlib",))


def test_checking_an_extra_imports_nothing() -> None:
    code = ("import sys; from famsec_core.extras import has_extra; "
            "assert has_extra('figures') and has_extra('traces'); "
            "print(sorted({'matplotlib', 'rerun', 'pyarrow'} & set(sys.modules)))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         timeout=60, check=True)
    assert out.stdout.strip() == "[]"


def test_an_unknown_extra_is_a_programming_error() -> None:
    with pytest.raises(ValueError, match="unknown extra 'figure'; famsec's extras: figures"):
        has_extra("figure")


def test_the_extras_match_the_pyproject() -> None:
    from importlib import metadata

    provided = set(metadata.metadata("famsec").get_all("Provides-Extra") or [])
    assert set(EXTRAS) <= provided
    assert provided - set(EXTRAS) == {"all"}
