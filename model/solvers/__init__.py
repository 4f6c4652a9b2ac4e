"""The solvers: the one symbolic problem, the solver protocol and its implementations, events,
results."""
