"""Mamdani fuzzy inference with the MATLAB Fuzzy Logic Toolbox defaults.

AND = min, implication = min, aggregation = max, defuzzification = centroid over the output
universe sampled at ``n_points`` evenly spaced points (MATLAB: 101), i.e.
``y* = sum(mu(y_j) y_j) / sum(mu(y_j))``. Crisp inputs are clamped to their universes. When no
rule fires, the output is the middle of its universe (MATLAB's fallback).
"""

from __future__ import annotations

import dataclasses
import functools
from collections.abc import Sequence

import numpy as np
from numpy.typing import ArrayLike, NDArray

from dsm_control.fuzzy.membership import MembershipBank, MembershipFunction
from dsm_control.validation import ParameterError, check, check_int

# batches of at least this many points aggregate set by set (large batches: the control
# surfaces); smaller ones in one broadcast (a controller step's single point)
_SET_BY_SET = 64


@dataclasses.dataclass(frozen=True)
class FuzzyVariable:
    """A linguistic variable: a universe [low, high] and its named fuzzy sets, in order."""

    name: str
    low: float
    high: float
    terms: tuple[tuple[str, MembershipFunction], ...]

    def __post_init__(self) -> None:
        low = check(f"{self.name}.low", self.low)
        high = check(f"{self.name}.high", self.high)
        if not low < high:
            raise ParameterError(f"'{self.name}' universe needs low < high, got [{low}, {high}]")
        if not self.terms:
            raise ParameterError(f"'{self.name}' needs at least one fuzzy set")
        names = [t for t, _ in self.terms]
        if len(set(names)) != len(names):
            raise ParameterError(f"'{self.name}' has repeated set names {names}")
        object.__setattr__(self, "low", low)
        object.__setattr__(self, "high", high)

    @property
    def term_names(self) -> tuple[str, ...]:
        return tuple(t for t, _ in self.terms)

    def index(self, term: str) -> int:
        """Position of the set called ``term``."""
        try:
            return self.term_names.index(term)
        except ValueError:
            raise ParameterError(
                f"'{self.name}' has no fuzzy set {term!r}; sets: {self.term_names}"
            ) from None

    @functools.cached_property
    def _bank(self) -> MembershipBank:
        return MembershipBank(tuple(mf for _, mf in self.terms))

    def memberships(self, x: NDArray[np.float64]) -> NDArray[np.float64]:
        """Degrees of ``x`` (shape (N,)) in every set: shape (N, n_sets)."""
        return self._bank(np.asarray(x, dtype=float))


@dataclasses.dataclass(frozen=True)
class RuleBase:
    """Rules as index tables: ``antecedents[r, k]`` is the set of input k in rule r,
    ``consequents[r, m]`` the set of output m. All antecedents are joined by AND."""

    antecedents: NDArray[np.int64]
    consequents: NDArray[np.int64]

    @classmethod
    def from_table(
        cls,
        row_input: FuzzyVariable,
        column_input: FuzzyVariable,
        outputs: Sequence[FuzzyVariable],
        tables: Sequence[Sequence[Sequence[str]]],
    ) -> RuleBase:
        """Two-input grid rules: ``tables[m][i][j]`` is output m's set for row set i and
        column set j (one rule per cell, rows = ``row_input``, columns = ``column_input``)."""
        if len(tables) != len(outputs):
            raise ParameterError(f"'tables' needs one table per output ({len(outputs)})")
        n_rows, n_cols = len(row_input.terms), len(column_input.terms)
        antecedents, consequents = [], []
        for i in range(n_rows):
            for j in range(n_cols):
                antecedents.append((i, j))
                consequents.append(tuple(
                    out.index(_cell(table, i, j, n_rows, n_cols, out.name))
                    for out, table in zip(outputs, tables, strict=True)
                ))
        return cls(np.array(antecedents, dtype=np.int64), np.array(consequents, dtype=np.int64))


def _cell(table: Sequence[Sequence[str]], i: int, j: int, rows: int, cols: int, name: str) -> str:
    if len(table) != rows or any(len(row) != cols for row in table):
        raise ParameterError(f"rule table for '{name}' must be {rows} x {cols}")
    return table[i][j]


