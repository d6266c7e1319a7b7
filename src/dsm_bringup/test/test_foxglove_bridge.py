"""The live view: a WebSocket client of the Foxglove protocol subscribes and decodes.

The client speaks the protocol itself (text ops in JSON, binary message data: opcode 1,
subscription id, log time, payload), so the test does not trust the SDK's own client.
"""

from __future__ import annotations

import contextlib
import json
import os
import re
import socket
import struct
import subprocess
import sys
import threading
import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest

from dsm_bringup.foxglove_bridge import FoxgloveBridge, LiveView
from dsm_bringup.graph import RECORDED_TOPICS, TOPIC_TYPES
from dsm_runtime import messages
from dsm_runtime.bag import BagReader
from dsm_runtime.cli.common import CliError
from dsm_runtime.messages import deserialize
from dsm_runtime.node_support import latched_qos
from dsm_runtime.rclpy_compat import Context, SingleThreadedExecutor
from dsm_runtime.rclpy_compat.node import Node
from dsm_runtime.ros import msgs

REPO = Path(__file__).resolve().parents[3]
DEADLINE_S = 60.0
SUBPROTOCOLS = ['foxglove.sdk.v1', 'foxglove.websocket.v1']
MESSAGE_DATA = 1


class FoxgloveClient:
    """Subscribe to advertised channels by topic; decode the message data frames."""

    def __init__(self, url: str) -> None:
        from websockets.sync.client import connect

        self._connect = connect(url, subprotocols=SUBPROTOCOLS, open_timeout=DEADLINE_S)
        self.channels: dict[str, dict[str, Any]] = {}
        self.subscriptions: dict[int, str] = {}

    def __enter__(self) -> FoxgloveClient:
        self.socket = self._connect.__enter__()
        return self

    def __exit__(self, *exc: object) -> None:
        self._connect.__exit__(*exc)

    def _frame(self, timeout: float = DEADLINE_S) -> str | bytes:
        frame = self.socket.recv(timeout=timeout)
        if isinstance(frame, str):
            op = json.loads(frame)
            if op['op'] == 'advertise':
                self.channels.update({c['topic']: c for c in op['channels']})
        return frame

    def subscribe(self, topic: str) -> dict[str, Any]:
        """Wait until ``topic`` is advertised, subscribe; its channel description."""
        while topic not in self.channels:
            self._frame()
        ident = len(self.subscriptions) + 1
        self.subscriptions[ident] = topic
        self.socket.send(json.dumps({'op': 'subscribe', 'subscriptions': [
            {'id': ident, 'channelId': self.channels[topic]['id']}]}))
        return self.channels[topic]

    def message(self, topic: str, timeout: float = DEADLINE_S) -> tuple[int, Any]:
        """The next message on ``topic``: (log time ns, decoded with the channel's schema);
        TimeoutError when no frame at all comes within ``timeout``."""
        while True:
            frame = self._frame(timeout)
            if isinstance(frame, bytes) and frame[0] == MESSAGE_DATA:
                ident, log_time = struct.unpack_from('<IQ', frame, 1)
                if self.subscriptions.get(ident) == topic:
                    channel = self.channels[topic]
                    assert channel['encoding'] == 'cdr'
                    assert channel['schemaEncoding'] == 'ros2msg'
                    return log_time, deserialize(frame[13:], channel['schemaName'])


@pytest.fixture
def graph(monkeypatch: pytest.MonkeyPatch) -> Iterator[tuple[Context, SingleThreadedExecutor]]:
    """An in-process graph spun in a thread until the test ends."""
    monkeypatch.setenv('DSM_TRANSPORT', 'inprocess')
    context = Context()
    context.init(args=[])
    executor = SingleThreadedExecutor(context=context)
    stop = threading.Event()

    def spin() -> None:
        while not stop.is_set():
            executor.spin_once(timeout_sec=0.02)

    spinner = threading.Thread(target=spin, daemon=True)
    spinner.start()
    yield context, executor
    stop.set()
    spinner.join(timeout=DEADLINE_S)
    context.try_shutdown()


