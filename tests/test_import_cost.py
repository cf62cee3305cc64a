"""Loading the plugin registry must not import the heavy libraries plugins use.

Every ``famsec`` command loads every installed plugin's ``plugin.py``; a plugin that
imports scikit-learn, xgboost, numba, scipy, matplotlib or rerun at module level makes
every command pay for it (about a second for scikit-learn's GP alone). Plugins import
them where they fit, predict or compile instead.
"""

from __future__ import annotations

import json
import subprocess
import sys

HEAVY = ("sklearn", "xgboost", "numba", "scipy", "matplotlib", "rerun")

_PROBE = f"""
import json, sys
import famsec_core
registry = famsec_core.get_registry()
print(json.dumps({{"heavy": [m for m in {HEAVY!r} if m in sys.modules],
                  "surrogate": registry.names("surrogate"),
                  "solver": registry.names("solver")}}))
"""


def test_loading_the_registry_imports_no_heavy_library() -> None:
    out = subprocess.run([sys.executable, "-c", _PROBE], capture_output=True, text=True,
                         check=True, timeout=120)
    probe = json.loads(out.stdout.strip().splitlines()[-1])
    # the plugins that use those libraries did load (else this test would prove nothing)
    assert {"gp", "mlp", "xgboost"} <= set(probe["surrogate"])
    assert {"mcts", "value-iteration"} <= set(probe["solver"])
    heavy = probe["heavy"]
    assert heavy == [], (f"loading the registry imported {heavy}; import them inside the "
                         f"methods that use them (run `python -X importtime -c 'import "
                         f"famsec_core; famsec_core.get_registry()'` to find the plugin)")
