"""Every import of every package is declared: in its setup.py (PyPI) and package.xml (rosdep).

The imports are read from the packages' sources (not their tests); each third-party module
must be in MODULES with its PyPI distribution and rosdep key, so a new dependency fails here
until it is declared everywhere, requirements-ros.txt included.
"""

from __future__ import annotations

import ast
import re
import sys
import xml.etree.ElementTree as ElementTree
from importlib import metadata
from pathlib import Path

import pytest
from packaging.requirements import Requirement

REPO = Path(__file__).resolve().parents[1]
PACKAGES = ('src/dsm_runtime', 'src/dsm_sim', 'src/dsm_control', 'src/dsm_bringup', 'src/dsm_cfd',
            'examples/dsm_example_controller')
WORKSPACE = {Path(p).name for p in PACKAGES} | {'dsm_interfaces'}
# module -> (PyPI distribution or None where only ROS ships it, rosdep key)
MODULES = {
    'numpy': ('numpy', 'python3-numpy'),
    'scipy': ('scipy', 'python3-scipy'),
    'numba': ('numba', 'python3-numba'),
    'yaml': ('PyYAML', 'python3-yaml'),
    'matplotlib': ('matplotlib', 'python3-matplotlib'),
    'zstandard': ('zstandard', 'python3-zstandard'),
    'lz4': ('lz4', 'python3-lz4'),
    'joblib': ('joblib', 'python3-joblib'),
    'rosbags': ('rosbags', 'python3-rosbags-pip'),  # rosdep/dsm.yaml
    'mcap': ('mcap', 'python3-mcap-pip'),
    'cyclonedds': ('cyclonedds', 'python3-cyclonedds-pip'),
    'PIL': ('Pillow', 'python3-pil'),
    'foxglove': ('foxglove-sdk', 'python3-foxglove-sdk-pip'),  # rosdep/dsm.yaml
    'dask': ('dask', 'python3-dask-pip'),  # rosdep/dsm.yaml (no rosdistro key)
    'distributed': ('distributed', 'python3-distributed-pip'),
    'rclpy': (None, 'rclpy'),
    'launch': (None, 'launch'),
    'launch_ros': (None, 'launch_ros'),
    'ament_index_python': (None, 'ament_index_python'),
    'xarray': ('xarray', 'python3-xarray-pip'),  # rosdep/dsm.yaml; setup.py extra 'rao'
    'capytaine': ('capytaine', 'python3-capytaine-pip'),  # rosdep/dsm.yaml; extra 'rao'
}
# modules imported only where an optional feature needs them: declared in a setup.py extra
OPTIONAL = {'xarray': 'rao', 'capytaine': 'rao'}


def imported_modules(package: Path) -> set[str]:
    """Top-level modules imported anywhere in the package's sources (not setup.py, tests)."""
    found = set()
    for path in package.rglob('*.py'):
        if 'test' in path.relative_to(package).parts or path.name == 'setup.py':
            continue
        for node in ast.walk(ast.parse(path.read_text(encoding='utf-8'))):
            if isinstance(node, ast.Import):
                found |= {alias.name.partition('.')[0] for alias in node.names}
            elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
                found.add(node.module.partition('.')[0])
    return {m for m in found if m not in sys.stdlib_module_names}


def exec_depends(package: Path) -> set[str]:
    root = ElementTree.parse(package / 'package.xml').getroot()
    return {e.text for tag in ('exec_depend', 'depend') for e in root.iter(tag)}


def install_requires(name: str, extra: str | None = None) -> dict[str, Requirement]:
    """The distribution's requirements: the plain ones, or those of one extra."""
    requirements = [Requirement(r) for r in metadata.requires(name) or []]
    if extra is None:
        return {r.name.lower(): r for r in requirements if not r.marker}
    return {r.name.lower(): r for r in requirements
            if r.marker and r.marker.evaluate({'extra': extra})}


@pytest.mark.parametrize('package', PACKAGES, ids=lambda p: Path(p).name)
def test_every_import_is_declared(package: str) -> None:
    path = REPO / package
    modules = imported_modules(path) - {path.name}
    unknown = modules - set(MODULES) - WORKSPACE
    assert not unknown, f'{package}: imports {sorted(unknown)}: add them to MODULES'
    depends = exec_depends(path)
    requires = install_requires(path.name)
    for module in sorted(modules):
        pypi, key = MODULES.get(module, (module if module != 'dsm_interfaces' else None,
                                         module))
        assert key in depends, f'{package}/package.xml: no <exec_depend>{key}</exec_depend>'
        if pypi is not None and module in OPTIONAL:
            extra = OPTIONAL[module]
            assert pypi.lower() in install_requires(path.name, extra), (
                f"{package}/setup.py: {pypi} not in extras_require['{extra}']")
        elif pypi is not None:
            assert pypi.lower() in requires, f'{package}/setup.py: {pypi} not in install_requires'


def test_requirements_ros_lists_the_pypi_dependencies_with_the_same_ranges() -> None:
    listed = {}
    for line in (REPO / 'requirements-ros.txt').read_text().splitlines():
        line = re.sub(r'#.*', '', line).strip()
        if line:
            requirement = Requirement(line)
            listed[requirement.name.lower()] = requirement
    ros_only = {pypi.lower() for pypi, _ in MODULES.values() if pypi} - {'cyclonedds'}
    for package in PACKAGES:
        for name, requirement in install_requires(Path(package).name).items():
            if name in ros_only:
                assert name in listed, f'requirements-ros.txt: {requirement} missing'
                assert listed[name].specifier == requirement.specifier, (
                    f'requirements-ros.txt: {listed[name]} but {package}: {requirement}')
