"""famsec factor x_I: interpretation confidence, and a VIP-escort command interpreter."""
