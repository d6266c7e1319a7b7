"""Readers a node's publishers wait for at the start of a lockstep mission.

A lockstep mission sends each message once, on volatile topics: a message published before
a subscriber's reader is matched with the publisher's writer is lost to it, and nothing
sends it again. On a busy machine discovery can lag behind the first state, so the
simulator waits for its readers before it publishes the first state (``SimNode``), and each
controller holds its first answers until its readers are matched (``HeldPublisher``).

The parameter ``lockstep.wait_subscribers`` lists ``'topic=N'`` items: N readers of the
topic (its subscribers in the mission's graph, the recorder and any live view).
"""

from __future__ import annotations

import time
from typing import Any

from dsm_runtime.node_support import NodeConfigError
from dsm_runtime.ros import rclpy

WAIT_SUBSCRIBERS = 'lockstep.wait_subscribers'
POLL_PERIOD = 0.02  # s of wall time between looks at a held publisher's readers


def parse_reader_counts(items: list[str]) -> dict[str, int]:
    """['/vehicle/odom=3', ...] -> {'/vehicle/odom': 3, ...}; '' entries are ignored."""
    counts = {}
    for item in items:
        if not item:
            continue
        topic, sep, count = item.rpartition('=')
        if not sep or not topic or not count.isdigit():
            raise NodeConfigError(f"parameter '{WAIT_SUBSCRIBERS}': '{item}' is not "
                                  "'topic=count'")
        counts[topic] = int(count)
    return counts


def declare_reader_counts(node: Any) -> dict[str, int]:
    """Declare ``lockstep.wait_subscribers`` on ``node`` (empty: wait for nothing) and parse
    it."""
    return parse_reader_counts(list(node.declare_parameter(WAIT_SUBSCRIBERS, ['']).value))


class HeldPublisher:
    """A publisher whose messages wait until ``readers`` subscriptions are matched with it.

    Until then ``publish`` keeps the messages, and a wall-clock timer (the simulation clock
    stands still while the simulator waits for the answers) sends them in order once the
    readers are there; from then on every message goes out at once, whoever comes or goes.
    After ``timeout`` seconds the held messages go out anyway, with a warning that names
    the topic and its readers: the simulator's own timeout then names the silent node.
    With ``readers`` 0 it is the plain publisher.
    """

    def __init__(self, node: Any, publisher: Any, readers: int, timeout: float = 10.0) -> None:
        self._node = node
        self._publisher = publisher
        self._readers = readers
        self._timeout = timeout
        self._held: list[Any] = []
        self._since = 0.0
        self._timer: Any = None

    @property
    def topic_name(self) -> str:
        return self._publisher.topic_name

    @property
    def held(self) -> int:
        """How many messages wait for the readers."""
        return len(self._held)

    def publish(self, msg: Any) -> None:
        if self._readers and (self._held or self._missing()):
            self._held.append(msg)
            if self._timer is None:
                self._since = time.monotonic()
                steady = rclpy.clock.Clock(clock_type=rclpy.clock.ClockType.STEADY_TIME)
                self._timer = self._node.create_timer(POLL_PERIOD, self._poll, clock=steady)
            return
        self._readers = 0  # once the readers are there, a reader that goes later is no reason
        self._publisher.publish(msg)

    def _missing(self) -> bool:
        return self._publisher.get_subscription_count() < self._readers

    def _poll(self) -> None:
        if not self._node.context.ok():  # stopped meanwhile: rclpy refuses the publisher
            return
        if self._missing():
            if time.monotonic() - self._since < self._timeout:
                return
            self._node.get_logger().warning(
                f'{self.topic_name}: {self._publisher.get_subscription_count()} of '
                f'{self._readers} readers after {self._timeout:g} s; publishing anyway')
        self._node.destroy_timer(self._timer)
        self._timer, self._readers = None, 0
        held, self._held = self._held, []
        for msg in held:
            self._publisher.publish(msg)


def held_publisher(node: Any, publisher: Any, counts: dict[str, int]) -> HeldPublisher:
    """``publisher`` held until the readers ``counts`` gives for its topic are matched."""
    return HeldPublisher(node, publisher, counts.get(publisher.topic_name, 0))
