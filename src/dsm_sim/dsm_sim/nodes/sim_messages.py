"""Messages of the simulator built from a SystemSnapshot (frames per REP-103 / REP-105)."""

from __future__ import annotations

from typing import Any

import numpy as np

from dsm_runtime.field_values import float64_sequence, points
from dsm_runtime.geometry import floats, set_point, set_quaternion_from_rpy
from dsm_runtime.ros import msgs
from dsm_sim.system import RiserSnapshot, SystemSnapshot
from dsm_sim.vessel_motion import rotation_rpy

# looked up once: on rclpy every ``msgs`` lookup is an import_module call
Clock = msgs.rosgraph_msgs.Clock
Marker = msgs.visualization_msgs.Marker
MarkerArray = msgs.visualization_msgs.MarkerArray
Odometry = msgs.nav_msgs.Odometry
PointStamped = msgs.geometry_msgs.PointStamped
PoseStamped = msgs.geometry_msgs.PoseStamped
RiserState = msgs.dsm_interfaces.RiserState
SimEvent = msgs.dsm_interfaces.SimEvent
TFMessage = msgs.tf2_msgs.TFMessage
Time = msgs.builtin_interfaces.Time
TrackSlip = msgs.dsm_interfaces.TrackSlip
TransformStamped = msgs.geometry_msgs.TransformStamped
WrenchStamped = msgs.geometry_msgs.WrenchStamped

# (key, message type, topic) of what every simulator publishes about the riser and vessel
RISER_OUTPUTS = (
    ('riser', RiserState, 'riser/state'),
    ('wrench', WrenchStamped, 'riser/vehicle_wrench'),
    ('buffer', PoseStamped, 'buffer/pose'),
    ('vessel', Odometry, 'vessel/odom'),
    ('elevation', PointStamped, 'sea/elevation'),
    ('tf', TFMessage, '/tf'),
    ('markers', MarkerArray, 'riser/markers'),
    ('events', SimEvent, 'sim/events'),
)
VEHICLE_OUTPUTS = (
    ('clock', Clock, '/clock'),
    ('odom', Odometry, 'vehicle/odom'),
    ('slip', TrackSlip, 'vehicle/track_slip'),
)

MAP = 'map'
BASE_LINK = 'base_link'
BUFFER = 'buffer'
VESSEL = 'vessel'


def stamp_of(ns: int) -> Any:
    """builtin_interfaces/Time of integer nanoseconds."""
    t = Time()
    t.sec, t.nanosec = divmod(ns, 1_000_000_000)
    return t


def _header(msg: Any, stamp: Any, frame: str) -> Any:
    msg.header.stamp = stamp
    msg.header.frame_id = frame
    return msg


def _set_quaternion_xyzw(q: Any, xyzw: np.ndarray) -> None:
    q.x, q.y, q.z, q.w = floats(xyzw)


def clock(stamp: Any) -> Any:
    msg = Clock()
    msg.clock = stamp
    return msg


def vehicle_odometry(s: SystemSnapshot, stamp: Any) -> Any:
    """Pose in map, twist in base_link."""
    msg = _header(Odometry(), stamp, MAP)
    msg.child_frame_id = BASE_LINK
    set_point(msg.pose.pose.position, s.vehicle_position)
    set_quaternion_from_rpy(msg.pose.pose.orientation, *s.vehicle_rpy)
    set_point(msg.twist.twist.linear, s.vehicle_velocity_body)
    msg.twist.twist.angular.z = float(s.vehicle_yaw_rate)
    return msg


def track_slip(s: SystemSnapshot, stamp: Any) -> Any:
    msg = _header(TrackSlip(), stamp, BASE_LINK)
    left, right = s.tracks
    msg.left_slip, msg.right_slip = float(left.slip), float(right.slip)
    msg.left_track_speed, msg.right_track_speed = float(left.track_speed), float(right.track_speed)
    msg.left_ground_speed = float(left.ground_speed)
    msg.right_ground_speed = float(right.ground_speed)
    msg.left_sinkage, msg.right_sinkage = float(left.mean_sinkage), float(right.mean_sinkage)
    msg.left_traction, msg.right_traction = float(left.traction), float(right.traction)
    return msg


def riser_state(s: RiserSnapshot, stamp: Any) -> Any:
    r = s.riser
    msg = _header(RiserState(), stamp, MAP)
    msg.arc_length = float64_sequence(r.arc_length)
    msg.tension = float64_sequence(r.tension)  # effective tension
    stresses = r.stresses
    msg.bending_moment = float64_sequence(stresses.bending_moment)
    msg.von_mises = float64_sequence(stresses.von_mises)
    msg.von_mises_allowable = float(stresses.von_mises_allowable)
    msg.hose_bend_radius = float64_sequence(stresses.hose_bend_radius)
    msg.hose_minimum_bend_radius = float(stresses.hose_minimum_bend_radius)
    msg.top_tension = float(r.top_tension)
    set_point(msg.top_force, r.top_force)
    set_point(msg.vehicle_force, r.vehicle_force)
    set_point(msg.vehicle_force_body, s.vehicle_force_body)
    msg.rigid_angle, msg.top_angle = float(r.rigid_angle), float(r.top_angle)
    set_point(msg.buffer_position, r.buffer_position)
    msg.module_positions = points(r.module_positions)
    return msg


