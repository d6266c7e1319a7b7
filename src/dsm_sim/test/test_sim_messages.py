"""The simulator's messages carry the snapshot's values, field by field."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest

from dsm_runtime.geometry import rotation_matrix
from dsm_sim.nodes import sim_messages as build
from dsm_sim.vessel_motion import rotation_rpy

RNG = np.random.default_rng(7)
JOINTS = 9


def _xyz(v) -> list[float]:
    return [v.x, v.y, v.z]


def _track(offset: float) -> SimpleNamespace:
    return SimpleNamespace(slip=offset + 0.1, track_speed=offset + 0.2, ground_speed=offset + 0.3,
                           mean_sinkage=offset + 0.4, traction=offset + 0.5)


def _snapshot() -> SimpleNamespace:
    """A SystemSnapshot's fields the builders read, each a distinct value."""
    stresses = SimpleNamespace(bending_moment=RNG.normal(size=JOINTS),
                               von_mises=RNG.normal(size=4), von_mises_allowable=5.5e8,
                               hose_bend_radius=RNG.normal(size=5),
                               hose_minimum_bend_radius=2.5)
    quaternion = RNG.normal(size=4)
    riser = SimpleNamespace(
        arc_length=np.linspace(0.0, 1000.0, JOINTS), tension=RNG.normal(size=JOINTS),
        stresses=stresses, top_tension=1.5e6, top_force=RNG.normal(size=3),
        vehicle_force=RNG.normal(size=3), rigid_angle=0.25, top_angle=0.125,
        buffer_position=RNG.normal(size=3), buffer_orientation=quaternion / np.linalg.norm(
            quaternion), module_positions=RNG.normal(size=(2, 3)),
        joint_positions=RNG.normal(size=(JOINTS, 3)))
    return SimpleNamespace(
        riser=riser, vehicle_force_body=RNG.normal(size=3), vessel_position=RNG.normal(size=3),
        vessel_velocity=RNG.normal(size=3), vessel_rpy=np.array([0.02, -0.03, 2.5]),
        vessel_angular_velocity=RNG.normal(size=3), vessel_reference=RNG.normal(size=3),
        sea_elevation=0.75, vehicle_position=RNG.normal(size=3), vehicle_rpy=(0.01, 0.04, -1.2),
        vehicle_velocity_body=np.array([0.5, -0.05, 0.0]), vehicle_yaw_rate=0.015,
        tracks=(_track(1.0), _track(2.0)))


@pytest.fixture(scope='module')
def snap() -> SimpleNamespace:
    return _snapshot()


STAMP_NS = 12_345_600_000


def test_stamp_and_clock() -> None:
    stamp = build.stamp_of(STAMP_NS)
    assert (stamp.sec, stamp.nanosec) == (12, 345_600_000)
    assert build.clock(stamp).clock == stamp


def test_riser_state_carries_the_profiles_and_the_loads(snap) -> None:
    msg = build.riser_state(snap, build.stamp_of(STAMP_NS))
    r, stresses = snap.riser, snap.riser.stresses
    assert msg.header.frame_id == 'map' and msg.header.stamp.sec == 12
    for field, expected in (('arc_length', r.arc_length), ('tension', r.tension),
                            ('bending_moment', stresses.bending_moment),
                            ('von_mises', stresses.von_mises),
                            ('hose_bend_radius', stresses.hose_bend_radius)):
        assert list(getattr(msg, field)) == expected.tolist(), field
    assert (msg.von_mises_allowable, msg.hose_minimum_bend_radius, msg.top_tension,
            msg.rigid_angle, msg.top_angle) == (5.5e8, 2.5, 1.5e6, 0.25, 0.125)
    assert _xyz(msg.top_force) == r.top_force.tolist()
    assert _xyz(msg.vehicle_force) == r.vehicle_force.tolist()
    assert _xyz(msg.vehicle_force_body) == snap.vehicle_force_body.tolist()
    assert _xyz(msg.buffer_position) == r.buffer_position.tolist()
    assert [_xyz(p) for p in msg.module_positions] == r.module_positions.tolist()
    assert all(type(v) is float for p in msg.module_positions for v in _xyz(p))


