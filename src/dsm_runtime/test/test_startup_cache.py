"""The start-up cache: computed once, read back for equal arguments and code, off on request."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest

from dsm_runtime.startup_cache import memo, source_digest

CALLS: list[float] = []


def square(x: np.ndarray, *, offset: float = 0.0) -> np.ndarray:
    CALLS.append(offset)
    return x * x + offset


@pytest.fixture
def cache(tmp_path: Path, monkeypatch) -> Path:
    monkeypatch.setenv('DSM_CACHE_DIR', str(tmp_path / 'cache'))
    CALLS.clear()
    return tmp_path / 'cache'


def test_equal_arguments_are_read_back_and_others_computed(cache: Path) -> None:
    x = np.arange(4.0)
    first = memo()(square)(x, offset=1.0)
    again = memo()(square)(x.copy(), offset=1.0)  # a new process's decorator, equal input
    assert np.array_equal(first, x * x + 1.0) and np.array_equal(again, first)
    assert CALLS == [1.0]
    assert np.array_equal(memo()(square)(x, offset=2.0), x * x + 2.0)
    assert np.array_equal(memo()(square)(x + 1.0, offset=2.0), (x + 1.0) ** 2 + 2.0)
    assert CALLS == [1.0, 2.0, 2.0]
    assert cache.is_dir()


def test_an_empty_cache_dir_turns_it_off_and_an_unwritable_one_is_no_cache(
        tmp_path: Path, monkeypatch) -> None:
    monkeypatch.setenv('DSM_CACHE_DIR', '')
    assert memo() is None
    blocker = tmp_path / 'file'
    blocker.write_text('')
    monkeypatch.setenv('DSM_CACHE_DIR', str(blocker / 'cache'))
    assert memo() is None


def test_the_digest_follows_the_package_source(tmp_path: Path, monkeypatch) -> None:
    package = tmp_path / 'cachedpkg'
    (package / 'sub').mkdir(parents=True)
    (package / '__init__.py').write_text('')
    (package / 'sub' / '__init__.py').write_text('')
    (package / 'sub' / 'work.py').write_text('def f():\n    return 1\n')
    monkeypatch.syspath_prepend(str(tmp_path))
    from cachedpkg.sub.work import f

    before = source_digest(f)
    assert source_digest(f) == before
    (package / 'helper.py').write_text('K = 2\n')  # any file of the package counts
    assert source_digest(f) != before
    monkeypatch.delitem(sys.modules, 'cachedpkg')
    monkeypatch.delitem(sys.modules, 'cachedpkg.sub')
    monkeypatch.delitem(sys.modules, 'cachedpkg.sub.work')
