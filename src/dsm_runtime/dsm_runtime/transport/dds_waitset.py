"""A Cyclone DDS waitset on the readers of the subscriptions, woken by a guard condition.

An executor that waits here is woken by Cyclone's own receive thread, and takes the samples
in its own thread, as rclpy's executors do on rmw_cyclonedds. The alternative, a listener,
runs Python in Cyclone's thread and hands every sample over to the executor's thread: one
GIL hand-over and one thread wake more per message.

The waitset's attach value of an entity is its handle, so a wait says which readers have
data (cyclonedds' WaitSet.wait only counts them).
"""

from __future__ import annotations

import ctypes
import threading
from typing import Any

from cyclonedds.core import DDSException, GuardCondition, ReadCondition, WaitSet
from cyclonedds.domain import DomainParticipant
from cyclonedds.sub import DataReader

MAX_TRIGGERED = 256  # readers reported by one wait; more stay triggered for the next


class DataWaitSet:
    """Readers with data and a guard condition to interrupt the wait."""

    def __init__(self, participant: DomainParticipant, any_sample: int) -> None:
        self._waitset = WaitSet(participant)
        self._guard = GuardCondition(participant)
        self._any_sample = any_sample
        self._owners: dict[int, Any] = {}  # condition handle -> its subscription
        self._lock = threading.Lock()
        self._triggered = (ctypes.c_void_p * MAX_TRIGGERED)()
        self._guard_ref = self._guard._ref
        self._attach(self._guard_ref)

    def _attach(self, handle: int) -> None:
        ret = self._waitset._waitset_attach(self._waitset._ref, handle, handle)
        if ret < 0:
            raise DDSException(ret, 'while attaching a condition to the waitset')

    def add(self, reader: DataReader, owner: Any) -> ReadCondition:
        """Watch ``reader``; a wait reports ``owner`` while the reader holds samples."""
        condition = ReadCondition(reader, self._any_sample)
        with self._lock:
            self._owners[condition._ref] = owner
        self._attach(condition._ref)
        return condition

    def remove(self, condition: ReadCondition) -> None:
        """Stop watching the reader of ``condition`` (before deleting either)."""
        with self._lock:
            self._owners.pop(condition._ref, None)
        self._waitset._waitset_detach(self._waitset._ref, condition._ref)

    def wait(self, timeout_ns: int) -> tuple[list[Any], bool]:
        """The owners of the readers with data and whether the guard is set, once either is,
        or after ``timeout_ns`` (nothing); the GIL is released meanwhile."""
        count = self._waitset._waitset_wait(self._waitset._ref, self._triggered,
                                            MAX_TRIGGERED, timeout_ns)
        if count < 0:
            raise DDSException(count, 'while waiting for data')
        handles = self._triggered[:min(count, MAX_TRIGGERED)]
        found = (self._owners.get(handle) for handle in handles)
        return [owner for owner in found if owner is not None], self._guard_ref in handles

    def interrupt(self) -> None:
        """End the current wait, or the next."""
        self._guard.set(True)

    def clear_interrupt(self) -> None:
        """Reset the guard (after a wait that reported it)."""
        self._guard.take()

    def entities(self) -> list[Any]:
        """The Cyclone entities to delete, the waitset first."""
        return [self._waitset, self._guard]
