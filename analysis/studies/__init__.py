"""The studies: Table 1, convergence, modes, frequency responses, random roads, IRI, preview
control, sweeps and lift-off maps, their reports and figures."""