def test_a_client_subscribes_and_decodes_odometry_and_the_latched_path(
        graph: tuple[Context, SingleThreadedExecutor]) -> None:
    context, executor = graph
    talker = Node('talker', context=context)
    odom_pub = talker.create_publisher(msgs.nav_msgs.Odometry, '/vehicle/odom', 10)
    path_pub = talker.create_publisher(msgs.nav_msgs.Path, '/mission/path', latched_qos())
    path = msgs.nav_msgs.Path()
    path.poses = [msgs.geometry_msgs.PoseStamped() for _ in range(3)]
    path.poses[2].pose.position.x = 7.5
    path_pub.publish(path)  # before any client: only the latch can deliver it
    live = LiveView(0, {'/vehicle/odom': 'nav_msgs/msg/Odometry',
                        '/mission/path': 'nav_msgs/msg/Path'}, latched=['/mission/path'])
    bridge = FoxgloveBridge(live, context=context)
    executor.add_node(talker)
    executor.add_node(bridge)
    try:
        assert re.fullmatch(r'ws://127\.0\.0\.1:\d+', live.url)
        with FoxgloveClient(live.url) as client:
            assert client.subscribe('/vehicle/odom')['schemaName'] == 'nav_msgs/msg/Odometry'
            client.subscribe('/mission/path')
            odom = msgs.nav_msgs.Odometry()
            odom.pose.pose.position.x = 12.25
            _, latched = client.message('/mission/path')
            assert latched.poses[2].pose.position.x == 7.5
            deadline = time.monotonic() + DEADLINE_S
            received = None
            while received is None and time.monotonic() < deadline:
                odom_pub.publish(odom)  # until the server has taken the subscription
                with contextlib.suppress(TimeoutError):
                    log_time, received = client.message('/vehicle/odom', timeout=0.5)
            assert received is not None, 'no odometry within the deadline'
            assert received.pose.pose.position.x == 12.25
            assert log_time > 0
    finally:
        live.close()
        bridge.destroy_node()
        talker.destroy_node()


def test_every_recorded_topic_has_its_type() -> None:
    assert list(TOPIC_TYPES) == list(RECORDED_TOPICS)
    for type_name in TOPIC_TYPES.values():
        messages.get_message(type_name)


def test_a_busy_port_is_one_error_naming_it() -> None:
    with socket.socket() as busy:
        busy.bind(('127.0.0.1', 0))
        busy.listen()
        port = busy.getsockname()[1]
        with pytest.raises(CliError) as err:
            LiveView(port, {})
    assert str(err.value) == f'--foxglove: cannot listen on 127.0.0.1 port {port}: the port is busy'


@pytest.mark.slow
def test_dsm_run_streams_the_mission_live(tmp_path: Path) -> None:
    """A free-running mission (10 s of wall time) with --foxglove on any free port."""
    env = dict(os.environ, DSM_RUNTIME='builtin', OMP_NUM_THREADS='1')
    run = subprocess.Popen(
        [sys.executable, '-m', 'dsm_runtime.cli.main', 'run', '--inprocess', '--realtime',
         '--duration', '10', '--no-analysis', '--quiet', '--out', str(tmp_path / 'bag'),
         '--foxglove', '0'], stderr=subprocess.PIPE, text=True, env=env, cwd=REPO)
    try:
        assert run.stderr is not None
        url = None
        for line in run.stderr:
            found = re.search(r'live view on (ws://127\.0\.0\.1:\d+)', line)
            if found:
                url = found.group(1)
                break
        assert url is not None, 'no live view line'
        with FoxgloveClient(url) as client:
            client.subscribe(RECORDED_TOPICS[-1])  # the last channel made
            assert set(client.channels) == set(RECORDED_TOPICS)  # all there before any data
            client.subscribe('/vehicle/odom')
            _, odom = client.message('/vehicle/odom')
            assert odom.child_frame_id == 'base_link'
            assert client.subscribe('/riser/markers')['schemaName'] == (
                'visualization_msgs/msg/MarkerArray')
            _, markers = client.message('/riser/markers')
            assert any(m.ns == 'riser' for m in markers.markers)
        rest = run.stderr.read()
        assert run.wait(timeout=DEADLINE_S) == 0, rest[-2000:]
        counts = {t.name: t.count for t in BagReader(tmp_path / 'bag').topics}
        assert [t for t in RECORDED_TOPICS if not counts.get(t)] == []
    finally:
        if run.poll() is None:
            run.kill()
            run.wait()
