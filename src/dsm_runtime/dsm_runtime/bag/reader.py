"""BagReader: topics, counts, times, custom data and messages of a rosbag2 MCAP bag.

A finalised MCAP file is read through its summary (statistics, chunk indexes): its chunks are
decompressed and split into records here, in one loop over the bytes, the messages of the
topics asked for merged into log-time order (mcap's reader does the same through a record
object and a heap entry per message, several times slower). A file whose recording process
died before finalising (no footer or summary) is read sequentially up to the last complete
chunk, and a warning says so; a bag directory without metadata.yaml is read from its .mcap
files alone.
"""

from __future__ import annotations

import bisect
import os
import struct
import zlib
from collections.abc import Iterable, Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import IO, Any

import zstandard
from mcap.exceptions import McapError
from mcap.reader import SeekingReader
from mcap.records import Channel, ChunkIndex, Message, Metadata, Schema
from mcap.stream_reader import StreamReader

from .errors import BagError
from .metadata import METADATA_FILE, read_metadata
from .qos import parse_qos_profiles

MCAP_MAGIC = b'\x89MCAP0\r\n'
# What a file cut off mid-record raises inside the mcap library.
_TRUNCATION_ERRORS = (McapError, EOFError, ValueError, struct.error, RuntimeError,
                      zstandard.ZstdError, KeyError)
_CHUNK_OPCODE = 0x06
_MESSAGE_OPCODE = 0x05
# A record's opcode and content length; a chunk's fixed fields up to its compression name;
# a message's channel id, sequence and log time (its publish time and data follow).
_RECORD_HEAD = struct.Struct('<BQ')
_CHUNK_HEAD = struct.Struct('<BQQQQII')
_MESSAGE_HEAD = struct.Struct('<HIQ')
_MESSAGE_DATA_OFFSET = _RECORD_HEAD.size + 22
_U64 = struct.Struct('<Q')

# (log time, chunk offset, record offset in the chunk, topic, type name, data): the first
# three are mcap's log-time order, ties broken by the position in the file.
_Pending = tuple[int, int, int, str, str, bytes]


@dataclass
class TopicInfo:
    """One topic of a bag."""

    name: str
    type: str
    count: int
    serialization_format: str = 'cdr'
    offered_qos_profiles: list[dict[str, Any]] = field(default_factory=list)
    type_hash: str = ''
    message_definition: str = ''


@dataclass
class _FileScan:
    """What one MCAP file holds."""

    path: Path
    finalised: bool
    schemas: dict[int, Schema]
    channels: dict[int, Channel]
    counts: dict[int, int]
    start_ns: int
    end_ns: int
    rosbag2_metadata: str | None
    chunk_indexes: list[ChunkIndex] = field(default_factory=list)


def _check_magic(path: Path, stream: IO[bytes]) -> None:
    head = stream.read(len(MCAP_MAGIC))
    if not head:
        raise BagError(f"'{path}' is empty: not an MCAP file")
    if head != MCAP_MAGIC:
        raise BagError(f"'{path}' is not an MCAP file")
    stream.seek(0)


def _has_footer(stream: IO[bytes]) -> bool:
    stream.seek(0, os.SEEK_END)
    size = stream.tell()
    if size < 2 * len(MCAP_MAGIC) + 29:
        return False
    stream.seek(size - len(MCAP_MAGIC))
    tail = stream.read(len(MCAP_MAGIC))
    stream.seek(0)
    return tail == MCAP_MAGIC


def _scan_summary(path: Path, stream: IO[bytes]) -> _FileScan | None:
    """Counts from the summary section; None when the file has none."""
    reader = SeekingReader(stream)
    summary = reader.get_summary()
    if summary is None or summary.statistics is None:
        return None
    stats = summary.statistics
    rosbag2_metadata = None
    for record in reader.iter_metadata():
        if record.name == 'rosbag2':
            rosbag2_metadata = record.metadata.get('serialized_metadata')
    return _FileScan(path=path, finalised=True, schemas=dict(summary.schemas),
                     channels=dict(summary.channels),
                     counts=dict(stats.channel_message_counts),
                     start_ns=stats.message_start_time, end_ns=stats.message_end_time,
                     rosbag2_metadata=rosbag2_metadata,
                     chunk_indexes=list(summary.chunk_indexes))


def _sequential_records(stream: IO[bytes]) -> Iterator[object]:
    """Records in file order, stopping quietly where a truncated file ends."""
    records = StreamReader(stream, validate_crcs=True).records
    while True:
        try:
            record = next(records)
        except StopIteration:
            return
        except _TRUNCATION_ERRORS:
            return
        yield record


