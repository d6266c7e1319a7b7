"""ratio_pd: a user's track speed-ratio controller, written against plain rclpy.

It takes the place of the mission's ``ratio_controller`` (``dsm run --without
ratio_controller``) and keeps its contract (docs/user_nodes.md):

- the node is named ``ratio_controller``: the simulator waits for that name before it starts;
- it subscribes ``/vehicle/tracking_error`` and ``/vehicle/speed_setpoint``, pairs the two
  by header stamp, and answers each pair with one ``/vehicle/track_cmd`` carrying that same
  stamp: in lockstep the simulator steps only once the command stamped t_k has arrived;
- the track speeds follow eq. 12 of the paper from the speed V and the ratio i = V_r / V_l;
- the first commands wait until ``readers`` subscriptions (the simulator and the recorder)
  are matched with its publisher: a command sent before would be lost to them, and the
  lockstep simulator would wait for it in vain.

The law is a proportional-derivative one on the deviation e and the heading error alpha
around the segment's nominal ratio: i = i0 - k_e e - k_alpha alpha, limited to a band.
"""

import rclpy
from rclpy.clock import Clock, ClockType
from rclpy.executors import ExternalShutdownException
from rclpy.node import Node

from dsm_example_controller.law import speed_ratio, track_speeds
from dsm_interfaces.msg import SpeedSetpoint, TrackCommand, TrackingError


class RatioPdController(Node):
    """Answers each (tracking error, speed setpoint) pair with a track command."""

    def __init__(self) -> None:
        super().__init__('ratio_controller')
        self.k_e = self.declare_parameter('k_e', 0.4).value
        self.k_alpha = self.declare_parameter('k_alpha', 2.0).value
        self.limit = self.declare_parameter('ratio_limit', 0.5).value
        self.errors: dict[tuple[int, int], TrackingError] = {}
        self.setpoints: dict[tuple[int, int], SpeedSetpoint] = {}
        self.readers = self.declare_parameter('readers', 2).value
        self.held: list[TrackCommand] = []
        self.pub = self.create_publisher(TrackCommand, 'vehicle/track_cmd', 10)
        # a wall-clock timer: the simulation clock stands still while the simulator waits
        self.hold_timer = self.create_timer(0.02, self._release,
                                            clock=Clock(clock_type=ClockType.STEADY_TIME))
        self.create_subscription(TrackingError, 'vehicle/tracking_error', self.on_error, 10)
        self.create_subscription(SpeedSetpoint, 'vehicle/speed_setpoint', self.on_setpoint, 10)

    @staticmethod
    def _key(msg) -> tuple[int, int]:
        return msg.header.stamp.sec, msg.header.stamp.nanosec

    def on_error(self, msg: TrackingError) -> None:
        self.errors[self._key(msg)] = msg
        self._answer(self._key(msg))

    def on_setpoint(self, msg: SpeedSetpoint) -> None:
        self.setpoints[self._key(msg)] = msg
        self._answer(self._key(msg))

    def _answer(self, key: tuple[int, int]) -> None:
        if key not in self.errors or key not in self.setpoints:
            return
        err, setpoint = self.errors.pop(key), self.setpoints.pop(key)
        for old in [k for k in self.errors if k < key]:  # never to be paired now
            del self.errors[old]
        for old in [k for k in self.setpoints if k < key]:
            del self.setpoints[old]
        cmd = TrackCommand()
        cmd.header.stamp = err.header.stamp
        cmd.header.frame_id = 'base_link'
        if err.finished:
            cmd.speed, cmd.speed_ratio = 0.0, 1.0
        else:
            cmd.speed = setpoint.speed
            cmd.speed_ratio = speed_ratio(err.e, err.alpha, err.nominal_ratio, self.k_e,
                                          self.k_alpha, self.limit)
        cmd.left_speed, cmd.right_speed = track_speeds(cmd.speed, cmd.speed_ratio)
        if self.hold_timer is None:
            self.pub.publish(cmd)
        else:
            self.held.append(cmd)

    def _release(self) -> None:
        if not self.context.ok():  # stopped meanwhile (Ctrl-C): rclpy refuses the publisher
            return
        if self.pub.get_subscription_count() < self.readers:
            return
        self.destroy_timer(self.hold_timer)
        self.hold_timer = None
        for cmd in self.held:
            self.pub.publish(cmd)
        self.held.clear()


def main(args=None) -> None:
    rclpy.init(args=args)
    node = RatioPdController()
    try:
        rclpy.spin(node)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        node.destroy_node()
        rclpy.try_shutdown()
