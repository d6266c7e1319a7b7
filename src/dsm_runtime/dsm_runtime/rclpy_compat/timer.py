"""rclpy.timer: periodic callbacks on a clock (system, steady or ROS / sim time)."""

from __future__ import annotations

import threading
from collections.abc import Callable

from .clock import Clock, follows_ros_time
from .duration import Duration


class Timer:
    """Calls back every period of its clock; missed periods are skipped, as in rcl."""

    def __init__(self, callback: Callable[[], None] | None, period_ns: int, clock: Clock,
                 *, autostart: bool = True, node: object = None) -> None:
        if period_ns < 0:
            raise ValueError('timer period must not be negative')
        self.callback = callback
        self._period_ns = int(period_ns)
        self._clock = clock
        self._node = node
        self._canceled = not autostart
        self._last_call_ns = clock._now_ns()
        self._next_call_ns = self._last_call_ns + self._period_ns
        self._destroyed = False

    @property
    def handle(self) -> Timer:
        return self

    @property
    def clock(self) -> Clock:
        return self._clock

    @property
    def timer_period_ns(self) -> int:
        return self._period_ns

    @timer_period_ns.setter
    def timer_period_ns(self, value: int) -> None:
        self._period_ns = int(value)
        self.reset()

    def follows_ros_time(self) -> bool:
        """Does the clock advance only with /clock messages?"""
        return follows_ros_time(self._clock)

    def ready_in_ns(self) -> int | None:
        """Nanoseconds of the timer's clock until due (<= 0: due now), None if canceled."""
        if self._canceled or self._destroyed:
            return None
        now = self._clock._now_ns()
        if now < self._last_call_ns:  # the clock jumped back (e.g. a replayed bag looped)
            self._last_call_ns = now
            self._next_call_ns = now + self._period_ns
        return self._next_call_ns - now

    def is_ready(self) -> bool:
        remaining = self.ready_in_ns()
        return remaining is not None and remaining <= 0

    def run(self) -> None:
        """Record the call and run the callback (executor use)."""
        now = self._clock._now_ns()
        self._last_call_ns = now
        period = self._period_ns
        next_call = self._next_call_ns + period
        if next_call <= now and period > 0:
            next_call = now + period - (now - next_call) % period
        self._next_call_ns = next_call if period > 0 else now
        if self.callback is not None:
            self.callback()

    def cancel(self) -> None:
        self._canceled = True

    def is_canceled(self) -> bool:
        return self._canceled

    def reset(self) -> None:
        """Restart the period from now (and un-cancel)."""
        self._canceled = False
        self._last_call_ns = self._clock._now_ns()
        self._next_call_ns = self._last_call_ns + self._period_ns
        if self._node is not None and getattr(self._node, 'executor', None) is not None:
            self._node.executor.wake()

    def time_since_last_call(self) -> int:
        """Nanoseconds since the last call (or since creation / reset)."""
        return self._clock._now_ns() - self._last_call_ns

    def time_until_next_call(self) -> int | None:
        """Nanoseconds until the next call, None if canceled."""
        if self._canceled:
            return None
        return self._next_call_ns - self._clock._now_ns()

    def destroy(self) -> None:
        if self._node is not None:
            self._node.destroy_timer(self)
        self._destroyed = True


class Rate:
    """Sleeps to keep a loop at a frequency; needs the node to be spun in another thread."""

    def __init__(self, timer: Timer, *, context: object) -> None:
        self._timer = timer
        self._context = context
        self._event = threading.Event()
        timer.callback = self._event.set

    def sleep(self) -> None:
        """Block until the next period (raises ROSInterruptException on shutdown)."""
        from .exceptions import ROSInterruptException
        if not self._context.ok():
            raise ROSInterruptException()
        self._event.clear()
        while not self._event.wait(0.05):
            if not self._context.ok():
                raise ROSInterruptException()

    def destroy(self) -> None:
        self._timer.destroy()


def period_ns(timer_period_sec: float) -> int:
    """A timer period in seconds as nanoseconds."""
    return Duration(seconds=timer_period_sec).nanoseconds
