"""The generated CDR code: rosbags' bytes for every type, round trips, decode errors."""

from __future__ import annotations

import os
import random
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from dsm_runtime import messages
from dsm_runtime.bag import BagReader
from dsm_runtime.messages import MessageDecodeError, MessageFieldError
from dsm_runtime.messages.classes import numpy_dtype

REPO = Path(__file__).resolve().parents[3]
TYPESTORE = messages._STORE.typestore
GRAPH_TYPES = [
    'builtin_interfaces/msg/Time', 'std_msgs/msg/Header', 'std_msgs/msg/String',
    'rosgraph_msgs/msg/Clock', 'nav_msgs/msg/Odometry', 'nav_msgs/msg/Path',
    'geometry_msgs/msg/PoseStamped', 'geometry_msgs/msg/PointStamped',
    'geometry_msgs/msg/WrenchStamped', 'geometry_msgs/msg/TransformStamped',
    'tf2_msgs/msg/TFMessage', 'visualization_msgs/msg/MarkerArray',
    'rmw_dds_common/msg/ParticipantEntitiesInfo',
    *sorted(f'dsm_interfaces/msg/{path.stem}'
            for path in (REPO / 'src' / 'dsm_interfaces' / 'msg').glob('*.msg')),
]
# every standard type rosbags knows: many more field layouts than the node graph's
ALL_TYPES = sorted(set(GRAPH_TYPES) | set(TYPESTORE.fielddefs))
INT_RANGES = {'int8': 7, 'int16': 15, 'int32': 31, 'int64': 63, 'byte': 7}


def rosbags_bytes(msg: object) -> bytes:
    """rosbags' generated CDR code run on the same object (the reference encoder)."""
    return bytes(TYPESTORE.serialize_cdr(msg, msg.__msgtype__, little_endian=True))


def primitive(base: str, rng: random.Random) -> object:
    if base == 'bool':
        return rng.random() < 0.5
    if base in ('float32', 'float64'):
        value = rng.uniform(-1e6, 1e6)
        return float(np.float32(value)) if base == 'float32' else value
    if base == 'string':
        return ''.join(rng.choice('abcxyz_/é') for _ in range(rng.randrange(8)))
    if base in INT_RANGES:
        bits = INT_RANGES[base]
        return rng.randrange(-2**bits, 2**bits)
    bits = {'uint8': 8, 'char': 8, 'uint16': 16, 'uint32': 32, 'uint64': 64}[base]
    return rng.randrange(2**bits)


def filled(type_name: str, rng: random.Random) -> object:
    """A message with varied values: strings of 0..7 bytes, sequences of 0..3 items."""
    cls = messages.get_message(type_name)
    msg = cls()
    for spec in cls._field_specs:
        if spec.kind == 'message':
            value = filled(spec.base, rng)
        elif spec.kind in ('scalar', 'string'):
            value = primitive(spec.base, rng)
        else:
            count = spec.length if spec.kind == 'array' else rng.randrange(4)
            if spec.kind == 'sequence' and spec.length:
                count = min(count, spec.length)
            if spec.is_message:
                value = [filled(spec.base, rng) for _ in range(count)]
            else:
                value = [primitive(spec.base, rng) for _ in range(count)]
                if spec.is_numeric:
                    value = np.array(value, dtype=numpy_dtype(spec.base))
        setattr(msg, spec.attr, value)
    return msg


def samples(type_name: str) -> list[object]:
    rng = random.Random(type_name)
    return [messages.get_message(type_name)(), *(filled(type_name, rng) for _ in range(6))]


@pytest.mark.parametrize('type_name', ALL_TYPES)
def test_bytes_equal_rosbags_and_round_trip(type_name: str) -> None:
    for msg in samples(type_name):
        data = messages.serialize(msg)
        assert data == rosbags_bytes(msg)
        back = messages.deserialize(data, type_name)
        assert back == msg and type(back) is type(msg)
        assert back == TYPESTORE.deserialize_cdr(data, type_name)


def test_every_graph_type_has_generated_code() -> None:
    for type_name in GRAPH_TYPES:
        cls = messages.get_message(type_name)
        messages.deserialize(messages.serialize(cls()), type_name)
        assert messages._CODECS.serializers[cls] is not None
        assert messages._CODECS.deserializers[cls] is not None


def test_decoded_arrays_are_writeable_copies() -> None:
    Odometry = messages.get_message('nav_msgs/msg/Odometry')
    data = bytearray(messages.serialize(filled('nav_msgs/msg/Odometry', random.Random(1))))
    back = messages.deserialize(bytes(data), 'nav_msgs/msg/Odometry')
    back.pose.covariance[0] = 7.0
    assert isinstance(back, Odometry) and back.pose.covariance[0] == 7.0
    riser = messages.deserialize(messages.serialize(filled('dsm_interfaces/msg/RiserState',
                                                           random.Random(2))),
                                 'dsm_interfaces/msg/RiserState')
    riser.tension = np.append(riser.tension, 1.0)  # a sequence stays assignable
    assert riser.tension.flags.writeable and riser.tension.dtype == np.float64


