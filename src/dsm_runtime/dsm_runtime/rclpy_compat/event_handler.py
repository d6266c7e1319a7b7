"""rclpy.event_handler: the QoS event callback containers a publisher or subscription takes.

The built-in runtime raises no QoS events (its transports match endpoints by the DDS
request-versus-offered rule and simply do not connect incompatible ones), so these only
hold their arguments, with rclpy's signatures, for node code that passes them to
``create_publisher`` / ``create_subscription`` on either runtime.
"""

from __future__ import annotations

from collections.abc import Callable

__all__ = ['PublisherEventCallbacks', 'SubscriptionEventCallbacks']

Callback = Callable[[object], None] | None


class SubscriptionEventCallbacks:
    """Callbacks for a subscription's QoS events (rclpy's keyword arguments)."""

    def __init__(self, *, deadline: Callback = None, incompatible_qos: Callback = None,
                 liveliness: Callback = None, message_lost: Callback = None,
                 incompatible_type: Callback = None, matched: Callback = None,
                 use_default_callbacks: bool = True) -> None:
        self.deadline = deadline
        self.incompatible_qos = incompatible_qos
        self.liveliness = liveliness
        self.message_lost = message_lost
        self.incompatible_type = incompatible_type
        self.matched = matched
        self.use_default_callbacks = use_default_callbacks


class PublisherEventCallbacks:
    """Callbacks for a publisher's QoS events (rclpy's keyword arguments)."""

    def __init__(self, *, deadline: Callback = None, liveliness: Callback = None,
                 incompatible_qos: Callback = None, incompatible_type: Callback = None,
                 matched: Callback = None, use_default_callbacks: bool = True) -> None:
        self.deadline = deadline
        self.liveliness = liveliness
        self.incompatible_qos = incompatible_qos
        self.incompatible_type = incompatible_type
        self.matched = matched
        self.use_default_callbacks = use_default_callbacks
