"""famsec factor x_M: model validity from surprise indices of observed transitions."""
