"""famsec visual traces: rerun recordings of episodes, MCTS decisions and factor sweeps."""
