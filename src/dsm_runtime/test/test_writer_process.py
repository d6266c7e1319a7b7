"""BagWriterProcess: the same bag as BagWriter's, errors named, a finalised bag when the
parent is killed."""

from __future__ import annotations

import fcntl
import random
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import pytest
import yaml

from dsm_runtime import messages
from dsm_runtime.bag import BagError, BagReader, BagWriter, OfferedQos, qos_profiles_yaml
from dsm_runtime.bag.writer_process import BagWriterProcess

STRING = 'std_msgs/msg/String'
ODOM = 'nav_msgs/msg/Odometry'


def odometry(rng: random.Random, i: int) -> object:
    msg = messages.get_message(ODOM)()
    msg.header.stamp.sec = i
    msg.header.frame_id = 'odom'
    msg.pose.pose.position.x = rng.uniform(-100, 100)
    msg.pose.covariance[:] = [rng.random() for _ in range(36)]
    return msg


def string(rng: random.Random, i: int) -> object:
    return messages.get_message(STRING)(data=f'hello {i} {rng.random()}')


MAKERS = {'/vehicle/odom': (ODOM, odometry), '/chatter': (STRING, string)}


def write(writer: BagWriter | BagWriterProcess, n: int) -> None:
    rng = random.Random(3)
    handles = {topic: writer.add_topic(topic, type_name, qos_profiles_yaml([OfferedQos()]))
               for topic, (type_name, _) in MAKERS.items()}
    topics = list(MAKERS)
    for i in range(n):
        topic = topics[i % len(topics)]
        writer.write(handles[topic], 1_000 + i, messages.serialize(MAKERS[topic][1](rng, i)))
        if i == n // 2:
            writer.flush()
    writer.set_custom_data('status', {'exit': 0})


def contents(bag: Path) -> tuple[list, dict]:
    reader = BagReader(bag)
    assert reader.finalised
    metadata = yaml.safe_load((bag / 'metadata.yaml').read_text())['rosbag2_bagfile_information']
    topics = {t['topic_metadata']['name']: (t['topic_metadata']['type'], t['message_count'])
              for t in metadata['topics_with_message_count']}
    return list(reader.messages()), {'topics': topics, 'count': metadata['message_count'],
                                     'custom': metadata['custom_data']}


def test_the_bag_is_the_one_bagwriter_writes(tmp_path: Path) -> None:
    n = 3000  # several batches of 512, a flush in between
    with BagWriter(tmp_path / 'direct', custom_data={'who': 'me'}) as direct:
        write(direct, n)
    with BagWriterProcess(tmp_path / 'child', custom_data={'who': 'me'}) as child:
        write(child, n)
        assert child.message_count == n
    assert child.closed
    assert contents(tmp_path / 'child') == contents(tmp_path / 'direct')


def test_errors_name_the_bag_and_the_topic(tmp_path: Path) -> None:
    (tmp_path / 'full').mkdir()
    (tmp_path / 'full' / 'x').write_text('')
    with pytest.raises(BagError, match=r"bag directory '.*full' already exists and is not empty"):
        BagWriterProcess(tmp_path / 'full')
    with pytest.raises(BagError, match="compression 'gzip'"):
        BagWriterProcess(tmp_path / 'gz', compression='gzip')
    writer = BagWriterProcess(tmp_path / 'bag')
    handle = writer.add_topic('/chatter', STRING)
    assert writer.add_topic('/chatter', STRING) == handle
    with pytest.raises(BagError, match=r"topic '/chatter' is already in bag .* with type "
                                       r'std_msgs/msg/String, not nav_msgs/msg/Odometry'):
        writer.add_topic('/chatter', 'nav_msgs/msg/Odometry')
    with pytest.raises(BagError, match="topic '/qos'"):
        writer.add_topic('/qos', STRING, 'reliability: reliable\n')
    with pytest.raises(BagError, match='no topic handle 7'):
        writer.write(7, 0, b'')
    writer.close()
    with pytest.raises(BagError, match='already closed'):
        writer.write(handle, 0, b'')


def test_an_error_of_the_child_comes_back_at_the_next_flush(tmp_path: Path) -> None:
    writer = BagWriterProcess(tmp_path / 'bag')
    writer.add_topic('/chatter', STRING)
    writer.flush()
    writer._send('custom', 'key', object)  # a value the parent itself refuses
    with pytest.raises(BagError, match="custom_data 'key' is not a string or JSON value"):
        writer.flush()
    writer.flush()  # told once
    writer.close()
    assert BagReader(tmp_path / 'bag').finalised


def test_a_writer_whose_child_died_says_so(tmp_path: Path) -> None:
    writer = BagWriterProcess(tmp_path / 'bag')
    writer.add_topic('/chatter', STRING)
    writer._child.kill()
    writer._child.wait()
    with pytest.raises(BagError, match=r"the writer process of bag '.*bag' has stopped"):
        writer.flush()
    with pytest.raises(BagError, match='has stopped'):
        writer.close()


KILLED_PARENT = textwrap.dedent('''
    import os, signal, sys
    from dsm_runtime import messages
    from dsm_runtime.bag.writer_process import BagWriterProcess
    writer = BagWriterProcess(sys.argv[1])
    handle = writer.add_topic('/chatter', 'std_msgs/msg/String')
    cls = messages.get_message('std_msgs/msg/String')
    for i in range(2000):
        writer.write(handle, i, messages.serialize(cls(data=str(i))))
    writer.flush()
    os.kill(os.getpid(), signal.SIGKILL)
''')


def test_a_parent_killed_outright_leaves_a_finalised_bag(tmp_path: Path) -> None:
    bag = tmp_path / 'bag'
    parent = subprocess.run([sys.executable, '-c', KILLED_PARENT, str(bag)],
                            capture_output=True, text=True, timeout=120)
    assert parent.returncode == -signal.SIGKILL, parent.stderr
    # the child finishes the bag on its own once the parent's end of the pipe is gone;
    # metadata.yaml is the last thing it writes
    deadline = time.monotonic() + 120.0
    while not (bag / 'metadata.yaml').exists() and time.monotonic() < deadline:
        time.sleep(0.01)
    assert (bag / 'metadata.yaml').exists()
    reader = BagReader(bag)
    assert reader.finalised
    values = [messages.deserialize(d, STRING).data for _, _, _, d in reader.messages()]
    assert values == [str(i) for i in range(2000)]


@pytest.mark.skipif(not hasattr(fcntl, 'F_GETPIPE_SZ'),
                    reason='the pipe buffer size is set on Linux only')
def test_the_pipe_to_the_child_holds_a_batch(tmp_path: Path) -> None:
    """A batch (512 messages of a mission, about 400 kB) is sent without waiting for the child
    to read it: the pipe holds 1 MiB where the system allows it, else the system's size."""
    allowed = int(Path('/proc/sys/fs/pipe-max-size').read_text())
    with BagWriterProcess(tmp_path / 'bag') as writer:
        size = fcntl.fcntl(writer._to_child.fileno(), fcntl.F_GETPIPE_SZ)
    assert size == 1024 * 1024 if allowed >= 1024 * 1024 else size >= 4096
