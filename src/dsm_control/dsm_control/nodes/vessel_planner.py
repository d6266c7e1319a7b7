"""vessel_planner: the vessel set point that tows the riser after the vehicle.

Subscribes ``vehicle/odom``, ``vessel/odom`` (the first set point starts at the vessel),
with ``use_buffer_feedback`` ``buffer/pose``, and with ``lookahead`` > 0 ``mission/path``
(transient local; a state that arrives before it is answered when it comes); publishes
``vessel/setpoint`` (PoseStamped at the sea surface) stamped with the vehicle odometry it
answers. With ``pair_by_stamp`` (a lockstep simulator stamps all of one state alike) the
inputs are paired by header stamp, so the answer does not depend on the order they arrive
in; without it (free-run, a real vehicle) each vehicle odometry is answered with the latest
vessel and buffer positions received.
"""

from __future__ import annotations

from functools import partial

from dsm_control.validation import ParameterError
from dsm_control.vessel_planner import VesselFollowPlanner, VesselPlannerParams
from dsm_runtime.geometry import yaw_from_quaternion
from dsm_runtime.node_support import (
    ExactTimeSync,
    declare_dataclass,
    latched_qos,
    run_node,
    stamp_ns,
)
from dsm_runtime.reader_wait import declare_reader_counts, held_publisher
from dsm_runtime.ros import QUIET_PUBLISHER_EVENTS, msgs, rclpy

Odometry = msgs.nav_msgs.Odometry
Path = msgs.nav_msgs.Path
PoseStamped = msgs.geometry_msgs.PoseStamped


class VesselPlannerNode(rclpy.node.Node):
    """Set point (x, y) from the vehicle pose and the vessel and buffer positions."""

    def __init__(self, **kwargs) -> None:
        super().__init__('vessel_planner', **kwargs)
        self.planner = VesselFollowPlanner(declare_dataclass(self, '', VesselPlannerParams))
        self.frame_id = self.declare_parameter('frame_id', 'map').value
        use_buffer = self.declare_parameter('use_buffer_feedback', False).value
        pair = self.declare_parameter('pair_by_stamp', True).value
        self.pub = held_publisher(self, self.create_publisher(
            PoseStamped, 'vessel/setpoint', 10, event_callbacks=QUIET_PUBLISHER_EVENTS),
            declare_reader_counts(self))
        self.latest: dict[str, object] = {}
        self.pending: tuple[Odometry, Odometry | None, PoseStamped | None] | None = None
        if self.planner.wants_path:
            self.create_subscription(Path, 'mission/path', self.on_path, latched_qos())
        inputs = [(Odometry, 'vessel/odom')] + ([(PoseStamped, 'buffer/pose')] if use_buffer
                                                else [])
        if pair:
            self.sync = ExactTimeSync(1 + len(inputs), self.on_state)
            self.create_subscription(Odometry, 'vehicle/odom', partial(self.sync.add, 0), 10)
            for k, (kind, topic) in enumerate(inputs, start=1):
                self.create_subscription(kind, topic, partial(self.sync.add, k), 10)
        else:
            self.create_subscription(Odometry, 'vehicle/odom', self.on_latest, 10)
            for kind, topic in inputs:
                self.create_subscription(kind, topic,
                                         lambda m, t=topic: self.latest.__setitem__(t, m), 10)

    def on_path(self, path: Path) -> None:
        try:
            self.planner.set_path([(pose.pose.position.x, pose.pose.position.y)
                                   for pose in path.poses])
        except ParameterError as err:
            self.get_logger().error(f'mission/path ignored: {err}')
            return
        self.get_logger().info(
            f'placing the vessel for the next {self.planner.params.lookahead:.0f} m of '
            f'mission/path ({len(path.poses)} poses)')
        if self.pending is not None:
            pending, self.pending = self.pending, None
            self.on_state(*pending)

    def on_latest(self, odom: Odometry) -> None:
        self.on_state(odom, self.latest.get('vessel/odom'), self.latest.get('buffer/pose'))

    def on_state(self, odom: Odometry, vessel: Odometry | None = None,
                 buffer: PoseStamped | None = None) -> None:
        if self.planner.wants_path and not self.planner.has_path:
            self.pending = (odom, vessel, buffer)  # the latest state waits for the path
            return
        p = odom.pose.pose
        x, y = self.planner.update(
            stamp_ns(odom) * 1e-9,
            (p.position.x, p.position.y, yaw_from_quaternion(p.orientation)),
            None if buffer is None else (buffer.pose.position.x, buffer.pose.position.y),
            None if vessel is None else (vessel.pose.pose.position.x,
                                         vessel.pose.pose.position.y),
        )
        msg = PoseStamped()
        msg.header.stamp = odom.header.stamp
        msg.header.frame_id = self.frame_id
        msg.pose.position.x, msg.pose.position.y = x, y
        msg.pose.orientation.w = 1.0
        self.pub.publish(msg)


def main(args=None) -> int:
    return run_node(VesselPlannerNode, args)
