"""famsec factor implementations: x_Q (solver quality), x_O (UPM/LPM outcome assessment), GOA."""
