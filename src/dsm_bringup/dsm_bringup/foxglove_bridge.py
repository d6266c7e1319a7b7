"""The live view: the mission's topics streamed to Foxglove over its WebSocket protocol.

:class:`LiveView` is the server (``foxglove-sdk``, on 127.0.0.1 unless told otherwise), bound
before the run starts so that a busy port stops it at once. :class:`FoxgloveBridge` is a
node (built-in runtime or rclpy) that subscribes to the topics raw and logs each message on a
Foxglove channel of the same name: the CDR bytes under the type's ``ros2msg`` schema, which
Foxglove decodes as it does a ROS 2 bag. A latched topic's last message is sent again to
each client that subscribes to it (a late client still gets ``/mission/path``).
"""

from __future__ import annotations

import threading
from collections.abc import Iterable
from typing import Any

import foxglove

from dsm_runtime import messages
from dsm_runtime.cli.common import CliError
from dsm_runtime.node_support import latched_qos
from dsm_runtime.ros import msgs, rclpy

LOOPBACK = '127.0.0.1'
DEFAULT_PORT = 8765
DEPTH = 10


class LiveView:
    """A Foxglove WebSocket server and its channels, one per forwarded topic."""

    def __init__(self, port: int, host: str = LOOPBACK) -> None:
        if not 0 <= port <= 65535:
            raise CliError(f'--foxglove: port must be 0..65535, got {port}')
        self.context = foxglove.Context()
        self.channels: dict[str, foxglove.Channel] = {}
        self.latched: dict[str, tuple[bytes, int]] = {}
        self._lock = threading.Lock()
        try:
            self.server = foxglove.start_server(name='dsm', host=host, port=port,
                                                context=self.context, server_listener=self)
        except RuntimeError as exc:
            raise CliError(f'--foxglove: cannot listen on {host} port {port}: '
                           f'{_reason(exc)}') from None
        self.url = f'ws://{host}:{self.server.port}'

    def add_channel(self, topic: str, type_name: str, latched: bool) -> None:
        """Advertise ``topic`` with the CDR encoding and the ros2msg schema of its type."""
        schema = foxglove.Schema(name=type_name, encoding='ros2msg',
                                 data=messages.message_definition(type_name).encode())
        self.channels[topic] = foxglove.Channel(topic, schema=schema, message_encoding='cdr',
                                                context=self.context)
        if latched:
            self.latched.setdefault(topic, (b'', 0))

    def log(self, topic: str, data: bytes, log_time_ns: int) -> None:
        """Send one serialised message to the clients subscribed to ``topic``."""
        if topic in self.latched:
            with self._lock:
                self.latched[topic] = (bytes(data), log_time_ns)
        self.channels[topic].log(bytes(data), log_time=log_time_ns)

    def on_subscribe(self, client: Any, channel: Any) -> None:
        """A client subscribed: a latched topic's last message is sent again."""
        with self._lock:
            data, log_time = self.latched.get(channel.topic, (b'', 0))
        if data:
            self.channels[channel.topic].log(data, log_time=log_time)

    def close(self) -> None:
        self.server.stop()


def _reason(exc: RuntimeError) -> str:
    """'Address already in use' out of the SDK's 'FoxgloveError: Failed to bind port: ...'."""
    text = str(exc)
    if 'already in use' in text:
        return 'the port is busy'
    return text.rsplit(': ', 1)[-1].split(' (os error')[0]


class FoxgloveBridge(rclpy.node.Node):
    """Forward ``topics`` (as they appear in the graph) to the channels of ``live``."""

    def __init__(self, live: LiveView, topics: Iterable[str], *,
                 latched: Iterable[str] = (), node_name: str = 'foxglove_bridge',
                 discovery_period: float = 1.0, **node_kwargs: Any) -> None:
        super().__init__(node_name, **node_kwargs)
        self.live = live
        self.wanted = set(topics)
        self.latched = set(latched)
        self.forwarded: dict[str, str] = {}
        self.discover()
        steady = rclpy.clock.Clock(clock_type=rclpy.clock.ClockType.STEADY_TIME)
        self._discovery_timer = self.create_timer(discovery_period, self.discover,
                                                  clock=steady)

    def discover(self) -> None:
        """Subscribe to wanted topics that appeared since the last look."""
        for topic, types in self.get_topic_names_and_types():
            if topic in self.wanted and topic not in self.forwarded and types:
                self._forward(topic, messages.type_name_of(messages.get_message(types[0])))

    def _forward(self, topic: str, type_name: str) -> None:
        package, _, name = type_name.split('/')
        qos = latched_qos() if topic in self.latched else DEPTH
        self.live.add_channel(topic, type_name, topic in self.latched)
        clock, log = self.get_clock(), self.live.log

        def on_message(data: bytes) -> None:
            log(topic, data, clock.now().nanoseconds)

        self.create_subscription(getattr(getattr(msgs, package), name), topic, on_message,
                                 qos, raw=True)
        self.forwarded[topic] = type_name
