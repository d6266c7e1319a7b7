"""The live view: the mission's topics streamed to Foxglove over its WebSocket protocol.

:class:`LiveView` is the server (``foxglove-sdk``, on 127.0.0.1 unless told otherwise), bound
before the run starts so that a busy port stops it at once, with one channel per topic: the
CDR bytes under the type's ``ros2msg`` schema, which Foxglove decodes as it does a ROS 2
bag. The channels exist before the server starts: foxglove-sdk 0.30 can refuse a
subscription that follows a new channel's advertisement closely ("Unknown channel ID").
:class:`FoxgloveBridge` is a node (built-in runtime or rclpy) that subscribes to those topics
raw and logs each message on its channel. A latched topic's last message is sent again to
each client that subscribes to it (a late client still gets ``/mission/path``).
"""

from __future__ import annotations

import threading
from collections.abc import Callable, Iterable, Mapping
from typing import Any

import foxglove

from dsm_runtime import messages
from dsm_runtime.cli.common import CliError
from dsm_runtime.node_support import latched_qos
from dsm_runtime.ros import msgs, rclpy

LOOPBACK = '127.0.0.1'
DEPTH = 10


class LiveView:
    """A Foxglove WebSocket server with a channel for each of ``topics`` (topic -> type)."""

    def __init__(self, port: int, topics: Mapping[str, str], latched: Iterable[str] = (),
                 host: str = LOOPBACK) -> None:
        if not 0 <= port <= 65535:
            raise CliError(f'--foxglove: port must be 0..65535, got {port}')
        self.context = foxglove.Context()
        self.types = dict(topics)
        self.channels = {topic: self._channel(topic, type_name)
                         for topic, type_name in self.types.items()}
        self.latched: dict[str, tuple[bytes, int]] = {topic: (b'', 0) for topic in latched}
        self._lock = threading.Lock()
        try:
            self.server = foxglove.start_server(name='dsm', host=host, port=port,
                                                context=self.context,
                                                server_listener=_Replay(self))
        except RuntimeError as exc:
            raise CliError(f'--foxglove: cannot listen on {host} port {port}: '
                           f'{_reason(exc)}') from None
        self.url = f'ws://{host}:{self.server.port}'

    def _channel(self, topic: str, type_name: str) -> foxglove.Channel:
        """``topic`` with the CDR encoding and the ros2msg schema of its type."""
        schema = foxglove.Schema(name=type_name, encoding='ros2msg',
                                 data=messages.message_definition(type_name).encode())
        return foxglove.Channel(topic, schema=schema, message_encoding='cdr',
                                context=self.context)

    def log(self, topic: str, data: bytes, log_time_ns: int) -> None:
        """Send one serialised message to the clients subscribed to ``topic``."""
        if topic in self.latched:
            with self._lock:
                self.latched[topic] = (bytes(data), log_time_ns)
        self.channels[topic].log(bytes(data), log_time=log_time_ns)

    def replay(self, topic: str) -> None:
        """Send a latched topic's last message again (a client has just subscribed)."""
        with self._lock:
            data, log_time = self.latched.get(topic, (b'', 0))
        if data:
            self.channels[topic].log(data, log_time=log_time)

    def close(self) -> None:
        self.server.stop()


class _Replay(foxglove.websocket.ServerListener):
    """The server's listener: a new subscriber to a latched topic gets its last message."""

    def __init__(self, live: LiveView) -> None:
        self.live = live

    def on_subscribe(self, client: Any, channel: Any) -> None:
        self.live.replay(channel.topic)


def _reason(exc: RuntimeError) -> str:
    """'the port is busy' out of the SDK's 'FoxgloveError: Failed to bind port: ...'."""
    text = str(exc)
    if 'already in use' in text:
        return 'the port is busy'
    return text.rsplit(': ', 1)[-1].split(' (os error')[0]


class FoxgloveBridge(rclpy.node.Node):
    """Subscribe to every topic of ``live`` and forward each message to its channel."""

    def __init__(self, live: LiveView, *, node_name: str = 'foxglove_bridge',
                 **node_kwargs: Any) -> None:
        super().__init__(node_name, **node_kwargs)
        clock = self.get_clock()
        for topic, type_name in live.types.items():
            package, _, name = type_name.split('/')
            qos = latched_qos() if topic in live.latched else DEPTH
            self.create_subscription(getattr(getattr(msgs, package), name), topic,
                                     _forwarder(live, topic, clock), qos, raw=True)


def _forwarder(live: LiveView, topic: str, clock: Any) -> Callable[[bytes], None]:
    def on_message(data: bytes) -> None:
        live.log(topic, data, clock.now().nanoseconds)

    return on_message