def _scan_sequential(path: Path, stream: IO[bytes], finalised: bool) -> _FileScan:
    scan = _FileScan(path=path, finalised=finalised, schemas={}, channels={}, counts={},
                     start_ns=2**63 - 1, end_ns=0, rosbag2_metadata=None)
    for record in _sequential_records(stream):
        if isinstance(record, Message):
            scan.counts[record.channel_id] = scan.counts.get(record.channel_id, 0) + 1
            scan.start_ns = min(scan.start_ns, record.log_time)
            scan.end_ns = max(scan.end_ns, record.log_time)
        elif isinstance(record, Schema):
            scan.schemas[record.id] = record
        elif isinstance(record, Channel):
            scan.channels[record.id] = record
        elif isinstance(record, Metadata) and record.name == 'rosbag2':
            scan.rosbag2_metadata = record.metadata.get('serialized_metadata')
    return scan


class BagReader:
    """Read a rosbag2 bag directory (metadata.yaml + .mcap) or a single .mcap file.

    Times are integer nanoseconds (the log time, i.e. receive time, of the messages).
    ``use_metadata=False`` reads a directory's .mcap files alone, as if it had no
    metadata.yaml (what a reindex starts from).
    """

    def __init__(self, path: str | os.PathLike[str], *, use_metadata: bool = True) -> None:
        self.path = Path(path)
        self.warnings: list[str] = []
        self.metadata: dict[str, Any] | None = None
        self._use_metadata = use_metadata
        if not self.path.exists():
            raise BagError(f"bag '{self.path}' does not exist")
        self.files = self._locate_files()
        self._scans = [self._scan(file) for file in self.files]
        self._topics = self._collect_topics()

    # -- opening ------------------------------------------------------------------------
    def _locate_files(self) -> list[Path]:
        if self.path.is_file():
            return [self.path]
        metadata_path = self.path / METADATA_FILE
        if self._use_metadata and metadata_path.is_file():
            self.metadata = read_metadata(metadata_path)
            storage = self.metadata.get('storage_identifier', 'mcap')
            if storage != 'mcap':
                raise BagError(f"'{metadata_path}': storage '{storage}' is not supported "
                               "(only mcap)")
            names = self.metadata.get('relative_file_paths') or []
            files = [self.path / Path(str(name)).name for name in names]
            missing = [f for f in files if not f.is_file()]
            if missing:
                raise BagError(f"'{missing[0]}' listed in '{metadata_path}' does not exist")
            if files:
                return files
        files = sorted(self.path.glob('*.mcap'))
        if not files:
            raise BagError(f"'{self.path}' is not a rosbag2 bag (no {METADATA_FILE}, no .mcap "
                           "file)")
        if self.metadata is None and self._use_metadata:
            self.warnings.append(f"'{self.path}' has no {METADATA_FILE}: reading "
                                 f"{', '.join(f.name for f in files)} directly")
        return files

    def _scan(self, file: Path) -> _FileScan:
        try:
            with file.open('rb') as stream:
                _check_magic(file, stream)
                if _has_footer(stream):
                    try:
                        scan = _scan_summary(file, stream)
                    except _TRUNCATION_ERRORS as err:
                        raise BagError(f"'{file}' is corrupt: {err}") from None
                    if scan is not None:
                        return scan
                    stream.seek(0)
                    return _scan_sequential(file, stream, finalised=True)
                scan = _scan_sequential(file, stream, finalised=False)
        except OSError as err:
            raise BagError(f"cannot read '{file}': {err.strerror}") from None
        recovered = sum(scan.counts.values())
        self.warnings.append(f"'{file}' was not finalised (no MCAP summary, the recording "
                             f"was killed?): read sequentially, {recovered} messages recovered")
        return scan

    def _collect_topics(self) -> list[TopicInfo]:
        qos_by_topic: dict[str, list[dict[str, Any]]] = {}
        for entry in (self.metadata or {}).get('topics_with_message_count') or []:
            meta = entry.get('topic_metadata') or {}
            if 'name' in meta:
                qos_by_topic[meta['name']] = parse_qos_profiles(
                    meta.get('offered_qos_profiles'), source=f"'{self.path / METADATA_FILE}'")
        topics: dict[str, TopicInfo] = {}
        for scan in self._scans:
            for channel_id, channel in scan.channels.items():
                schema = scan.schemas.get(channel.schema_id)
                info = topics.get(channel.topic)
                if info is None:
                    qos = qos_by_topic.get(channel.topic)
                    if qos is None:
                        qos = parse_qos_profiles(channel.metadata.get('offered_qos_profiles'),
                                                 source=f"'{scan.path}' topic '{channel.topic}'")
                    info = TopicInfo(
                        name=channel.topic, type=schema.name if schema else '', count=0,
                        serialization_format=channel.message_encoding,
                        offered_qos_profiles=qos,
                        type_hash=channel.metadata.get('topic_type_hash', ''),
                        message_definition=schema.data.decode() if schema else '')
                    topics[channel.topic] = info
                info.count += scan.counts.get(channel_id, 0)
        return list(topics.values())

    # -- information --------------------------------------------------------------------
    @property
    def topics(self) -> list[TopicInfo]:
        return list(self._topics)

    @property
    def finalised(self) -> bool:
        return all(scan.finalised for scan in self._scans)

    @property
    def message_count(self) -> int:
        return sum(t.count for t in self._topics)

    @property
    def file_statistics(self) -> list[tuple[Path, int, int, int]]:
        """(file, message count, first and last log time) of each file."""
        return [(scan.path, sum(scan.counts.values()), scan.start_ns, scan.end_ns)
                for scan in self._scans]

    @property
    def embedded_ros_distro(self) -> str:
        """ros_distro of the MCAP's 'rosbag2' metadata record ('' without one)."""
        return str(self._embedded_information().get('ros_distro') or '')

    @property
    def start(self) -> int:
        """Log time of the first message (0 for an empty bag)."""
        starts = [s.start_ns for s in self._scans if sum(s.counts.values())]
        return min(starts) if starts else 0

    @property
    def end(self) -> int:
        """Log time of the last message (0 for an empty bag)."""
        ends = [s.end_ns for s in self._scans if sum(s.counts.values())]
        return max(ends) if ends else 0

    @property
    def duration(self) -> int:
        return self.end - self.start

    @property
    def custom_data(self) -> dict[str, str]:
        data = (self.metadata or {}).get('custom_data')
        if data is None and self.metadata is None:
            data = self._embedded_custom_data()
        return {str(k): str(v) for k, v in (data or {}).items()}

    @property
    def ros_distro(self) -> str:
        return str((self.metadata or {}).get('ros_distro') or '')

    @property
    def storage_identifier(self) -> str:
        return 'mcap'

    @property
    def size_bytes(self) -> int:
        return sum(f.stat().st_size for f in self.files)

    def _embedded_custom_data(self) -> dict[str, str] | None:
        """custom_data of the 'rosbag2' metadata record, for a bag without metadata.yaml."""
        data = self._embedded_information().get('custom_data')
        return data if isinstance(data, dict) else None

    def _embedded_information(self) -> dict[str, Any]:
        """The bag information rosbag2 stores in the MCAP ('rosbag2' metadata record)."""
        import yaml

        for scan in self._scans:
            if scan.rosbag2_metadata:
                try:
                    info = yaml.safe_load(scan.rosbag2_metadata)
                except yaml.YAMLError:
                    continue
                if isinstance(info, dict):
                    return info
        return {}

    # -- messages -----------------------------------------------------------------------
    def messages(self, topics: Iterable[str] | None = None
                 ) -> Iterator[tuple[str, str, int, bytes]]:
        """(topic, type_name, timestamp_ns, data) in log-time order within each file."""
        wanted = None if topics is None else set(topics)
        for scan in self._scans:
            try:
                with scan.path.open('rb') as stream:
                    if scan.finalised:
                        yield from self._indexed_messages(scan, stream, wanted)
                    else:
                        yield from self._sequential_messages(scan, stream, wanted)
            except OSError as err:
                raise BagError(f"cannot read '{scan.path}': {err.strerror}") from None

    @staticmethod
    def _indexed_messages(scan: _FileScan, stream: IO[bytes], wanted: set[str] | None
                          ) -> Iterator[tuple[str, str, int, bytes]]:
        if not scan.chunk_indexes:  # a finalised file without chunks: mcap reads it whole
            yield from BagReader._unchunked_messages(scan, stream, wanted)
            return
        channels: dict[int, tuple[str, str] | None] = {}
        for channel_id, channel in scan.channels.items():
            schema = scan.schemas.get(channel.schema_id)
            keep = wanted is None or channel.topic in wanted
            channels[channel_id] = (channel.topic, schema.name if schema else '') if keep else None
        chunks = sorted((index for index in scan.chunk_indexes
                         if _may_hold(index, channels)),
                        key=lambda index: (index.message_start_time, index.chunk_start_offset))
        pending: list[_Pending] = []
        for index in chunks:
            # what is older than this chunk's first message can be given out
            ready = bisect.bisect_left(pending, (index.message_start_time,
                                                 index.chunk_start_offset))
            for item in pending[:ready]:
                yield item[3], item[4], item[0], item[5]
            try:
                found = _chunk_messages(stream, index, channels)
            except _TRUNCATION_ERRORS as err:
                raise BagError(f"'{scan.path}' is corrupt: {err}") from None
            pending = pending[ready:]
            if pending:  # chunks that overlap in time
                pending += found
                pending.sort()
            else:
                pending = found
        for item in pending:
            yield item[3], item[4], item[0], item[5]

    @staticmethod
    def _unchunked_messages(scan: _FileScan, stream: IO[bytes], wanted: set[str] | None
                            ) -> Iterator[tuple[str, str, int, bytes]]:
        reader = SeekingReader(stream, validate_crcs=True)
        iterator = reader.iter_messages(topics=wanted, log_time_order=True)
        while True:
            try:
                schema, channel, message = next(iterator)
            except StopIteration:
                return
            except _TRUNCATION_ERRORS as err:
                raise BagError(f"'{scan.path}' is corrupt: {err}") from None
            yield channel.topic, schema.name if schema else '', message.log_time, message.data

    @staticmethod
    def _sequential_messages(scan: _FileScan, stream: IO[bytes], wanted: set[str] | None
                             ) -> Iterator[tuple[str, str, int, bytes]]:
        for record in _sequential_records(stream):
            if not isinstance(record, Message):
                continue
            channel = scan.channels.get(record.channel_id)
            if channel is None or (wanted is not None and channel.topic not in wanted):
                continue
            schema = scan.schemas.get(channel.schema_id)
            yield channel.topic, schema.name if schema else '', record.log_time, record.data


