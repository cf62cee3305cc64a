"""famsec task: the VIP-escort road-network pursuit-evasion MDP (Israelsen et al. 2018)."""

from __future__ import annotations

from .generators import GENERATORS
from .model import ACTION_MODES, Kernels
from .networks import NAMED_NETWORKS, Network
from .sensors_task import VipEscortSensorsTask
from .tabular import VipFactored
from .task import FEATURE_NAMES, VipEscortTask

__all__ = ["VipEscortTask", "VipEscortSensorsTask", "VipFactored", "Kernels", "Network",
           "FEATURE_NAMES", "GENERATORS", "ACTION_MODES", "NAMED_NETWORKS"]
