"""BagWriter / BagReader: round trips checked with rosbags' and mcap's own readers."""

from __future__ import annotations

import os
import random
import shutil
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import pytest
import yaml
from mcap.reader import make_reader
from mcap.writer import Writer as McapWriter
from rosbags.rosbag2 import Reader as RosbagsReader
from rosbags.rosbag2.metadata import parse_qos
from rosbags.typesys import Stores, get_types_from_msg, get_typestore

from dsm_runtime import messages
from dsm_runtime.bag import BagError, BagReader, BagWriter, OfferedQos, qos_profiles_yaml

ODOM = 'nav_msgs/msg/Odometry'
STRING = 'std_msgs/msg/String'
TRACK = 'dsm_interfaces/msg/TrackCommand'
CLOCK = 'rosgraph_msgs/msg/Clock'


def odometry(rng: random.Random, i: int) -> object:
    msg = messages.get_message(ODOM)()
    msg.header.stamp.sec = i
    msg.header.frame_id = 'odom'
    msg.child_frame_id = 'base_link'
    msg.pose.pose.position.x = rng.uniform(-100, 100)
    msg.pose.pose.orientation.w = 1.0
    msg.pose.covariance[:] = [rng.random() for _ in range(36)]
    msg.twist.twist.angular.z = rng.uniform(-1, 1)
    return msg


def track_command(rng: random.Random, i: int) -> object:
    msg = messages.get_message(TRACK)()
    msg.header.stamp.nanosec = i
    msg.left_speed = rng.uniform(0, 1)
    msg.right_speed = rng.uniform(0, 1)
    return msg


def string(rng: random.Random, i: int) -> object:
    return messages.get_message(STRING)(data=f'hello {i} {rng.random()}')


def clock(rng: random.Random, i: int) -> object:
    msg = messages.get_message(CLOCK)()
    msg.clock.sec = i
    return msg


MAKERS = {'/vehicle/odom': (ODOM, odometry), '/chatter': (STRING, string),
          '/vehicle/track_cmd': (TRACK, track_command), '/clock': (CLOCK, clock)}


def write_bag(path: Path, n: int = 200, *, compression: str = 'zstd',
              custom_data: dict | None = None) -> list[tuple[str, str, int, bytes]]:
    """Write n messages spread over the topics of MAKERS; return what was written."""
    rng = random.Random(7)
    written = []
    with BagWriter(path, compression=compression, custom_data=custom_data) as writer:
        handles = {topic: writer.add_topic(topic, type_name, qos_profiles_yaml([OfferedQos()]))
                   for topic, (type_name, _) in MAKERS.items()}
        topics = list(MAKERS)
        for i in range(n):
            topic = topics[i % len(topics)]
            type_name, make = MAKERS[topic]
            data = messages.serialize(make(rng, i))
            stamp = 1_700_000_000_000_000_000 + i * 10_000_000
            writer.write(handles[topic], stamp, data)
            written.append((topic, type_name, stamp, data))
    return written


def jazzy_store_from_bag(connections) -> object:
    """A rosbags typestore that knows every type from the bag's own message definitions."""
    store = get_typestore(Stores.ROS2_JAZZY)
    for connection in connections:
        if connection.msgtype not in store.types:
            store.register(get_types_from_msg(connection.msgdef.data, connection.msgtype))
    return store


@pytest.mark.parametrize('compression', ['zstd', 'lz4', 'none'])
def test_round_trip_with_rosbags_reader(tmp_path: Path, compression: str) -> None:
    bag = tmp_path / 'bag'
    written = write_bag(bag, compression=compression)
    with RosbagsReader(bag) as reader:
        assert reader.message_count == len(written)
        got = [(c.topic, c.msgtype, t, bytes(raw)) for c, t, raw in reader.messages()]
        store = jazzy_store_from_bag(reader.connections)
        decoded = [store.deserialize_cdr(raw, c.msgtype) for c, _, raw in reader.messages()]
    assert got == written
    # The types rebuilt from the bag's schemas decode every message to the values written.
    for (topic, type_name, _, data), value in zip(written, decoded, strict=True):
        ours = messages.deserialize(data, type_name)
        if type_name == ODOM:
            assert value.pose.pose.position.x == ours.pose.pose.position.x
            assert list(value.pose.covariance) == list(ours.pose.covariance)
            assert value.child_frame_id == 'base_link'
        elif type_name == TRACK:
            assert (value.left_speed, value.right_speed) == (ours.left_speed, ours.right_speed)
        elif type_name == STRING:
            assert value.data == ours.data
        else:
            assert value.clock.sec == ours.clock.sec
        assert bytes(store.serialize_cdr(value, type_name)) == data, topic


