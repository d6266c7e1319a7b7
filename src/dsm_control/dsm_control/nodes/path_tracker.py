"""path_tracker: the key-hole path and the vehicle's deviation from it (eqs. 13-15).

Subscribes ``vehicle/odom``; publishes ``mission/path`` (transient local) once, stamped t = 0
of simulation time (the plan holds from the start of the mission), and, for every odometry
message, ``vehicle/tracking_error`` stamped with the odometry's stamp, with the radius of
the segment ``preview_distance`` ahead (``radius_ahead``, the enhanced controller's preview).
"""

from __future__ import annotations

from dsm_control.path import KeyholePath, PathParams
from dsm_control.tracking import PathTracker
from dsm_control.validation import ParameterError
from dsm_runtime.geometry import set_quaternion_from_rpy, yaw_from_quaternion
from dsm_runtime.node_support import (
    NodeConfigError,
    declare_dataclass,
    latched_qos,
    run_node,
)
from dsm_runtime.reader_wait import declare_reader_counts, held_publisher
from dsm_runtime.ros import QUIET_PUBLISHER_EVENTS, msgs, rclpy

Odometry = msgs.nav_msgs.Odometry
Path = msgs.nav_msgs.Path
PoseStamped = msgs.geometry_msgs.PoseStamped
TrackingError = msgs.dsm_interfaces.TrackingError

SEGMENT_TYPES = {'line': TrackingError.SEGMENT_LINE, 'arc': TrackingError.SEGMENT_ARC}


class PathTrackerNode(rclpy.node.Node):
    """Computes e, alpha, delta-theta and the segment for each vehicle pose."""

    def __init__(self, **kwargs) -> None:
        super().__init__('path_tracker', **kwargs)
        params = declare_dataclass(self, '', PathParams)
        track_gauge = self.declare_parameter('track_gauge', 4.0).value
        self.frame_id = self.declare_parameter('frame_id', 'map').value
        spacing = self.declare_parameter('path_sample_spacing', 0.5).value
        preview = self.declare_parameter('preview_distance', 1.0).value
        try:
            self.tracker = PathTracker(KeyholePath.from_params(params), track_gauge, preview)
        except ParameterError as exc:
            raise NodeConfigError(str(exc)) from None
        self.path_pub = self.create_publisher(Path, 'mission/path', latched_qos())
        self.error_pub = held_publisher(self, self.create_publisher(
            TrackingError, 'vehicle/tracking_error', 10, event_callbacks=QUIET_PUBLISHER_EVENTS),
            declare_reader_counts(self))
        self.create_subscription(Odometry, 'vehicle/odom', self.on_odom, 10)
        self.path_pub.publish(self.path_message(spacing))
        self.get_logger().info(
            f'key-hole path of {len(self.tracker.path.segments)} segments, '
            f'{self.tracker.path.length:.1f} m')

    def path_message(self, spacing: float) -> Path:
        path = Path()
        path.header.frame_id = self.frame_id
        path.header.stamp = msgs.builtin_interfaces.Time()  # t = 0: the mission's start
        points = self.tracker.path.sample(spacing)
        for k, (x, y) in enumerate(points):
            pose = PoseStamped()
            pose.header.frame_id = self.frame_id
            pose.pose.position.x, pose.pose.position.y = float(x), float(y)
            s = min(k * spacing, self.tracker.path.length)
            set_quaternion_from_rpy(pose.pose.orientation, 0.0, 0.0,
                                    self.tracker.path.heading_at(s))
            path.poses.append(pose)
        return path

    def on_odom(self, odom: Odometry) -> None:
        p = odom.pose.pose
        err = self.tracker.update(p.position.x, p.position.y, yaw_from_quaternion(p.orientation))
        msg = TrackingError()
        msg.header.stamp = odom.header.stamp
        msg.header.frame_id = self.frame_id
        msg.e, msg.alpha, msg.delta_theta = err.e, err.alpha, err.delta_theta
        msg.segment_index = err.segment_index
        msg.segment_type = SEGMENT_TYPES[err.segment_type]
        msg.radius, msg.nominal_ratio = err.radius, err.nominal_ratio
        msg.progress, msg.path_length, msg.finished = err.progress, err.path_length, err.finished
        msg.radius_ahead = err.radius_ahead
        self.error_pub.publish(msg)


def main(args=None) -> int:
    return run_node(PathTrackerNode, args)
