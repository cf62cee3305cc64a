"""The paper's direct experiments as shipped assessment files (``famsec_paper/assessments``).

Each file declares one experiment at the paper's scale; :func:`load_shipped` reads it with
the core's assessment format, and the presets change only what they say they change.
"""

from __future__ import annotations

from importlib import resources

from famsec_core.assessment import Assessment, loads
from famsec_core.errors import ParameterError
from famsec_core.params import suggest

__all__ = ["ASSESSMENT_FILES", "shipped_text", "load_shipped"]

#: The shipped assessment files, by key: an experiment's (``pomdp`` runs two, its solver
#: comparison and ``pomdp-sensors``).
ASSESSMENT_FILES = {"1": "experiment-1.toml", "2": "experiment-2.toml",
                    "classes": "classes.toml", "pomdp": "pomdp.toml",
                    "pomdp-sensors": "pomdp-sensors.toml"}


def shipped_text(name: str) -> str:
    """The text of the shipped assessment file ``name`` (``experiment-1.toml`` ...)."""
    if name not in ASSESSMENT_FILES.values():
        known = tuple(ASSESSMENT_FILES.values())
        raise ParameterError(f"no shipped assessment file {name!r} (shipped: "
                             f"{', '.join(known)}){suggest(name, known)}")
    return (resources.files(__package__) / "assessments" / name).read_text(encoding="utf-8")


def load_shipped(name: str) -> Assessment:
    """The shipped assessment file ``name`` as an :class:`~famsec_core.assessment.Assessment`."""
    return loads(shipped_text(name), source=f"famsec_paper/assessments/{name}")