def test_round_trip_with_mcap_reader(tmp_path: Path) -> None:
    bag = tmp_path / 'bag'
    written = write_bag(bag, compression='zstd')
    mcap_files = list(bag.glob('*.mcap'))
    assert [f.name for f in mcap_files] == ['bag_0.mcap']
    with mcap_files[0].open('rb') as stream:
        reader = make_reader(stream)
        assert reader.get_header().profile == 'ros2'
        summary = reader.get_summary()
        assert summary is not None and summary.statistics.message_count == len(written)
        assert {c.compression for c in summary.chunk_indexes} == {'zstd'}
        for channel in summary.channels.values():
            schema = summary.schemas[channel.schema_id]
            assert channel.message_encoding == 'cdr'
            assert schema.encoding == 'ros2msg'
            assert schema.name == MAKERS[channel.topic][0]
            assert schema.data.decode() == messages.message_definition(schema.name)
            assert channel.metadata['topic_type_hash'] == messages.type_hash(schema.name)
            assert parse_qos(channel.metadata['offered_qos_profiles'])[0].depth == 10
        got = [(c.topic, s.name, m.log_time, m.data) for s, c, m in reader.iter_messages()]
        records = {m.name: m.metadata for m in reader.iter_metadata()}
    assert got == written
    embedded = yaml.safe_load(records['rosbag2']['serialized_metadata'])
    assert embedded['message_count'] == len(written)


def test_metadata_yaml_is_rosbag2_version_9(tmp_path: Path) -> None:
    bag = tmp_path / 'bag'
    written = write_bag(bag, n=40, custom_data={'run': 'mission-1', 'params': {'k': 2}})
    info = yaml.safe_load((bag / 'metadata.yaml').read_text())['rosbag2_bagfile_information']
    assert info['version'] == 9
    assert info['storage_identifier'] == 'mcap'
    assert info['relative_file_paths'] == ['bag_0.mcap']
    assert info['compression_format'] == '' and info['compression_mode'] == ''
    stamps = [w[2] for w in written]
    assert info['starting_time']['nanoseconds_since_epoch'] == min(stamps)
    assert info['duration']['nanoseconds'] == max(stamps) - min(stamps)
    assert info['message_count'] == len(written)
    counts = {t['topic_metadata']['name']: t['message_count']
              for t in info['topics_with_message_count']}
    assert counts == {topic: sum(1 for w in written if w[0] == topic) for topic in MAKERS}
    topic = info['topics_with_message_count'][0]['topic_metadata']
    assert topic['serialization_format'] == 'cdr'
    assert topic['type_description_hash'].startswith('RIHS01_')
    assert topic['offered_qos_profiles'][0]['reliability'] == 'reliable'
    assert info['custom_data'] == {'run': 'mission-1', 'params': '{"k": 2}'}
    assert info['files'][0]['message_count'] == len(written)


def test_bag_reader_reports_what_was_written(tmp_path: Path) -> None:
    bag = tmp_path / 'bag'
    written = write_bag(bag, n=50, custom_data={'a': 'b'})
    reader = BagReader(bag)
    assert reader.warnings == [] and reader.finalised
    assert {(t.name, t.type, t.count) for t in reader.topics} == {
        (topic, type_name, sum(1 for w in written if w[0] == topic))
        for topic, (type_name, _) in MAKERS.items()}
    assert (reader.start, reader.end) == (written[0][2], written[-1][2])
    assert reader.duration == written[-1][2] - written[0][2]
    assert reader.custom_data == {'a': 'b'}
    assert list(reader.messages()) == written
    assert list(reader.messages(['/chatter'])) == [w for w in written if w[0] == '/chatter']


