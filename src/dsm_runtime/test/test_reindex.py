"""dsm bag reindex: metadata.yaml rebuilt from the MCAP files of a bag."""

from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

from dsm_runtime import messages
from dsm_runtime.bag import BagError, BagReader, BagWriter
from dsm_runtime.bag.metadata import METADATA_FILE, read_metadata
from dsm_runtime.bag.reindex import reindex

STRING = 'std_msgs/msg/String'


def write(path: Path, n: int, **kwargs) -> None:
    cls = messages.get_message(STRING)
    with BagWriter(path, custom_data={'who': 'me'}, **kwargs) as writer:
        chatter = writer.add_topic('/chatter', STRING)
        other = writer.add_topic('/other', STRING)
        for i in range(n):
            writer.write(chatter if i % 3 else other, 1_000 + 10 * i,
                         messages.serialize(cls(data=str(i))))


def test_reindex_rebuilds_the_metadata_the_writer_wrote(tmp_path: Path) -> None:
    bag = tmp_path / 'bag'
    write(bag, 90)
    written = read_metadata(bag / METADATA_FILE)
    (bag / METADATA_FILE).unlink()
    result = reindex(bag)
    assert (result.message_count, result.topic_count, result.finalised) == (90, 2, True)
    assert result.describe() == '90 messages on 2 topics recovered from bag_0.mcap (finalised)'
    assert read_metadata(bag / METADATA_FILE) == written
    assert BagReader(bag).warnings == []


def test_reindex_of_a_killed_recording_keeps_what_was_written(tmp_path: Path) -> None:
    bag = tmp_path / 'bag'
    write(bag, 600, chunk_size=2048)
    data = (bag / 'bag_0.mcap').read_bytes()
    cut = tmp_path / 'cut'
    cut.mkdir()
    (cut / 'cut_0.mcap').write_bytes(data[: len(data) // 2])  # no summary, no footer
    before = BagReader(cut)
    result = reindex(cut)
    assert not result.finalised and 0 < result.message_count < 600
    assert result.message_count == before.message_count
    assert 'not finalised' in result.describe()
    info = yaml.safe_load((cut / METADATA_FILE).read_text())['rosbag2_bagfile_information']
    assert info['message_count'] == result.message_count
    assert info['relative_file_paths'] == ['cut_0.mcap']
    assert sum(t['message_count'] for t in info['topics_with_message_count']) == \
        result.message_count
    assert info['custom_data'] == {}  # the MCAP's rosbag2 record comes at close: cut off
    again = BagReader(cut)
    assert [d for *_, d in again.messages()] == [d for *_, d in before.messages()]


def test_reindex_replaces_a_broken_metadata_file(tmp_path: Path) -> None:
    bag = tmp_path / 'bag'
    write(bag, 30)
    (bag / METADATA_FILE).write_text('rosbag2_bagfile_information: [unclosed\n')
    with pytest.raises(BagError):
        BagReader(bag)
    assert reindex(bag).message_count == 30
    assert BagReader(bag).message_count == 30


def test_reindex_errors_name_the_directory(tmp_path: Path) -> None:
    with pytest.raises(BagError, match='is not a bag directory'):
        reindex(tmp_path / 'missing')
    with pytest.raises(BagError, match=r'no \.mcap file'):
        reindex(tmp_path)


def test_dsm_bag_reindex_says_what_it_recovered(tmp_path: Path) -> None:
    bag = tmp_path / 'bag'
    write(bag, 12)
    shutil.move(bag / METADATA_FILE, tmp_path / 'old.yaml')
    result = subprocess.run([sys.executable, '-m', 'dsm_runtime.cli.main', 'bag', 'reindex',
                             str(bag)], capture_output=True, text=True, timeout=60)
    assert result.returncode == 0, result.stderr
    assert '12 messages on 2 topics recovered from bag_0.mcap' in result.stdout
    assert (bag / METADATA_FILE).is_file()
