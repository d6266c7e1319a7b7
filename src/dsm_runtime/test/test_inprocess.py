"""In-process transport: pub/sub between nodes, QoS matching, history, graph, threads."""

from __future__ import annotations

import threading
import time

import pytest

from dsm_runtime import messages
from dsm_runtime import rclpy_compat as rclpy
from dsm_runtime.rclpy_compat.executors import ExternalShutdownException, SingleThreadedExecutor
from dsm_runtime.rclpy_compat.qos import (
    DurabilityPolicy,
    HistoryPolicy,
    QoSProfile,
    ReliabilityPolicy,
)
from dsm_runtime.rclpy_compat.signals import SignalHandlerOptions

String = messages.get_message('std_msgs/msg/String')
Odometry = messages.get_message('nav_msgs/msg/Odometry')
LATCHED = QoSProfile(depth=3, durability=DurabilityPolicy.TRANSIENT_LOCAL)


def node(ctx, name, **kwargs):
    return rclpy.create_node(name, context=ctx, **kwargs)


def drain(executor):
    """Run callbacks until no message is queued for the executor's context."""
    for _ in range(10_000):
        if not executor.context.ready:
            return
        executor.spin_once(timeout_sec=0)
    raise AssertionError('messages still queued')


def test_pub_sub_between_nodes_in_order(context):
    talker, listener = node(context, 'talker'), node(context, 'listener')
    got, raw = [], []
    listener.create_subscription(String, 'chatter', lambda m: got.append(m.data), 100)
    listener.create_subscription(String, '/chatter', raw.append, 100, raw=True)
    pub = talker.create_publisher(String, 'chatter', 10)
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(talker)
    executor.add_node(listener)
    sent = [String(data=f'msg {i}') for i in range(20)]
    for msg in sent:
        pub.publish(msg)
    drain(executor)
    assert got == [m.data for m in sent]
    assert raw == [messages.serialize(m) for m in sent]
    assert pub.get_subscription_count() == 2
    pub.publish(messages.serialize(String(data='as bytes')))
    drain(executor)
    assert got[-1] == 'as bytes'


def test_wrong_message_type_is_refused(context):
    pub = node(context, 'talker').create_publisher(String, '/chatter', 10)
    with pytest.raises(TypeError, match="'/chatter' expects std_msgs/msg/String, got "
                                        'nav_msgs/msg/Odometry'):
        pub.publish(Odometry())


def test_transient_local_late_joiner_gets_last_depth(context):
    talker, listener = node(context, 'talker'), node(context, 'listener')
    pub = talker.create_publisher(String, '/path', LATCHED)
    for i in range(5):
        pub.publish(String(data=str(i)))
    latched, volatile = [], []
    listener.create_subscription(String, '/path', lambda m: latched.append(m.data), LATCHED)
    listener.create_subscription(String, '/path', lambda m: volatile.append(m.data), 10)
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(listener)
    drain(executor)
    assert latched == ['2', '3', '4'] and volatile == []
    pub.publish(String(data='5'))
    drain(executor)
    assert latched[-1] == '5' and volatile == ['5']


def test_qos_request_versus_offered(context):
    talker, listener = node(context, 'talker'), node(context, 'listener')
    volatile_pub = talker.create_publisher(String, '/a', 10)
    best_effort_pub = talker.create_publisher(
        String, '/b', QoSProfile(depth=10, reliability=ReliabilityPolicy.BEST_EFFORT))
    got = []
    latched_sub = listener.create_subscription(String, '/a', got.append, LATCHED)
    reliable_sub = listener.create_subscription(String, '/b', got.append, 10)
    tolerant_sub = listener.create_subscription(
        String, '/b', got.append, QoSProfile(depth=1, reliability=ReliabilityPolicy.BEST_EFFORT))
    assert volatile_pub.get_subscription_count() == 0
    assert latched_sub.get_publisher_count() == 0
    assert reliable_sub.get_publisher_count() == 0
    assert tolerant_sub.get_publisher_count() == 1
    volatile_pub.publish(String(data='x'))
    best_effort_pub.publish(String(data='y'))
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(listener)
    drain(executor)
    assert [m.data for m in got] == ['y']