def _shuffled_bag(path: Path, compression: str) -> None:
    """Small chunks whose log times overlap (each message up to 30 steps early or late) and
    tie (two messages a step), as a bag recorded from several clocks can have them."""
    rng = random.Random(3)
    with BagWriter(path, compression=compression, chunk_size=2048) as writer:
        handles = {topic: writer.add_topic(topic, type_name)
                   for topic, (type_name, _) in MAKERS.items()}
        topics = list(MAKERS)
        for i in range(600):
            topic = topics[i % len(topics)]
            stamp = 1_000 * (30 + i // 2 + rng.randint(-30, 30))
            writer.write(handles[topic], stamp, messages.serialize(MAKERS[topic][1](rng, i)))


def _mcap_order(mcap: Path, topics: list[str] | None) -> list[tuple[str, str, int, bytes]]:
    with mcap.open('rb') as stream:
        return [(c.topic, s.name, m.log_time, m.data)
                for s, c, m in make_reader(stream).iter_messages(topics=topics)]


@pytest.mark.parametrize('compression', ['zstd', 'lz4', 'none'])
def test_messages_come_in_the_log_time_order_mcap_gives(tmp_path: Path,
                                                       compression: str) -> None:
    bag = tmp_path / 'bag'
    _shuffled_bag(bag, compression)
    reader = BagReader(bag)
    for topics in (None, ['/chatter', '/clock'], ['/nowhere']):
        got = list(reader.messages(topics))
        assert got == _mcap_order(bag / 'bag_0.mcap', topics)
    stamps = [stamp for _, _, stamp, _ in reader.messages()]
    assert len(stamps) == 600 and stamps == sorted(stamps) and len(set(stamps)) < 600


def test_unchunked_mcap_is_read_in_log_time_order(tmp_path: Path) -> None:
    mcap = tmp_path / 'plain.mcap'
    data = [messages.serialize(messages.get_message(STRING)(data=str(i))) for i in range(5)]
    with mcap.open('wb') as stream:
        writer = McapWriter(stream, use_chunking=False)
        writer.start(profile='ros2')
        schema = writer.register_schema(STRING, 'ros2msg',
                                        messages.message_definition(STRING).encode())
        channel = writer.register_channel('/chatter', 'cdr', schema)
        for stamp, payload in zip((30, 10, 40, 10, 20), data, strict=True):
            writer.add_message(channel, stamp, payload, stamp)
        writer.finish()
    got = list(BagReader(mcap).messages())
    assert [(stamp, payload) for _, _, stamp, payload in got] == [
        (10, data[1]), (10, data[3]), (20, data[4]), (30, data[0]), (40, data[2])]


def test_offered_qos_yaml_parses_like_rosbags() -> None:
    text = qos_profiles_yaml([OfferedQos('best_effort', 'transient_local', 'keep_last', 3)])
    (qos,) = parse_qos(text)
    assert (qos.reliability.name, qos.durability.name, qos.history.name, qos.depth) == (
        'BEST_EFFORT', 'TRANSIENT_LOCAL', 'KEEP_LAST', 3)


def test_exception_inside_context_still_finalises(tmp_path: Path) -> None:
    bag = tmp_path / 'bag'
    data = messages.serialize(messages.get_message(STRING)(data='x'))
    with pytest.raises(RuntimeError), BagWriter(bag) as writer:
        handle = writer.add_topic('/chatter', STRING)
        writer.write(handle, 5, data)
        raise RuntimeError('boom')
    with RosbagsReader(bag) as reader:
        assert [bytes(raw) for _, _, raw in reader.messages()] == [data]


def test_same_topic_same_handle_other_type_is_an_error(tmp_path: Path) -> None:
    with BagWriter(tmp_path / 'bag') as writer:
        handle = writer.add_topic('/chatter', STRING)
        assert writer.add_topic('/chatter', STRING) == handle
        with pytest.raises(BagError, match=r"'/chatter'.*std_msgs/msg/String"):
            writer.add_topic('/chatter', ODOM)
        with pytest.raises(BagError, match='handle 99'):
            writer.write(99, 0, b'')


def test_writer_refuses_existing_bag_and_bad_compression(tmp_path: Path) -> None:
    write_bag(tmp_path / 'bag', n=4)
    with pytest.raises(BagError, match='already exists'):
        BagWriter(tmp_path / 'bag')
    with pytest.raises(BagError, match="compression 'gzip'"):
        BagWriter(tmp_path / 'other', compression='gzip')


def test_reader_errors_name_the_file(tmp_path: Path) -> None:
    with pytest.raises(BagError, match='does not exist'):
        BagReader(tmp_path / 'missing')
    (tmp_path / 'empty').mkdir()
    with pytest.raises(BagError, match='not a rosbag2 bag'):
        BagReader(tmp_path / 'empty')
    garbage = tmp_path / 'garbage'
    garbage.mkdir()
    (garbage / 'garbage_0.mcap').write_bytes(b'this is not mcap at all')
    with pytest.raises(BagError, match=r'garbage_0\.mcap.* not an MCAP file'):
        BagReader(garbage)
    broken = tmp_path / 'broken'
    write_bag(broken, n=4)
    (broken / 'metadata.yaml').write_text('rosbag2_bagfile_information: [unclosed\n')
    with pytest.raises(BagError, match=r'metadata\.yaml.*malformed YAML'):
        BagReader(broken)


def test_truncated_bag_is_read_sequentially_with_a_warning(tmp_path: Path) -> None:
    bag = tmp_path / 'bag'
    rng = random.Random(1)
    with BagWriter(bag, chunk_size=4096) as writer:
        handle = writer.add_topic('/vehicle/odom', ODOM)
        payloads = [messages.serialize(odometry(rng, i)) for i in range(300)]
        for i, data in enumerate(payloads):
            writer.write(handle, i, data)
    mcap = bag / 'bag_0.mcap'
    size = mcap.stat().st_size
    cut = tmp_path / 'cut'
    cut.mkdir()
    # As a killed recorder leaves it: no metadata.yaml, the file cut mid-way.
    (cut / 'cut_0.mcap').write_bytes(mcap.read_bytes()[: size // 2])
    reader = BagReader(cut)
    assert not reader.finalised
    assert any('no metadata.yaml' in w for w in reader.warnings)
    assert any('not finalised' in w for w in reader.warnings)
    recovered = [data for _, _, _, data in reader.messages()]
    assert 0 < len(recovered) < len(payloads)
    assert recovered == payloads[: len(recovered)]
    assert reader.topics[0].count == len(recovered)


KILLED_WRITER = textwrap.dedent('''
    import sys, time
    from dsm_runtime import messages
    from dsm_runtime.bag import BagWriter
    writer = BagWriter(sys.argv[1], flush_interval=0.05)
    handle = writer.add_topic('/chatter', 'std_msgs/msg/String')
    cls = messages.get_message('std_msgs/msg/String')
    i = 0
    while True:
        writer.write(handle, i, messages.serialize(cls(data=str(i))))
        i += 1
        if i == 500:
            writer.flush()
            print('flushed', flush=True)
        time.sleep(0.0005)
''')


def test_sigkilled_writer_leaves_a_readable_prefix(tmp_path: Path) -> None:
    bag = tmp_path / 'bag'
    child = subprocess.Popen([sys.executable, '-c', KILLED_WRITER, str(bag)],
                             stdout=subprocess.PIPE, text=True)
    assert child.stdout is not None
    assert child.stdout.readline().strip() == 'flushed'
    time.sleep(0.2)
    child.send_signal(signal.SIGKILL)
    child.wait()
    reader = BagReader(bag)
    assert not reader.finalised
    values = [messages.deserialize(d, STRING).data for _, _, _, d in reader.messages()]
    assert len(values) >= 500
    assert values == [str(i) for i in range(len(values))]


def test_bag_copied_without_metadata_yaml_keeps_custom_data(tmp_path: Path) -> None:
    bag = tmp_path / 'bag'
    write_bag(bag, n=8, custom_data={'who': 'me'})
    bare = tmp_path / 'bare'
    bare.mkdir()
    shutil.copy(bag / 'bag_0.mcap', bare / 'bare_0.mcap')
    reader = BagReader(bare)
    assert reader.finalised and reader.message_count == 8
    assert reader.custom_data == {'who': 'me'}
    single = BagReader(bare / 'bare_0.mcap')
    assert single.message_count == 8 and single.warnings == []


def test_writer_closes_at_interpreter_exit(tmp_path: Path) -> None:
    bag = tmp_path / 'bag'
    script = ('import sys\nfrom dsm_runtime.bag import BagWriter\n'
              'w = BagWriter(sys.argv[1])\nw.write(w.add_topic("/c", "std_msgs/msg/String"), '
              '1, bytes(8))\nsys.exit(0)\n')
    subprocess.run([sys.executable, '-c', script, str(bag)], check=True,
                   env={**os.environ, 'PYTHONWARNINGS': 'ignore'})
    assert BagReader(bag).finalised
    assert (bag / 'metadata.yaml').is_file()


def test_corrupt_chunk_is_a_bag_error_naming_the_file(tmp_path: Path) -> None:
    bag = tmp_path / 'bag'
    write_bag(bag, n=100, compression='none')
    mcap = bag / 'bag_0.mcap'
    raw = bytearray(mcap.read_bytes())
    marker = raw.find(b'hello 1 ')  # inside an uncompressed chunk
    raw[marker:marker + 5] = b'HELLO'
    mcap.write_bytes(bytes(raw))
    reader = BagReader(bag)  # the summary is intact
    with pytest.raises(BagError, match=r"'.*bag_0\.mcap' is corrupt"):
        list(reader.messages())