def test_odometry_of_the_vehicle_and_the_vessel(snap) -> None:
    stamp = build.stamp_of(STAMP_NS)
    odom = build.vehicle_odometry(snap, stamp)
    assert (odom.header.frame_id, odom.child_frame_id) == ('map', 'base_link')
    assert _xyz(odom.pose.pose.position) == snap.vehicle_position.tolist()
    assert rotation_matrix(odom.pose.pose.orientation) == pytest.approx(
        rotation_rpy(*snap.vehicle_rpy), abs=1e-12)
    assert _xyz(odom.twist.twist.linear) == snap.vehicle_velocity_body.tolist()
    assert _xyz(odom.twist.twist.angular) == [0.0, 0.0, 0.015]
    vessel = build.vessel_odometry(snap, stamp)
    assert (vessel.header.frame_id, vessel.child_frame_id) == ('map', 'vessel')
    assert _xyz(vessel.pose.pose.position) == snap.vessel_position.tolist()
    rotation = rotation_rpy(*snap.vessel_rpy)
    assert rotation_matrix(vessel.pose.pose.orientation) == pytest.approx(rotation, abs=1e-12)
    assert _xyz(vessel.twist.twist.linear) == pytest.approx(
        rotation.T @ snap.vessel_velocity, abs=1e-12)
    assert _xyz(vessel.twist.twist.angular) == snap.vessel_angular_velocity.tolist()


def test_elevation_buffer_wrench_and_slip(snap) -> None:
    stamp = build.stamp_of(STAMP_NS)
    elevation = build.sea_elevation(snap, stamp)
    assert _xyz(elevation.point) == [*snap.vessel_reference[:2].tolist(), 0.75]
    buffer = build.buffer_pose(snap, stamp)
    q = buffer.pose.orientation
    assert [q.x, q.y, q.z, q.w] == snap.riser.buffer_orientation.tolist()
    assert _xyz(buffer.pose.position) == snap.riser.buffer_position.tolist()
    wrench = build.vehicle_wrench(snap, stamp)
    assert wrench.header.frame_id == 'base_link'
    assert _xyz(wrench.wrench.force) == snap.vehicle_force_body.tolist()
    slip = build.track_slip(snap, stamp)
    assert [slip.left_slip, slip.left_track_speed, slip.left_ground_speed, slip.left_sinkage,
            slip.left_traction] == pytest.approx([1.1, 1.2, 1.3, 1.4, 1.5])
    assert [slip.right_slip, slip.right_track_speed, slip.right_ground_speed,
            slip.right_sinkage, slip.right_traction] == pytest.approx([2.1, 2.2, 2.3, 2.4, 2.5])


def test_transforms_of_the_three_frames(snap) -> None:
    stamp = build.stamp_of(STAMP_NS)
    odom, buffer = build.vehicle_odometry(snap, stamp), build.buffer_pose(snap, stamp)
    vessel = build.vessel_odometry(snap, stamp)
    tf = build.transforms(snap, odom, buffer, vessel).transforms
    assert [t.child_frame_id for t in tf] == ['base_link', 'buffer', 'vessel']
    assert all(t.header.frame_id == 'map' for t in tf)
    positions = (snap.vehicle_position, snap.riser.buffer_position, snap.vessel_position)
    orientations = (odom.pose.pose.orientation, buffer.pose.orientation,
                    vessel.pose.pose.orientation)
    for t, position, orientation in zip(tf, positions, orientations, strict=True):
        assert _xyz(t.transform.translation) == position.tolist()
        assert t.transform.rotation == orientation


def test_markers_draw_the_riser_modules_buffer_vessel_and_vehicle(snap) -> None:
    stamp = build.stamp_of(STAMP_NS)
    odom, buffer = build.vehicle_odometry(snap, stamp), build.buffer_pose(snap, stamp)
    markers = build.markers(snap, stamp, odom, buffer, (2.0, 3.0, 4.0), (5.0, 6.0, 7.0)).markers
    assert [(m.ns, m.id) for m in markers] == [
        ('riser', 0), ('buffer', 0), ('buoyancy_modules', 0), ('buoyancy_modules', 1),
        ('vessel', 0), ('vehicle', 0)]
    line, box, *modules, vessel, vehicle = markers
    assert line.type == build.Marker.LINE_STRIP and line.scale.x == 1.0
    assert [_xyz(p) for p in line.points] == snap.riser.joint_positions.tolist()
    assert box.pose == buffer.pose and _xyz(box.scale) == [2.0, 3.0, 4.0]
    assert [_xyz(m.pose.position) for m in modules] == snap.riser.module_positions.tolist()
    assert _xyz(vessel.pose.position) == snap.vessel_reference.tolist()
    assert rotation_matrix(vessel.pose.orientation) == pytest.approx(
        rotation_rpy(*snap.vessel_rpy), abs=1e-12)
    assert vehicle.pose == odom.pose.pose and _xyz(vehicle.scale) == [5.0, 6.0, 7.0]
    assert all(m.header.stamp == stamp and m.action == build.Marker.ADD for m in markers)
    assert [(m.color.r, m.color.a) for m in (line, vehicle)] == [(0.9, 1.0), (0.8, 1.0)]
    assert all(_xyz(m.scale) == [3.0, 3.0, 3.0] for m in modules)
