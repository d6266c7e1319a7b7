"""How the benchmarks start the `dsm` command: as a user does, by a tree's own console script."""

from __future__ import annotations

from pathlib import Path


def dsm_command(python: str) -> list[str]:
    """The `dsm` console script beside ``python`` (a venv's), or ``python -m
    dsm_runtime.cli.main`` where there is none."""
    script = Path(python).with_name('dsm')
    if script.is_file():
        return [str(script)]
    return [python, '-m', 'dsm_runtime.cli.main']
