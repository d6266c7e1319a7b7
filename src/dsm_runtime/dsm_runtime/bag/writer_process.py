"""BagWriterProcess: a BagWriter in a child process, so that a recorder sharing its thread
with the nodes (``dsm run --inprocess``) hands the MCAP encoding, compression and file I/O
to another core.

The parent checks what it can at once (the directory, a topic's type and QoS, the handle of
a write) and queues each message; it sends the queue as one batch every ``batch_size``
messages or ``batch_interval`` seconds, before a new topic and at every flush. Only flush
and close wait for the child, whose answer carries the first error it met since (a full
disk, say). The child ignores SIGINT and SIGTERM: the parent, which receives them too,
decides when the bag ends. When the parent goes away without closing it, the child writes
what it was sent and closes the bag itself, so even a parent killed outright leaves a
finalised bag.

    python -m dsm_runtime.bag.writer_process   (the child, started by BagWriterProcess)
"""

from __future__ import annotations

import atexit
import contextlib
import fcntl
import os
import pickle
import signal
import subprocess
import sys
import time
from collections.abc import Mapping
from multiprocessing.connection import Connection
from pathlib import Path
from types import TracebackType

from .errors import BagError
from .qos import parse_qos_profiles
from .writer import (
    BagWriter,
    check_compression,
    check_same_type,
    custom_value,
    make_bag_directory,
    type_definition,
)

# the pipe to the child holds a whole batch (512 messages of a mission are about 400 kB),
# so that sending one does not wait for the child to read it (Linux: up to
# /proc/sys/fs/pipe-max-size, 1 MiB unless raised; elsewhere the system's size)
_PIPE_SIZE = 1024 * 1024


def _enlarge_pipe(fd: int) -> None:
    """Ask for a pipe buffer of _PIPE_SIZE where the system lets a process set it."""
    set_size = getattr(fcntl, 'F_SETPIPE_SZ', None)
    if set_size is None:
        return
    with contextlib.suppress(OSError):  # above the system's limit for this user: the default
        fcntl.fcntl(fd, set_size, _PIPE_SIZE)


class BagWriterProcess:
    """BagWriter's interface; the writing itself runs in a child process."""

    def __init__(self, path: str | os.PathLike[str], *, compression: str = 'zstd',
                 custom_data: Mapping[str, object] | None = None,
                 chunk_size: int = 1024 * 1024, flush_interval: float | None = 1.0,
                 batch_size: int = 512, batch_interval: float = 0.05) -> None:
        self.path = Path(path)
        check_compression(compression)
        make_bag_directory(self.path)
        options = {'compression': compression, 'chunk_size': chunk_size,
                   'flush_interval': flush_interval,
                   'custom_data': {k: custom_value(k, v) for k, v in (custom_data or {}).items()}}
        self._topics: dict[str, tuple[int, str]] = {}
        self._batch: list[tuple[int, int, bytes]] = []
        self._batch_size = batch_size
        self._batch_interval = batch_interval
        self._last_send = time.monotonic()
        self._count = 0
        self._closed = False
        self._child = subprocess.Popen(
            [sys.executable, '-m', 'dsm_runtime.bag.writer_process'],
            stdin=subprocess.PIPE, stdout=subprocess.PIPE, close_fds=True)
        _enlarge_pipe(self._child.stdin.fileno())
        self._to_child = Connection(os.dup(self._child.stdin.fileno()), readable=False)
        self._from_child = Connection(os.dup(self._child.stdout.fileno()), writable=False)
        self._child.stdin.close()
        self._child.stdout.close()
        self._send('open', str(self.path), options)
        atexit.register(self.close)

    # -- the conversation with the child ---------------------------------------------------
    def _send(self, *request: object) -> None:
        try:
            self._to_child.send_bytes(pickle.dumps(request, pickle.HIGHEST_PROTOCOL))
        except OSError:
            raise BagError(f"the writer process of bag '{self.path}' has stopped "
                           f'(exit status {self._child.poll()})') from None

    def _call(self, *request: object) -> None:
        """Send a request and wait for the child's answer: the error it met, if any."""
        self._send(*request)
        try:
            failure = pickle.loads(self._from_child.recv_bytes())
        except (EOFError, OSError):
            raise BagError(f"the writer process of bag '{self.path}' has stopped "
                           f'(exit status {self._child.wait()})') from None
        if failure is not None:
            raise BagError(failure)

    def _send_batch(self) -> None:
        if self._batch:
            batch, self._batch = self._batch, []
            self._send('write', batch)
        self._last_send = time.monotonic()

    def _end_child(self) -> None:
        for conn in (self._to_child, self._from_child):
            conn.close()
        self._child.wait()

    # -- BagWriter's interface ---------------------------------------------------------------
    def add_topic(self, topic: str, type_name: str, qos_profiles_yaml: str | None = None, *,
                  message_definition: str | None = None, type_hash: str | None = None) -> int:
        """As BagWriter.add_topic (the handle is given here; the child maps it to its own)."""
        self._check_open()
        known = self._topics.get(topic)
        if known is not None:
            check_same_type(self.path, topic, known[1], type_name)
            return known[0]
        parse_qos_profiles(qos_profiles_yaml or '', source=f"topic '{topic}'")
        message_definition, type_hash = type_definition(type_name, message_definition,
                                                        type_hash)
        handle = len(self._topics) + 1
        self._topics[topic] = (handle, type_name)
        self._send_batch()
        self._send('topic', handle, topic, type_name, qos_profiles_yaml, message_definition,
                   type_hash)
        return handle

    def set_custom_data(self, key: str, value: object) -> None:
        self._check_open()
        self._send('custom', key, custom_value(key, value))

    def write(self, handle: int, timestamp_ns: int, data: bytes) -> None:
        """Queue one serialized (CDR) message received at timestamp_ns."""
        self._check_open()
        if not 0 < handle <= len(self._topics):
            raise BagError(f"bag '{self.path}' has no topic handle {handle!r}")
        self._batch.append((handle, timestamp_ns, data))
        self._count += 1
        if (len(self._batch) >= self._batch_size
                or time.monotonic() - self._last_send >= self._batch_interval):
            self._send_batch()

    def flush(self) -> None:
        """Hand everything queued to the child, which finishes its chunk (BagWriter.flush)."""
        self._check_open()
        self._send_batch()
        self._call('flush')

    @property
    def message_count(self) -> int:
        return self._count

    @property
    def closed(self) -> bool:
        return self._closed

    def close(self) -> None:
        """Send what is queued, let the child finalise the bag and wait for it."""
        if self._closed:
            return
        self._closed = True
        atexit.unregister(self.close)
        try:
            self._send_batch()
            self._call('close')
        finally:
            self._end_child()

    def _check_open(self) -> None:
        if self._closed:
            raise BagError(f"bag '{self.path}' is already closed")

    def __enter__(self) -> BagWriterProcess:
        return self

    def __exit__(self, exc_type: type[BaseException] | None, exc: BaseException | None,
                 tb: TracebackType | None) -> None:
        self.close()


