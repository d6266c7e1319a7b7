"""The built-in runtime: the slice of the rclpy (ROS 2 Jazzy) API the project's nodes use.

Same module names and signatures as rclpy: ``init``, ``shutdown``, ``spin``, ``node.Node``,
``qos``, ``time``, ``duration``, ``clock``, ``parameter``, ``executors``, ``serialization``,
``logging``, ``exceptions``, ``task``, ``event_handler``. Messages travel over the transport
chosen by ``DSM_TRANSPORT`` (dds by default, or inprocess).
"""

from __future__ import annotations

from . import (
    callback_groups,
    clock,
    clock_type,
    context,
    duration,
    event_handler,
    exceptions,
    executors,
    logging,
    node,
    parameter,
    publisher,
    qos,
    serialization,
    signals,
    subscription,
    task,
    time,
    timer,
    utilities,
)
from .context import Context, get_default_context
from .executors import Executor, SingleThreadedExecutor
from .node import Node
from .signals import SignalHandlerOptions
from .task import Future

__all__ = [
    'Context', 'Future', 'Node', 'SignalHandlerOptions', 'callback_groups', 'clock',
    'clock_type', 'context', 'create_node', 'duration', 'event_handler', 'exceptions',
    'executors', 'get_default_context', 'get_global_executor', 'init', 'logging', 'node', 'ok',
    'parameter', 'publisher', 'qos', 'serialization', 'shutdown', 'signals', 'spin', 'spin_once',
    'spin_until_future_complete', 'subscription', 'task', 'time', 'timer', 'try_shutdown',
    'utilities',
]

_GLOBAL_EXECUTOR: list[Executor] = []


def _on_signal() -> None:
    for ctx in context.all_contexts():
        ctx.request_shutdown()


def init(*, args: list[str] | None = None, context: Context | None = None,
         domain_id: int | None = None,
         signal_handler_options: SignalHandlerOptions | None = None) -> None:
    """Initialize a context (the default one unless given): parse args, open the transport."""
    ctx = get_default_context() if context is None else context
    ctx.init(args, domain_id=domain_id)
    options = SignalHandlerOptions.ALL if signal_handler_options is None else \
        signal_handler_options
    if options != SignalHandlerOptions.NO:
        signals.install_signal_handlers(options, _on_signal)


def shutdown(*, context: Context | None = None, uninstall_handlers: bool | None = None) -> None:
    """Shut down a context; RuntimeError if it is not initialized or already shut down."""
    ctx = get_default_context() if context is None else context
    try:
        ctx.shutdown()
    finally:
        _after_shutdown(uninstall_handlers)


def try_shutdown(*, context: Context | None = None,
                 uninstall_handlers: bool | None = None) -> None:
    """Shut down a context if it is not already."""
    ctx = get_default_context() if context is None else context
    ctx.try_shutdown()
    _after_shutdown(uninstall_handlers)


def _after_shutdown(uninstall_handlers: bool | None) -> None:
    if uninstall_handlers or (uninstall_handlers is None
                              and not any(c.ok() for c in context.all_contexts())):
        signals.uninstall_signal_handlers()
    if _GLOBAL_EXECUTOR and not _GLOBAL_EXECUTOR[0].context.ok():
        _GLOBAL_EXECUTOR.clear()


def ok(*, context: Context | None = None) -> bool:
    """True while the context is initialized and not shut down."""
    return (get_default_context() if context is None else context).ok()


def get_global_executor() -> Executor:
    """The executor ``spin`` uses when none is given."""
    if not _GLOBAL_EXECUTOR:
        _GLOBAL_EXECUTOR.append(SingleThreadedExecutor())
    return _GLOBAL_EXECUTOR[0]


def create_node(node_name: str, *, context: Context | None = None,
                cli_args: list[str] | None = None, namespace: str | None = None,
                use_global_arguments: bool = True, enable_rosout: bool = True,
                start_parameter_services: bool = True,
                parameter_overrides: list | None = None,
                allow_undeclared_parameters: bool = False,
                automatically_declare_parameters_from_overrides: bool = False,
                enable_logger_service: bool = False) -> Node:
    """Create a Node."""
    return Node(node_name, context=context, cli_args=cli_args, namespace=namespace,
                use_global_arguments=use_global_arguments, enable_rosout=enable_rosout,
                start_parameter_services=start_parameter_services,
                parameter_overrides=parameter_overrides,
                allow_undeclared_parameters=allow_undeclared_parameters,
                automatically_declare_parameters_from_overrides=(
                    automatically_declare_parameters_from_overrides),
                enable_logger_service=enable_logger_service)


def spin_once(node: Node, *, executor: Executor | None = None,
              timeout_sec: float | None = None) -> None:
    """Run at most one callback of the node."""
    executor = get_global_executor() if executor is None else executor
    try:
        executor.add_node(node)
        executor.spin_once(timeout_sec=timeout_sec)
    finally:
        executor.remove_node(node)


def spin(node: Node, executor: Executor | None = None) -> None:
    """Run the node's callbacks until its context shuts down."""
    executor = get_global_executor() if executor is None else executor
    try:
        executor.add_node(node)
        while executor.context.ok():
            executor.spin_once()
    finally:
        executor.remove_node(node)


def spin_until_future_complete(node: Node, future: Future, executor: Executor | None = None,
                               timeout_sec: float | None = None) -> None:
    """Run the node's callbacks until the future is done or the timeout passes."""
    executor = get_global_executor() if executor is None else executor
    try:
        executor.add_node(node)
        executor.spin_until_future_complete(future, timeout_sec)
    finally:
        executor.remove_node(node)
