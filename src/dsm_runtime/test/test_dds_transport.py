"""The Cyclone DDS transport: cross-process pub/sub, ROS 2 wire names, QoS, graph, loopback.

Every test picks a random ROS domain in 100..200 and forces the loopback-only discovery
settings (ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST, no CYCLONEDDS_URI / ROS_STATIC_PEERS), in
this process and in the child processes it starts.
"""

import contextlib
import math
import os
import queue
import random
import signal
import subprocess
import sys
import textwrap
import threading
import time
from collections.abc import Callable

import pytest
from cyclonedds.builtin import (
    BuiltinDataReader,
    BuiltinTopicDcpsPublication,
    BuiltinTopicDcpsSubscription,
)
from cyclonedds.core import Policy
from cyclonedds.domain import DomainParticipant

from dsm_runtime import messages
from dsm_runtime.rclpy_compat.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from dsm_runtime.transport import dds as dds_module
from dsm_runtime.transport.dds import (
    DdsPublishError,
    DdsTopicError,
    DdsTransport,
    pad_cdr,
    unpad_cdr,
)
from dsm_runtime.transport.dds_config import cyclone_config_xml, discovery_options

pytestmark = pytest.mark.dds

TIMEOUT = 20.0
STRING = 'std_msgs/msg/String'
ODOMETRY = 'nav_msgs/msg/Odometry'

# Deterministic test messages, built the same way in this process and in the children.
BUILDERS = textwrap.dedent('''
    import numpy as np
    from dsm_runtime import messages

    def make_string(text):
        return messages.get_message('std_msgs/msg/String')(data=text)

    def make_odometry(seed):
        odom = messages.get_message('nav_msgs/msg/Odometry')(child_frame_id='base_link')
        odom.header.frame_id = 'odom'
        odom.header.stamp.sec, odom.header.stamp.nanosec = 1700000000 + seed, 123456789
        odom.pose.pose.position.x = 12.5 * seed
        odom.pose.pose.orientation.z = 0.25
        odom.pose.covariance = np.linspace(-1.0, 1.0, 36) * seed
        odom.twist.twist.linear.x = -0.75
        odom.twist.covariance = np.full(36, 1e-3)
        return odom
''')
_builders: dict = {}
exec(BUILDERS, _builders)
make_string: Callable = _builders['make_string']
make_odometry: Callable = _builders['make_odometry']

CHILD_PRELUDE = BUILDERS + textwrap.dedent('''
    import signal, sys, time
    # Ctrl-C as from a terminal, also when the tests run in a background job (SIGINT ignored)
    signal.signal(signal.SIGINT, signal.default_int_handler)
    from dsm_runtime.rclpy_compat.qos import DurabilityPolicy, QoSProfile
    from dsm_runtime.transport.dds import DdsTransport

    DOMAIN = int(sys.argv[1])

    def wait_for(predicate, what):
        deadline = time.monotonic() + 20.0
        while not predicate():
            if time.monotonic() > deadline:
                sys.exit('timed out waiting for ' + what)
            time.sleep(0.01)

    def say(*words):
        print(*words, flush=True)
''')


