"""The garbage collector over a dsm process's life (the `dsm` command, a launched node).

A process's start-up (numba, scipy, the message classes, the nodes) allocates long-lived
objects by the hundred thousand, and the collector's default of a pass every 700
allocations walked them over and over: 0.20 s of collections in the calm mission's start-up,
0.11 s with ``STARTUP_GC_THRESHOLD``. At the exit the interpreter's last collection walked
them all again (0.45-0.6 s after a mission); frozen, they are freed without it
(docs/performance.md, start-up and exit). Only for a process's own entry point: a library
call must not change its caller's collector.
"""

from __future__ import annotations

import gc
from collections.abc import Callable

# allocations between two collections of the youngest objects (the interpreter's: 700)
STARTUP_GC_THRESHOLD = 50_000


def run_process(main: Callable[[], int]) -> int:
    """``main()`` (which does the process's imports) with the collector set for a process's
    life, then what is left frozen for the exit; ``main``'s exit status."""
    gc.set_threshold(STARTUP_GC_THRESHOLD, *gc.get_threshold()[1:])
    status = main()
    gc.freeze()
    return status
