"""The files of a new plugin, as ``string.Template`` texts (``$package``, ``$Title``, ...).

Each component skeleton is a small working component that passes the kit's checks, so
the generated tests pass before the author changes anything; the docstrings say what to
replace.
"""

from __future__ import annotations

__all__ = ["PYPROJECT", "README", "INIT", "PLUGIN", "HOOK", "TASK", "SOLVER", "FACTOR",
           "TESTS", "TEST_TASK", "TEST_SOLVER", "TEST_FACTOR", "GITIGNORE"]

#: The ``string.Template`` of the plugin's ``pyproject.toml`` (``famsec new plugin``).
PYPROJECT = '''\
[build-system]
requires = ["setuptools>=69"]
build-backend = "setuptools.build_meta"

[project]
name = "$distribution"
version = "0.1.0"
description = "A famsec plugin: $kinds_text"
readme = "README.md"
requires-python = ">=3.11"
dependencies = ["$famsec_requirement"]

[project.optional-dependencies]
# pytest, hypothesis and famsec's testing kit
test = ["famsec[test]"]

[project.entry-points.famsec]
$plugin = "$package.plugin"

[tool.setuptools.packages.find]
include = ["$package*"]

[tool.ruff]
line-length = 100

[tool.ruff.lint.isort]
known-first-party = ["$package"]

[tool.pytest.ini_options]
testpaths = ["tests"]
# famsec's pytest plugin: the kit's hypothesis profile for quick runs (famsec-ci on CI)
addopts = "--famsec-profile famsec-dev"
'''

#: The ``string.Template`` of its ``README.md`` (``famsec new plugin``).
README = '''\
# $distribution

A [famsec](https://pypi.org/project/famsec/) plugin providing $kinds_text.

```console
$$ pip install -e '.[test]'
$$ famsec plugins          # lists the components of plugin '$plugin'
$$ famsec check $plugin     # conformance checks and property suites, per component
$$ pytest                  # the tests in tests/, with famsec's testing kit
```

$components_text

The tests (`tests/test_plugin.py`) use famsec's testing kit (`famsec_core.testing`): the
conformance checkers (`check_task`, `check_solver`, `check_factor`) and the property
suites (`check_task_properties`, ...). `pytest --famsec-profile famsec-ci` runs them
derandomised with 200 examples per property, as CI should; see famsec's plugin guide,
"Testing your plugin".
'''

#: The ``string.Template`` of its package's ``__init__.py`` (``famsec new plugin``).
INIT = '''\
"""$distribution: a famsec plugin ($kinds_text)."""

from __future__ import annotations

$imports
__all__ = [$exports]
'''

#: The ``string.Template`` of its ``plugin.py``, the module its entry point names
#: (``famsec new plugin``).
PLUGIN = '''\
"""The module the ``famsec`` entry point names: it registers this plugin's components."""

from __future__ import annotations

from famsec_core import Registrar, hookimpl

$imports
__all__ = [
    "FAMSEC_PLUGIN_API",$hook_names
]

#: The famsec plugin API this plugin is written against (see famsec's plugin guide).
FAMSEC_PLUGIN_API = "$api"
$hooks'''

#: The ``string.Template`` of one registration hook in ``plugin.py`` (``famsec new plugin``).
HOOK = '''

@hookimpl
def famsec_register_${kind}s(registry: Registrar) -> None:
    """Register the ${kind}s of this plugin."""
    registry.add($cls)
'''

#: The ``string.Template`` of the example task module (``famsec new plugin``).
TASK = '''\
"""$Title task: a corridor of cells from a start to a goal (replace with your task).

A Task says what its states, actions and rewards are. This one: cells 0 .. length; action
1 moves right (failing with probability ``slip``, which leaves the agent in place),
action 0 moves left. Every move costs 1; the move into the goal pays ``goal``.

The tabular export (optional) lets compiled solvers work on the task. ``step`` samples the
export's row by famsec's sampling convention (one ``rng.random()``, inverse CDF over the
row in stored order), so every solver path gives the same episodes.
"""

from __future__ import annotations

import numpy as np
from famsec_core import Param, ParamSpec, TabularMDP, Task

__all__ = ["${Title}Task"]


class ${Title}Task(Task):
    """A corridor walk to a goal cell."""

    name = "$plugin"
    summary = "walk a corridor to its goal cell"
    params = ParamSpec((
        Param("length", int, 5, "moves from the start to the goal", low=1, high=1000),
        Param("slip", float, 0.2, "probability that a move right fails", low=0.0, high=1.0,
              high_open=True),
        Param("goal", float, 10.0, "reward of reaching the goal"),
    ))
    outcomes = ("goal", "timeout")    # every label outcome() can return
    n_actions = 2
    discount = 0.95
    max_steps = 50

    def __init__(self, **values):
        super().__init__(**values)
        self._mdp = self._export()

    def initial_state(self) -> int:
        return 0

    def is_terminal(self, state: int) -> bool:
        return state == self.options["length"]

    def step(self, state: int, action: int, rng: np.random.Generator):
        nxt, reward = self._mdp.sample(state, action, rng)   # state indices in and out
        return nxt, reward, self.is_terminal(nxt)

    def outcome(self, state: int, steps: int) -> str:
        return "goal" if self.is_terminal(state) else "timeout"

    def tabular(self) -> TabularMDP:
        return self._mdp

    def _export(self) -> TabularMDP:
        n, slip, goal = self.options["length"], self.options["slip"], self.options["goal"]
        rows = []                      # one row per (state, action): (next, prob, reward)
        for s in range(n + 1):
            if s == n:                 # the goal absorbs
                rows += [[(s, 1.0, 0.0)], [(s, 1.0, 0.0)]]
                continue
            rows.append([(max(s - 1, 0), 1.0, -1.0)])
            rows.append([(s + 1, 1.0 - slip, goal if s + 1 == n else -1.0), (s, slip, -1.0)])
        flat = [t for row in rows for t in row]
        return TabularMDP(
            n_states=n + 1, n_actions=2, row_ptr=np.cumsum([0] + [len(r) for r in rows]),
            next_state=[t[0] for t in flat], prob=[t[1] for t in flat],
            reward=[t[2] for t in flat], terminal=np.arange(n + 1) == n, initial_state=0,
            discount=self.discount, decode=int, encode=int)
'''

