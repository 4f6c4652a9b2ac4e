"""The ``wheelhop`` command line (:func:`main`)."""

import os
import signal
import sys


def _interrupted_while_starting(signum: int, frame: object) -> None:
    """Ctrl-C (or SIGTERM) while the command line's own modules import, before :func:`main`
    installs its handlers: the one line and the exit code, not a KeyboardInterrupt traceback."""
    os.write(2, b"wheelhop: interrupted\n")
    os._exit(128 + signum)


# Only where this process is the program (the console script, or ``python -m`` locating this
# package): a caller importing the package keeps its own handlers.
if os.path.basename(sys.argv[0]) == "wheelhop" or sys.argv[0] == "-m":
    for _signal in (signal.SIGINT, signal.SIGTERM):
        if signal.getsignal(_signal) in (signal.default_int_handler, signal.SIG_DFL):
            signal.signal(_signal, _interrupted_while_starting)

from wheelhop.analysis.cli.main import main  # noqa: E402 - after the handlers

__all__ = ["main"]
