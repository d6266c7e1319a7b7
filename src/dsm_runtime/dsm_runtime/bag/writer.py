"""BagWriter: a rosbag2 directory (metadata.yaml v9 + one chunked, compressed MCAP file).

The MCAP file follows the `ros2` profile as rosbag2_storage_mcap writes it: schema name
'pkg/msg/Type' with encoding 'ros2msg' and the full message definition, channel message
encoding 'cdr', channel metadata `offered_qos_profiles` and `topic_type_hash`, log time =
receive time, and a 'rosbag2' metadata record holding the serialized bag metadata.
Chunks are flushed to disk at least every `flush_interval` seconds, so that a process
killed without warning leaves all but the last moments readable.
"""

from __future__ import annotations

import atexit
import json
import os
import threading
import time
from collections.abc import Mapping
from pathlib import Path
from types import TracebackType

from mcap.writer import CompressionType
from mcap.writer import Writer as McapWriter

from .errors import BagError
from .metadata import BagSummary, TopicRecord, bag_information, dump_information, write_metadata
from .qos import parse_qos_profiles

_COMPRESSION = {'zstd': CompressionType.ZSTD, 'lz4': CompressionType.LZ4,
                'none': CompressionType.NONE}
LIBRARY = 'dsm_runtime'


def check_compression(compression: str) -> None:
    if compression not in _COMPRESSION:
        raise BagError(f"compression '{compression}' is not one of zstd, lz4, none")


def check_same_type(path: Path, topic: str, known: str, type_name: str) -> None:
    """BagError if a topic already in the bag at ``path`` with type ``known`` comes again
    with another type."""
    if known != type_name:
        raise BagError(f"topic '{topic}' is already in bag '{path}' with type {known}, "
                       f"not {type_name}")


def type_definition(type_name: str, message_definition: str | None,
                    type_hash: str | None) -> tuple[str, str]:
    """The message definition and RIHS01 hash of a topic's type: those given, else those of
    dsm_runtime.messages."""
    if message_definition is None or type_hash is None:
        from dsm_runtime import messages
        message_definition = (messages.message_definition(type_name)
                              if message_definition is None else message_definition)
        type_hash = messages.type_hash(type_name) if type_hash is None else type_hash
    return message_definition, type_hash


def make_bag_directory(path: Path) -> None:
    """Create the bag's directory; BagError if it exists and is not empty, or cannot be made."""
    if path.exists() and (not path.is_dir() or any(path.iterdir())):
        raise BagError(f"bag directory '{path}' already exists and is not empty")
    try:
        path.mkdir(parents=True, exist_ok=True)
    except OSError as err:
        raise BagError(f"cannot create bag '{path}': {err.strerror}") from None


def custom_value(key: str, value: object) -> str:
    """custom_data holds strings; other values are stored as their JSON text."""
    if isinstance(value, str):
        return value
    try:
        return json.dumps(value, sort_keys=True)
    except (TypeError, ValueError):
        raise BagError(f"custom_data '{key}' is not a string or JSON value: {value!r}") from None


