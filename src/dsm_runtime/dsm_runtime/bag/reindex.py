"""Rebuild a bag's metadata.yaml from its MCAP files, as `ros2 bag reindex` does.

A recorder that was killed leaves its .mcap (finalised or not) without metadata.yaml, or with
a stale one. The topics, their types, QoS and message counts, the times and the custom data
(from the MCAP's 'rosbag2' record) are read out of the files themselves; a file that was not
finalised is read sequentially up to its last complete chunk.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from .errors import BagError
from .metadata import BagSummary, TopicRecord, bag_information, write_information
from .reader import BagReader


@dataclass
class Reindexed:
    """What a reindex found: messages, topics, files and whether every file was finalised."""

    directory: Path
    message_count: int
    topic_count: int
    files: list[str]
    finalised: bool
    warnings: list[str]

    def describe(self) -> str:
        state = 'finalised' if self.finalised else 'not finalised, read up to the last chunk'
        return (f'{self.message_count} messages on {self.topic_count} topics recovered from '
                f"{', '.join(self.files)} ({state})")


def reindex(directory: str | Path) -> Reindexed:
    """Write ``directory``/metadata.yaml anew from the directory's .mcap files."""
    directory = Path(directory)
    if not directory.is_dir():
        raise BagError(f"'{directory}' is not a bag directory")
    reader = BagReader(directory, use_metadata=False)
    stats = reader.file_statistics
    topics = [TopicRecord(t.name, t.type, t.count, t.serialization_format,
                          t.offered_qos_profiles, t.type_hash) for t in reader.topics]
    information = bag_information(BagSummary(
        stats[0][0].name, topics, reader.start, reader.end, reader.custom_data,
        reader.embedded_ros_distro))
    information['relative_file_paths'] = [path.name for path, *_ in stats]
    information['files'] = [
        {'path': path.name, 'starting_time': {'nanoseconds_since_epoch': first if count else 0},
         'duration': {'nanoseconds': max(0, last - first) if count else 0},
         'message_count': count}
        for path, count, first, last in stats]
    write_information(directory, information)
    return Reindexed(directory, reader.message_count, len(topics),
                     [path.name for path, *_ in stats], reader.finalised, reader.warnings)
