"""Closed-loop controllers of the active suspension, run against the hybrid simulator."""
