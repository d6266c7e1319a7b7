"""Helpers shared by the project's nodes; they use only the public rclpy API.

``declare_dataclass`` declares one ROS parameter per field of a parameter dataclass (its
default as the parameter's default), reads the values back, and builds the dataclass, whose
own validation then names any bad value. ``run_node`` is the ``main()`` every node uses:
init, spin, a one-line error and a non-zero status on a configuration error, clean shutdown.
"""

from __future__ import annotations

import dataclasses
import sys
from collections.abc import Callable, Sequence
from typing import Any, TypeVar

from dsm_runtime.ros import rclpy

T = TypeVar('T')

EXIT_CONFIG_ERROR = 2


class NodeConfigError(ValueError):
    """A node's parameters are invalid; the message names the parameter."""


def _default(field: dataclasses.Field) -> Any:
    if field.default is not dataclasses.MISSING:
        return field.default
    if field.default_factory is not dataclasses.MISSING:
        return field.default_factory()
    raise NodeConfigError(f"parameter field '{field.name}' has no default")


def _coerce(default: Any, value: Any) -> Any:
    """The parameter's value in the type of the dataclass default (ROS has no tuples)."""
    if isinstance(default, float) and isinstance(value, int) and not isinstance(value, bool):
        return float(value)
    if isinstance(default, tuple) and isinstance(value, list | tuple):
        return tuple(_coerce(d, v) for d, v in zip(default, value, strict=False)) + tuple(
            value[len(default):])
    return value


def _is_record_tuple(value: Any) -> bool:
    return isinstance(value, tuple) and bool(value) and all(
        dataclasses.is_dataclass(v) for v in value)


def _declare(node: Any, name: str, default: Any) -> Any:
    try:
        value = node.declare_parameter(name, list(default) if isinstance(default, tuple)
                                       else default).value
    except Exception as exc:  # rclpy raises several unrelated types here
        raise NodeConfigError(str(exc)) from None
    return _coerce(default, value)


def _declare_records(node: Any, name: str, records: tuple) -> tuple:
    """A tuple of records as one array parameter per record field ('modules.buoyancy')."""
    columns = {}
    for field in dataclasses.fields(records[0]):
        column = tuple(getattr(r, field.name) for r in records)
        columns[field.name] = _declare(node, f'{name}.{field.name}', column)
    lengths = {len(v) for v in columns.values()}
    if len(lengths) != 1:
        sizes = ', '.join(f'{k}: {len(v)}' for k, v in columns.items())
        raise NodeConfigError(f"parameters '{name}.*' must be lists of one length ({sizes})")
    count = lengths.pop()
    kind = type(records[0])
    out = []
    for i in range(count):
        values = {k: v[i] for k, v in columns.items()}
        base = records[i] if i < len(records) else None
        out.append(dataclasses.replace(base, **values) if base else kind(**values))
    return tuple(out)


def _declare_fields(node: Any, prefix: str, cls: type, base: Any,
                    fixed: dict[str, Any]) -> dict[str, Any]:
    values: dict[str, Any] = {}
    for field in dataclasses.fields(cls):
        if field.name in fixed or not field.init:
            continue
        default = getattr(base, field.name) if base is not None else _default(field)
        name = f'{prefix}.{field.name}' if prefix else field.name
        if dataclasses.is_dataclass(default):
            sub = _declare_fields(node, name, type(default), default, {})
            values[field.name] = dataclasses.replace(default, **sub)
        elif _is_record_tuple(default):
            values[field.name] = _declare_records(node, name, default)
        elif default is None:
            text = _declare(node, name, '')
            values[field.name] = text or None
        else:
            values[field.name] = _declare(node, name, default)
    return values


def declare_dataclass(node: Any, prefix: str, cls: type[T], **fixed: Any) -> T:
    """Declare a ROS parameter per field of ``cls`` under ``prefix`` and build ``cls``.

    Nested dataclasses become dotted names (``riser.pump.mass``); a tuple of records becomes
    one list parameter per record field (``riser.modules.buoyancy: [42e3, 84e3]``); an
    optional (``None``) field is a string parameter where '' means None. Fields given in
    ``fixed`` are not declared. The dataclass validates the values and names a bad one.
    """
    try:
        values = _declare_fields(node, prefix, cls, None, fixed)
        return cls(**values, **fixed)
    except NodeConfigError:
        raise
    except (TypeError, ValueError) as exc:
        raise NodeConfigError(f'{exc}') from None


