"""The `dsm` console script: the garbage collector set for a command's life, then the verbs
(:mod:`dsm_runtime.cli.main`).

A command's start-up (numba, scipy, the message classes, the nodes) allocates long-lived
objects by the hundred thousand, and the collector's default of a pass every 700
allocations walked them over and over: 0.20 s of collections in the calm mission's start-up,
0.11 s with ``STARTUP_GC_THRESHOLD``. At the exit the interpreter's last collection walked
them all again (0.45-0.6 s after a mission); frozen, they are freed without it
(docs/performance.md, start-up and exit).
"""

from __future__ import annotations

import gc
import sys

# allocations between two collections of the youngest objects (the interpreter's: 700)
STARTUP_GC_THRESHOLD = 50_000


def run() -> int:
    """``dsm_runtime.cli.main.main`` on the process's arguments, its exit status."""
    gc.set_threshold(STARTUP_GC_THRESHOLD, *gc.get_threshold()[1:])
    from dsm_runtime.cli.main import main

    status = main()
    gc.freeze()
    return status


if __name__ == '__main__':
    sys.exit(run())
