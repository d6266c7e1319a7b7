"""The recorder node: subscribes (raw) to topics and writes every message into a BagWriter.

Topics are taken from the graph (get_topic_names_and_types) every `discovery_period`
seconds (rosbag2's 100 ms polling interval), so topics that appear later are recorded too:
either the named ones or, with `topics=None`, all (`ros2 bag record -a`). Like rosbag2, the
recorder stops looking once every named topic is recorded, and with `discovery=False` it
records only what it finds at start (`--no-discovery`). Each message is stamped with its
receive time on the node's clock, i.e. sim time when use_sim_time is set (rosbag2's
--use-sim-time).

On the built-in runtime the recorder takes its messages from the transport as they are
delivered (in one process: as they are published), not through the executor: a message is
written in the call that hands it over, with no callback queued for it. Its sim time is then
that of the last /clock delivered before it (the recorder's own /clock reader comes first),
which is what the node's clock reads when the executor runs the callbacks in delivery order.

The offered QoS stored for a topic is the profile the recorder subscribed with (reliable,
volatile, keep-last 100 unless overridden per topic): this runtime's graph API does not
report the publishers' own profiles.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Mapping
from typing import Any

from dsm_runtime import messages
from dsm_runtime.ros import RUNTIME, msgs, rclpy

from .qos import qos_profiles_yaml
from .writer import BagWriter

DEFAULT_DEPTH = 100


def default_recording_qos() -> Any:
    qos = rclpy.qos
    return qos.QoSProfile(history=qos.HistoryPolicy.KEEP_LAST, depth=DEFAULT_DEPTH,
                          reliability=qos.ReliabilityPolicy.RELIABLE,
                          durability=qos.DurabilityPolicy.VOLATILE)


class Recorder(rclpy.node.Node):
    """Record `topics` (None: every topic) into `writer`; the caller closes the writer."""

    def __init__(self, writer: BagWriter, topics: Iterable[str] | None = None, *,
                 node_name: str = 'recorder', discovery_period: float = 0.1,
                 discovery: bool = True, qos_overrides: Mapping[str, Any] | None = None,
                 **node_kwargs: Any) -> None:
        super().__init__(node_name, **node_kwargs)
        self.writer = writer
        self.wanted = None if topics is None else set(topics)
        self.qos_overrides = dict(qos_overrides or {})
        self.recorded: dict[str, str] = {}
        self._rec_skipped: set[str] = set()
        self._rec_discovery_timer = None
        # the built-in transport's endpoints this recorder reads directly, and the latest
        # /clock (ns) they delivered when the node is on sim time
        self._rec_transport = self.context.transport if RUNTIME == 'builtin' else None
        self._rec_endpoints: list[Any] = []
        self._rec_sim_ns: list[int] | None = None
        if self._rec_transport is not None and self.get_parameter('use_sim_time').value:
            self._rec_sim_ns = [0]
            self._rec_endpoints.append(self._rec_transport.create_subscription(
                self._rec_identity(), '/clock', 'rosgraph_msgs/msg/Clock',
                default_recording_qos(), self._on_direct_clock, False))
        self.discover()
        # Discovery and flushing run on the steady clock: with use_sim_time the node's own
        # clock stands still until /clock is published, and the publisher of /clock may be
        # waiting for this recorder to subscribe first.
        steady = rclpy.clock.Clock(clock_type=rclpy.clock.ClockType.STEADY_TIME)
        if discovery and not self._all_found():
            self._rec_discovery_timer = self.create_timer(discovery_period, self.discover,
                                                          clock=steady)
        self._rec_flush_timer = self.create_timer(1.0, self._flush, clock=steady)

    def discover(self) -> None:
        """Subscribe to wanted topics that appeared since the last look."""
        for topic, types in self.get_topic_names_and_types():
            if topic in self.recorded or topic in self._rec_skipped or not types:
                continue
            if self.wanted is not None and topic not in self.wanted:
                continue
            self._subscribe(topic, types)
        if self._rec_discovery_timer is not None and self._all_found():
            self.get_logger().info('All requested topics are subscribed. Stopping discovery...')
            self.destroy_timer(self._rec_discovery_timer)
            self._rec_discovery_timer = None

    def _all_found(self) -> bool:
        """Every named topic is recorded (or refused); never with all topics wanted."""
        return self.wanted is not None and self.wanted <= self.recorded.keys() | self._rec_skipped

    def _subscribe(self, topic: str, types: list[str]) -> None:
        type_name = types[0]
        if len(types) > 1:
            self.get_logger().warning(
                f"topic '{topic}' has several types ({', '.join(types)}): recording {type_name}")
        try:
            type_name = messages.type_name_of(messages.get_message(type_name))
            package, _, name = type_name.split('/')
            msg_class = getattr(getattr(msgs, package), name)
        except (messages.UnknownMessageTypeError, AttributeError) as err:
            self.get_logger().warning(f"not recording '{topic}': {err}")
            self._rec_skipped.add(topic)
            return
        qos = self.qos_overrides.get(topic) or default_recording_qos()
        handle = self.writer.add_topic(topic, type_name, qos_profiles_yaml([qos]))
        if self._rec_transport is not None:
            self._rec_endpoints.append(self._rec_transport.create_subscription(
                self._rec_identity(), self.resolve_topic_name(topic), type_name, qos,
                self._writer_for(handle), True))
        else:
            self.create_subscription(msg_class, topic, self._writer_for(handle), qos, raw=True)
        self.recorded[topic] = type_name
        self.get_logger().info(f"recording '{topic}' [{type_name}]")

    def _rec_identity(self) -> tuple[str, str]:
        return self.get_name(), self.get_namespace()

    def _on_direct_clock(self, msg: Any) -> None:
        assert self._rec_sim_ns is not None
        self._rec_sim_ns[0] = msg.clock.sec * 1_000_000_000 + msg.clock.nanosec

    def _writer_for(self, handle: int) -> Callable[[bytes], None]:
        write = self.writer.write
        sim_ns = self._rec_sim_ns
        if sim_ns is not None:
            def on_message(data: bytes) -> None:
                write(handle, sim_ns[0], data)
            return on_message
        clock = self.get_clock()

        def on_message(data: bytes) -> None:
            write(handle, clock.now().nanoseconds, data)

        return on_message

    def destroy_node(self) -> None:
        for endpoint in self._rec_endpoints:
            endpoint.destroy()
        self._rec_endpoints.clear()
        super().destroy_node()

    def _flush(self) -> None:
        if not self.writer.closed:
            self.writer.flush()
