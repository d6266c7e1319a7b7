"""Cyclone DDS transport, wire-compatible with ROS 2 Jazzy's rmw_cyclonedds_cpp.

Conventions (as ROS 2 uses them): DDS topic ``rt/<name>`` for ROS topic ``/<name>``, type
``<pkg>::msg::dds_::<Type>_`` (final, keyless, XCDR1), endpoint USER_DATA
``typehash=RIHS01_<hash>;`` (REP-2011), participant USER_DATA ``enclave=/;``, and the graph
on ``ros_discovery_info``. Messages travel as the CDR bytes of ``messages.serialize``: they are
written to Cyclone as they are and handed to ``messages.deserialize`` (or, raw, to the
subscriber) when taken; the run-time IDL types only describe the topics to Cyclone. A
context's executor takes them itself when it waits (``deliver_on_wait``: a waitset on the
readers, so no Python runs in Cyclone's threads for them); a transport used on its own
takes them in the readers' listeners as they arrive.

One DDS participant per transport; the Cyclone domain (configured by ``dds_config``) is shared
by all transports of a process on the same domain id.
"""

from __future__ import annotations

import atexit
import math
import sys
import threading
import time
from collections.abc import Callable
from typing import Any, ClassVar

from cyclonedds._clayer import ddspy_take, ddspy_write
from cyclonedds.builtin import (
    BuiltinDataReader,
    BuiltinTopicDcpsParticipant,
    BuiltinTopicDcpsPublication,
    BuiltinTopicDcpsSubscription,
)
from cyclonedds.core import (
    DDSException,
    DDSStatus,
    Entity,
    InstanceState,
    Listener,
    Policy,
    Qos,
    ReadCondition,
    SampleState,
    ViewState,
)
from cyclonedds.domain import Domain, DomainParticipant
from cyclonedds.pub import DataWriter
from cyclonedds.sub import DataReader
from cyclonedds.topic import Topic
from cyclonedds.util import duration

from dsm_runtime import messages
from dsm_runtime.transport.base import PublisherEndpoint, SubscriptionEndpoint, Transport
from dsm_runtime.transport.dds_config import cyclone_config_xml, discovery_options
from dsm_runtime.transport.dds_graph import (
    GRAPH_TOPIC,
    GRAPH_TYPE,
    GraphState,
    ParticipantEntitiesInfo_,
)
from dsm_runtime.transport.dds_types import IdlTypeFactory, ros_type_name
from dsm_runtime.transport.dds_waitset import DataWaitSet

__all__ = ['DdsConfigError', 'DdsPublishError', 'DdsTopicError', 'DdsTransport', 'dds_topic_name',
           'ros_topic_name']

ROS_TOPIC_PREFIX = 'rt'
MAX_DOMAIN_ID = 232
TAKE_BATCH = 64
GRAPH_READ_LIMIT = 16_384  # discovered endpoints read per graph query
GRAPH_CACHE_S = 1.0  # longest a graph query answers from the last read of the discovery data
MAX_BLOCKING = duration(seconds=1)
ANY_SAMPLE = SampleState.Any | ViewState.Any | InstanceState.Any
ENCLAVE_USER_DATA = b'enclave=/;'
CDR_HEADERS = (b'\x00\x00', b'\x00\x01')  # plain CDR, big / little endian (XCDR1)


class DdsConfigError(ValueError):
    """A DDS setting that cannot be used (names the setting)."""


class DdsTopicError(ValueError):
    """A topic that cannot be created (names the topic)."""


class DdsPublishError(ValueError):
    """Serialized bytes that are not plain CDR of the publisher's type (names the topic)."""


def dds_topic_name(topic: str) -> str:
    """ROS topic '/vehicle/odom' -> DDS topic 'rt/vehicle/odom'."""
    return f'{ROS_TOPIC_PREFIX}/{topic.lstrip("/")}'