def run_node(factory: Callable[[], Any], args: Sequence[str] | None = None) -> int:
    """Init, build the node, spin until shutdown; return the process exit status."""
    rclpy.init(args=list(args) if args is not None else None)
    node = None
    status = 0
    try:
        node = factory()
        check_command_line_parameters(node, sys.argv if args is None else list(args))
        rclpy.spin(node)
        status = getattr(node, 'exit_status', 0)
    except NodeConfigError as exc:
        print(f'error: {exc}', file=sys.stderr)
        status = EXIT_CONFIG_ERROR
    except (KeyboardInterrupt, rclpy.executors.ExternalShutdownException):
        status = getattr(node, 'exit_status', 0)  # 0 as well when no node was built
    except Exception:
        if rclpy.ok():
            raise
        # stopped (Ctrl-C, SIGTERM) while the node was being built or between two waits of
        # the executor: rclpy refuses the rest of the construction, or the next wait set
        # (RCLError: the given context is not valid), on the shut-down context: a stop
        status = getattr(node, 'exit_status', 0)
    finally:
        if node is not None:
            node.destroy_node()
        rclpy.try_shutdown()
    return status


def check_command_line_parameters(node: Any, args: Sequence[str]) -> None:
    """Refuse a ``-p name:=value`` of this node's command line that names a parameter the node
    does not declare: rcl would ignore it, and a mistyped name would silently run with the
    default. Parameter files may hold more than one node reads and are not checked."""
    from dsm_runtime.arguments import parse_ros_args
    from dsm_runtime.errors import RuntimeConfigError

    try:
        assignments = parse_ros_args(list(args)).params
    except RuntimeConfigError as exc:
        raise NodeConfigError(str(exc)) from None
    name = node.get_name()
    for assignment in assignments:
        if assignment.node in (None, name) and not node.has_parameter(assignment.name):
            raise NodeConfigError(f"-p '{assignment.name}': node '{name}' has no parameter "
                                  f"'{assignment.name}'")


def latched_qos() -> Any:
    """Depth 1, transient local: what a late subscriber still gets (ROS 2's "latched")."""
    return rclpy.qos.QoSProfile(depth=1, durability=rclpy.qos.DurabilityPolicy.TRANSIENT_LOCAL)


def stamp_ns(msg: Any) -> int:
    """The header stamp of ``msg`` in integer nanoseconds."""
    return msg.header.stamp.sec * 1_000_000_000 + msg.header.stamp.nanosec


class ExactTimeSync:
    """Pair messages of several inputs that carry the same header stamp.

    The behaviour of message_filters' ExactTime policy: ``add(k, msg)`` stores the message of
    input ``k``; once every input has a message with one stamp, ``callback(*msgs)`` runs and
    everything older is dropped. Messages arrive in any order across inputs, so the result
    does not depend on the transport. At most ``queue_size`` stamps are kept waiting.
    """

    def __init__(self, inputs: int, callback: Callable[..., None], queue_size: int = 10) -> None:
        self._inputs = inputs
        self._callback = callback
        self._queue_size = queue_size
        self._pending: dict[int, list[Any]] = {}
        self.dropped = 0

    def add(self, index: int, msg: Any) -> None:
        stamp = stamp_ns(msg)
        pending = self._pending
        slot = pending.get(stamp)
        if slot is None:
            slot = pending[stamp] = [None] * self._inputs
        slot[index] = msg
        for m in slot:
            if m is None:  # an input of this stamp is still missing
                if len(pending) > self._queue_size:
                    del pending[min(pending)]
                    self.dropped += 1
                return
        if len(pending) == 1:
            pending.clear()  # the lockstep case: nothing older is waiting
        else:
            for old in [s for s in pending if s <= stamp]:
                if old != stamp:
                    self.dropped += 1
                del pending[old]
        self._callback(*slot)
