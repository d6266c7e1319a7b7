"""Recorder and Player nodes on the in-process transport."""

from __future__ import annotations

import time
from pathlib import Path

import pytest

from dsm_runtime import messages
from dsm_runtime import rclpy_compat as rclpy
from dsm_runtime.bag import BagError, BagReader, BagWriter
from dsm_runtime.bag.player import Player
from dsm_runtime.bag.recorder import Recorder
from dsm_runtime.rclpy_compat.executors import SingleThreadedExecutor
from dsm_runtime.rclpy_compat.parameter import Parameter
from dsm_runtime.rclpy_compat.signals import SignalHandlerOptions

String = messages.get_message('std_msgs/msg/String')
Odometry = messages.get_message('nav_msgs/msg/Odometry')
Clock = messages.get_message('rosgraph_msgs/msg/Clock')


@pytest.fixture
def context(monkeypatch):
    monkeypatch.setenv('DSM_TRANSPORT', 'inprocess')
    monkeypatch.setenv('DSM_RUNTIME', 'builtin')
    ctx = rclpy.Context()
    rclpy.init(args=[], context=ctx, signal_handler_options=SignalHandlerOptions.NO)
    yield ctx
    rclpy.try_shutdown(context=ctx)


def spin(executor, condition=lambda: False, timeout: float = 2.0) -> None:
    deadline = time.monotonic() + timeout
    while not condition() and time.monotonic() < deadline:
        executor.spin_once(timeout_sec=0.01)


def executor_for(ctx, *nodes) -> SingleThreadedExecutor:
    executor = SingleThreadedExecutor(context=ctx)
    for node in nodes:
        executor.add_node(node)
    return executor


def test_recorder_records_the_named_topics_with_receive_time(context, tmp_path: Path) -> None:
    talker = rclpy.create_node('talker', context=context)
    chatter = talker.create_publisher(String, '/chatter', 100)
    odom = talker.create_publisher(Odometry, '/odom', 100)
    writer = BagWriter(tmp_path / 'bag')
    recorder = Recorder(writer, ['/chatter'], context=context)
    executor = executor_for(context, talker, recorder)
    before = time.time_ns()
    sent = [f'm{i}' for i in range(20)]
    for text in sent:
        chatter.publish(String(data=text))
        odom.publish(Odometry())
    spin(executor, lambda: writer.message_count == len(sent))
    after = time.time_ns()
    recorder.destroy_node()
    writer.close()
    reader = BagReader(tmp_path / 'bag')
    assert [(t.name, t.type) for t in reader.topics] == [('/chatter', 'std_msgs/msg/String')]
    got = list(reader.messages())
    assert [messages.deserialize(d, 'std_msgs/msg/String').data for *_, d in got] == sent
    stamps = [stamp for _, _, stamp, _ in got]
    assert stamps == sorted(stamps) and before <= stamps[0] and stamps[-1] <= after
    assert reader.topics[0].offered_qos_profiles[0]['depth'] == 100


def test_recorder_all_topics_finds_topics_that_appear_later(context, tmp_path: Path) -> None:
    writer = BagWriter(tmp_path / 'bag')
    recorder = Recorder(writer, None, discovery_period=0.02, context=context)
    talker = rclpy.create_node('talker', context=context)
    executor = executor_for(context, talker, recorder)
    publisher = talker.create_publisher(Odometry, '/vehicle/odom', 10)
    spin(executor, lambda: '/vehicle/odom' in recorder.recorded)
    msg = Odometry()
    msg.pose.pose.position.x = 3.25
    publisher.publish(msg)
    spin(executor, lambda: writer.message_count == 1)
    recorder.destroy_node()
    writer.close()
    ((topic, type_name, _, data),) = BagReader(tmp_path / 'bag').messages()
    assert (topic, type_name) == ('/vehicle/odom', 'nav_msgs/msg/Odometry')
    assert messages.deserialize(data, type_name).pose.pose.position.x == 3.25


def test_recorder_stops_looking_once_every_named_topic_is_recorded(context,
                                                                    tmp_path: Path) -> None:
    writer = BagWriter(tmp_path / 'bag')
    recorder = Recorder(writer, ['/chatter', '/odom'], discovery_period=0.02, context=context)
    talker = rclpy.create_node('talker', context=context)
    executor = executor_for(context, talker, recorder)
    talker.create_publisher(String, '/chatter', 10)
    spin(executor, lambda: '/chatter' in recorder.recorded)
    assert recorder._rec_discovery_timer is not None  # /odom is still missing
    talker.create_publisher(Odometry, '/odom', 10)
    spin(executor, lambda: '/odom' in recorder.recorded)
    assert recorder._rec_discovery_timer is None
    assert len(recorder.timers) == 1  # the flush timer alone
    recorder.destroy_node()
    writer.close()


def test_recorder_of_all_topics_keeps_looking(context, tmp_path: Path) -> None:
    writer = BagWriter(tmp_path / 'bag')
    talker = rclpy.create_node('talker', context=context)
    talker.create_publisher(String, '/chatter', 10)
    recorder = Recorder(writer, None, discovery_period=0.02, context=context)
    assert '/chatter' in recorder.recorded and recorder._rec_discovery_timer is not None
    recorder.destroy_node()
    writer.close()