def ros_topic_name(dds_name: str) -> str | None:
    """DDS topic 'rt/vehicle/odom' -> '/vehicle/odom'; None for non-ROS-topic names."""
    prefix = ROS_TOPIC_PREFIX + '/'
    return '/' + dds_name[len(prefix):] if dds_name.startswith(prefix) else None


def _policy(value: object) -> str:
    """The name of a QoS policy value ('RELIABLE', 'TRANSIENT_LOCAL', 'KEEP_ALL', ...)."""
    return str(getattr(value, 'name', value)).upper().rsplit('.', 1)[-1]


def endpoint_qos(qos: Any, type_hash: str, *, writer: bool) -> Qos:
    """DDS QoS of a ROS endpoint (rmw_cyclonedds_cpp's mapping; SYSTEM_DEFAULT -> ROS default)."""
    depth = max(1, int(getattr(qos, 'depth', 10) or 1))
    keep_all = _policy(getattr(qos, 'history', 'KEEP_LAST')) == 'KEEP_ALL'
    history = Policy.History.KeepAll if keep_all else Policy.History.KeepLast(depth)
    best_effort = _policy(getattr(qos, 'reliability', 'RELIABLE')) == 'BEST_EFFORT'
    transient = _policy(getattr(qos, 'durability', 'VOLATILE')) == 'TRANSIENT_LOCAL'
    policies = [
        Policy.Reliability.BestEffort if best_effort
        else Policy.Reliability.Reliable(max_blocking_time=MAX_BLOCKING),
        Policy.Durability.TransientLocal if transient else Policy.Durability.Volatile,
        history,
        Policy.DataRepresentation(use_cdrv0_representation=True),
        Policy.Userdata(data=f'typehash={type_hash};'.encode()),
    ]
    if writer and transient:
        # Cyclone keeps the durability-service history for late joiners: the last `depth`.
        policies.append(Policy.DurabilityService(
            cleanup_delay=0, history=history, max_samples=-1, max_instances=-1,
            max_samples_per_instance=-1))
    return Qos(*policies)


def pad_cdr(data: bytes) -> bytes:
    """Pad CDR to a multiple of 4 bytes, noting the padding in the encapsulation options."""
    pad = -len(data) & 3
    if not pad:
        return data
    return b''.join((data[:3], bytes(((data[3] & 0xFC) | pad,)), data[4:], b'\0' * pad))


def unpad_cdr(data: bytes) -> bytes:
    """Undo ``pad_cdr``: the CDR bytes exactly as they were serialized."""
    pad = data[3] & 3 if len(data) >= 4 else 0
    if not pad:
        return data
    return b''.join((data[:3], bytes((data[3] & 0xFC,)), data[4:-pad]))


def listening_reader(participant: DomainParticipant, topic: Topic, qos: Qos,
                     on_data: Callable[[DataReader | None], None]) -> DataReader:
    """A DataReader whose ``on_data_available`` listener is ``on_data``, set once the reader
    is built, and then handed the reader for what arrived meanwhile. Given to the constructor,
    cyclonedds can call the listener before the Python reader is whole (with None, or with a
    reader that has no topic yet): the samples it takes are lost, and a transient local
    sample that arrives then is not signalled again."""
    reader = DataReader(participant, topic, qos)
    reader.set_listener(Listener(on_data_available=on_data))
    on_data(reader)
    return reader


def _delete(entity: Entity) -> None:
    """Delete a Cyclone entity now (instead of whenever Python collects it)."""
    if Entity._entities.pop(entity._ref, None) is not None:
        entity._delete(entity._ref)


def _warn(text: str) -> None:
    print(f'[dsm] dds: {text}', file=sys.stderr)


