"""Neural-network laws: the Lewis NN controller."""
