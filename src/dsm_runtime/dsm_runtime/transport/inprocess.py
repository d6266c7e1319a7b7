"""The in-process transport: one bus per process, delivery is an enqueue of the object.

Endpoints match as DDS endpoints do: same topic and type, offered reliability at least the
requested one (a best-effort publisher does not match a reliable subscription) and offered
durability at least the requested one (a volatile publisher does not match a
transient-local subscription). Transient-local publishers keep their last ``depth``
messages and hand them to subscriptions that join later. Delivery order is publish order.
Subscribers receive the published object itself (no copy): they must not modify it. A message
published as an object is serialized once for all raw subscriptions, one published as CDR
bytes deserialized once for all the others.
"""

from __future__ import annotations

import threading
from collections import deque
from collections.abc import Callable

from dsm_runtime import messages
from dsm_runtime.rclpy_compat.qos import (
    DurabilityPolicy,
    HistoryPolicy,
    QoSProfile,
    ReliabilityPolicy,
)

from .base import PublisherEndpoint, SubscriptionEndpoint, Transport

__all__ = ['InProcessTransport']

_SERIALIZED = (bytes, bytearray, memoryview)


def qos_compatible(offered: QoSProfile, requested: QoSProfile) -> bool:
    """DDS request-versus-offered rule for reliability and durability."""
    reliable_ok = not (requested.reliability == ReliabilityPolicy.RELIABLE
                       and offered.reliability == ReliabilityPolicy.BEST_EFFORT)
    durable_ok = not (requested.durability == DurabilityPolicy.TRANSIENT_LOCAL
                      and offered.durability == DurabilityPolicy.VOLATILE)
    return reliable_ok and durable_ok


class _Publisher(PublisherEndpoint):
    def __init__(self, bus: _Bus, owner: InProcessTransport, node: tuple[str, str],
                 topic: str, type_name: str, qos: QoSProfile) -> None:
        self.bus, self.owner, self.node = bus, owner, node
        self.topic, self.type_name, self.qos = topic, type_name, qos
        self.targets: tuple[_Subscription, ...] = ()
        keep = qos.durability == DurabilityPolicy.TRANSIENT_LOCAL
        maxlen = None if qos.history == HistoryPolicy.KEEP_ALL else max(qos.depth, 1)
        self.history: deque[object] | None = deque(maxlen=maxlen) if keep else None
        self.alive = True

    def publish(self, msg: object) -> None:
        if not self.alive:
            raise RuntimeError(f"publisher on '{self.topic}' has been destroyed")
        if self.history is not None:
            with self.bus.lock:
                self.history.append(msg)
        # each form made at most once, when the first target that takes it comes
        serialized, instance = (msg, None) if isinstance(msg, _SERIALIZED) else (None, msg)
        for target in self.targets:
            if target.raw:
                if serialized is None:
                    serialized = messages.serialize(instance)
                target.deliver(serialized)
            else:
                if instance is None:
                    instance = messages.deserialize(bytes(serialized), self.type_name)
                target.deliver(instance)

    def subscription_count(self) -> int:
        return len(self.targets)

    def wait_for_all_acked(self, timeout_ns: int) -> bool:
        return True  # publish hands every message to its subscriptions' queues at once

    def destroy(self) -> None:
        self.bus.remove_publisher(self)


class _Subscription(SubscriptionEndpoint):
    def __init__(self, bus: _Bus, owner: InProcessTransport, node: tuple[str, str],
                 topic: str, type_name: str, qos: QoSProfile,
                 deliver: Callable[[object], None], raw: bool) -> None:
        self.bus, self.owner, self.node = bus, owner, node
        self.topic, self.type_name, self.qos = topic, type_name, qos
        self.deliver, self.raw = deliver, raw
        self.sources: int = 0
        self.alive = True

    def receive(self, msg: object, type_name: str) -> None:
        """Deliver one message in the form this subscription takes (a publisher's history)."""
        if self.raw:
            if not isinstance(msg, _SERIALIZED):
                msg = messages.serialize(msg)
        elif isinstance(msg, _SERIALIZED):
            msg = messages.deserialize(bytes(msg), type_name)
        self.deliver(msg)

    def publisher_count(self) -> int:
        return self.sources

    def destroy(self) -> None:
        self.bus.remove_subscription(self)