def serve(requests: Connection, answers: Connection) -> None:
    """The child: run the parent's requests on a BagWriter until 'close' or end of input.
    Only flush and close are answered; the answer is the first error met since the last
    one, if any."""
    writer: BagWriter | None = None
    channels: dict[int, int] = {}  # the parent's topic handles -> the writer's
    failure: str | None = None

    def answer() -> None:
        nonlocal failure
        answers.send_bytes(pickle.dumps(failure, pickle.HIGHEST_PROTOCOL))
        failure = None

    while True:
        try:
            op, *args = pickle.loads(requests.recv_bytes())
        except EOFError:  # the parent went away without closing: finalise what it sent
            break
        try:
            if op == 'open':
                path, options = args
                writer = BagWriter(path, **options)
            elif writer is None:  # the bag could not be opened: that error is the answer
                pass
            elif op == 'write':
                for handle, stamp, data in args[0]:
                    writer.write(channels[handle], stamp, data)
            elif op == 'topic':
                handle, topic, type_name, qos, definition, type_hash = args
                channels[handle] = writer.add_topic(topic, type_name, qos,
                                                    message_definition=definition,
                                                    type_hash=type_hash)
            elif op == 'custom':
                writer.set_custom_data(*args)
            elif op == 'flush':
                writer.flush()
        except (BagError, OSError) as err:
            failure = failure or str(err)
        if op == 'close':
            if writer is not None:
                try:
                    writer.close()
                except (BagError, OSError) as err:
                    failure = failure or str(err)
            answer()
            return
        if op == 'flush':
            answer()
    if writer is not None:
        writer.close()


def main() -> None:
    # the parent ends the bag: a Ctrl-C (sent to the whole process group) or a SIGTERM must
    # not cut the child off before the parent's last batch and close
    for signum in (signal.SIGINT, signal.SIGTERM):
        signal.signal(signum, signal.SIG_IGN)
    requests = Connection(os.dup(sys.stdin.fileno()), writable=False)
    answers = Connection(os.dup(sys.stdout.fileno()), readable=False)
    os.dup2(sys.stderr.fileno(), sys.stdout.fileno())  # a stray print must not reach the parent
    serve(requests, answers)


if __name__ == '__main__':
    main()
