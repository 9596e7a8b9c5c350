"""Stage (b) and (c): the pressure Poisson equation and the pressure-gradient correction."""