def test_decode_accepts_buffers_and_big_endian() -> None:
    msg = filled('visualization_msgs/msg/MarkerArray', random.Random(3))
    data = messages.serialize(msg)
    assert messages.deserialize(memoryview(data), 'visualization_msgs/msg/MarkerArray') == msg
    assert messages.deserialize(bytearray(data), 'visualization_msgs/msg/MarkerArray') == msg
    big = bytes(TYPESTORE.serialize_cdr(msg, msg.__msgtype__, little_endian=False))
    assert messages.deserialize(big, 'visualization_msgs/msg/MarkerArray') == msg


@pytest.mark.parametrize('type_name', ['nav_msgs/msg/Odometry', 'tf2_msgs/msg/TFMessage',
                                       'dsm_interfaces/msg/RiserState',
                                       'visualization_msgs/msg/MarkerArray'])
def test_truncated_or_padded_bytes_fail_to_decode(type_name: str) -> None:
    data = messages.serialize(filled(type_name, random.Random(4)))
    for end in range(2, len(data), max(1, len(data) // 300)):
        with pytest.raises(MessageDecodeError, match=type_name):
            messages.deserialize(data[:end], type_name)
    messages.deserialize(data + b'\x00' * 3, type_name)  # CDR's trailing alignment padding
    with pytest.raises(MessageDecodeError, match='trailing bytes'):
        messages.deserialize(data + b'\x00' * 4, type_name)


def test_bad_strings_and_counts_fail_to_decode() -> None:
    String = messages.get_message('std_msgs/msg/String')
    data = messages.serialize(String(data='abc'))
    assert data == b'\x00\x01\x00\x00\x04\x00\x00\x00abc\x00'
    for bad in (data[:-1] + b'!', data[:4] + b'\x00' * 4 + data[8:],
                data[:4] + b'\xff\x00\x00\x00' + data[8:]):
        with pytest.raises(MessageDecodeError, match='std_msgs/msg/String'):
            messages.deserialize(bad, 'std_msgs/msg/String')
    path = messages.serialize(messages.get_message('nav_msgs/msg/Path')())
    with pytest.raises(MessageDecodeError, match='invalid sequence length 2147483647'):
        messages.deserialize(path[:-4] + b'\xff\xff\xff\x7f', 'nav_msgs/msg/Path')
    for type_name in ('geometry_msgs/msg/Polygon', 'std_msgs/msg/Float64MultiArray'):
        empty = messages.serialize(messages.get_message(type_name)())
        with pytest.raises(MessageDecodeError, match=type_name):
            messages.deserialize(empty[:-4] + b'\xff\xff\xff\x7f', type_name)


def test_serialize_errors_name_the_field() -> None:
    msg = filled('visualization_msgs/msg/MarkerArray', random.Random(5))
    msg.markers = [messages.get_message('visualization_msgs/msg/Marker')()]
    msg.markers[0].points = [messages.get_message('geometry_msgs/msg/Point')(), 'p']
    with pytest.raises(MessageFieldError, match=r"field 'markers\[0\]\.points\[1\]'"):
        messages.serialize(msg)
    msg.markers[0].points = []
    msg.markers[0].ns = None
    with pytest.raises(MessageFieldError, match=r"field 'markers\[0\]\.ns' expects string"):
        messages.serialize(msg)
    riser = messages.get_message('dsm_interfaces/msg/RiserState')()
    riser.top_tension = 'high'
    with pytest.raises(MessageFieldError, match="field 'top_tension' expects float64"):
        messages.serialize(riser)
    slip = messages.get_message('dsm_interfaces/msg/TrackingError')(segment_index=-1)
    with pytest.raises(MessageFieldError, match="field 'segment_index' expects uint32"):
        messages.serialize(slip)


@pytest.mark.slow
def test_a_mission_bag_reencodes_to_its_bytes(tmp_path: Path) -> None:
    out = tmp_path / 'bag'
    result = subprocess.run(
        [sys.executable, '-m', 'dsm_runtime.cli.main', 'run', '--inprocess', '--duration', '20',
         '--no-analysis', '--quiet', '--out', str(out)],
        capture_output=True, text=True, timeout=300, cwd=REPO,
        env=dict(os.environ, DSM_RUNTIME='builtin'))
    assert result.returncode == 0, result.stderr[-3000:]
    topics = set()
    for topic, type_name, _time, data in BagReader(out).messages():
        msg = messages.deserialize(data, type_name)
        assert msg == TYPESTORE.deserialize_cdr(data, type_name)
        assert messages.serialize(msg) == data == rosbags_bytes(msg), topic
        topics.add(topic)
    assert {'/riser/markers', '/riser/state', '/tf', '/vehicle/odom'} <= topics
