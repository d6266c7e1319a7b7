"""rclpy.executors: run timer, subscription and task callbacks of nodes, one at a time.

Each ``spin_once`` runs one ready callback: due timers first, then queued messages in
arrival order, then tasks. Timers on a clock following /clock fire when a received /clock
message moves the clock past their next call time.

Between callbacks the executor keeps, for each clock that drives one of its timers, the
earliest next call and the time the clock read then: while no clock has reached its earliest
call (or gone back), no timer can be due and the timers are not looked at one by one. A clock
on /clock reads the same until it is set, which counts up its version: it is not read, its
version is compared. A timer made, reset or given a new period wakes the executor, which
forgets these deadlines.

The context's lock guards the ready queue, the subscriptions' pending queues and these
deadlines; a delivery notifies only when a thread waits, so a callback ready at once costs one
lock round trip, a read of each running timer clock and no wake-up.
"""

from __future__ import annotations

import inspect
import time as _time
from collections.abc import Callable, Coroutine

from .clock import Clock
from .context import Context, get_default_context
from .subscription import Subscription
from .task import Future, Task
from .timer import Timer

__all__ = ['ConditionReachedException', 'Executor', 'ExternalShutdownException',
           'MultiThreadedExecutor', 'ShutdownException', 'SingleThreadedExecutor',
           'TimeoutException']


class ExternalShutdownException(Exception):  # noqa: N818 (rclpy's name)
    """Context has been shutdown."""


class ShutdownException(Exception):  # noqa: N818 (rclpy's name)
    """Signal that executor was shut down."""


class TimeoutException(Exception):  # noqa: N818 (rclpy's name)
    """Signal that a timeout occurred."""


class ConditionReachedException(Exception):  # noqa: N818 (rclpy's name)
    """Future has been completed."""


def _skip() -> None:
    """Nothing to run: the message was dropped (queue depth) or its subscription destroyed."""


# a callback to run and its arguments (a message's subscription and the message, or nothing)
_Work = tuple[Callable[..., object], tuple[object, ...]]
_SKIP: _Work = (_skip, ())
_WITH_INFO = Subscription.CallbackType.WithMessageInfo


