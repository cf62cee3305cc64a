"""famsec solver: Monte-Carlo tree search (UCT) with MCTS.jl vanilla semantics, compiled with numba."""
