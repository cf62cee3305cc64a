"""How traces look in the viewer: colours, node and agent sizes, the log levels."""

from __future__ import annotations

__all__ = ["TEXT_LEVELS", "NODE_COLOR", "NODE_RADIUS", "AGENT_RADIUS", "AGENT_DISTANCE",
           "PALETTE", "STEP_REWARD_COLOR", "TOTAL_REWARD_COLOR", "Q_COLOR", "VISITS_COLOR",
           "HISTOGRAM_COLOR", "BELIEF_COLOR"]

#: Levels ``log_text`` accepts (rerun's TextLog levels).
TEXT_LEVELS = ("CRITICAL", "ERROR", "WARN", "INFO", "DEBUG", "TRACE")

NODE_COLOR = (150, 150, 150)
NODE_RADIUS = 14.0
AGENT_RADIUS = 11.0
#: How far from its node an agent is drawn (graph-view units).
AGENT_DISTANCE = 24.0
#: Agents and sweep series take colours from this list in order of first appearance.
PALETTE = ((31, 119, 180), (214, 39, 40), (44, 160, 44), (148, 103, 189), (255, 127, 14),
           (23, 190, 207), (227, 119, 194), (140, 86, 75))
STEP_REWARD_COLOR = (255, 127, 14)
TOTAL_REWARD_COLOR = (31, 119, 180)
Q_COLOR = (44, 160, 44)
VISITS_COLOR = (148, 103, 189)
HISTOGRAM_COLOR = (31, 119, 180)
BELIEF_COLOR = (23, 190, 207)
