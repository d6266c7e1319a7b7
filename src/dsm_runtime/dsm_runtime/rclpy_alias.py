"""Code written against plain rclpy, run on the built-in runtime.

After ``install()``, ``rclpy`` and ``rclpy.<sub>`` are the built-in runtime
(:mod:`dsm_runtime.rclpy_compat`), and an import hook makes ``<pkg>.msg`` (``std_msgs``,
``nav_msgs``, ``dsm_interfaces``, ...) a module of the built-in message classes, so that a
user's node with ``import rclpy`` and ``from dsm_interfaces.msg import TrackCommand`` runs
unchanged where ROS is not installed (``dsm exec``, ``dsm run --inprocess --node``).
"""

from __future__ import annotations

import importlib.abc
import importlib.machinery
import sys
from types import ModuleType

RUNTIME_PACKAGE = 'dsm_runtime.rclpy_compat'


class _MessageLoader(importlib.abc.Loader):
    """``<pkg>`` as an empty package, ``<pkg>.msg`` as the package's message classes."""

    def create_module(self, spec: importlib.machinery.ModuleSpec) -> ModuleType:
        module = ModuleType(spec.name)
        package, _, sub = spec.name.partition('.')
        if sub:
            from dsm_runtime.messages import MessagePackage

            classes = MessagePackage(package)
            module.__getattr__ = classes.__getattr__  # PEP 562: classes built on first use
        else:
            module.__path__ = []
        return module

    def exec_module(self, module: ModuleType) -> None:
        """The module is complete once created."""


class MessagePackageFinder(importlib.abc.MetaPathFinder):
    """Resolves ``<pkg>`` and ``<pkg>.msg`` imports to the built-in message classes."""

    def __init__(self) -> None:
        from dsm_runtime.messages import message_packages

        self.packages = message_packages()

    def find_spec(self, fullname: str, path: object = None,
                  target: object = None) -> importlib.machinery.ModuleSpec | None:
        head, _, tail = fullname.partition('.')
        if head in self.packages and tail in ('', 'msg'):
            return importlib.machinery.ModuleSpec(fullname, _MessageLoader(),
                                                  is_package=not tail)
        return None


def install() -> None:
    """Make ``rclpy`` and its submodules the built-in runtime's, and put the message-package
    hook first on sys.meta_path (once); imports made before stay as they are."""
    from dsm_runtime import rclpy_compat

    sys.modules['rclpy'] = rclpy_compat
    for name, module in vars(rclpy_compat).items():
        if isinstance(module, ModuleType) and module.__name__.startswith(RUNTIME_PACKAGE):
            sys.modules[f'rclpy.{name}'] = module
    if not any(isinstance(finder, MessagePackageFinder) for finder in sys.meta_path):
        sys.meta_path.insert(0, MessagePackageFinder())