def test_recorder_without_discovery_records_what_it_finds_at_start(context,
                                                                   tmp_path: Path) -> None:
    talker = rclpy.create_node('talker', context=context)
    chatter = talker.create_publisher(String, '/chatter', 10)
    writer = BagWriter(tmp_path / 'bag')
    recorder = Recorder(writer, None, discovery=False, context=context)
    executor = executor_for(context, talker, recorder)
    later = talker.create_publisher(String, '/later', 10)
    chatter.publish(String(data='found at start'))
    later.publish(String(data='appeared later'))
    spin(executor, lambda: writer.message_count == 1)
    assert recorder._rec_discovery_timer is None and list(recorder.recorded) == ['/chatter']
    recorder.destroy_node()
    writer.close()
    assert [t for t, *_ in BagReader(tmp_path / 'bag').messages()] == ['/chatter']


def test_recorder_with_sim_time_stamps_with_the_clock(context, tmp_path: Path) -> None:
    talker = rclpy.create_node('sim', context=context)
    clock = talker.create_publisher(Clock, '/clock', 10)
    chatter = talker.create_publisher(String, '/chatter', 10)
    writer = BagWriter(tmp_path / 'bag')
    recorder = Recorder(writer, ['/chatter'], context=context,
                        parameter_overrides=[Parameter('use_sim_time', value=True)])
    executor = executor_for(context, talker, recorder)
    tick = Clock()
    tick.clock.sec, tick.clock.nanosec = 42, 500
    clock.publish(tick)
    spin(executor, lambda: recorder.get_clock().now().nanoseconds == 42_000_000_500)
    chatter.publish(String(data='at 42 s'))
    spin(executor, lambda: writer.message_count == 1)
    recorder.destroy_node()
    writer.close()
    ((_, _, stamp, _),) = BagReader(tmp_path / 'bag').messages()
    assert stamp == 42_000_000_500


def test_recorder_writes_in_process_messages_as_they_are_published(context, tmp_path: Path
                                                                    ) -> None:
    talker = rclpy.create_node('sim', context=context)
    clock = talker.create_publisher(Clock, '/clock', 10)
    chatter = talker.create_publisher(String, '/chatter', 10)
    writer = BagWriter(tmp_path / 'bag')
    recorder = Recorder(writer, ['/chatter', '/clock'], context=context,
                        parameter_overrides=[Parameter('use_sim_time', value=True)])
    assert talker.count_subscribers('/chatter') == 1
    for sec, text in ((7, 'a'), (8, 'b')):
        tick = Clock()
        tick.clock.sec = sec
        clock.publish(tick)
        chatter.publish(String(data=text))
    # nothing spun: each message is in the bag already, stamped with the /clock before it
    assert writer.message_count == 4
    recorder.destroy_node()
    assert talker.count_subscribers('/chatter') == 0
    writer.close()
    assert [(t, stamp) for t, _, stamp, _ in BagReader(tmp_path / 'bag').messages()] == [
        ('/clock', 7_000_000_000), ('/chatter', 7_000_000_000),
        ('/clock', 8_000_000_000), ('/chatter', 8_000_000_000)]


def write_bag(path: Path, topics: dict[str, list[tuple[int, object]]]) -> None:
    with BagWriter(path) as writer:
        handles = {topic: writer.add_topic(topic, messages.type_name_of(items[0][1]))
                   for topic, items in topics.items()}
        rows = sorted((stamp, topic, msg) for topic, items in topics.items()
                      for stamp, msg in items)
        for stamp, topic, msg in rows:
            writer.write(handles[topic], stamp, messages.serialize(msg))


def test_player_replays_in_order_and_publishes_clock(context, tmp_path: Path) -> None:
    start = 1_000_000_000_000
    sent = [(start + i * 20_000_000, String(data=f'p{i}')) for i in range(10)]
    write_bag(tmp_path / 'bag', {'/chatter': sent})
    listener = rclpy.create_node('listener', context=context)
    got, clocks = [], []
    listener.create_subscription(String, '/chatter', lambda m: got.append(m.data), 100)
    listener.create_subscription(
        Clock, '/clock', lambda m: clocks.append(m.clock.sec * 10**9 + m.clock.nanosec), 1000)
    player = Player(BagReader(tmp_path / 'bag'), rate=5.0, clock_hz=500.0, context=context)
    executor = executor_for(context, listener, player)
    assert player.play() == len(sent)
    spin(executor, lambda: len(got) == len(sent))
    assert got == [m.data for _, m in sent]
    assert clocks == sorted(clocks)
    assert start in clocks and sent[-1][0] in clocks
    assert all(start <= c <= sent[-1][0] for c in clocks)


def test_player_replays_a_recorded_clock_instead_of_its_own(context, tmp_path: Path) -> None:
    ticks = []
    for i in range(5):
        tick = Clock()
        tick.clock.sec = 100 + i
        ticks.append((i * 1_000_000, tick))
    write_bag(tmp_path / 'bag', {'/clock': ticks})
    listener = rclpy.create_node('listener', context=context)
    clocks = []
    listener.create_subscription(Clock, '/clock', lambda m: clocks.append(m.clock.sec), 100)
    player = Player(BagReader(tmp_path / 'bag'), clock_hz=1000.0, context=context)
    executor = executor_for(context, listener, player)
    player.play()
    spin(executor, lambda: len(clocks) == len(ticks))
    spin(executor, timeout=0.05)
    assert clocks == [100, 101, 102, 103, 104]


def test_player_bad_options(context, tmp_path: Path) -> None:
    write_bag(tmp_path / 'bag', {'/chatter': [(1, String(data='x'))]})
    reader = BagReader(tmp_path / 'bag')
    with pytest.raises(BagError, match="has no topic '/nope'"):
        Player(reader, topics=['/nope'], context=context)
    with pytest.raises(BagError, match='rate must be > 0'):
        Player(reader, rate=0.0, context=context)
