"""Tests that run OpenFOAM's tools (marked ``openfoam``) are skipped, with the one-line
reason, where it is not installed."""

import shutil

import pytest


def pytest_collection_modifyitems(items: list[pytest.Item]) -> None:
    if shutil.which('simpleFoam') is not None:
        return
    skip = pytest.mark.skip(reason='OpenFOAM not installed: apt-get install openfoam')
    for item in items:
        if item.get_closest_marker('openfoam') is not None:
            item.add_marker(skip)