class FuzzyInferenceSystem:
    """A Mamdani system with any number of inputs and outputs, evaluated in batches."""

    def __init__(
        self,
        inputs: Sequence[FuzzyVariable],
        outputs: Sequence[FuzzyVariable],
        rules: RuleBase,
        n_points: int = 101,
    ) -> None:
        self.inputs = tuple(inputs)
        self.outputs = tuple(outputs)
        self.n_points = check_int("n_points", n_points, 2)
        ante = np.asarray(rules.antecedents, dtype=np.int64)
        cons = np.asarray(rules.consequents, dtype=np.int64)
        if ante.ndim != 2 or ante.shape[1] != len(self.inputs):
            raise ParameterError(f"'antecedents' must have one column per input ({len(inputs)})")
        if cons.shape != (ante.shape[0], len(self.outputs)):
            raise ParameterError(f"'consequents' must have one column per output ({len(outputs)})")
        for k, var in enumerate(self.inputs):
            _check_indices(ante[:, k], len(var.terms), var.name)
        for m, var in enumerate(self.outputs):
            _check_indices(cons[:, m], len(var.terms), var.name)
        self._antecedents = ante
        self._low = np.array([v.low for v in self.inputs])
        self._high = np.array([v.high for v in self.inputs])
        self._universes = [np.linspace(v.low, v.high, self.n_points) for v in self.outputs]
        self._sampled_sets = [v.memberships(u).T for v, u in zip(self.outputs, self._universes,
                                                                 strict=True)]
        self._groups = [_group_rules(cons[:, m]) for m in range(len(self.outputs))]

    def _firing(self, xs: NDArray[np.float64]) -> NDArray[np.float64]:
        """Rule firing strengths, the min of the antecedent degrees: (N, n_rules)."""
        firing = np.ones((xs.shape[0], self._antecedents.shape[0]))
        for k, var in enumerate(self.inputs):
            degrees = var.memberships(xs[:, k])
            firing = np.minimum(firing, degrees[:, self._antecedents[:, k]])
        return firing

    def aggregate(self, x: ArrayLike) -> list[NDArray[np.float64]]:
        """Aggregated output fuzzy sets sampled on the output universes: one (N, n_points)
        array per output (min implication, max aggregation)."""
        return self._aggregate(self._as_batch(x))

    def _aggregate(self, xs: NDArray[np.float64]) -> list[NDArray[np.float64]]:
        firing = self._firing(xs)
        aggregated = []
        for (order, starts, used), sampled in zip(self._groups, self._sampled_sets, strict=True):
            strength = np.maximum.reduceat(firing[:, order], starts, axis=1)
            sets = sampled[used]
            if xs.shape[0] < _SET_BY_SET:
                mu = np.minimum(strength[:, :, None], sets[None, :, :]).max(axis=1)
            else:
                # the same max over the sets of min(strength, set), one set at a time: two
                # (N, points) arrays instead of an (N, sets, points) one
                mu = np.minimum(strength[:, :1], sets[0])
                clipped = np.empty_like(mu)
                for k in range(1, len(sets)):
                    np.minimum(strength[:, k:k + 1], sets[k], out=clipped)
                    np.maximum(mu, clipped, out=mu)
            aggregated.append(mu)
        return aggregated

    def evaluate(self, x: ArrayLike) -> NDArray[np.float64]:
        """Crisp outputs for inputs ``x``: shape (n_inputs,) -> (n_outputs,),
        (N, n_inputs) -> (N, n_outputs)."""
        single = np.ndim(x) == 1
        xs = self._as_batch(x)
        out = np.empty((xs.shape[0], len(self.outputs)))
        for m, (mu, universe, var) in enumerate(
            zip(self._aggregate(xs), self._universes, self.outputs, strict=True)
        ):
            out[:, m] = centroid(universe, mu, fallback=0.5 * (var.low + var.high))
        return out[0] if single else out

    def _as_batch(self, x: ArrayLike) -> NDArray[np.float64]:
        xs = np.atleast_2d(np.asarray(x, dtype=float))
        if xs.ndim != 2 or xs.shape[1] != len(self.inputs):
            raise ParameterError(
                f"fuzzy inputs must have {len(self.inputs)} columns "
                f"({', '.join(v.name for v in self.inputs)}), got shape {np.shape(x)}"
            )
        if not np.all(np.isfinite(xs)):
            raise ParameterError("fuzzy inputs must be finite")
        return np.minimum(np.maximum(xs, self._low), self._high)


def centroid(
    universe: NDArray[np.float64], mu: NDArray[np.float64], fallback: float
) -> NDArray[np.float64]:
    """Discrete centroid ``sum(mu y) / sum(mu)`` along the last axis; ``fallback`` where
    ``mu`` is all zero."""
    weight = mu.sum(axis=-1)
    moment = mu @ universe
    safe = np.where(weight > 0.0, weight, 1.0)
    return np.where(weight > 0.0, moment / safe, fallback)


def _group_rules(
    consequents: NDArray[np.int64],
) -> tuple[NDArray[np.int64], NDArray[np.int64], NDArray[np.int64]]:
    """Rule order grouping rules by consequent set, each group's start, and the sets used:
    the strongest firing per used set is then one ``maximum.reduceat``."""
    order = np.argsort(consequents, kind="stable")
    used, starts = np.unique(consequents[order], return_index=True)
    if used.size == 0:
        raise ParameterError("the rule base is empty")
    return order, starts, used


def _check_indices(indices: NDArray[np.int64], n_sets: int, name: str) -> None:
    if indices.size and (indices.min() < 0 or indices.max() >= n_sets):
        raise ParameterError(f"rule refers to a set of '{name}' outside 0..{n_sets - 1}")