class _Bus:
    """The process-wide registry of in-process endpoints and nodes."""

    def __init__(self) -> None:
        self.lock = threading.RLock()
        self.publishers: dict[str, list[_Publisher]] = {}
        self.subscriptions: dict[str, list[_Subscription]] = {}
        self.nodes: list[tuple[InProcessTransport, str, str]] = []

    def _rematch(self, topic: str) -> None:
        pubs = self.publishers.get(topic, [])
        subs = self.subscriptions.get(topic, [])
        for sub in subs:
            sub.sources = 0
        for pub in pubs:
            matched = tuple(sub for sub in subs if sub.type_name == pub.type_name
                            and qos_compatible(pub.qos, sub.qos))
            pub.targets = matched
            for sub in matched:
                sub.sources += 1

    def add_publisher(self, pub: _Publisher) -> None:
        with self.lock:
            self.publishers.setdefault(pub.topic, []).append(pub)
            self._rematch(pub.topic)

    def add_subscription(self, sub: _Subscription) -> None:
        with self.lock:
            self.subscriptions.setdefault(sub.topic, []).append(sub)
            self._rematch(sub.topic)
            if sub.qos.durability == DurabilityPolicy.TRANSIENT_LOCAL:
                for pub in self.publishers.get(sub.topic, []):
                    if pub.history is not None and sub in pub.targets:
                        for msg in pub.history:
                            sub.receive(msg, pub.type_name)

    def remove_publisher(self, pub: _Publisher) -> None:
        with self.lock:
            pub.alive = False
            pubs = self.publishers.get(pub.topic, [])
            if pub in pubs:
                pubs.remove(pub)
                if not pubs:
                    del self.publishers[pub.topic]
                self._rematch(pub.topic)
            pub.targets = ()

    def remove_subscription(self, sub: _Subscription) -> None:
        with self.lock:
            sub.alive = False
            subs = self.subscriptions.get(sub.topic, [])
            if sub in subs:
                subs.remove(sub)
                if not subs:
                    del self.subscriptions[sub.topic]
                self._rematch(sub.topic)


_BUS = _Bus()


class InProcessTransport(Transport):
    """A view of the process-wide bus; ``shutdown`` releases only this view's endpoints."""

    name = 'inprocess'

    def __init__(self) -> None:
        self._bus = _BUS

    def add_node(self, name: str, namespace: str) -> None:
        with self._bus.lock:
            self._bus.nodes.append((self, name, namespace))

    def remove_node(self, name: str, namespace: str) -> None:
        with self._bus.lock:
            entry = (self, name, namespace)
            if entry in self._bus.nodes:
                self._bus.nodes.remove(entry)

    def create_publisher(self, node: tuple[str, str], topic: str, type_name: str,
                         qos: QoSProfile) -> PublisherEndpoint:
        pub = _Publisher(self._bus, self, node, topic, type_name, qos)
        self._bus.add_publisher(pub)
        return pub

    def create_subscription(self, node: tuple[str, str], topic: str, type_name: str,
                            qos: QoSProfile, deliver: Callable[[object], None],
                            raw: bool) -> SubscriptionEndpoint:
        sub = _Subscription(self._bus, self, node, topic, type_name, qos, deliver, raw)
        self._bus.add_subscription(sub)
        return sub

    def topic_names_and_types(self) -> list[tuple[str, list[str]]]:
        with self._bus.lock:
            found: dict[str, set[str]] = {}
            for table in (self._bus.publishers, self._bus.subscriptions):
                for topic, endpoints in table.items():
                    found.setdefault(topic, set()).update(e.type_name for e in endpoints)
        return [(topic, sorted(types)) for topic, types in sorted(found.items())]

    def node_names_and_namespaces(self) -> list[tuple[str, str]]:
        with self._bus.lock:
            return [(name, namespace) for _owner, name, namespace in self._bus.nodes]

    def count_publishers(self, topic: str) -> int:
        with self._bus.lock:
            return len(self._bus.publishers.get(topic, []))

    def count_subscribers(self, topic: str) -> int:
        with self._bus.lock:
            return len(self._bus.subscriptions.get(topic, []))

    def shutdown(self) -> None:
        with self._bus.lock:
            for pubs in list(self._bus.publishers.values()):
                for pub in list(pubs):
                    if pub.owner is self:
                        self._bus.remove_publisher(pub)
            for subs in list(self._bus.subscriptions.values()):
                for sub in list(subs):
                    if sub.owner is self:
                        self._bus.remove_subscription(sub)
            self._bus.nodes = [n for n in self._bus.nodes if n[0] is not self]
