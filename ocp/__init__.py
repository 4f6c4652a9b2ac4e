"""wheelhop.ocp: controllers and optimal control built on wheelhop.model."""
