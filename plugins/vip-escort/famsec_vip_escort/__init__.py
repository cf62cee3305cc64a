"""famsec task: the VIP-escort road-network pursuit-evasion MDP."""
