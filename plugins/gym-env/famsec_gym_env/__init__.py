"""famsec's Gymnasium adapter: the ``gym-env`` task (an environment declared by id)."""
