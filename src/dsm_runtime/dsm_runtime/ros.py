"""The one import of every node module: real rclpy when it imports, else the built-in runtime.

    from dsm_runtime.ros import rclpy, msgs
    class SimNode(rclpy.node.Node): ...
    Odometry = msgs.nav_msgs.Odometry

``DSM_RUNTIME`` = auto (default) | rclpy | builtin forces the choice. In auto, rclpy not
being installed selects the built-in runtime; an installed rclpy that fails to import is an
error (never a silent fallback from a broken ROS install). ``RUNTIME`` is 'rclpy' or
'builtin'. The choice is printed once to stderr: on ROS when this module is imported, for
the built-in runtime at ``rclpy.init`` (with its transport and domain).
"""

from __future__ import annotations

import importlib
import os
import sys
from types import ModuleType

from dsm_runtime.errors import RuntimeConfigError

__all__ = ['QUIET_PUBLISHER_EVENTS', 'RUNTIME', 'DurabilityPolicy', 'Duration', 'HistoryPolicy',
           'Node', 'Parameter', 'QoSProfile', 'ReliabilityPolicy', 'Time', 'msgs', 'rclpy']

RCLPY_SUBMODULES = ('node', 'qos', 'time', 'duration', 'clock', 'parameter', 'executors',
                    'serialization', 'logging', 'exceptions', 'task', 'signals',
                    'event_handler')
CHOICES = ('auto', 'rclpy', 'builtin')


class RosMessagePackages:
    """``msgs`` on ROS: ``msgs.nav_msgs`` is the rosidl-generated ``nav_msgs.msg`` module."""

    def __getattr__(self, package: str) -> ModuleType:
        if package.startswith('__'):
            raise AttributeError(package)
        try:
            return importlib.import_module(f'{package}.msg')
        except ModuleNotFoundError as exc:
            raise AttributeError(f"no message package '{package}' ({exc})") from None


def _import_rclpy() -> ModuleType:
    module = importlib.import_module('rclpy')
    for name in RCLPY_SUBMODULES:
        importlib.import_module(f'rclpy.{name}')
    return module


def _select() -> tuple[str, ModuleType]:
    choice = os.environ.get('DSM_RUNTIME', '').strip().lower() or 'auto'
    if choice not in CHOICES:
        raise RuntimeConfigError(
            f"DSM_RUNTIME must be one of {', '.join(CHOICES)}, got '{choice}'")
    if choice != 'builtin':
        try:
            return 'rclpy', _import_rclpy()
        except ModuleNotFoundError as exc:
            if choice == 'rclpy' or exc.name != 'rclpy':
                raise RuntimeConfigError(
                    f'rclpy cannot be imported ({exc}); source a ROS 2 Jazzy setup, or set '
                    'DSM_RUNTIME=builtin') from exc
        except Exception as exc:
            raise RuntimeConfigError(
                f'rclpy is installed but fails to import ({type(exc).__name__}: {exc}); fix '
                'the ROS installation, or set DSM_RUNTIME=builtin') from exc
    from dsm_runtime import rclpy_compat
    return 'builtin', rclpy_compat


RUNTIME, rclpy = _select()

if RUNTIME == 'rclpy':
    msgs = RosMessagePackages()
    print(f"[dsm] runtime: rclpy, rmw: {os.environ.get('RMW_IMPLEMENTATION') or 'default'}, "
          f"domain: {os.environ.get('ROS_DOMAIN_ID') or 0}", file=sys.stderr)
else:
    from dsm_runtime.messages import MessagePackages
    msgs = MessagePackages()

Node = rclpy.node.Node
QoSProfile = rclpy.qos.QoSProfile
ReliabilityPolicy = rclpy.qos.ReliabilityPolicy
DurabilityPolicy = rclpy.qos.DurabilityPolicy
HistoryPolicy = rclpy.qos.HistoryPolicy
Parameter = rclpy.parameter.Parameter
Time = rclpy.time.Time
Duration = rclpy.duration.Duration
# ``event_callbacks`` of the nodes' publishers: without rclpy's default handlers of the
# incompatible-QoS and incompatible-type events. On rclpy each handler is a waitable that
# every spin of the executor visits, two per publisher (the simulator's twelve publishers
# made 24 of its waitables); the subscription at the other end of a mismatch still warns.
QUIET_PUBLISHER_EVENTS = rclpy.event_handler.PublisherEventCallbacks(use_default_callbacks=False)