def test_keep_last_depth_drops_oldest(context):
    talker, listener = node(context, 'talker'), node(context, 'listener')
    got = []
    listener.create_subscription(String, '/burst', lambda m: got.append(m.data), 2)
    listener.create_subscription(
        String, '/burst', lambda m: got.append('all ' + m.data),
        QoSProfile(history=HistoryPolicy.KEEP_ALL))
    pub = talker.create_publisher(String, '/burst', 10)
    for i in range(5):
        pub.publish(String(data=str(i)))
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(listener)
    drain(executor)
    assert [g for g in got if not g.startswith('all')] == ['3', '4']
    assert [g for g in got if g.startswith('all')] == [f'all {i}' for i in range(5)]


def test_different_types_on_one_topic_do_not_match(context):
    talker, listener = node(context, 'talker'), node(context, 'listener')
    pub = talker.create_publisher(String, '/mixed', 10)
    sub = listener.create_subscription(Odometry, '/mixed', lambda m: None, 10)
    assert pub.get_subscription_count() == 0 and sub.get_publisher_count() == 0
    names = dict(listener.get_topic_names_and_types())
    assert names['/mixed'] == ['nav_msgs/msg/Odometry', 'std_msgs/msg/String']


def test_graph_queries_and_destroy(context):
    talker = node(context, 'talker', namespace='vehicle')
    listener = node(context, 'listener')
    talker.create_publisher(Odometry, 'odom', 10)
    listener.create_subscription(Odometry, '/vehicle/odom', lambda m: None, 10)
    assert talker.get_fully_qualified_name() == '/vehicle/talker'
    assert ('talker', '/vehicle') in listener.get_node_names_and_namespaces()
    assert set(listener.get_node_names()) >= {'talker', 'listener'}
    assert ('/vehicle/odom', ['nav_msgs/msg/Odometry']) in listener.get_topic_names_and_types()
    assert listener.count_publishers('/vehicle/odom') == 1
    assert talker.count_subscribers('odom') == 1
    talker.destroy_node()
    assert listener.count_publishers('/vehicle/odom') == 0
    assert 'talker' not in listener.get_node_names()


def test_remapping_and_renaming(context):
    talker = node(context, 'talker', cli_args=['--ros-args', '-r', 'chatter:=/renamed',
                                                '-r', '__node:=speaker', '-r', '__ns:=/deep'])
    assert (talker.get_name(), talker.get_namespace()) == ('speaker', '/deep')
    pub = talker.create_publisher(String, 'chatter', 10)
    assert pub.topic_name == '/renamed'
    private = talker.create_publisher(String, '~/status', 10)
    assert private.topic_name == '/deep/speaker/status'
    relative = talker.create_publisher(String, 'other', 10)
    assert relative.topic_name == '/deep/other'


def test_global_arguments_and_node_specific_rules(monkeypatch):
    monkeypatch.setenv('DSM_TRANSPORT', 'inprocess')
    ctx = rclpy.Context()
    rclpy.init(context=ctx, signal_handler_options=SignalHandlerOptions.NO,
               args=['prog', '--ros-args', '-r', 'talker:chatter:=/talk', '-r', 'odom:=/odom2'])
    try:
        talker, other = node(ctx, 'talker'), node(ctx, 'other')
        assert talker.create_publisher(String, 'chatter', 1).topic_name == '/talk'
        assert other.create_publisher(String, 'chatter', 1).topic_name == '/chatter'
        assert other.create_publisher(Odometry, 'odom', 1).topic_name == '/odom2'
        ignoring = node(ctx, 'ignoring', use_global_arguments=False)
        assert ignoring.create_publisher(Odometry, 'odom', 1).topic_name == '/odom'
    finally:
        rclpy.try_shutdown(context=ctx)


