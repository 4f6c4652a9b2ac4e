"""The full parser of the ``wheelhop`` command, every command's options included, for sphinx-argparse.

The CLI builds a command's options only when that command is named (so that ``wheelhop --help``
imports nothing heavy); the documentation needs them all at once, so this module configures every
sub-parser with the CLI's own :func:`~wheelhop.analysis.cli.main.configure`.
"""

from __future__ import annotations

import argparse

from wheelhop.analysis.cli.main import build_parser, configure


def full_parser() -> argparse.ArgumentParser:
    """``wheelhop``'s parser with every command configured."""
    parser = build_parser([])
    for action in parser._actions:  # argparse keeps its sub-parsers in a private action
        if isinstance(action, argparse._SubParsersAction):
            for name, sub in action.choices.items():
                configure(sub, name)
    return parser
