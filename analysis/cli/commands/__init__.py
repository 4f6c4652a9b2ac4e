"""The commands, one module each: its one line of help (``HELP``), the kind of its case
(``KIND``), the setup of its own options (``setup``) and its handler (``run``).

Handlers check everything they can (options, output paths, plot format) before any work, write
the files they were asked for, and print through :class:`~wheelhop.analysis.cli.output.Output`.
The tables they print are formatted by the studies themselves. The table of commands is
:data:`wheelhop.analysis.cli.table.COMMANDS`.
"""