@pytest.fixture
def domain(monkeypatch) -> int:
    monkeypatch.setenv('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
    monkeypatch.delenv('CYCLONEDDS_URI', raising=False)
    monkeypatch.delenv('ROS_STATIC_PEERS', raising=False)
    return random.randint(100, 200)


@pytest.fixture
def transport(domain):
    t = DdsTransport(domain)
    yield t
    t.shutdown()


class Child:
    """A Python child process with line-wise stdout (read with a timeout) and stdin."""

    def __init__(self, code: str, domain_id: int) -> None:
        self.proc = subprocess.Popen(
            [sys.executable, '-c', code, str(domain_id)], stdin=subprocess.PIPE,
            stdout=subprocess.PIPE, text=True, env=dict(os.environ))
        self.lines: queue.Queue = queue.Queue()
        threading.Thread(target=self._read, daemon=True).start()

    def _read(self) -> None:
        for line in self.proc.stdout:
            self.lines.put(line.strip())
        self.lines.put(None)

    def expect(self, prefix: str) -> str:
        """The rest of the next line starting with prefix."""
        while True:
            line = self.lines.get(timeout=TIMEOUT)
            if line is None:
                raise AssertionError(f'child exited (rc={self.proc.wait()}) before {prefix!r}')
            if line.startswith(prefix):
                return line[len(prefix):].strip()

    def send(self, line: str) -> None:
        self.proc.stdin.write(line + '\n')
        self.proc.stdin.flush()

    def finish(self) -> int:
        if self.proc.poll() is None:
            with contextlib.suppress(BrokenPipeError):
                self.proc.stdin.close()
        try:
            return self.proc.wait(timeout=TIMEOUT)
        finally:
            if self.proc.poll() is None:
                self.proc.kill()
                self.proc.wait()


@pytest.fixture
def spawn():
    children: list[Child] = []

    def start(code: str, domain_id: int) -> Child:
        child = Child(CHILD_PRELUDE + textwrap.dedent(code), domain_id)
        children.append(child)
        return child

    yield start
    for child in children:
        child.finish()


def wait_for(predicate: Callable[[], bool], what: str) -> None:
    deadline = time.monotonic() + TIMEOUT
    while not predicate():
        if time.monotonic() > deadline:
            raise AssertionError(f'timed out waiting for {what}')
        time.sleep(0.01)


def collect(q: queue.Queue, n: int) -> list:
    return [q.get(timeout=TIMEOUT) for _ in range(n)]


NODE = ('test_node', '/')
DEFAULT_QOS = QoSProfile(depth=10)


def test_child_publishes_string_and_odometry_parent_receives_them_equal(transport, domain, spawn):
    objects: queue.Queue = queue.Queue()
    raw: queue.Queue = queue.Queue()
    odometry: queue.Queue = queue.Queue()
    transport.add_node(*NODE)
    transport.create_subscription(NODE, '/t/chatter', STRING, DEFAULT_QOS, objects.put, False)
    transport.create_subscription(NODE, '/t/chatter', STRING, DEFAULT_QOS, raw.put, True)
    transport.create_subscription(NODE, '/t/odom', ODOMETRY, DEFAULT_QOS, odometry.put, False)
    child = spawn('''
        t = DdsTransport(DOMAIN)
        node = ('child_talker', '/')
        t.add_node(*node)
        chatter = t.create_publisher(node, '/t/chatter', 'std_msgs/msg/String',
                                     QoSProfile(depth=10))
        odom = t.create_publisher(node, '/t/odom', 'nav_msgs/msg/Odometry', QoSProfile(depth=10))
        wait_for(lambda: chatter.subscription_count() >= 2 and odom.subscription_count() >= 1,
                 'subscribers')
        for text in ('hello from the child', 'hi', ''):
            chatter.publish(make_string(text))
        for seed in (1, 2):
            odom.publish(make_odometry(seed))
        say('published')
        sys.stdin.readline()
        t.shutdown()
    ''', domain)
    child.expect('published')
    expected = [make_string(t) for t in ('hello from the child', 'hi', '')]
    assert collect(objects, 3) == expected
    assert collect(raw, 3) == [messages.serialize(m) for m in expected]
    received = collect(odometry, 2)
    assert received == [make_odometry(1), make_odometry(2)]
    assert [messages.serialize(m) for m in received] == [
        messages.serialize(make_odometry(s)) for s in (1, 2)]
    assert child.finish() == 0


def test_parent_publishes_child_receives_them_equal(transport, domain, spawn):
    child = spawn('''
        from dsm_runtime import messages
        t = DdsTransport(DOMAIN)
        node = ('child_listener', '/')
        t.add_node(*node)
        got = []
        t.create_subscription(node, '/t/chatter', 'std_msgs/msg/String', QoSProfile(depth=10),
                              got.append, False)
        t.create_subscription(node, '/t/odom', 'nav_msgs/msg/Odometry', QoSProfile(depth=10),
                              got.append, False)
        wait_for(lambda: len(got) == 2, 'two messages')
        by_type = {type(m).__name__: m for m in got}
        say('string', by_type['String'] == make_string('to the child'))
        say('odometry', by_type['Odometry'] == make_odometry(3),
            messages.serialize(by_type['Odometry']).hex())
        t.shutdown()
    ''', domain)
    transport.add_node(*NODE)
    chatter = transport.create_publisher(NODE, '/t/chatter', STRING, DEFAULT_QOS)
    odom = transport.create_publisher(NODE, '/t/odom', ODOMETRY, DEFAULT_QOS)
    wait_for(lambda: chatter.subscription_count() == 1 and odom.subscription_count() == 1,
             'the child subscriptions')
    chatter.publish(make_string('to the child'))
    odom.publish(messages.serialize(make_odometry(3)))  # serialized bytes publish as well
    assert child.expect('string') == 'True'
    equal, cdr = child.expect('odometry').split()
    assert equal == 'True'
    assert bytes.fromhex(cdr) == messages.serialize(make_odometry(3))
    assert child.finish() == 0


def test_wire_topic_type_names_and_user_data_are_ros2s(transport, domain):
    transport.add_node(*NODE)
    transport.create_publisher(NODE, '/chatter', STRING, DEFAULT_QOS)
    transport.create_subscription(NODE, '/chatter', STRING, QoSProfile(depth=5), print, False)
    observer = DomainParticipant(domain)
    endpoints = {kind: (BuiltinDataReader(observer, topic), [])
                 for kind, topic in (('publication', BuiltinTopicDcpsPublication),
                                     ('subscription', BuiltinTopicDcpsSubscription))}

    def discovered() -> bool:
        for reader, found in endpoints.values():
            found.extend(s for s in reader.take(64) if s.topic_name == 'rt/chatter'
                         and s.participant_key.bytes == transport.guid)
        return all(found for _, found in endpoints.values())

    wait_for(discovered, 'the DCPSPublication and DCPSSubscription of rt/chatter')
    (pub,), (sub,) = (found for _, found in endpoints.values())
    for endpoint, depth in ((pub, 10), (sub, 5)):
        assert endpoint.type_name == 'std_msgs::msg::dds_::String_'
        user_data = endpoint.qos[Policy.Userdata].data
        assert user_data == f'typehash={messages.type_hash(STRING)};'.encode()
        assert user_data.startswith(b'typehash=RIHS01_')
        assert isinstance(endpoint.qos[Policy.Reliability], Policy.Reliability.Reliable)
        assert endpoint.qos[Policy.Durability] == Policy.Durability.Volatile
        assert endpoint.qos[Policy.History] == Policy.History.KeepLast(depth)
        assert endpoint.qos[Policy.DataRepresentation] == Policy.DataRepresentation(
            use_cdrv0_representation=True)


def test_transient_local_late_joiner_gets_last_depth_volatile_gets_nothing(
        transport, domain, spawn):
    child = spawn('''
        t = DdsTransport(DOMAIN)
        node = ('child_latcher', '/')
        t.add_node(*node)
        tl = QoSProfile(depth=3, durability=DurabilityPolicy.TRANSIENT_LOCAL)
        latched = t.create_publisher(node, '/t/latched', 'std_msgs/msg/String', tl)
        volatile = t.create_publisher(node, '/t/volatile', 'std_msgs/msg/String',
                                      QoSProfile(depth=10))
        for i in range(5):
            latched.publish(make_string(f'm{i}'))
            volatile.publish(make_string(f'v{i}'))
        say('published')
        sys.stdin.readline()
        volatile.publish(make_string('marker'))
        sys.stdin.readline()
        t.shutdown()
    ''', domain)
    child.expect('published')
    transport.add_node(*NODE)
    latched: queue.Queue = queue.Queue()
    volatile: queue.Queue = queue.Queue()
    tl = QoSProfile(depth=3, durability=DurabilityPolicy.TRANSIENT_LOCAL)
    transport.create_subscription(NODE, '/t/latched', STRING, tl, latched.put, False)
    sub = transport.create_subscription(NODE, '/t/volatile', STRING, DEFAULT_QOS, volatile.put,
                                        False)
    assert [m.data for m in collect(latched, 3)] == ['m2', 'm3', 'm4']
    wait_for(lambda: sub.publisher_count() == 1, 'the volatile publisher')
    child.send('marker')
    assert volatile.get(timeout=TIMEOUT).data == 'marker'  # nothing published before joining
    assert latched.empty() and volatile.empty()
    child.send('quit')
    assert child.finish() == 0


PLAIN_PEER = '''
    # A plain Cyclone DDS peer using only ROS 2's naming conventions, as a ROS 2 node would.
    from dataclasses import dataclass
    from cyclonedds.core import Policy, Qos
    from cyclonedds.domain import Domain, DomainParticipant
    from cyclonedds.idl import IdlStruct
    from cyclonedds.pub import DataWriter
    from cyclonedds.sub import DataReader
    from cyclonedds.topic import Topic

    @dataclass
    class String_(IdlStruct, typename='std_msgs::msg::dds_::String_'):
        data: str

    domain = Domain(DOMAIN, '<CycloneDDS><Domain><General><Interfaces>'
                    '<NetworkInterface name="lo"/></Interfaces>'
                    '<AllowMulticast>false</AllowMulticast></General><Discovery>'
                    '<ParticipantIndex>auto</ParticipantIndex>'
                    '<MaxAutoParticipantIndex>64</MaxAutoParticipantIndex>'
                    '<Peers><Peer address="localhost"/></Peers></Discovery></Domain></CycloneDDS>')
    dp = DomainParticipant(DOMAIN)
    qos = Qos(Policy.Reliability.Reliable(max_blocking_time=10**9), Policy.History.KeepLast(10),
              Policy.Durability.Volatile)
    writer = DataWriter(dp, Topic(dp, 'rt/t/from_peer', String_), qos)
    reader = DataReader(dp, Topic(dp, 'rt/t/to_peer', String_), qos)
    wait_for(lambda: writer.get_publication_matched_status().current_count == 2, 'two readers')
    writer.write(String_(data='from the plain peer'))
    got = []
    wait_for(lambda: got.extend(reader.take(10)) or got, 'a sample')
    say('got', repr(got[0].data))
    sys.stdin.readline()
'''


def test_plain_cyclonedds_peer_exchanges_messages_both_ways(transport, domain, spawn):
    child = spawn(PLAIN_PEER, domain)
    transport.add_node(*NODE)
    received: queue.Queue = queue.Queue()
    raw: queue.Queue = queue.Queue()
    transport.create_subscription(NODE, '/t/from_peer', STRING, DEFAULT_QOS, received.put, False)
    transport.create_subscription(NODE, '/t/from_peer', STRING, DEFAULT_QOS, raw.put, True)
    pub = transport.create_publisher(NODE, '/t/to_peer', STRING, DEFAULT_QOS)
    wait_for(lambda: pub.subscription_count() == 1, 'the peer reader')
    pub.publish(make_string('to the plain peer'))
    assert received.get(timeout=TIMEOUT) == make_string('from the plain peer')
    # the peer pads to 4 bytes without noting it in the header: the payload still decodes
    assert messages.deserialize(raw.get(timeout=TIMEOUT), STRING) == make_string(
        'from the plain peer')
    assert child.expect('got') == repr('to the plain peer')
    child.send('quit')
    assert child.finish() == 0


def test_ros_discovery_info_names_nodes_across_processes(transport, domain, spawn):
    transport.add_node('graph_probe', '/')
    child = spawn('''
        t = DdsTransport(DOMAIN)
        node = ('remote_node', '/ns1')
        t.add_node(*node)
        pub = t.create_publisher(node, '/ns1/remote_topic', 'std_msgs/msg/String',
                                 QoSProfile(depth=10))
        say('guids', t.guid.hex(), pub.guid.hex())
        wait_for(lambda: ('graph_probe', '/') in t.node_names_and_namespaces(), 'the parent')
        say('seen')
        sys.stdin.readline()
        t.shutdown()
    ''', domain)
    participant, writer = (bytes.fromhex(g) for g in child.expect('guids').split())
    child.expect('seen')
    wait_for(lambda: ('remote_node', '/ns1') in transport.node_names_and_namespaces(),
             'remote_node in the node list')
    assert ('graph_probe', '/') in transport.node_names_and_namespaces()
    wait_for(lambda: ('/ns1/remote_topic', [STRING]) in transport.topic_names_and_types(),
             'the remote topic')
    assert transport.count_publishers('/ns1/remote_topic') == 1
    assert transport.count_subscribers('/ns1/remote_topic') == 0

    # the sample on the wire, decoded independently as rmw_dds_common/ParticipantEntitiesInfo
    infos = ros_discovery_samples(domain)
    info = next(i for i in infos if bytes(i.gid.data) == participant)
    (node_info,) = info.node_entities_info_seq
    assert (node_info.node_name, node_info.node_namespace) == ('remote_node', '/ns1')
    assert [bytes(g.data) for g in node_info.writer_gid_seq] == [writer]
    assert list(node_info.reader_gid_seq) == []
    # ... and the writer GID is the key ROS tools see for that publication
    observer = DomainParticipant(domain)
    reader = BuiltinDataReader(observer, BuiltinTopicDcpsPublication)
    keys: list = []
    wait_for(lambda: keys.extend(s.key.bytes for s in reader.take(64)
                                 if s.topic_name == 'rt/ns1/remote_topic') or keys,
             'the DCPSPublication of the remote topic')
    assert keys == [writer]

    child.send('quit')
    assert child.finish() == 0
    wait_for(lambda: ('remote_node', '/ns1') not in transport.node_names_and_namespaces(),
             'remote_node to leave the node list')


def ros_discovery_samples(domain_id: int) -> list:
    """ros_discovery_info samples read by a separate participant, via rosbags' CDR decoder."""
    from cyclonedds._clayer import ddspy_take
    from cyclonedds.core import InstanceState, Qos, SampleState, ViewState
    from cyclonedds.sub import DataReader
    from cyclonedds.topic import Topic

    from dsm_runtime.transport.dds_graph import ParticipantEntitiesInfo_

    dp = DomainParticipant(domain_id)
    reader = DataReader(dp, Topic(dp, 'ros_discovery_info', ParticipantEntitiesInfo_), Qos(
        Policy.Reliability.Reliable(max_blocking_time=10**9), Policy.Durability.TransientLocal,
        Policy.History.KeepAll))
    found: list = []

    def take() -> bool:
        samples = ddspy_take(reader._ref, SampleState.Any | ViewState.Any | InstanceState.Any, 64)
        found.extend(messages.deserialize(unpad_cdr(data), 'rmw_dds_common/msg/'
                                          'ParticipantEntitiesInfo')
                     for data, info in samples if info.valid_data)
        return len({bytes(i.gid.data) for i in found}) >= 2

    wait_for(take, 'two participants on ros_discovery_info')
    return found


def test_graph_queries_and_endpoint_counts_in_one_process(transport):
    transport.add_node(*NODE)
    pub = transport.create_publisher(NODE, '/t/a/b', STRING, DEFAULT_QOS)
    assert ('/t/a/b', [STRING]) in transport.topic_names_and_types()
    assert transport.count_publishers('/t/a/b') == 1
    assert transport.count_subscribers('/t/a/b') == 0
    sub = transport.create_subscription(NODE, '/t/a/b', STRING, DEFAULT_QOS, lambda m: None,
                                        False)
    wait_for(lambda: pub.subscription_count() == 1 and sub.publisher_count() == 1, 'matching')
    assert transport.count_subscribers('/t/a/b') == 1
    sub.destroy()
    wait_for(lambda: pub.subscription_count() == 0, 'the subscription to go')
    assert transport.count_subscribers('/t/a/b') == 0
    assert NODE in transport.node_names_and_namespaces()
    transport.remove_node(*NODE)
    assert NODE not in transport.node_names_and_namespaces()


def test_graph_answers_follow_endpoints_of_another_participant(transport, domain,
                                                               monkeypatch):
    """Cached discovery data is read again when the built-in readers have news (not on
    a timer: the cache's age limit is lifted here)."""
    monkeypatch.setattr(dds_module, 'GRAPH_CACHE_S', math.inf)
    assert transport.count_publishers('/t/remote') == 0  # fills the cache
    other = DdsTransport(domain)
    try:
        other.add_node('remote_node', '/')
        pub = other.create_publisher(('remote_node', '/'), '/t/remote', STRING, DEFAULT_QOS)
        wait_for(lambda: transport.count_publishers('/t/remote') == 1, 'the remote publisher')
        assert ('/t/remote', [STRING]) in transport.topic_names_and_types()
        wait_for(lambda: ('remote_node', '/') in transport.node_names_and_namespaces(),
                 'the remote node')
        pub.destroy()
        wait_for(lambda: transport.count_publishers('/t/remote') == 0, 'the publisher to go')
    finally:
        other.shutdown()
    wait_for(lambda: ('remote_node', '/') not in transport.node_names_and_namespaces(),
             'the remote participant to go')


def test_wait_for_all_acked_waits_for_the_reader_of_another_process(transport, domain,
                                                                    spawn):
    child = spawn('''
        from dsm_runtime.rclpy_compat.qos import ReliabilityPolicy
        t = DdsTransport(DOMAIN)
        got = []
        t.create_subscription(('child_listener', '/'), '/t/acked', 'std_msgs/msg/String',
                              QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE),
                              got.append, True)
        say('ready')
        wait_for(lambda: len(got) == 200, '200 messages')
        say('received', len(got))
        t.shutdown()
    ''', domain)
    child.expect('ready')
    pub = transport.create_publisher(NODE, '/t/acked', STRING, QoSProfile(
        depth=1000, reliability=ReliabilityPolicy.RELIABLE))
    wait_for(lambda: pub.subscription_count() == 1, 'the child subscription')
    assert pub.wait_for_all_acked(0)  # nothing written yet
    for i in range(200):
        pub.publish(make_string(f'm{i}'))
    # the reader acknowledges on the writer's heartbeat, not as each sample is written
    assert not pub.wait_for_all_acked(0)
    assert pub.wait_for_all_acked(round(TIMEOUT * 1e9))
    assert child.expect('received') == '200'
    assert child.finish() == 0


def test_same_topic_with_another_type_is_rejected(transport):
    transport.create_publisher(NODE, '/typed', STRING, DEFAULT_QOS)
    with pytest.raises(DdsTopicError, match="topic '/typed' already has type std_msgs/msg/Str"):
        transport.create_subscription(NODE, '/typed', ODOMETRY, DEFAULT_QOS, print, False)


def test_publishing_the_wrong_message_type_names_the_topic(transport):
    pub = transport.create_publisher(NODE, '/typed', STRING, DEFAULT_QOS)
    with pytest.raises(TypeError, match="publisher on '/typed' expects std_msgs/msg/String"):
        pub.publish(make_odometry(1))


@pytest.mark.parametrize('data', [b'', b'\x00', b'\x00\x07\x00\x00abcd',
                                  b'\x00\x01\x00\x00\xff\xff\xff\xff'])
def test_publishing_invalid_cdr_bytes_names_the_topic(transport, data):
    pub = transport.create_publisher(NODE, '/typed', ODOMETRY, DEFAULT_QOS)
    with pytest.raises(DdsPublishError, match="cannot publish on '/typed'"):
        pub.publish(data)


def test_shutdown_is_idempotent_and_final(domain):
    t = DdsTransport(domain)
    t.add_node(*NODE)
    pub = t.create_publisher(NODE, '/x', STRING, DEFAULT_QOS)
    t.shutdown()
    t.shutdown()
    assert pub.subscription_count() == 0
    with pytest.raises(RuntimeError, match='shut down'):
        t.create_publisher(NODE, '/y', STRING, DEFAULT_QOS)
    # the domain can be joined again afterwards
    again = DdsTransport(domain)
    again.shutdown()


def test_ctrl_c_leaves_no_hanging_threads(domain, spawn):
    child = spawn('''
        import threading
        t = DdsTransport(DOMAIN)
        t.add_node('sleeper', '/')
        t.create_subscription(('sleeper', '/'), '/t/chatter', 'std_msgs/msg/String',
                              QoSProfile(depth=10), print, False)
        t.create_publisher(('sleeper', '/'), '/t/chatter', 'std_msgs/msg/String',
                           QoSProfile(depth=10)).publish(make_string('x'))
        try:
            say('ready')
            time.sleep(60)
        except KeyboardInterrupt:
            say('interrupted', threading.active_count())
        # no explicit shutdown: the transport is shut down at interpreter exit
    ''', domain)
    child.expect('ready')
    child.proc.send_signal(signal.SIGINT)
    assert child.expect('interrupted') == '1'  # DDS threads are not Python threads
    assert child.finish() == 0


@pytest.mark.parametrize('bad', [-1, 233, 'seven', True])
def test_invalid_domain_id_is_named(bad):
    with pytest.raises(ValueError, match='ROS_DOMAIN_ID'):
        DdsTransport(bad)


@pytest.mark.parametrize('payload', [b'', b'a', b'ab', b'abc', b'abcd', b'abcde'])
def test_cdr_padding_round_trip(payload):
    cdr = b'\x00\x01\x00\x00' + payload
    padded = pad_cdr(cdr)
    assert len(padded) % 4 == 0
    assert padded[3] & 3 == len(padded) - len(cdr)
    assert unpad_cdr(padded) == cdr


def test_loopback_only_default_config_is_used_and_binds_no_other_interface(transport):
    xml = transport.config_xml
    assert xml == cyclone_config_xml(discovery_options())
    assert '<NetworkInterface name="lo"/>' in xml
    assert '<AllowMulticast>false</AllowMulticast>' in xml
    assert '<Peer address="localhost"/>' in xml
    try:
        out = subprocess.run(['ss', '-uanp'], capture_output=True, text=True, check=True).stdout
    except (OSError, subprocess.CalledProcessError):
        pytest.skip('ss is not available')
    mine = [line.split() for line in out.splitlines() if f'pid={os.getpid()},' in line]
    assert mine, 'no UDP sockets of this process found'
    local_hosts = {fields[3].rsplit(':', 1)[0] for fields in mine}
    # Cyclone binds its receive sockets to the wildcard address and its transmit socket to
    # the selected interface: only 127.0.0.1 may appear as a specific address.
    assert local_hosts <= {'127.0.0.1', '0.0.0.0', '*', '[::]'}
    assert '127.0.0.1' in local_hosts


def test_every_new_participant_learns_the_nodes_already_announced(transport, domain):
    # the announcements of the nodes already there reach a new participant at once, while
    # its graph reader is being built: none of them may be lost to it
    transport.add_node('early', '/')
    for _ in range(8):
        late = DdsTransport(domain)
        try:
            wait_for(lambda t=late: ('early', '/') in t.node_names_and_namespaces(),
                     "the node announced before the participant's reader existed")
        finally:
            late.shutdown()


def test_a_new_subscription_gets_the_latched_sample_of_a_participant_already_there(
        transport, domain):
    # the transient local sample can reach the reader while it is being built: it must be
    # delivered all the same (in one process it always arrives then)
    latched = QoSProfile(depth=1, durability=DurabilityPolicy.TRANSIENT_LOCAL)
    pub = transport.create_publisher(NODE, '/latched', STRING, latched)
    pub.publish(messages.get_message(STRING)(data='plan'))
    for _ in range(4):
        late = DdsTransport(domain)
        got: queue.Queue = queue.Queue()
        try:
            late.create_subscription(('late', '/'), '/latched', STRING, latched, got.put, False)
            assert got.get(timeout=TIMEOUT).data == 'plan'
        finally:
            late.shutdown()


def waiting_transport(domain_id: int) -> DdsTransport:
    t = DdsTransport(domain_id)
    t.deliver_on_wait()
    return t


def test_a_wait_delivers_without_setting_its_own_interrupt(domain):
    """A delivery from within the wait asks to interrupt it (as the context's does): the wait
    has ended, so the guard stays clear and the next wait blocks."""
    t = waiting_transport(domain)
    try:
        got, guard_set = [], []

        def deliver(msg: object) -> None:
            got.append(msg.data)
            t.interrupt()
            guard_set.append(t._waitset._guard.read())

        pub = t.create_publisher(NODE, '/t/wait', STRING, DEFAULT_QOS)
        t.create_subscription(NODE, '/t/wait', STRING, DEFAULT_QOS, deliver, False)
        wait_for(lambda: pub.subscription_count() == 1, 'matching')
        pub.publish(make_string('one'))
        pub.publish(make_string('two'))
        deadline = time.monotonic() + TIMEOUT
        while len(got) < 2 and time.monotonic() < deadline:
            t.wait_for_data(round(TIMEOUT * 1e9))
        assert got == ['one', 'two']
        assert guard_set == [False, False]
        assert not t._waitset.wait(0)[1]
    finally:
        t.shutdown()


def test_an_interrupt_from_another_thread_ends_the_current_or_next_wait_once(domain):
    t = waiting_transport(domain)
    try:
        t.create_subscription(NODE, '/t/wait', STRING, DEFAULT_QOS, lambda m: None, False)
        t.interrupt()  # before the wait: the next one returns at once
        t.wait_for_data(-1)
        assert not t._waitset._guard.read()  # reported and cleared
        waiter = threading.Thread(target=t.wait_for_data, args=(-1,))
        waiter.start()
        wait_for(lambda: t._delivering is not None, 'the wait to start')
        t.interrupt()
        waiter.join(TIMEOUT)
        assert not waiter.is_alive()
        assert not t._waitset._guard.read()
    finally:
        t.shutdown()