def vehicle_wrench(s: RiserSnapshot, stamp: Any) -> Any:
    """The riser's force on the vehicle in base_link (x longitudinal, y lateral, z up)."""
    msg = _header(WrenchStamped(), stamp, BASE_LINK)
    set_point(msg.wrench.force, s.vehicle_force_body)
    return msg


def buffer_pose(s: RiserSnapshot, stamp: Any) -> Any:
    msg = _header(PoseStamped(), stamp, MAP)
    set_point(msg.pose.position, s.riser.buffer_position)
    _set_quaternion_xyzw(msg.pose.orientation, s.riser.buffer_orientation)
    return msg


def vessel_odometry(s: RiserSnapshot, stamp: Any) -> Any:
    """The vessel frame (origin at the hang-off, the DP point; full roll, pitch, yaw) in map;
    its twist in the vessel frame."""
    msg = _header(Odometry(), stamp, MAP)
    msg.child_frame_id = VESSEL
    set_point(msg.pose.pose.position, s.vessel_position)
    rpy = floats(s.vessel_rpy)
    set_quaternion_from_rpy(msg.pose.pose.orientation, *rpy)
    set_point(msg.twist.twist.linear, rotation_rpy(*rpy).T @ s.vessel_velocity)
    set_point(msg.twist.twist.angular, s.vessel_angular_velocity)
    return msg


def sea_elevation(s: RiserSnapshot, stamp: Any) -> Any:
    """The sea surface's elevation z (m) at the vessel's reference point (x, y), in map."""
    msg = _header(PointStamped(), stamp, MAP)
    point = msg.point
    point.x, point.y, _ = floats(s.vessel_reference)
    point.z = float(s.sea_elevation)
    return msg


def _transform(stamp: Any, child: str, position: np.ndarray, orientation: Any) -> Any:
    tf = _header(TransformStamped(), stamp, MAP)
    tf.child_frame_id = child
    set_point(tf.transform.translation, position)
    tf.transform.rotation = orientation
    return tf


def transforms_riser(s: RiserSnapshot, buffer: Any, vessel: Any) -> Any:
    """/tf: map -> buffer, map -> vessel."""
    msg = TFMessage()
    msg.transforms = [
        _transform(buffer.header.stamp, BUFFER, s.riser.buffer_position,
                   buffer.pose.orientation),
        _transform(vessel.header.stamp, VESSEL, s.vessel_position, vessel.pose.pose.orientation),
    ]
    return msg


def transforms(s: SystemSnapshot, odom: Any, buffer: Any, vessel: Any) -> Any:
    """/tf: map -> base_link, map -> buffer, map -> vessel."""
    msg = transforms_riser(s, buffer, vessel)
    msg.transforms.insert(0, _transform(odom.header.stamp, BASE_LINK, s.vehicle_position,
                                        odom.pose.pose.orientation))
    return msg


def _marker(stamp: Any, ns: str, marker_id: int, kind: int, rgba: tuple[float, ...]) -> Any:
    m = _header(Marker(), stamp, MAP)
    m.ns, m.id, m.type, m.action = ns, marker_id, kind, Marker.ADD
    m.color.r, m.color.g, m.color.b, m.color.a = rgba
    m.pose.orientation.w = 1.0
    return m


def riser_markers(s: RiserSnapshot, stamp: Any, buffer: Any,
                  buffer_size: tuple[float, float, float]) -> Any:
    """MarkerArray: riser line, buffer box, buoyancy modules and vessel."""
    out = MarkerArray()
    line = _marker(stamp, 'riser', 0, Marker.LINE_STRIP, (0.9, 0.6, 0.1, 1.0))
    line.scale.x = 1.0
    line.points = points(s.riser.joint_positions)
    box = _marker(stamp, 'buffer', 0, Marker.CUBE, (0.2, 0.4, 0.9, 1.0))
    box.pose = buffer.pose
    box.scale.x, box.scale.y, box.scale.z = buffer_size
    out.markers = [line, box]
    for k, position in enumerate(s.riser.module_positions):
        module = _marker(stamp, 'buoyancy_modules', k, Marker.SPHERE, (1.0, 0.9, 0.1, 1.0))
        set_point(module.pose.position, position)
        module.scale.x = module.scale.y = module.scale.z = 3.0
        out.markers.append(module)
    vessel = _marker(stamp, 'vessel', 0, Marker.CUBE, (0.6, 0.6, 0.6, 1.0))
    set_point(vessel.pose.position, s.vessel_reference)
    set_quaternion_from_rpy(vessel.pose.orientation, *floats(s.vessel_rpy))
    vessel.scale.x, vessel.scale.y, vessel.scale.z = 90.0, 18.0, 10.0
    out.markers.append(vessel)
    return out


def markers(s: SystemSnapshot, stamp: Any, odom: Any, buffer: Any,
            buffer_size: tuple[float, float, float],
            vehicle_size: tuple[float, float, float]) -> Any:
    """MarkerArray: the riser's markers and the vehicle."""
    out = riser_markers(s, stamp, buffer, buffer_size)
    vehicle = _marker(stamp, 'vehicle', 0, Marker.CUBE, (0.8, 0.1, 0.1, 1.0))
    vehicle.pose = odom.pose.pose
    vehicle.scale.x, vehicle.scale.y, vehicle.scale.z = vehicle_size
    out.markers.append(vehicle)
    return out


def sim_event(stamp: Any, level: int, source: str, code: str, text: str) -> Any:
    msg = _header(SimEvent(), stamp, '')
    msg.level, msg.source, msg.code, msg.text = level, source, code, text
    return msg
