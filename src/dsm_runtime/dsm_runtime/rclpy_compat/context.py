"""rclpy.context: an init/shutdown lifecycle holding the transport and the delivery queue.

Deliveries from the transport (possibly from other threads) are appended to the pending
queue of their subscription and announced in the context's ready queue, in arrival order;
executors take them from there, inside spin. A delivery wakes waiting executors only when one
waits: an executor that runs a ready callback at once needs no wake-up.
"""

from __future__ import annotations

import atexit
import os
import sys
import threading
import weakref
from collections import deque
from collections.abc import Callable

from dsm_runtime.arguments import RosArguments, parse_ros_args
from dsm_runtime.errors import RuntimeConfigError
from dsm_runtime.params_file import load_params_file
from dsm_runtime.transport import Transport, create_transport, transport_name_from_env

from . import logging as rcl_logging

_ANNOUNCED: list[str] = []
_ALL_CONTEXTS: weakref.WeakSet[Context] = weakref.WeakSet()


def domain_id_from_env() -> int:
    """``ROS_DOMAIN_ID`` (default 0), validated."""
    text = os.environ.get('ROS_DOMAIN_ID', '').strip()
    if not text:
        return 0
    try:
        value = int(text)
    except ValueError:
        raise RuntimeConfigError(f"ROS_DOMAIN_ID must be an integer, got '{text}'") from None
    return check_domain_id(value, 'ROS_DOMAIN_ID')


def check_domain_id(value: int, name: str = 'domain_id') -> int:
    """A DDS domain id in 0..232."""
    if not isinstance(value, int) or isinstance(value, bool) or not 0 <= value <= 232:
        raise RuntimeConfigError(f'{name} must be an integer in 0..232, got {value!r}')
    return value


# Python runs a signal handler (Ctrl-C) only between bytecodes, not during a wait in C: a
# wait in the transport lasts at most this long, then the executor looks again.
TRANSPORT_WAIT_S = 0.1


