"""The VIP escort's mission profiles: what each sets in the task (its three rewards).

| profile | rwd_exit | rwd_caught | rwd_sense | meaning |
|---|---|---|---|---|
| aggressive | 2000 | -1000 | -200 | get out fast: steps are dear, capture is tolerable |
| balanced | 2000 | -2000 | -100 | the paper's experiments 3 and 4 |
| cautious | 2000 | -10000 | -20 | never get caught: capture is catastrophic, waiting is cheap |
"""

from __future__ import annotations

from collections.abc import Mapping

import attrs

__all__ = ["Profile", "VIP_ESCORT_PROFILES"]


@attrs.frozen
class Profile:
    """A mission profile: its name, what it means, and the task parameters it sets."""

    name: str
    description: str
    task_params: Mapping[str, float]

    def to_json(self) -> dict[str, object]:
        return {"name": self.name, "description": self.description,
                "task_params": dict(self.task_params)}


#: The built-in VIP-escort profiles, in the order interpretations list them.
VIP_ESCORT_PROFILES: tuple[Profile, ...] = (
    Profile("aggressive", "head for the exit fast, accepting the risk of capture",
            {"rwd_exit": 2000.0, "rwd_caught": -1000.0, "rwd_sense": -200.0}),
    Profile("balanced", "weigh speed against the risk of capture (the paper's rewards)",
            {"rwd_exit": 2000.0, "rwd_caught": -2000.0, "rwd_sense": -100.0}),
    Profile("cautious", "avoid capture above all, taking as long as it needs",
            {"rwd_exit": 2000.0, "rwd_caught": -10000.0, "rwd_sense": -20.0}),
)
