"""wheelhop.analysis: studies, tables, plots and the command-line interface."""
