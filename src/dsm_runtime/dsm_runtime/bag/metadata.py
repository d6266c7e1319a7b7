"""rosbag2 `metadata.yaml`, version 9, for a one-file MCAP bag.

Keys and their order follow rosbag2_storage's YAML encoding of BagMetadata. Chunk
compression is a storage-level setting of the MCAP plugin, so `compression_format` and
`compression_mode` stay empty (they describe rosbag2's own file/message compression).
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

from dsm_runtime.params_file import YAML_LOADER, yaml_error_line

from .errors import BagError

METADATA_FILE = 'metadata.yaml'
METADATA_VERSION = 9


@dataclass
class TopicRecord:
    """What the bag knows about one topic."""

    name: str
    type: str
    count: int = 0
    serialization_format: str = 'cdr'
    offered_qos_profiles: list[dict[str, Any]] = field(default_factory=list)
    type_description_hash: str = ''


@dataclass
class BagSummary:
    """Counts and times over the whole bag (nanoseconds)."""

    file_name: str
    topics: list[TopicRecord]
    start_ns: int
    end_ns: int
    custom_data: dict[str, str]
    ros_distro: str

    @property
    def message_count(self) -> int:
        return sum(t.count for t in self.topics)

    @property
    def duration_ns(self) -> int:
        return max(0, self.end_ns - self.start_ns) if self.message_count else 0


def bag_information(summary: BagSummary) -> dict[str, Any]:
    """The `rosbag2_bagfile_information` mapping (also stored in the MCAP 'rosbag2' record)."""
    start = summary.start_ns if summary.message_count else 0
    return {
        'version': METADATA_VERSION,
        'storage_identifier': 'mcap',
        'duration': {'nanoseconds': summary.duration_ns},
        'starting_time': {'nanoseconds_since_epoch': start},
        'message_count': summary.message_count,
        'topics_with_message_count': [
            {
                'topic_metadata': {
                    'name': t.name,
                    'type': t.type,
                    'serialization_format': t.serialization_format,
                    'offered_qos_profiles': t.offered_qos_profiles,
                    'type_description_hash': t.type_description_hash,
                },
                'message_count': t.count,
            }
            for t in summary.topics
        ],
        'compression_format': '',
        'compression_mode': '',
        'relative_file_paths': [summary.file_name],
        'files': [
            {
                'path': summary.file_name,
                'starting_time': {'nanoseconds_since_epoch': start},
                'duration': {'nanoseconds': summary.duration_ns},
                'message_count': summary.message_count,
            }
        ],
        'custom_data': dict(summary.custom_data),
        'ros_distro': summary.ros_distro,
    }


def dump_information(information: dict[str, Any]) -> str:
    """Block-style YAML in key order, as rosbag2 writes it (by PyYAML's own emitter:
    libyaml's folds long strings differently, and this text is also the MCAP's metadata
    record, which stays the same to the byte)."""
    return yaml.safe_dump(information, default_flow_style=False, sort_keys=False)


def write_metadata(directory: Path, summary: BagSummary) -> None:
    """Write metadata.yaml atomically (temporary file, then rename)."""
    write_information(directory, bag_information(summary))


def update_custom_data(directory: Path, values: dict[str, str]) -> None:
    """Add entries to the custom_data of a finished bag's metadata.yaml (e.g. run results
    known only after the recorder closed the bag)."""
    information = read_metadata(directory / METADATA_FILE)
    custom = information.get('custom_data') or {}
    custom.update({str(k): str(v) for k, v in values.items()})
    information['custom_data'] = custom
    write_information(directory, information)


def write_information(directory: Path, information: dict[str, Any]) -> None:
    text = dump_information({'rosbag2_bagfile_information': information})
    target = directory / METADATA_FILE
    tmp = target.with_name(METADATA_FILE + '.tmp')
    with tmp.open('w', encoding='utf-8') as out:
        out.write(text)
        out.flush()
        os.fsync(out.fileno())
    tmp.replace(target)


def read_metadata(path: Path) -> dict[str, Any]:
    """The `rosbag2_bagfile_information` mapping of a metadata.yaml."""
    try:
        loaded = yaml.load(path.read_text(encoding='utf-8'), Loader=YAML_LOADER)
    except yaml.YAMLError as err:
        where = yaml_error_line(err)
        raise BagError(f"'{path}'{where}: malformed YAML") from None
    except OSError as err:
        raise BagError(f"'{path}': {err.strerror}") from None
    info = loaded.get('rosbag2_bagfile_information') if isinstance(loaded, dict) else None
    if not isinstance(info, dict):
        raise BagError(f"'{path}' has no rosbag2_bagfile_information: not a rosbag2 metadata file")
    return info