class _DomainRegistry:
    """The configured Cyclone domains of this process, shared by reference count."""

    def __init__(self) -> None:
        self._domains: dict[int, tuple[Domain | None, int]] = {}
        self._lock = threading.Lock()

    def acquire(self, domain_id: int, config: str | None) -> None:
        with self._lock:
            domain, count = self._domains.get(domain_id, (None, 0))
            if count == 0 and config is not None:
                try:
                    domain = Domain(domain_id, config)
                except DDSException:
                    domain = None  # already created in this process without our registry
            self._domains[domain_id] = (domain, count + 1)

    def release(self, domain_id: int) -> None:
        with self._lock:
            domain, count = self._domains.get(domain_id, (None, 0))
            if count <= 1:
                self._domains.pop(domain_id, None)
                if domain is not None:
                    _delete(domain)
            else:
                self._domains[domain_id] = (domain, count - 1)


class DdsPublisher(PublisherEndpoint):
    """A DataWriter on one ROS topic."""

    def __init__(self, transport: DdsTransport, node: tuple[str, str], topic: str,
                 type_name: str, writer: DataWriter) -> None:
        self._transport = transport
        self._node = node
        self.topic = topic
        self.type_name = type_name
        self._msg_class = messages.get_message(type_name)
        self._writer: DataWriter | None = writer
        self._ref = writer._ref
        self.guid = writer.guid.bytes

    def publish(self, msg: object) -> None:
        if self._writer is None:
            raise RuntimeError(f"publisher on '{self.topic}' has been destroyed")
        if isinstance(msg, (bytes, bytearray, memoryview)):
            data = bytes(msg)
            if data[:2] not in CDR_HEADERS or len(data) < 4:
                raise DdsPublishError(f"cannot publish on '{self.topic}': the bytes do not start "
                                      'with a plain CDR encapsulation header')
        elif msg.__class__ is self._msg_class:
            data = messages.serialize(msg)
        else:
            raise TypeError(f"publisher on '{self.topic}' expects {self.type_name}, "
                            f'got {type(msg).__module__}.{type(msg).__qualname__}')
        ret = ddspy_write(self._ref, pad_cdr(data))
        if ret == DDSException.DDS_RETCODE_BAD_PARAMETER:
            raise DdsPublishError(f"cannot publish on '{self.topic}': the bytes are not a valid "
                                  f'CDR encoding of {self.type_name}')
        if ret < 0:
            raise DDSException(ret, f"while publishing on '{self.topic}'")

    def subscription_count(self) -> int:
        if self._writer is None:
            return 0
        return int(self._writer.get_publication_matched_status().current_count)

    def wait_for_all_acked(self, timeout_ns: int) -> bool:
        if self._writer is None:
            return True
        # the C call itself: DataWriter.wait_for_acks (cyclonedds 11) fails on its own
        # timeout code with an AttributeError
        ret = self._writer._wait_for_acks(
            self._ref, duration(infinite=True) if timeout_ns < 0 else timeout_ns)
        if ret == DDSException.DDS_RETCODE_TIMEOUT:
            return False
        if ret < 0:
            raise DDSException(ret, f"while waiting for the readers of '{self.topic}'")
        return True

    def destroy(self) -> None:
        writer, self._writer = self._writer, None
        if writer is not None:
            self._transport._forget_endpoint(self, self._node, self.guid)
            _delete(writer)