class Context:
    """Encapsulates the lifecycle of init and shutdown."""

    def __init__(self) -> None:
        self._lock = threading.RLock()
        self._initialized = False
        self._shutdown = False
        self._finalized = False
        self._callbacks: list[Callable[[], None]] = []
        self._domain_id = 0
        self.arguments = RosArguments()
        self.transport: Transport | None = None
        # guards ready, the subscriptions' pending queues and the executors' timer deadlines
        self.ready_lock = threading.RLock()
        self.wake = threading.Condition(self.ready_lock)
        self.ready: deque[object] = deque()
        # threads in wait(), counted under ready_lock: a notify finds them all, since a waiter
        # holds the lock from its last look at the queues until the wait releases it
        self._waiters = 0
        self._transport_waits = False  # the transport delivers only from wait_for_data
        self._transport_waiter = False  # a thread is in wait_for_data
        self.nodes: list[object] = []

    @property
    def handle(self) -> Context:
        return self

    def init(self, args: list[str] | None = None, *, initialize_logging: bool = True,
             domain_id: int | None = None) -> None:
        """Parse the ROS arguments and open the transport."""
        with self._lock:
            if self._initialized and not self._finalized:
                raise RuntimeError('Context.init() must only be called once')
            if self._finalized:  # shut down before: start afresh, as rclpy allows
                self._shutdown = self._finalized = False
                self.ready.clear()
                self.nodes.clear()
            arguments = parse_ros_args(args if args is not None else sys.argv)
            for path in arguments.params_files:  # report a bad file at init, as rcl does
                load_params_file(path)
            domain = domain_id_from_env() if domain_id is None else check_domain_id(domain_id)
            transport_name = transport_name_from_env()
            self.transport = create_transport(transport_name, domain_id=domain)
            self._transport_waits = self.transport.deliver_on_wait()
            self.arguments = arguments
            self._domain_id = domain
            self._initialized = True
            if initialize_logging:
                for logger, level in arguments.log_levels:
                    rcl_logging.set_logger_level(logger or '', level)
            _ALL_CONTEXTS.add(self)
        announcement = f'[dsm] runtime: builtin, transport: {transport_name}, domain: {domain}'
        if announcement not in _ANNOUNCED:
            _ANNOUNCED.append(announcement)
            print(announcement, file=sys.stderr, flush=True)

    def ok(self) -> bool:
        """True between init and shutdown."""
        return self._initialized and not self._shutdown

    def request_shutdown(self) -> None:
        """Mark shut down and wake the executors (safe in a signal handler)."""
        self._shutdown = True
        self.notify()

    def notify(self) -> None:
        """Wake every thread waiting for work (``wait``)."""
        with self.ready_lock:
            if self._waiters:
                self.wake.notify_all()
                if self._transport_waiter:
                    self.transport.interrupt()

    def wait(self, timeout: float | None) -> None:
        """Wait, holding ``wake``, for ``notify`` or at most ``timeout`` s (None: without
        limit; in the transport at most TRANSPORT_WAIT_S). One thread at a time waits in the
        transport when it delivers data only then (DDS: a waitset on the readers), and
        delivers what has arrived; the others wait for its ``deliver`` to notify them."""
        self._waiters += 1
        try:
            if not self._transport_waits or self._transport_waiter or self.transport is None:
                self.wake.wait(timeout)
                return
            self._transport_waiter = True
            state = self.wake._release_save()  # as Condition.wait: the lock, however deep
            slice_s = TRANSPORT_WAIT_S if timeout is None else min(max(timeout, 0.0),
                                                                    TRANSPORT_WAIT_S)
            try:
                self.transport.wait_for_data(round(slice_s * 1e9))
            finally:
                self.wake._acquire_restore(state)
                self._transport_waiter = False
        finally:
            self._waiters -= 1  # the lock is held again here

    def _finalize(self) -> None:
        with self._lock:
            if self._finalized or not self._initialized:
                return
            self._finalized = True
            callbacks, self._callbacks = self._callbacks, []
        for callback in callbacks:
            callback()
        for node in list(self.nodes):
            node.destroy_node()
        if self.transport is not None:
            self.transport.shutdown()

    def shutdown(self) -> None:
        """Shut down; RuntimeError if not initialized or already shut down."""
        with self._lock:
            if not self._initialized:
                raise RuntimeError('Context must be initialized before it can be shutdown')
            already = self._shutdown
            self.request_shutdown()
        self._finalize()
        if already:
            raise RuntimeError('rcl_shutdown already called on the given context')

    def try_shutdown(self) -> None:
        """Shut down if not already done."""
        if self._initialized:
            self.request_shutdown()
            self._finalize()

    def on_shutdown(self, callback: Callable[[], None]) -> None:
        """Call back on shutdown (immediately if already shut down)."""
        with self._lock:
            if not self._shutdown:
                self._callbacks.append(callback)
                return
        callback()

    def get_domain_id(self) -> int:
        """The DDS domain id of this context."""
        return self._domain_id

    def deliver(self, subscription: object, msg: object) -> None:
        """Queue one message for a subscription and wake the executors (any thread)."""
        pending = subscription.pending
        with self.ready_lock:
            # a ready entry per pending message: a full keep-last queue drops its oldest
            # message, whose entry the new one takes over
            if len(pending) != pending.maxlen:
                self.ready.append(subscription)
            pending.append(msg)
            if self._waiters:
                self.notify()


_DEFAULT: list[Context] = []


def get_default_context() -> Context:
    """The process-wide default context."""
    if not _DEFAULT:
        _DEFAULT.append(Context())
    return _DEFAULT[0]


def all_contexts() -> list[Context]:
    """Every context initialized in this process and still alive."""
    return list(_ALL_CONTEXTS)


@atexit.register
def _finalize_all() -> None:
    for context in all_contexts():
        context.try_shutdown()
