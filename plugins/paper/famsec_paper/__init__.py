"""famsec reproduce: the paper's experiments end to end, with figures and a report."""