class DdsSubscription(SubscriptionEndpoint):
    """A DataReader on one ROS topic whose samples go to ``deliver``: from the transport's
    wait (``deliver_on_wait``) or else from the reader's listener."""

    def __init__(self, transport: DdsTransport, node: tuple[str, str], topic: str,
                 type_name: str, deliver: Callable[[object], None], raw: bool) -> None:
        self._transport = transport
        self._node = node
        self.topic = topic
        self.type_name = type_name
        self._deliver = deliver
        self._raw = raw
        self._reader: DataReader | None = None
        self._condition: ReadCondition | None = None
        self.guid = b''

    def attach(self, reader: DataReader, condition: ReadCondition | None = None) -> None:
        self._reader = reader
        self._condition = condition
        self.guid = reader.guid.bytes

    def take_all(self) -> None:
        """Deliver what the reader holds (the transport's wait found data)."""
        if self._reader is not None:
            self.on_data_available(self._reader)

    def on_data_available(self, reader: DataReader | None) -> None:
        """Take every sample and deliver it."""
        if reader is None:  # the reader is being deleted
            return
        ref = reader._ref
        while True:
            samples = ddspy_take(ref, ANY_SAMPLE, TAKE_BATCH)
            if isinstance(samples, int) or not samples:
                return
            for data, info in samples:
                if info.valid_data:
                    self._hand_over(unpad_cdr(data))

    def _hand_over(self, data: bytes) -> None:
        try:
            self._deliver(data if self._raw else messages.deserialize(data, self.type_name))
        except Exception as exc:  # a bad sample must not kill the DDS thread
            _warn(f"dropped a sample on '{self.topic}': {exc}")

    def publisher_count(self) -> int:
        if self._reader is None:
            return 0
        return int(self._reader.get_subscription_matched_status().current_count)

    def destroy(self) -> None:
        reader, self._reader = self._reader, None
        if reader is not None:
            self._transport._forget_endpoint(self, self._node, self.guid)
            if self._condition is not None:
                self._transport._stop_watching(self._condition)
                _delete(self._condition)
            _delete(reader)


