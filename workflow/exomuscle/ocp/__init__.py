"""Optimal control of the arm (AOM) and arm-and-muscles (AMM) models: Radau collocation, CasADi + IPOPT."""
