"""ratio_controller: fuzzy-adaptive PID on the speed-ratio increment, then eq. 12.

``controller_mode: enhanced`` replaces the PID by the curvature feed-forward yaw-rate law
(``CurvatureFeedforwardRatioController``, fed the tracker's ``radius_ahead``); inputs and
output are the same.

Subscribes ``vehicle/tracking_error`` and ``vehicle/speed_setpoint``, pairs them by stamp
(the result does not depend on arrival order), and publishes ``vehicle/track_cmd`` with
that stamp. The PID's step is the time between consecutive stamps.
"""

from __future__ import annotations

from functools import partial

from dsm_control.ratio import (
    CurvatureFeedforwardRatioController,
    FuzzyAdaptivePidRatioController,
    RatioControllerParams,
)
from dsm_runtime.node_support import ExactTimeSync, declare_dataclass, run_node, stamp_ns
from dsm_runtime.reader_wait import declare_reader_counts, held_publisher
from dsm_runtime.ros import QUIET_PUBLISHER_EVENTS, msgs, rclpy
from dsm_runtime.startup_cache import memo

TrackingError = msgs.dsm_interfaces.TrackingError
SpeedSetpoint = msgs.dsm_interfaces.SpeedSetpoint
TrackCommand = msgs.dsm_interfaces.TrackCommand


class RatioControllerNode(rclpy.node.Node):
    """i = i0 + delta_i, (V_l, V_r) from V and i."""

    def __init__(self, **kwargs) -> None:
        super().__init__('ratio_controller', **kwargs)
        params = declare_dataclass(self, '', RatioControllerParams)
        self.enhanced = params.controller_mode == 'enhanced'
        self.controller = (CurvatureFeedforwardRatioController(params) if self.enhanced
                           else FuzzyAdaptivePidRatioController(params, memo()))
        self.first_step = self.declare_parameter('first_step', 0.1).value
        self.last_stamp: int | None = None
        self.pub = held_publisher(self, self.create_publisher(
            TrackCommand, 'vehicle/track_cmd', 10, event_callbacks=QUIET_PUBLISHER_EVENTS),
            declare_reader_counts(self))
        self.sync = ExactTimeSync(2, self.on_pair)
        self.create_subscription(TrackingError, 'vehicle/tracking_error',
                                 partial(self.sync.add, 0), 10)
        self.create_subscription(SpeedSetpoint, 'vehicle/speed_setpoint',
                                 partial(self.sync.add, 1), 10)

    def on_pair(self, err: TrackingError, setpoint: SpeedSetpoint) -> None:
        stamp = stamp_ns(err)
        if self.last_stamp is None or stamp <= self.last_stamp:
            self.controller.reset()  # first command, or time went back (a replay restarted)
            dt = self.first_step
        else:
            dt = (stamp - self.last_stamp) * 1e-9
        self.last_stamp = stamp
        msg = TrackCommand()
        msg.header.stamp = err.header.stamp
        msg.header.frame_id = 'base_link'
        if err.finished:
            msg.speed, msg.speed_ratio = 0.0, 1.0
        else:
            msg.speed = setpoint.speed
            msg.speed_ratio = (
                self.controller.update(err.e, err.alpha, dt, setpoint.speed, err.radius_ahead)
                if self.enhanced else
                self.controller.update(err.e, err.alpha, dt, err.nominal_ratio))
        msg.left_speed, msg.right_speed = self.controller.track_speeds(msg.speed, msg.speed_ratio)
        self.pub.publish(msg)

def main(args=None) -> int:
    return run_node(RatioControllerNode, args)
