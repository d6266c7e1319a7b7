"""Precomputed control surface of a two-input fuzzy system, read by bilinear interpolation."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from dsm_control.fuzzy.engine import FuzzyInferenceSystem
from dsm_control.validation import ParameterError, check_int

_CHUNK = 1024  # points a batch: the (points, samples) work arrays stay in cache


Memo = Callable[[Callable[..., Any]], Callable[..., Any]]


def tabulate(system: FuzzyInferenceSystem, resolution: int) -> NDArray[np.float64]:
    """Outputs of ``system`` on the ``resolution`` x ``resolution`` grid spanning its two
    input universes: shape (n_outputs, resolution, resolution)."""
    first, second = system.inputs
    mesh1, mesh2 = np.meshgrid(np.linspace(first.low, first.high, resolution),
                               np.linspace(second.low, second.high, resolution), indexing="ij")
    points = np.column_stack([mesh1.ravel(), mesh2.ravel()])
    values = np.vstack([system.evaluate(points[k:k + _CHUNK])
                        for k in range(0, len(points), _CHUNK)])
    return values.T.reshape(len(system.outputs), resolution, resolution)


class ControlSurface:
    """Outputs of ``system`` tabulated on a ``resolution`` x ``resolution`` grid spanning both
    input universes; queries are clamped to the universes like the full inference. ``memo``
    (a caching decorator, as dsm_runtime.startup_cache gives) keeps the table across runs."""

    def __init__(self, system: FuzzyInferenceSystem, resolution: int = 361,
                 memo: Memo | None = None) -> None:
        if len(system.inputs) != 2:
            raise ParameterError(
                f"a control surface needs a two-input system, got {len(system.inputs)} inputs"
            )
        self.resolution = check_int("surface_resolution", resolution, 2)
        first, second = system.inputs
        self.values = (tabulate if memo is None else memo(tabulate))(system, self.resolution)
        self._low1, self._low2 = first.low, second.low
        self._step1 = (first.high - first.low) / (self.resolution - 1)
        self._step2 = (second.high - second.low) / (self.resolution - 1)
        self._rows = self.values.tolist()
        self._top = float(self.resolution - 1)

    def evaluate(self, x1: float, x2: float) -> tuple[float, ...]:
        """Bilinearly interpolated outputs at one point (fast scalar path)."""
        last, top = self.resolution - 1, self._top
        # clamped to the grid by comparisons, the same as min(max(.)) without the calls
        u = (x1 - self._low1) / self._step1
        u = 0.0 if u < 0.0 else top if u > top else u
        v = (x2 - self._low2) / self._step2
        v = 0.0 if v < 0.0 else top if v > top else v
        i = min(int(u), last - 1)
        j = min(int(v), last - 1)
        fu, fv = u - i, v - j
        out = []
        for grid in self._rows:
            r0, r1 = grid[i], grid[i + 1]
            low = r0[j] + (r0[j + 1] - r0[j]) * fv
            high = r1[j] + (r1[j + 1] - r1[j]) * fv
            out.append(low + (high - low) * fu)
        return tuple(out)

    def evaluate_batch(self, x: ArrayLike) -> NDArray[np.float64]:
        """Bilinearly interpolated outputs for points ``x`` (N, 2): shape (N, n_outputs)."""
        xs = np.asarray(x, dtype=float)
        if xs.ndim != 2 or xs.shape[1] != 2:
            raise ParameterError(f"surface inputs must have shape (N, 2), got {xs.shape}")
        last = self.resolution - 1
        u = np.clip((xs[:, 0] - self._low1) / self._step1, 0.0, last)
        v = np.clip((xs[:, 1] - self._low2) / self._step2, 0.0, last)
        i = np.minimum(u.astype(int), last - 1)
        j = np.minimum(v.astype(int), last - 1)
        fu, fv = (u - i)[:, None], (v - j)[:, None]
        vals = np.moveaxis(self.values, 0, -1)
        low = vals[i, j] + (vals[i, j + 1] - vals[i, j]) * fv
        high = vals[i + 1, j] + (vals[i + 1, j + 1] - vals[i + 1, j]) * fv
        return low + (high - low) * fu
