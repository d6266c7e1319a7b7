"""speed_controller: the fuzzy speed controller of Table 2.

Subscribes ``vehicle/tracking_error``; publishes ``vehicle/speed_setpoint`` with the same
stamp. The speed is zero once the path is finished.
"""

from __future__ import annotations

from dsm_control.speed import FuzzySpeedController, SpeedControllerParams
from dsm_runtime.node_support import declare_dataclass, run_node
from dsm_runtime.reader_wait import declare_reader_counts, held_publisher
from dsm_runtime.ros import QUIET_PUBLISHER_EVENTS, msgs, rclpy
from dsm_runtime.startup_cache import memo

TrackingError = msgs.dsm_interfaces.TrackingError
SpeedSetpoint = msgs.dsm_interfaces.SpeedSetpoint


class SpeedControllerNode(rclpy.node.Node):
    """V = fuzzy(e, alpha) for each tracking error."""

    def __init__(self, **kwargs) -> None:
        super().__init__('speed_controller', **kwargs)
        self.controller = FuzzySpeedController(
            declare_dataclass(self, '', SpeedControllerParams), memo())
        self.pub = held_publisher(self, self.create_publisher(
            SpeedSetpoint, 'vehicle/speed_setpoint', 10, event_callbacks=QUIET_PUBLISHER_EVENTS),
            declare_reader_counts(self))
        self.create_subscription(TrackingError, 'vehicle/tracking_error', self.on_error, 10)

    def on_error(self, err: TrackingError) -> None:
        msg = SpeedSetpoint()
        msg.header.stamp = err.header.stamp
        msg.header.frame_id = 'base_link'
        msg.speed = 0.0 if err.finished else self.controller.compute(err.e, err.alpha)
        self.pub.publish(msg)


def main(args=None) -> int:
    return run_node(SpeedControllerNode, args)