#: The ``string.Template`` of the example solver module (``famsec new plugin``).
SOLVER = '''\
"""$Title solver: the action with the best expected immediate reward (replace with yours).

A Solver turns a task into a Policy. This one reads the task's tabular export and, in
every state, takes the action with the highest expected immediate reward R(s, a), ties
to the lowest action; tasks without an export are not supported.
"""

from __future__ import annotations

import numpy as np
from famsec_core import ParameterError, ParamSpec, Policy, Solver, Task

__all__ = ["${Title}Solver"]


class _GreedyPolicy(Policy):
    def __init__(self, actions: np.ndarray, encode) -> None:
        self.actions, self.encode = actions, encode

    def act(self, state, rng: np.random.Generator) -> int:
        return int(self.actions[self.encode(state)])


class ${Title}Solver(Solver):
    """Greedy in the expected immediate reward."""

    name = "$plugin-greedy"
    summary = "the action with the best expected immediate reward"
    params = ParamSpec()

    def supports(self, task: Task) -> bool:
        return task.tabular() is not None

    def solve(self, task: Task, seed: int) -> Policy:
        mdp = task.tabular()
        if mdp is None:
            raise ParameterError(f"{self.label()} needs a task with a tabular export; "
                                 f"{task.label()} has none")
        return _GreedyPolicy(np.argmax(mdp.expected_reward(), axis=1), mdp.encode)
'''

#: The ``string.Template`` of the example factor module (``famsec new plugin``).
FACTOR = '''\
"""$Title factor: x_O as the goal rate, 2 P(goal) - 1 (replace with your factor).

A Factor turns evidence into a FactorResult. This one reads the outcome labels of the
episodes (``OutcomeEvidence.outcomes.table``, the episodes as columns): +1 when every
episode reached the goal, -1 when none did. Rewards without episode records carry no
labels and are refused.
"""

from __future__ import annotations

from famsec_core import (
    EvidenceError,
    Factor,
    FactorResult,
    OutcomeEvidence,
    Param,
    ParamSpec,
    VerbalScale,
)

__all__ = ["${Title}Factor"]


class ${Title}Factor(Factor):
    """x_O from the fraction of episodes that ended with the goal outcome."""

    name = "$plugin-goal-rate"
    summary = "x_O = 2 P(goal) - 1 from the episodes' outcome labels"
    factor_kind = "x_O"
    evidence = OutcomeEvidence
    params = ParamSpec((Param("goal", str, "goal", "the outcome label that counts as success"),))
    scale = VerbalScale((-0.5, -0.1, 0.1, 0.5), ("very unfavourable", "unfavourable", "even",
                                                  "favourable"), "very favourable")

    def compute(self, evidence: OutcomeEvidence) -> FactorResult:
        table = evidence.outcomes.table  # the episodes as columns (EpisodeTable)
        if table is None or not table.n:
            raise EvidenceError(f"{self.label()} needs episode records with outcome labels")
        goal = self.options["goal"]
        rate = table.outcome_counts().get(goal, 0) / table.n
        value = 2.0 * rate - 1.0
        return FactorResult(self.name, self.factor_kind, value, self.scale.label(value),
                            inputs={"goal": goal, "rate": rate, "episodes": table.n},
                            params=self.params.to_json(self.options))
'''

#: The ``string.Template`` of its tests module (``famsec new plugin``).
TESTS = '''\
"""The plugin's tests, with famsec's testing kit: installed, conformant, and its properties."""

from __future__ import annotations

from famsec_core.testing import (
$kit_imports
)

$imports

def test_the_plugin_registers_its_components(famsec_registry):
    # famsec_registry: the registry of installed plugins (a fixture of famsec's pytest plugin)
    names = {(e.kind, e.name) for e in famsec_registry.entries() if e.plugin == "$plugin"}
    assert names == {$registered
    }
    assert not [f for f in famsec_registry.failures if f.plugin == "$plugin"]
$tests'''

#: The ``string.Template`` of the task's test (``famsec new plugin``).
TEST_TASK = '''

def test_task_conforms():
    check_task(${Title}Task())
    check_task(${Title}Task(length=1, slip=0.0))


def test_task_properties():
    check_task_properties(${Title}Task())
    check_param_properties(${Title}Task)
'''

#: The ``string.Template`` of the solver's test (``famsec new plugin``).
TEST_SOLVER = '''

def test_solver_conforms():
    check_solver(${Title}Solver(), $solver_task)
    check_solver_properties(${Title}Solver(), $solver_task)
    check_param_properties(${Title}Solver)
'''

#: The ``string.Template`` of the factor's test (``famsec new plugin``).
TEST_FACTOR = '''

def test_factor_conforms():
    check_factor(${Title}Factor())


def test_factor_properties():
    check_factor_properties(${Title}Factor())
    check_param_properties(${Title}Factor)
'''

#: The ``string.Template`` of its ``.gitignore`` (``famsec new plugin``).
GITIGNORE = '''\
__pycache__/
*.egg-info/
build/
dist/
.venv/
'''
