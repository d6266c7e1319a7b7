"""The player node: publishes a bag's messages at their recorded pace, and /clock.

Message i is published at wall time t0 + (t_i - t_start) / rate. Unless the bag holds a
/clock topic of its own (then the recorded clock is replayed), the player publishes
rosgraph_msgs/Clock with the bag time at `clock_hz` (rosbag2 play --clock) and just before
every message, so that nodes with use_sim_time follow the bag.
"""

from __future__ import annotations

import time
from collections.abc import Iterable
from typing import Any

from dsm_runtime.ros import msgs, rclpy

from .errors import BagError
from .qos import offered_qos_from_dict
from .reader import BagReader, TopicInfo

CLOCK_TOPIC = '/clock'


def replay_qos(topic: TopicInfo) -> Any:
    """The profile to offer: the first recorded offer (rosbag2 does the same), else default."""
    qos = rclpy.qos
    offer = offered_qos_from_dict(topic.offered_qos_profiles[0]) if topic.offered_qos_profiles \
        else None
    if offer is None:
        return qos.QoSProfile(depth=10)
    return qos.QoSProfile(
        history=qos.HistoryPolicy.KEEP_ALL if offer.history == 'keep_all'
        else qos.HistoryPolicy.KEEP_LAST,
        depth=max(1, offer.depth),
        reliability=qos.ReliabilityPolicy.BEST_EFFORT if offer.reliability == 'best_effort'
        else qos.ReliabilityPolicy.RELIABLE,
        durability=qos.DurabilityPolicy.TRANSIENT_LOCAL if offer.durability == 'transient_local'
        else qos.DurabilityPolicy.VOLATILE)


class Player(rclpy.node.Node):
    """Replay `reader`; call play() (blocking, returns the number of messages published)."""

    def __init__(self, reader: BagReader, *, rate: float = 1.0, loop: bool = False,
                 clock_hz: float = 40.0, topics: Iterable[str] | None = None,
                 node_name: str = 'player', **node_kwargs: Any) -> None:
        if rate <= 0:
            raise BagError(f'play rate must be > 0, got {rate:g}')
        if clock_hz < 0:
            raise BagError(f'clock rate must be >= 0 Hz, got {clock_hz:g}')
        super().__init__(node_name, **node_kwargs)
        self.reader = reader
        self.rate = rate
        self.loop = loop
        known = {t.name: t for t in reader.topics}
        self.topics = sorted(known) if topics is None else list(topics)
        unknown = [t for t in self.topics if t not in known]
        if unknown:
            raise BagError(f"bag '{reader.path}' has no topic '{unknown[0]}'")
        self._play_publishers = {}
        for name in self.topics:
            package, _, short = known[name].type.split('/')
            msg_class = getattr(getattr(msgs, package), short)
            self._play_publishers[name] = self.create_publisher(msg_class, name,
                                                           replay_qos(known[name]))
        self._play_clock_period = 1.0 / clock_hz if clock_hz and CLOCK_TOPIC not in known else None
        self._play_clock_pub = None
        if self._play_clock_period is not None:
            self._play_clock_pub = self.create_publisher(
                msgs.rosgraph_msgs.Clock, CLOCK_TOPIC, rclpy.qos.QoSProfile(depth=10))

    def subscribed(self) -> bool:
        """Every played topic has at least one subscription."""
        return all(p.get_subscription_count() > 0 for p in self._play_publishers.values())

    def _publish_clock(self, stamp_ns: int) -> None:
        if self._play_clock_pub is None:
            return
        clock = msgs.rosgraph_msgs.Clock()
        clock.clock.sec, clock.clock.nanosec = divmod(stamp_ns, 1_000_000_000)
        self._play_clock_pub.publish(clock)

    def _wait_until(self, wall: float, bag_start: int, wall_start: float) -> None:
        """Sleep until `wall`, publishing /clock ticks on the way."""
        while True:
            now = time.monotonic()
            if now >= wall:
                return
            if self._play_clock_period is None:
                time.sleep(wall - now)
                return
            self._publish_clock(bag_start + int((now - wall_start) * self.rate * 1e9))
            time.sleep(min(self._play_clock_period, wall - now))

    def play(self) -> int:
        published = 0
        while True:
            bag_start = self.reader.start
            wall_start = time.monotonic()
            for topic, _type, stamp, data in self.reader.messages(self.topics):
                target = wall_start + (stamp - bag_start) / 1e9 / self.rate
                self._wait_until(target, bag_start, wall_start)
                self._publish_clock(stamp)
                self._play_publishers[topic].publish(data)
                published += 1
            if not self.loop or not published:
                return published
