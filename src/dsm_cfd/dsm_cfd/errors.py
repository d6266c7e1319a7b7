"""The package's errors: each message is one line, printed by ``dsm cfd`` after
``dsm cfd: `` with exit status 2."""

from __future__ import annotations


class CfdError(Exception):
    """A CFD run cannot go on; the message says why in one line."""


class CfdInputError(CfdError):
    """Bad input: an STL that is not a closed surface, a bad range or parameter."""


class OpenFoamMissingError(CfdError):
    """An OpenFOAM executable (or mpirun) is not on PATH."""


class ToolError(CfdError):
    """An OpenFOAM tool exited with an error; the message names the tool, its log and the
    log's last error line."""


class DivergedError(CfdError):
    """The solver diverged (NaN, floating point exception or residual blow-up)."""

    def __init__(self, message: str, iteration: int) -> None:
        super().__init__(message)
        self.iteration = iteration
