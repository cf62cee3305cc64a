"""Two hand-written policies for the ``scripted`` solver (and as templates for your own).

``-s policy=famsec_gym_env.heuristics:cartpole_lean`` on CartPole-v1, and
``...:mountaincar_swing`` on MountainCar-v0. Each is a function of Gymnasium's
observation that returns an action, the shape a user's own policy takes.
"""

from __future__ import annotations

from typing import Any

__all__ = ["cartpole_lean", "mountaincar_swing"]


def cartpole_lean(observation: Any) -> int:
    """CartPole-v1: push the cart towards where the pole is falling (angle plus angular
    velocity); action 1 pushes right, 0 left."""
    return int(observation[2] + observation[3] > 0)


def mountaincar_swing(observation: Any) -> int:
    """MountainCar-v0: accelerate in the direction the car moves, to build up the swing
    (action 2 pushes right, 0 left)."""
    return 2 if observation[1] >= 0 else 0
