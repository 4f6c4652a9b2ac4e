"""Optimal control: the OCP layer, its discretisations, the plant, the full-preview OCP."""
