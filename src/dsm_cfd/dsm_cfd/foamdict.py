"""Python values as OpenFOAM dictionary text (the syntax of v1912's system/, constant/ and 0/
files).

Mapping: a dict is a dictionary (``key value;`` entries, ``key { ... }`` sub-dictionaries);
a tuple is an inline list ``(a b c)`` (vectors, levels); a list is a list written one item a
line (vertices, blocks, boundary, features); a str is written as it is (words and several
tokens such as ``Gauss linear``); :class:`Quoted` is a double-quoted string (file names,
regular-expression keys); bool is ``true``/``false``; numbers in the shortest exact form;
a key starting with '#' is a directive (``#include "meshQualityDict"``, no semicolon).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

INDENT = '    '
KEY_WIDTH = 16

@dataclass(frozen=True)
class Quoted:
    """A double-quoted string: ``"motorBike.eMesh"``, ``"(body|seabed).*"``."""

    text: str

    def __str__(self) -> str:
        if '"' in self.text or '\n' in self.text:
            raise ValueError(f'a quoted OpenFOAM string cannot hold {self.text!r}')
        return f'"{self.text}"'


@dataclass(frozen=True)
class Named:
    """A list item that is a named dictionary: ``inlet { type patch; ... }``."""

    name: str
    entries: Mapping[Key, Value]


Value = str | int | float | bool | Quoted | Named | tuple | list | Mapping
Key = str | Quoted
Entries = dict[Key, Value]

def number(value: float) -> str:
    """A finite number, shortest round-trip form (1e-05, 0.1, 12)."""
    if isinstance(value, bool):
        raise TypeError('a bool is not a number here')
    if isinstance(value, int):
        return str(value)
    if not math.isfinite(value):
        raise ValueError(f'OpenFOAM dictionaries hold finite numbers, got {value!r}')
    if value == int(value) and abs(value) < 1e15:
        return str(int(value))
    short = f'{value:.15g}'
    return short if float(short) == value else repr(float(value))


def uniform(value: float | Sequence[float]) -> str:
    """A uniform field value: ``uniform 0`` or ``uniform (1 0 0)``."""
    return f'uniform {inline(value)}'


def inline(value: Value) -> str:
    """A value on one line: numbers, words, quoted strings and nested inline lists."""
    if isinstance(value, bool):
        return 'true' if value else 'false'
    if isinstance(value, int | float):
        return number(value)
    if isinstance(value, str):
        return value
    if isinstance(value, Quoted):
        return str(value)
    if isinstance(value, tuple | list):
        return '(' + ' '.join(inline(item) for item in value) + ')'
    raise TypeError(f'{type(value).__name__} cannot be written on one line')


def entries(mapping: Mapping[Key, Value], depth: int = 0) -> list[str]:
    """The lines of the entries of a dictionary at ``depth`` levels of indentation."""
    lines: list[str] = []
    pad = INDENT * depth
    for key, value in mapping.items():
        name = str(key)
        if name.startswith('#'):  # a directive: #include "meshQualityDict"
            lines.append(f'{pad}{name} {inline(value)}')
        elif isinstance(value, Mapping):
            lines += [f'{pad}{name}', f'{pad}{{', *entries(value, depth + 1), f'{pad}}}']
        elif isinstance(value, list):
            lines += [f'{pad}{name}', f'{pad}(', *_items(value, depth + 1), f'{pad});']
        else:
            lines.append(f'{pad}{name:<{KEY_WIDTH - 1}} {inline(value)};')
    return lines


def _items(items: list, depth: int) -> list[str]:
    lines: list[str] = []
    pad = INDENT * depth
    for item in items:
        if isinstance(item, Named):
            lines += [f'{pad}{item.name}', f'{pad}{{', *entries(item.entries, depth + 1),
                      f'{pad}}}']
        elif isinstance(item, Mapping):
            lines += [f'{pad}{{', *entries(item, depth + 1), f'{pad}}}']
        else:
            lines.append(pad + inline(item))
    return lines


def foam_file(object_name: str, body: Mapping[Key, Value], foam_class: str = 'dictionary',
              location: str | None = None) -> str:
    """A whole file: the ``FoamFile`` header, then ``body``'s entries."""
    header: Entries = {'version': 2.0, 'format': 'ascii', 'class': foam_class}
    if location is not None:
        header['location'] = Quoted(location)
    header['object'] = object_name
    lines = ['/* written by dsm_cfd (dsm cfd) */', *entries({'FoamFile': header}), '',
             *entries(body), '']
    return '\n'.join(lines)