def test_delivery_from_another_thread_wakes_spin(context):
    talker, listener = node(context, 'talker'), node(context, 'listener')
    got = threading.Event()
    listener.create_subscription(String, '/cross', lambda m: got.set(), 10)
    pub = talker.create_publisher(String, '/cross', 10)
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(listener)
    thread = threading.Thread(target=lambda: pub.publish(String(data='x')))
    thread.start()
    for _ in range(50):
        executor.spin_once(timeout_sec=0.2)
        if got.is_set():
            break
    thread.join()
    assert got.is_set()


def test_shutdown_from_another_thread_ends_spin(context):
    listener = node(context, 'listener')
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(listener)
    timer = threading.Timer(0.05, context.request_shutdown)
    timer.start()
    with pytest.raises(ExternalShutdownException):
        executor.spin_once(timeout_sec=10)
    timer.join()
    assert not rclpy.ok(context=context)


def test_shutdown_releases_endpoints(monkeypatch):
    monkeypatch.setenv('DSM_TRANSPORT', 'inprocess')
    first, second = rclpy.Context(), rclpy.Context()
    for ctx in (first, second):
        rclpy.init(args=[], context=ctx, signal_handler_options=SignalHandlerOptions.NO)
    observer = node(second, 'observer')
    node(first, 'talker').create_publisher(String, '/shared', 10)
    assert observer.count_publishers('/shared') == 1
    rclpy.shutdown(context=first)
    assert observer.count_publishers('/shared') == 0
    with pytest.raises(RuntimeError, match='already'):
        rclpy.shutdown(context=first)
    rclpy.try_shutdown(context=second)


def test_context_can_be_initialized_again_after_shutdown(monkeypatch):
    monkeypatch.setenv('DSM_TRANSPORT', 'inprocess')
    ctx = rclpy.Context()
    for name, gone in (('first_life', None), ('second_life', 'first_life')):
        rclpy.init(args=[], context=ctx, signal_handler_options=SignalHandlerOptions.NO)
        with pytest.raises(RuntimeError, match='only be called once'):
            rclpy.init(args=[], context=ctx, signal_handler_options=SignalHandlerOptions.NO)
        names = node(ctx, name).get_node_names()
        assert rclpy.ok(context=ctx) and name in names and gone not in names
        rclpy.shutdown(context=ctx)
        assert not rclpy.ok(context=ctx)


def test_qos_profiles_like_rclpy():
    from dsm_runtime.rclpy_compat import qos
    with pytest.raises(qos.InvalidQoSProfileException):
        QoSProfile()
    with pytest.raises(qos.InvalidQoSProfileException):
        QoSProfile(history=HistoryPolicy.KEEP_LAST)
    shorthand = qos.qos_from_depth_or_profile(7)
    assert (shorthand.history, shorthand.depth, shorthand.reliability, shorthand.durability) == (
        HistoryPolicy.KEEP_LAST, 7, ReliabilityPolicy.RELIABLE, DurabilityPolicy.VOLATILE)
    assert shorthand == QoSProfile(depth=7) != QoSProfile(depth=8)
    sensor = qos.qos_profile_sensor_data
    assert (sensor.reliability, sensor.depth) == (ReliabilityPolicy.BEST_EFFORT, 5)
    assert qos.QoSPresetProfiles.get_from_short_key('sensor_data') == sensor
    assert ReliabilityPolicy.get_from_short_key('best_effort') == 2
    with pytest.raises(TypeError):
        qos.qos_from_depth_or_profile('10')


def test_callback_with_message_info(context):
    talker, listener = node(context, 'talker'), node(context, 'listener')
    infos = []
    sub = listener.create_subscription(String, '/info', lambda msg, info: infos.append(info), 10)
    assert sub.callback_type == sub.CallbackType.WithMessageInfo
    pub = talker.create_publisher(String, '/info', 10)
    pub.publish(String(data='a'))
    pub.publish(String(data='b'))
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(listener)
    drain(executor)
    assert [i['reception_sequence_number'] for i in infos] == [1, 2]
    assert infos[0]['received_timestamp'] <= infos[1]['received_timestamp']