def _may_hold(index: ChunkIndex, channels: dict[int, tuple[str, str] | None]) -> bool:
    """Whether the chunk can hold a wanted message (its message indexes, where it has them,
    name its channels)."""
    if not index.message_index_offsets:
        return True
    return any(channels.get(channel_id) is not None
               for channel_id in index.message_index_offsets)


def _decompressed(compression: str, data: bytes | memoryview, size: int) -> bytes:
    if compression == 'zstd':
        return zstandard.ZstdDecompressor().decompress(data, max_output_size=size)
    if compression == 'lz4':
        import lz4.frame

        return lz4.frame.decompress(data)
    if compression == '':
        return bytes(data)
    raise McapError(f"chunk compression '{compression}' is not supported")


def _chunk_messages(stream: IO[bytes], index: ChunkIndex,
                    channels: dict[int, tuple[str, str] | None]) -> list[_Pending]:
    """The wanted messages of one chunk (its CRC checked), sorted in log-time order."""
    stream.seek(index.chunk_start_offset)
    raw = stream.read(index.chunk_length)
    opcode, length, start, _, size, crc, name_length = _CHUNK_HEAD.unpack_from(raw)
    if opcode != _CHUNK_OPCODE or len(raw) < _RECORD_HEAD.size + length:
        raise McapError(f'no chunk at offset {index.chunk_start_offset}')
    at = _CHUNK_HEAD.size + name_length
    compression = raw[_CHUNK_HEAD.size:at].decode()
    (data_length,) = _U64.unpack_from(raw, at)
    at += _U64.size
    records = _decompressed(compression, memoryview(raw)[at:at + data_length], size)
    if len(records) != size:
        raise McapError(f'chunk at offset {index.chunk_start_offset} holds {len(records)} '
                        f'bytes, not {size}')
    if crc and zlib.crc32(records) != crc:
        raise McapError(f'chunk at offset {index.chunk_start_offset} fails its CRC')
    found: list[_Pending] = []
    offset = index.chunk_start_offset
    position, in_order, last = 0, True, start
    record_head, message_head = _RECORD_HEAD.unpack_from, _MESSAGE_HEAD.unpack_from
    while position < size:
        opcode, length = record_head(records, position)
        end = position + _RECORD_HEAD.size + length
        if end > size or (opcode == _MESSAGE_OPCODE and end < position + _MESSAGE_DATA_OFFSET):
            raise McapError(f'chunk at offset {offset}: a record runs past its end')
        if opcode == _MESSAGE_OPCODE:
            channel_id, _, log_time = message_head(records, position + _RECORD_HEAD.size)
            try:
                channel = channels[channel_id]
            except KeyError:
                raise McapError(f'chunk at offset {offset}: a message on channel {channel_id}, '
                                'which the summary lacks') from None
            if channel is not None:
                found.append((log_time, offset, position, channel[0], channel[1],
                              records[position + _MESSAGE_DATA_OFFSET:end]))
                in_order = in_order and log_time >= last
                last = log_time
        position = end
    if not in_order:
        found.sort()
    return found