class Executor:
    """Holds nodes and runs their callbacks within spin."""

    def __init__(self, *, context: Context | None = None) -> None:
        self._context = get_default_context() if context is None else context
        self._nodes: list[object] = []
        # id() of every node in _nodes (which keeps them alive, so no other object has one of
        # these ids): a membership test per message that neither walks the list nor hashes
        self._node_ids: set[int] = set()
        self._tasks: list[Task] = []
        self._is_shutdown = False
        # per clock of the last scan of the timers: (clock, its _version then, its _reader(),
        # earliest next call, its reading then); None: scan again
        self._deadlines: list[tuple[Clock, int, Callable[[], int] | None, int, int]] | None = \
            None

    @property
    def context(self) -> Context:
        return self._context

    def add_node(self, node: object) -> bool:
        """Add a node whose callbacks should be managed by this executor."""
        if node.context is not self._context:
            raise ValueError(f"node '{node.get_name()}' belongs to another context than the "
                             'executor')
        if node in self._nodes:
            return False
        self._nodes.append(node)
        self._node_ids.add(id(node))
        node.executor = self
        self.wake()
        return True

    def remove_node(self, node: object) -> None:
        """Stop managing this node's callbacks."""
        if node in self._nodes:
            self._nodes.remove(node)
            self._node_ids.discard(id(node))
            self.wake()

    def get_nodes(self) -> list[object]:
        return list(self._nodes)

    def wake(self) -> None:
        """Wake the executor from waiting (and look at every timer again)."""
        with self._context.ready_lock:  # the lock the timers are scanned under
            self._deadlines = None
            self._context.notify()

    def create_task(self, callback: Callable | Coroutine, *args: object,
                    **kwargs: object) -> Task:
        """Run a callable or coroutine inside spin."""
        task = Task(callback, args, kwargs, executor=self)
        self._tasks.append(task)
        self.wake()
        return task

    def shutdown(self, timeout_sec: float | None = None) -> bool:
        """Stop the executor and release its nodes."""
        self._is_shutdown = True
        for node in list(self._nodes):
            self.remove_node(node)
        self.wake()
        return True

    def spin(self) -> None:
        """Run callbacks until the context shuts down."""
        while self._context.ok() and not self._is_shutdown:
            self.spin_once()

    def spin_until_future_complete(self, future: Future,
                                   timeout_sec: float | None = None) -> None:
        """Run callbacks until the future is done, or the timeout passes."""
        future.add_done_callback(lambda _f: self.wake())
        if timeout_sec is None or timeout_sec < 0:
            while self._context.ok() and not future.done() and not self._is_shutdown:
                self.spin_once()
            return
        end = _time.monotonic() + timeout_sec
        while self._context.ok() and not future.done() and not self._is_shutdown:
            remaining = end - _time.monotonic()
            if remaining <= 0:
                return
            self.spin_once(timeout_sec=remaining)

    def spin_once(self, timeout_sec: float | None = None) -> None:
        """Wait for one ready callback (up to ``timeout_sec``; None = forever) and run it."""
        work = self._wait_for_ready(timeout_sec)
        if work is not None:
            callback, args = work
            callback(*args)

    def spin_once_until_future_complete(self, future: Future,
                                        timeout_sec: float | None = None) -> None:
        future.add_done_callback(lambda _f: self.wake())
        self.spin_once(timeout_sec)

    def _take_message(self) -> _Work | None:
        """The oldest queued message of this executor's nodes, to run; an entry of a destroyed
        subscription is dropped on the way (whichever executor meets it)."""
        ready = self._context.ready
        node_ids = self._node_ids
        for index, subscription in enumerate(ready):
            if id(subscription.node) in node_ids or not subscription.alive:
                del ready[index]  # at index 0 (the usual case) a popleft
                if not subscription.pending or not subscription.alive:
                    return _SKIP
                return self._run_subscription, (subscription, subscription.pending.popleft())
        return None

    def _run_subscription(self, subscription: Subscription, msg: object) -> None:
        if subscription.callback_type is _WITH_INFO:
            msg, received_ns = msg
            result = subscription.callback(msg, subscription.message_info(received_ns))
        else:
            result = subscription.callback(msg)
        if result is not None and inspect.iscoroutine(result):
            self._tasks.append(Task(result, executor=self))

    def _timer_may_be_due(self) -> bool:
        """Has a clock of the last scan changed (a ROS clock: its source or its /clock time),
        reached its earliest next call or gone back?"""
        for clock, version, read, due, seen in self._deadlines:
            if clock._version != version or (read is not None and not seen <= read() < due):
                return True
        return False

    def _timer_wait(self) -> float | None:
        """Wall seconds until a timer on a running clock may be due (None: no such timer; a
        clock on /clock moves with a delivery, which wakes the executor)."""
        waits = [(due - read()) / 1e9 for _clock, _version, read, due, _seen
                 in self._deadlines or () if read is not None]
        return min(waits) if waits else None

    def _scan_timers(self) -> Timer | None:
        """A timer due now, else None and the deadlines of the timers' clocks kept."""
        earliest: dict[Clock, tuple[int, int, int]] = {}
        for node in self._nodes:
            for timer in node.timers:
                clock = timer.clock
                version = clock._version  # before the reading: a change after it shows
                remaining = timer.ready_in_ns()
                if remaining is None:
                    continue
                if remaining <= 0:
                    self._deadlines = None  # it runs now: its next call moves
                    return timer
                now = clock._now_ns()
                first_version, due, _ = earliest.get(clock, (version, now + remaining, now))
                earliest[clock] = (first_version, min(due, now + remaining), now)
        self._deadlines = [(clock, version, clock._reader(), due, seen)
                           for clock, (version, due, seen) in earliest.items()]
        return None

    def _take_task(self) -> Task | None:
        self._tasks = [task for task in self._tasks if not task.done()]
        for task in self._tasks:
            if task.ready():
                return task
        return None

    def _wait_for_ready(self, timeout_sec: float | None) -> _Work | None:
        context = self._context
        if self._is_shutdown:
            return None
        if not context.ok():
            raise ExternalShutdownException()
        timed = timeout_sec is not None and timeout_sec >= 0
        end: float | None = None  # set at the first look that finds nothing to run
        looked = False  # at data a transport delivers only on a wait
        with context.ready_lock:
            while True:
                if self._deadlines is None or self._timer_may_be_due():
                    timer = self._scan_timers()
                    if timer is not None:
                        return timer.run, ()
                work = self._take_message()
                if work is not None:
                    return work
                task = self._take_task()
                if task is not None:
                    return task, ()
                wait = self._timer_wait()
                if timed:
                    if end is None:
                        end = _time.monotonic() + timeout_sec
                    remaining = end - _time.monotonic()
                    if remaining <= 0:
                        if looked:
                            return None
                        remaining = 0.0
                    wait = remaining if wait is None else min(wait, remaining)
                looked = True
                context.wait(wait)
                if self._is_shutdown:  # as rclpy: spin_once returns quietly
                    return None
                if not context.ok():
                    raise ExternalShutdownException()


class SingleThreadedExecutor(Executor):
    """Runs callbacks in the thread that calls spin."""

    def __init__(self, *, context: Context | None = None) -> None:
        super().__init__(context=context)


class MultiThreadedExecutor(Executor):
    """rclpy's multi-threaded executor; here callbacks run one at a time in the spin thread."""

    def __init__(self, num_threads: int | None = None, *,
                 context: Context | None = None) -> None:
        super().__init__(context=context)
        if num_threads is not None and num_threads <= 0:
            raise ValueError('num_threads must be greater than 0')
        self._num_threads = num_threads or 1