class BagWriter:
    """Write serialized messages into a new rosbag2 MCAP bag directory."""

    def __init__(self, path: str | os.PathLike[str], *, compression: str = 'zstd',
                 custom_data: Mapping[str, object] | None = None,
                 chunk_size: int = 1024 * 1024, flush_interval: float | None = 1.0) -> None:
        check_compression(compression)
        self.path = Path(path)
        make_bag_directory(self.path)
        self.mcap_path = self.path / f'{self.path.name}_0.mcap'
        try:
            self._stream = self.mcap_path.open('xb')
        except OSError as err:
            raise BagError(f"cannot create bag '{self.path}': {err.strerror}") from None
        self._mcap = McapWriter(self._stream, chunk_size=chunk_size,
                                compression=_COMPRESSION[compression])
        self._mcap.start(profile='ros2', library=LIBRARY)
        self._custom_data = {k: custom_value(k, v) for k, v in (custom_data or {}).items()}
        self._topics: dict[str, tuple[int, TopicRecord]] = {}
        self._records: dict[int, TopicRecord] = {}
        self._schemas: dict[str, int] = {}
        self._sequence: dict[int, int] = {}
        self._start = 2**63 - 1
        self._end = 0
        self._lock = threading.RLock()
        self._flush_interval = flush_interval
        self._last_flush = time.monotonic()
        self._closed = False
        atexit.register(self.close)

    # -- topics -------------------------------------------------------------------------
    def add_topic(self, topic: str, type_name: str, qos_profiles_yaml: str | None = None, *,
                  message_definition: str | None = None, type_hash: str | None = None) -> int:
        """Register a topic; returns the handle for write(). Same topic and type: same handle.

        The definition and RIHS01 hash default to those of dsm_runtime.messages.
        """
        with self._lock:
            self._check_open()
            if topic in self._topics:
                handle, record = self._topics[topic]
                check_same_type(self.path, topic, record.type, type_name)
                return handle
            message_definition, type_hash = type_definition(type_name, message_definition,
                                                            type_hash)
            qos_text = qos_profiles_yaml or ''
            profiles = parse_qos_profiles(qos_text, source=f"topic '{topic}'")
            schema_id = self._schemas.get(type_name)
            if schema_id is None:
                schema_id = self._mcap.register_schema(
                    name=type_name, encoding='ros2msg', data=message_definition.encode())
                self._schemas[type_name] = schema_id
            handle = self._mcap.register_channel(
                topic=topic, message_encoding='cdr', schema_id=schema_id,
                metadata={'offered_qos_profiles': qos_text, 'topic_type_hash': type_hash})
            record = TopicRecord(name=topic, type=type_name, offered_qos_profiles=profiles,
                                 type_description_hash=type_hash)
            self._topics[topic] = (handle, record)
            self._records[handle] = record
            self._sequence[handle] = 0
            return handle

    def set_custom_data(self, key: str, value: object) -> None:
        """Add or replace one custom_data entry (written at close)."""
        self._custom_data[key] = custom_value(key, value)

    # -- messages -----------------------------------------------------------------------
    def write(self, handle: int, timestamp_ns: int, data: bytes) -> None:
        """Append one serialized (CDR) message received at timestamp_ns."""
        with self._lock:
            self._check_open()
            record = self._records.get(handle)
            if record is None:
                raise BagError(f"bag '{self.path}' has no topic handle {handle!r}")
            sequence = self._sequence[handle]
            self._sequence[handle] = sequence + 1
            self._mcap.add_message(channel_id=handle, log_time=timestamp_ns, data=data,
                                   publish_time=timestamp_ns, sequence=sequence & 0xFFFFFFFF)
            record.count += 1
            self._start = min(self._start, timestamp_ns)
            self._end = max(self._end, timestamp_ns)
            if self._flush_interval is not None:
                now = time.monotonic()
                if now - self._last_flush >= self._flush_interval:
                    self._mcap.flush()
                    self._last_flush = now

    def flush(self) -> None:
        """Finish the current chunk and hand everything written so far to the OS."""
        with self._lock:
            self._check_open()
            self._mcap.flush()
            self._last_flush = time.monotonic()

    # -- finalising ---------------------------------------------------------------------
    def _summary(self) -> BagSummary:
        return BagSummary(
            file_name=self.mcap_path.name,
            topics=[record for _, record in self._topics.values()],
            start_ns=self._start, end_ns=self._end, custom_data=dict(self._custom_data),
            ros_distro=os.environ.get('ROS_DISTRO', 'jazzy'))

    @property
    def message_count(self) -> int:
        return sum(record.count for record in self._records.values())

    @property
    def closed(self) -> bool:
        return self._closed

    def close(self) -> None:
        """Write the MCAP summary and metadata.yaml. Safe to call more than once."""
        with self._lock:
            if self._closed:
                return
            self._closed = True
            atexit.unregister(self.close)
            summary = self._summary()
            try:
                self._mcap.add_metadata('rosbag2', {
                    'serialized_metadata': dump_information(bag_information(summary))})
                self._mcap.finish()
                self._stream.flush()
                os.fsync(self._stream.fileno())
            finally:
                self._stream.close()
            write_metadata(self.path, summary)

    def _check_open(self) -> None:
        if self._closed:
            raise BagError(f"bag '{self.path}' is already closed")

    def __enter__(self) -> BagWriter:
        return self

    def __exit__(self, exc_type: type[BaseException] | None, exc: BaseException | None,
                 tb: TracebackType | None) -> None:
        self.close()
