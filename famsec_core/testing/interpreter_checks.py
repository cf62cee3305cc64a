"""``check_interpreter``: valid, deterministic interpretations; unknown commands do not raise."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from ..components import Interpreter
from ..evidence import Interpretation
from .component_checks import component_problems
from .problems import Problems, component_name, is_bool, json_problem

__all__ = ["check_interpreter"]


def check_interpreter(interpreter: Interpreter, commands: Sequence[str] = ()) -> None:
    """Check an Interpreter on ``commands`` plus a gibberish one; raise ConformanceError."""
    p = Problems(component_name(interpreter))
    if not p.expect(isinstance(interpreter, Interpreter), f"{interpreter!r} is not a famsec "
                    "Interpreter"):
        p.raise_if_any()
    component_problems(interpreter, p)
    for command in (*commands, "xyzzy plugh frobnicate"):
        with p.attempt(f"interpret({command!r})"):
            out = interpreter.interpret(command)
            if not p.expect(isinstance(out, Interpretation), f"interpret({command!r}) must "
                            f"return an Interpretation; got {type(out).__name__}"):
                continue
            p.expect(out.command == command, f"interpret({command!r}).command is "
                     f"{out.command!r}")
            p.expect(is_bool(out.known), f"interpret({command!r}).known must be a bool")
            p.expect(len(out.profiles) >= 1, f"interpret({command!r}) lists no profiles")
            again = interpreter.interpret(command)
            p.expect(again.profiles == out.profiles and
                     np.array_equal(again.probabilities, out.probabilities),
                     f"interpret({command!r}) differs between two calls")
            why = json_problem(out.task_spec)
            p.expect(why is None, f"interpret({command!r}).task_spec is not JSON-able: {why}")
    p.raise_if_any()
