"""A bag's messages decoded with the definition the bag was written with, where the project's
definition has changed since (a message that gained a field)."""

from pathlib import Path

import pytest
from rosbags.typesys import Stores, get_types_from_msg, get_typestore

from dsm_runtime import messages
from dsm_runtime.bag import BagDecoder, BagError, BagReader, BagWriter

TYPE = 'dsm_interfaces/msg/TrackingError'
ADDED = 'float64 radius_ahead'


def older_definition() -> str:
    """TrackingError as it was before it gained radius_ahead, with its dependencies."""
    current = messages.message_definition(TYPE)
    lines = current.splitlines(keepends=True)
    older = [line for line in lines if not line.startswith(ADDED)]
    assert len(older) == len(lines) - 1
    return ''.join(older)


def older_message(e: float, finished: bool) -> bytes:
    """CDR of an older TrackingError, serialised by rosbags from the older definition."""
    store = get_typestore(Stores.ROS2_JAZZY)
    main = older_definition().split('=' * 80)[0]
    store.register(get_types_from_msg(main, TYPE))
    cls = store.types[TYPE]
    time = store.types['builtin_interfaces/msg/Time'](sec=3, nanosec=5)
    header = store.types['std_msgs/msg/Header'](stamp=time, frame_id='map')
    msg = cls(header=header, e=e, alpha=0.1, delta_theta=0.0, segment_index=2,
              segment_type=1, radius=8.0, nominal_ratio=1.67, progress=12.0,
              path_length=551.1, finished=finished)
    return bytes(store.serialize_cdr(msg, TYPE))


def test_a_bag_of_an_older_definition_is_decoded_with_it(tmp_path: Path) -> None:
    bag = tmp_path / 'older'
    with BagWriter(bag) as writer:
        handle = writer.add_topic('/vehicle/tracking_error', TYPE,
                                  message_definition=older_definition(), type_hash='')
        for k, e in enumerate((0.25, -0.5)):
            writer.write(handle, k, older_message(e, finished=k == 1))
    reader = BagReader(bag)
    raw = [data for _, _, _, data in reader.messages()]
    with pytest.raises(messages.MessageDecodeError):
        messages.deserialize(raw[0], TYPE)  # the project's definition cannot read it
    decoder = BagDecoder(reader)
    assert decoder.own_definitions == [TYPE]
    decoded = [decoder.decode(data, TYPE) for data in raw]
    assert [(m.e, m.finished, m.radius, m.header.stamp.sec) for m in decoded] == [
        (0.25, False, 8.0, 3), (-0.5, True, 8.0, 3)]


def test_a_bag_of_the_current_definitions_uses_the_project_classes(tmp_path: Path) -> None:
    bag = tmp_path / 'current'
    msg = messages.get_message(TYPE)(e=0.5, radius_ahead=-8.0)
    with BagWriter(bag) as writer:
        writer.write(writer.add_topic('/vehicle/tracking_error', TYPE), 0,
                     messages.serialize(msg))
    reader = BagReader(bag)
    decoder = BagDecoder(reader)
    assert decoder.own_definitions == []
    (_, _, _, data), = reader.messages()
    assert decoder.decode(data, TYPE) == msg


def test_a_definition_that_does_not_parse_names_the_type_and_topic(tmp_path: Path) -> None:
    bag = tmp_path / 'broken'
    with BagWriter(bag) as writer:
        writer.add_topic('/vehicle/tracking_error', TYPE,
                         message_definition='float64 e\nint32[ x\n',
                         type_hash='')
    with pytest.raises(BagError, match="TrackingError on '/vehicle/tracking_error'"):
        BagDecoder(BagReader(bag))
