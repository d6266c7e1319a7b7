"""The `dsm` console script: :func:`dsm_runtime.cli.main.main` as a process's whole life
(:mod:`dsm_runtime.process`: the collector set before the verbs' imports, frozen at the
exit)."""

from __future__ import annotations

import sys

from dsm_runtime.process import run_process


def _main() -> int:
    from dsm_runtime.cli.main import main

    return main()


def run() -> int:
    """The `dsm` command on the process's arguments: its exit status."""
    return run_process(_main)


if __name__ == '__main__':
    sys.exit(run())
