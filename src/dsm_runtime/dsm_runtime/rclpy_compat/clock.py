"""rclpy.clock: system, steady and ROS clocks; the ROS clock can follow /clock (sim time)."""

from __future__ import annotations

import threading
import time as _time
from collections.abc import Callable
from enum import IntEnum

from .clock_type import ClockType
from .duration import Duration
from .time import Time

__all__ = ['Clock', 'ClockChange', 'ClockType', 'JumpHandle', 'JumpThreshold', 'ROSClock',
           'TimeJump']


class ClockChange(IntEnum):
    """Kind of a time jump."""

    ROS_TIME_NO_CHANGE = 1
    ROS_TIME_ACTIVATED = 2
    ROS_TIME_DEACTIVATED = 3
    SYSTEM_TIME_NO_CHANGE = 4


class JumpThreshold:
    """When a jump callback fires: forward / backward jumps past a size, or clock changes."""

    def __init__(self, *, min_forward: Duration | None, min_backward: Duration | None,
                 on_clock_change: bool = True) -> None:
        if min_forward is not None and min_forward.nanoseconds <= 0:
            raise ValueError('min_forward must be greater than zero')
        if min_backward is not None and min_backward.nanoseconds >= 0:
            raise ValueError('min_backward must be less than zero')
        self.min_forward = min_forward
        self.min_backward = min_backward
        self.on_clock_change = on_clock_change


class TimeJump:
    """A change of the ROS time."""

    def __init__(self, clock_change: ClockChange, delta: Duration) -> None:
        self.clock_change = clock_change
        self.delta = delta


class JumpHandle:
    """A registered jump callback; ``unregister()`` removes it."""

    def __init__(self, *, clock: Clock, threshold: JumpThreshold,
                 pre_callback: Callable[[], None] | None,
                 post_callback: Callable[[TimeJump], None] | None) -> None:
        self._clock = clock
        self.threshold = threshold
        self.pre_callback = pre_callback
        self.post_callback = post_callback

    def unregister(self) -> None:
        handles = self._clock._jump_handles
        if self in handles:
            handles.remove(self)


class Clock:
    """A clock of a type; ``Clock(clock_type=ROS_TIME)`` gives a ROSClock, as in rclpy."""

    def __new__(cls, *, clock_type: ClockType = ClockType.SYSTEM_TIME) -> Clock:
        if cls is Clock and clock_type == ClockType.ROS_TIME:
            return super().__new__(ROSClock)
        return super().__new__(cls)

    def __init__(self, *, clock_type: ClockType = ClockType.SYSTEM_TIME) -> None:
        if not isinstance(clock_type, ClockType):
            raise TypeError('Clock type must be a ClockType enum')
        if clock_type == ClockType.UNINITIALIZED:
            raise ValueError('Cannot create a clock of type UNINITIALIZED')
        self._clock_type = clock_type
        self._jump_handles: list[JumpHandle] = []
        self._changed = threading.Condition()
        # counts changes of what the clock reads (a ROS clock's source or its override)
        self._version = 0

    @property
    def clock_type(self) -> ClockType:
        return self._clock_type

    @property
    def handle(self) -> Clock:
        return self

    def __repr__(self) -> str:
        return f'Clock(clock_type={self._clock_type.name})'

    def _now_ns(self) -> int:
        if self._clock_type == ClockType.STEADY_TIME:
            return _time.monotonic_ns()
        return _time.time_ns()

    def _reader(self) -> Callable[[], int] | None:
        """The function that reads ``_now_ns`` until ``_version`` changes; None while the
        clock stands still until then (ROS time set from /clock)."""
        return _time.monotonic_ns if self._clock_type == ClockType.STEADY_TIME else \
            _time.time_ns

    def now(self) -> Time:
        return Time(nanoseconds=self._now_ns(), clock_type=self._clock_type)

    def create_jump_callback(self, threshold: JumpThreshold, *,
                             pre_callback: Callable[[], None] | None = None,
                             post_callback: Callable[[TimeJump], None] | None = None
                             ) -> JumpHandle:
        """Call back around ROS time jumps past the threshold."""
        handle = JumpHandle(clock=self, threshold=threshold, pre_callback=pre_callback,
                            post_callback=post_callback)
        self._jump_handles.append(handle)
        return handle

    def sleep_until(self, until: Time, context: object = None) -> bool:
        """Sleep until the clock reaches ``until``; False if the context shut down first."""
        if not isinstance(until, Time):
            raise TypeError('Time must be specified as rclpy.time.Time')
        if until.clock_type != self._clock_type:
            raise ValueError("until's clock type does not match this clock's type")
        from .context import get_default_context
        context = context or get_default_context()
        with self._changed:
            while context.ok():
                remaining = until.nanoseconds - self._now_ns()
                if remaining <= 0:
                    return True
                self._changed.wait(min(remaining / 1e9, 0.05))
        return False

    def sleep_for(self, rel_time: Duration, context: object = None) -> bool:
        """Sleep for a duration of this clock."""
        return self.sleep_until(self.now() + rel_time, context)