def test_executor_shutdown_ends_spin_quietly(context):
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(node(context, 'listener'))
    stopper = threading.Timer(0.05, executor.shutdown)
    stopper.start()
    executor.spin()  # returns once the executor is shut down; the context stays up
    stopper.join()
    assert rclpy.ok(context=context) and executor.get_nodes() == []


def test_delivery_to_a_waiting_spin_wakes_it_before_its_timeout(context):
    """A delivery notifies only while a thread waits: one that comes during the wait must
    still end it, long before the spin's timeout."""
    talker, listener = node(context, 'talker'), node(context, 'listener')
    got = []
    listener.create_subscription(String, '/wake', lambda m: got.append(m.data), 10)
    pub = talker.create_publisher(String, '/wake', 10)
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(listener)
    spinner = threading.Thread(target=lambda: executor.spin_once(timeout_sec=600.0),
                               daemon=True)
    spinner.start()
    deadline = time.monotonic() + 30.0
    while context._waiters == 0 and time.monotonic() < deadline:
        time.sleep(0.001)  # until the spin waits
    assert context._waiters == 1
    pub.publish(String(data='now'))
    spinner.join(timeout=30.0)
    assert not spinner.is_alive() and got == ['now']


def test_executors_on_one_context_take_only_their_nodes_messages(context):
    talker = node(context, 'talker')
    left, right = node(context, 'left'), node(context, 'right')
    got = []
    for listener in (left, right):
        name = listener.get_name()
        listener.create_subscription(String, '/both', lambda m, n=name: got.append((n, m.data)),
                                     10)
    pub = talker.create_publisher(String, '/both', 10)
    left_executor = SingleThreadedExecutor(context=context)
    left_executor.add_node(left)
    right_executor = SingleThreadedExecutor(context=context)
    right_executor.add_node(right)
    for data in ('a', 'b'):
        pub.publish(String(data=data))
    for _ in range(2):
        right_executor.spin_once(timeout_sec=0)
    assert got == [('right', 'a'), ('right', 'b')]  # past the left node's queued messages
    right_executor.spin_once(timeout_sec=0)
    assert len(got) == 2
    drain(left_executor)
    assert got[2:] == [('left', 'a'), ('left', 'b')]


def test_messages_of_a_destroyed_subscription_or_removed_node_are_not_run(context):
    talker, listener = node(context, 'talker'), node(context, 'listener')
    got = []
    sub = listener.create_subscription(String, '/gone', lambda m: got.append(m.data), 10)
    listener.create_subscription(String, '/kept', lambda m: got.append(m.data), 10)
    gone = talker.create_publisher(String, '/gone', 10)
    kept = talker.create_publisher(String, '/kept', 10)
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(listener)
    gone.publish(String(data='dropped'))
    kept.publish(String(data='kept'))
    listener.destroy_subscription(sub)
    drain(executor)
    assert got == ['kept']
    executor.remove_node(listener)
    kept.publish(String(data='after removal'))
    executor.spin_once(timeout_sec=0)
    assert got == ['kept'] and len(context.ready) == 1


def test_each_form_of_a_message_is_made_once_per_publish(context):
    """Raw subscriptions share one serialization of an object, the others one message
    deserialized from published bytes."""
    talker, listener = node(context, 'talker'), node(context, 'listener')
    raw, objects = [], []
    for _ in range(2):
        listener.create_subscription(String, '/forms', raw.append, 10, raw=True)
        listener.create_subscription(String, '/forms', objects.append, 10)
    pub = talker.create_publisher(String, '/forms', 10)
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(listener)
    sent = String(data='once')
    pub.publish(sent)
    drain(executor)
    assert raw[0] is raw[1] and raw[0] == messages.serialize(sent)
    assert objects == [sent, sent] and objects[0] is sent
    data = messages.serialize(String(data='bytes'))
    pub.publish(data)
    drain(executor)
    assert raw[2] is data and raw[3] is data
    assert objects[2] is objects[3] and objects[2].data == 'bytes'
