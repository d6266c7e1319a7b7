"""Input checking for the control library: every failure names the offending parameter."""

from __future__ import annotations

import dataclasses
import math
import numbers
from collections.abc import Callable, Mapping
from typing import Any, TypeVar

T = TypeVar("T")


class ParameterError(ValueError):
    """A control parameter or controller input is missing, of the wrong kind or out of range."""


@dataclasses.dataclass(frozen=True)
class Rule:
    """A named condition on a finite number, e.g. ``Rule("> 0", lambda v: v > 0)``."""

    text: str
    holds: Callable[[float], bool]


def above(bound: float, inclusive: bool = False) -> Rule:
    """``value > bound`` (or ``>=`` when ``inclusive``)."""
    if inclusive:
        return Rule(f">= {bound}", lambda v: v >= bound)
    return Rule(f"> {bound}", lambda v: v > bound)


def between(low: float, high: float) -> Rule:
    """``low <= value <= high``."""
    return Rule(f"in [{low}, {high}]", lambda v: low <= v <= high)


def check(name: str, value: Any, rule: Rule | None = None) -> float:
    """Return ``value`` as a finite float satisfying ``rule``; otherwise raise naming ``name``."""
    if value.__class__ is float:  # the usual case, without the slower numbers.Real look-up
        number = value
    elif isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise ParameterError(f"'{name}' must be a number, got {value!r}")
    else:
        number = float(value)
    if not math.isfinite(number):
        raise ParameterError(f"'{name}' must be finite, got {value!r}")
    if rule is not None and not rule.holds(number):
        raise ParameterError(f"'{name}' must be {rule.text}, got {value!r}")
    return number


def check_int(name: str, value: Any, minimum: int) -> int:
    """Return ``value`` if it is a whole number >= ``minimum``; otherwise raise naming ``name``."""
    if isinstance(value, bool) or not isinstance(value, numbers.Integral) or value < minimum:
        raise ParameterError(f"'{name}' must be a whole number >= {minimum}, got {value!r}")
    return int(value)


def check_bool(name: str, value: Any) -> bool:
    """Return ``value`` if it is a bool; otherwise raise naming ``name``."""
    if not isinstance(value, bool):
        raise ParameterError(f"'{name}' must be true or false, got {value!r}")
    return value


def check_choice(name: str, value: Any, choices: tuple[str, ...]) -> str:
    """Return ``value`` if it is one of ``choices``; otherwise raise naming ``name``."""
    if value not in choices:
        raise ParameterError(f"'{name}' must be one of {choices}, got {value!r}")
    return str(value)


def from_mapping(cls: type[T], values: Mapping[str, Any]) -> T:
    """Build the parameter dataclass ``cls`` from ``values``, rejecting unknown keys by name."""
    if not isinstance(values, Mapping):
        raise ParameterError(f"{cls.__name__} needs a mapping, got {type(values).__name__}")
    known = {f.name for f in dataclasses.fields(cls)}  # type: ignore[arg-type]
    unknown = sorted(set(values) - known)
    if unknown:
        raise ParameterError(
            f"unknown {cls.__name__} parameter(s): {', '.join(map(str, unknown))}; "
            f"known: {', '.join(sorted(known))}"
        )
    return cls(**values)