class ROSClock(Clock):
    """The ROS clock: system time, or the time set from /clock while ROS time is active."""

    def __init__(self, *, clock_type: ClockType = ClockType.ROS_TIME) -> None:
        super().__init__(clock_type=ClockType.ROS_TIME)
        self._active = False
        self._override_ns = 0

    @property
    def ros_time_is_active(self) -> bool:
        return self._active

    def _now_ns(self) -> int:
        return self._override_ns if self._active else _time.time_ns()

    def _reader(self) -> Callable[[], int] | None:
        return None if self._active else _time.time_ns

    def _set_ros_time_is_active(self, enabled: bool) -> None:
        if bool(enabled) != self._active:
            change = ClockChange.ROS_TIME_ACTIVATED if enabled else \
                ClockChange.ROS_TIME_DEACTIVATED
            self._update(change, bool(enabled), self._override_ns)

    def set_ros_time_override(self, time: Time) -> None:
        """Set the time the clock reads while ROS time is active."""
        if not isinstance(time, Time):
            raise TypeError('Time must be specified as rclpy.time.Time')
        change = ClockChange.ROS_TIME_NO_CHANGE if self._active else \
            ClockChange.SYSTEM_TIME_NO_CHANGE
        self._update(change, self._active, time.nanoseconds)

    def _update(self, change: ClockChange, active: bool, override_ns: int) -> None:
        before = self._now_ns()
        after = override_ns if active else _time.time_ns()
        delta = after - before
        fired = [h for h in self._jump_handles if self._passes(h.threshold, change, delta)]
        for handle in fired:
            if handle.pre_callback:
                handle.pre_callback()
        with self._changed:
            self._active, self._override_ns = active, override_ns
            self._version += 1
            self._changed.notify_all()
        if fired:
            jump = TimeJump(change, Duration(nanoseconds=delta))
            for handle in fired:
                if handle.post_callback:
                    handle.post_callback(jump)

    @staticmethod
    def _passes(threshold: JumpThreshold, change: ClockChange, delta_ns: int) -> bool:
        if change in (ClockChange.ROS_TIME_ACTIVATED, ClockChange.ROS_TIME_DEACTIVATED):
            return threshold.on_clock_change
        if change != ClockChange.ROS_TIME_NO_CHANGE:
            return False
        if threshold.min_forward is not None and delta_ns >= threshold.min_forward.nanoseconds:
            return True
        return threshold.min_backward is not None and \
            delta_ns <= threshold.min_backward.nanoseconds


def follows_ros_time(clock: Clock) -> bool:
    """Does the clock advance only with /clock messages (a ROS clock with ROS time active)?
    (Not rclpy's: what this runtime's timers and executor ask of a clock.)"""
    return isinstance(clock, ROSClock) and clock.ros_time_is_active