class DdsTransport(Transport):
    """ROS 2 pub/sub and graph over Cyclone DDS on one domain (ROS_DOMAIN_ID)."""

    name = 'dds'
    _registry: ClassVar[_DomainRegistry] = _DomainRegistry()

    def __init__(self, domain_id: int) -> None:
        if (not isinstance(domain_id, int) or isinstance(domain_id, bool)
                or not 0 <= domain_id <= MAX_DOMAIN_ID):
            raise DdsConfigError(
                f'ROS_DOMAIN_ID must be an integer in 0..{MAX_DOMAIN_ID}, got {domain_id!r}')
        self.domain_id = domain_id
        self.config_xml = cyclone_config_xml(discovery_options())
        self._lock = threading.RLock()
        self._closed = False
        self._types = IdlTypeFactory(messages.message_definition)
        self._topics: dict[str, tuple[str, Topic]] = {}
        self._endpoints: set[DdsPublisher | DdsSubscription] = set()
        self._registry.acquire(domain_id, self.config_xml)
        try:
            self._participant = DomainParticipant(
                domain_id, qos=Qos(Policy.Userdata(data=ENCLAVE_USER_DATA)))
        except DDSException as exc:
            self._registry.release(domain_id)
            raise DdsConfigError(f'cannot join DDS domain {domain_id}: {exc}') from None
        self.guid = self._participant.guid.bytes
        self._graph = GraphState(self.guid)
        self._builtin = {
            kind: BuiltinDataReader(self._participant, topic)
            for kind, topic in (('participant', BuiltinTopicDcpsParticipant),
                                ('publication', BuiltinTopicDcpsPublication),
                                ('subscription', BuiltinTopicDcpsSubscription))}
        self._alive = {kind: ReadCondition(reader, SampleState.Any | ViewState.Any
                                           | InstanceState.Alive)
                       for kind, reader in self._builtin.items()}
        self._alive_cache: dict[str, tuple[float, list[Any]]] = {}
        self._waitset: DataWaitSet | None = None
        self._delivering: int | None = None  # the thread in wait_for_data
        self._start_graph()
        atexit.register(self.shutdown)

    # -- graph ---------------------------------------------------------------------------

    def _start_graph(self) -> None:
        topic = Topic(self._participant, GRAPH_TOPIC, ParticipantEntitiesInfo_)
        type_hash = messages.type_hash(GRAPH_TYPE)
        common = [Policy.Reliability.Reliable(max_blocking_time=MAX_BLOCKING),
                  Policy.Durability.TransientLocal,
                  Policy.DataRepresentation(use_cdrv0_representation=True),
                  Policy.Userdata(data=f'typehash={type_hash};'.encode())]
        keep_one = Policy.History.KeepLast(1)
        self._graph_writer = DataWriter(self._participant, topic, Qos(
            *common, keep_one, Policy.WriterDataLifecycle(autodispose=False),
            Policy.DurabilityService(cleanup_delay=0, history=keep_one, max_samples=-1,
                                     max_instances=-1, max_samples_per_instance=-1)))
        self._graph_reader = listening_reader(self._participant, topic, Qos(
            *common, Policy.History.KeepAll, Policy.IgnoreLocal.Participant),
            self._on_graph_data)
        self._graph_topic = topic
        self._announce()

    def _on_graph_data(self, reader: DataReader | None) -> None:
        while reader is not None:
            try:
                samples = reader.take(TAKE_BATCH)
            except Exception as exc:  # malformed graph data from a foreign participant
                _warn(f'unreadable {GRAPH_TOPIC} sample: {exc}')
                return
            if not samples:
                return
            for sample in samples:
                if isinstance(sample, ParticipantEntitiesInfo_):
                    self._graph.receive(sample)

    def _announce(self) -> None:
        self._graph_writer.write(self._graph.announcement())

    def _forget_endpoint(self, endpoint: DdsPublisher | DdsSubscription,
                         node: tuple[str, str], guid: bytes) -> None:
        with self._lock:
            self._endpoints.discard(endpoint)
            self._graph.remove_endpoint(node, guid)
            if not self._closed:
                self._announce()

    def add_node(self, name: str, namespace: str) -> None:
        with self._lock:
            self._check_open()
            self._graph.add_node(name, namespace)
            self._announce()

    def remove_node(self, name: str, namespace: str) -> None:
        with self._lock:
            if self._closed:
                return
            self._graph.remove_node(name, namespace)
            self._announce()

    def _alive_samples(self, kind: str) -> list[Any]:
        """The alive discovered entities of ``kind``. A read converts every sample's QoS
        (some 0.1 ms an endpoint), so the last one is kept until the built-in reader has news
        (DATA_AVAILABLE: an entity appeared or went, cleared before the read), and for at most
        GRAPH_CACHE_S."""
        reader = self._builtin[kind]
        now = time.monotonic()
        read_at, samples = self._alive_cache.get(kind, (-math.inf, []))
        news = reader.take_status(DDSStatus.DataAvailable)
        if news or now - read_at > GRAPH_CACHE_S:
            samples = reader.read(GRAPH_READ_LIMIT, condition=self._alive[kind])
            self._alive_cache[kind] = (now, samples)
        return samples

    def node_names_and_namespaces(self) -> list[tuple[str, str]]:
        with self._lock:
            self._check_open()
            alive = {s.key.bytes for s in self._alive_samples('participant')}
            return self._graph.nodes(alive)

    def _ros_endpoints(self, kind: str) -> list[tuple[str, str | None]]:
        """(ROS topic, ROS type or None) of every alive ROS publication / subscription."""
        result = []
        for sample in self._alive_samples(kind):
            topic = ros_topic_name(sample.topic_name)
            if topic is not None:
                result.append((topic, ros_type_name(sample.type_name)))
        return result

    def topic_names_and_types(self) -> list[tuple[str, list[str]]]:
        with self._lock:
            self._check_open()
            found: dict[str, set[str]] = {}
            for kind in ('publication', 'subscription'):
                for topic, type_name in self._ros_endpoints(kind):
                    if type_name is not None:
                        found.setdefault(topic, set()).add(type_name)
            return [(topic, sorted(types)) for topic, types in sorted(found.items())]

    def count_publishers(self, topic: str) -> int:
        with self._lock:
            self._check_open()
            return sum(1 for t, _ in self._ros_endpoints('publication') if t == topic)

    def count_subscribers(self, topic: str) -> int:
        with self._lock:
            self._check_open()
            return sum(1 for t, _ in self._ros_endpoints('subscription') if t == topic)

    # -- endpoints -----------------------------------------------------------------------

    def _check_open(self) -> None:
        if self._closed:
            raise RuntimeError('the DDS transport has been shut down')

    def _topic(self, topic: str, type_name: str) -> Topic:
        name = dds_topic_name(topic)
        known = self._topics.get(name)
        if known is not None:
            if known[0] != type_name:
                raise DdsTopicError(
                    f"topic '{topic}' already has type {known[0]}, not {type_name}")
            return known[1]
        try:
            dds_topic = Topic(self._participant, name, self._types.get(type_name))
        except DDSException as exc:
            raise DdsTopicError(f"cannot create DDS topic for '{topic}': {exc}") from None
        self._topics[name] = (type_name, dds_topic)
        return dds_topic

    def create_publisher(self, node: tuple[str, str], topic: str, type_name: str,
                         qos: Any) -> DdsPublisher:
        with self._lock:
            self._check_open()
            dds_topic = self._topic(topic, type_name)
            writer = DataWriter(self._participant, dds_topic, endpoint_qos(
                qos, messages.type_hash(type_name), writer=True))
            publisher = DdsPublisher(self, node, topic, type_name, writer)
            self._endpoints.add(publisher)
            self._graph.add_endpoint(node, publisher.guid, writer=True)
            self._announce()
            return publisher

    def create_subscription(self, node: tuple[str, str], topic: str, type_name: str,
                            qos: Any, deliver: Callable[[object], None],
                            raw: bool) -> DdsSubscription:
        with self._lock:
            self._check_open()
            dds_topic = self._topic(topic, type_name)
            subscription = DdsSubscription(self, node, topic, type_name, deliver, raw)
            reader_qos = endpoint_qos(qos, messages.type_hash(type_name), writer=False)
            if self._waitset is not None:
                reader = DataReader(self._participant, dds_topic, reader_qos)
                subscription.attach(reader, self._waitset.add(reader, subscription))
            else:
                subscription.attach(listening_reader(self._participant, dds_topic, reader_qos,
                                                     subscription.on_data_available))
            self._endpoints.add(subscription)
            self._graph.add_endpoint(node, subscription.guid, writer=False)
            self._announce()
            return subscription

    # -- waiting for data ----------------------------------------------------------------
    def deliver_on_wait(self) -> bool:
        with self._lock:
            self._check_open()
            if self._endpoints:
                raise RuntimeError('deliver_on_wait() comes before the first endpoint')
            if self._waitset is None:
                self._waitset = DataWaitSet(self._participant, ANY_SAMPLE)
            return True

    def wait_for_data(self, timeout_ns: int) -> None:
        waitset = self._waitset
        if waitset is None or self._closed:
            return
        self._delivering = threading.get_ident()
        try:
            ready, interrupted = waitset.wait(
                duration(infinite=True) if timeout_ns < 0 else timeout_ns)
            for subscription in ready:
                subscription.take_all()
            if interrupted:  # what the interrupts stood for is delivered or queued
                waitset.clear_interrupt()
        except DDSException:
            if self._closed:
                return  # shut down meanwhile
            raise
        finally:
            self._delivering = None

    def interrupt(self) -> None:
        waitset = self._waitset
        # the thread that waited calls this for each sample it delivers: its wait has ended
        if (waitset is not None and not self._closed
                and self._delivering != threading.get_ident()):
            waitset.interrupt()

    def _stop_watching(self, condition: ReadCondition) -> None:
        if self._waitset is not None:
            self._waitset.remove(condition)

    def shutdown(self) -> None:
        with self._lock:
            if self._closed:
                return
            if self._waitset is not None:
                self._waitset.interrupt()  # a wait in progress returns
            self._closed = True
            atexit.unregister(self.shutdown)
            for endpoint in list(self._endpoints):
                endpoint.destroy()
            entities = [*(self._waitset.entities() if self._waitset is not None else ()),
                        *self._alive.values(), *self._builtin.values(), self._graph_reader,
                        self._graph_writer, self._graph_topic,
                        *(t for _, t in self._topics.values())]
            for entity in entities:
                _delete(entity)
            self._topics.clear()
            _delete(self._participant)
            self._registry.release(self.domain_id)
