"""An example third-party famsec plugin: a two-armed bandit task and a greedy solver."""
