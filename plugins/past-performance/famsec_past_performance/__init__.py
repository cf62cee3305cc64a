"""famsec factor x_P: past performance from a SQLite history of similar tasks."""
