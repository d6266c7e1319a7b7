"""The on-disk cache of a node's deterministic start-up work.

The fuzzy controllers' control surfaces and the riser's static equilibrium take about a
second each time a node starts, with the same inputs every mission of a study. ``memo()``
gives the decorator the libraries take (``memo=`` of ``ControlSurface``, ``MiningSystem``):
a function so decorated computes a result once and reads it back (joblib.Memory) on later
calls with equal arguments, and with equal source code of the function's package and equal
versions of Python, numpy and numba, so editing the library never serves a stale result.

``DSM_CACHE_DIR`` names the directory (default ``$XDG_CACHE_HOME/dsm``, or
``~/.cache/dsm``); set to '' it turns the cache off. It is kept under 512 MB, dropping the
least recently used results first; deleting the directory is always safe.
"""

from __future__ import annotations

import functools
import hashlib
import importlib.metadata
import os
import sys
from collections.abc import Callable
from pathlib import Path
from typing import Any, TypeVar

import joblib

F = TypeVar('F', bound=Callable[..., Any])
Memo = Callable[[F], F]

CACHE_ENV = 'DSM_CACHE_DIR'
SIZE_LIMIT = '512M'  # a control surface takes 1-3 MB, a riser's static solution 40 kB


def cache_dir() -> Path | None:
    """Where the cache lives, or None when ``DSM_CACHE_DIR`` is set empty (off)."""
    named = os.environ.get(CACHE_ENV)
    if named is not None:
        return Path(named).expanduser() if named else None
    base = os.environ.get('XDG_CACHE_HOME') or Path.home() / '.cache'
    return Path(base) / 'dsm'


def source_digest(func: Callable[..., Any]) -> str:
    """A digest of the source files of the package ``func`` belongs to (of its module, if
    that is no package) and of the versions of Python, numpy and numba."""
    top = sys.modules[func.__module__.partition('.')[0]]
    roots = [Path(root) for root in getattr(top, '__path__', ())]
    files = ([(path, path.relative_to(root)) for root in roots
              for path in sorted(root.rglob('*.py'))] if roots
             else [(Path(top.__file__), Path(top.__file__).name)])
    digest = hashlib.sha256(sys.version.encode())
    for name in ('numpy', 'numba'):
        try:
            digest.update(f'{name} {importlib.metadata.version(name)}'.encode())
        except importlib.metadata.PackageNotFoundError:
            digest.update(f'{name} absent'.encode())
    for path, name in files:
        digest.update(str(name).encode())
        digest.update(path.read_bytes())
    return digest.hexdigest()


def _call(func: Callable[..., Any], code: str, args: tuple, kwargs: dict) -> Any:
    """What the cache stores: ``func(*args, **kwargs)`` (``code``, the source digest, is
    part of the key)."""
    return func(*args, **kwargs)


def memo() -> Memo | None:
    """The caching decorator of this process's cache directory, or None when it is off."""
    location = cache_dir()
    if location is None:
        return None
    try:
        memory = joblib.Memory(location, verbose=0)
        memory.reduce_size(bytes_limit=SIZE_LIMIT)  # the least recently used go first
    except OSError:  # an unwritable place: no cache, the work is done each time
        return None
    cached = memory.cache(_call)

    def decorate(func: F) -> F:
        code = source_digest(func)

        @functools.wraps(func)
        def call(*args: Any, **kwargs: Any) -> Any:
            return cached(func, code, args, kwargs)
        return call  # type: ignore[return-value]
    return decorate
