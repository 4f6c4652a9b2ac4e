"""The exit codes of ``wheelhop``: nothing that failed exits 0."""

#: The command did what it was asked.
EXIT_OK = 0
#: The computation failed (a solver, some runs of a study).
EXIT_FAILED = 1
#: Bad input (one line on stderr names it).
EXIT_BAD_INPUT = 2
#: Interrupted by Ctrl-C (SIGINT): 128 + 2, as a shell reports it.
EXIT_INTERRUPTED = 130
#: Terminated by SIGTERM: 128 + 15.
EXIT_TERMINATED = 143
