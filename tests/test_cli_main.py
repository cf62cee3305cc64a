"""``famsec`` main: every failure is one line ``famsec: error: ...`` and exit code 2."""

from __future__ import annotations

import pytest

from famsec_core.cli import main
from famsec_core.cli import plugins as plugins_cmd


@pytest.mark.parametrize(("exc", "words"), [
    (MemoryError(), ["out of memory in 'famsec plugins'", "too large", "ask for less"]),
    (MemoryError("Unable to allocate 80.0 GiB"), ["out of memory in 'famsec plugins'",
                                                  "(Unable to allocate 80.0 GiB)"]),
    (OverflowError("int too large to convert to float"),
     ["a number in 'famsec plugins' is too large", "(int too large to convert to float)"]),
])
def test_too_large_is_one_line_exit_2(capsys, monkeypatch, exc, words):
    def explode(args):
        raise exc

    monkeypatch.setattr(plugins_cmd, "run", explode)
    code = main(["plugins"])
    out, err = capsys.readouterr()
    assert code == 2 and out == ""
    assert err.count("\n") == 1 and err.startswith("famsec: error: ")
    assert "Traceback" not in err
    for w in words:
        assert w in err


def test_factor_without_cli_evidence_says_so(capsys):
    import famsec_core as fc

    unreadable = [e.name for e in fc.get_registry().entries("factor")
                  if e.name == "gaussian-surprise-index"]
    if not unreadable:
        pytest.skip("needs the model-validity plugin")
    code = main(["factor", unreadable[0]])
    out, err = capsys.readouterr()
    assert code == 2 and out == "" and err.count("\n") == 1
    assert "needs GaussianPredictionEvidence evidence" in err
    assert "cannot read from files or arguments" in err


def test_a_reader_that_stops_early_is_not_an_error() -> None:
    import subprocess
    import sys

    # The reader's end is closed before famsec writes, so every write meets a broken pipe.
    proc = subprocess.Popen([sys.executable, "-m", "famsec_core.cli", "plugins"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    assert proc.stdout is not None and proc.stderr is not None
    proc.stdout.close()
    err = proc.stderr.read()
    assert proc.wait(timeout=120) == 0
    assert err == "", err
