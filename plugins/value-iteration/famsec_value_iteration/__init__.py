"""famsec solver: exact value iteration on tabular tasks."""
