"""The control nodes as a graph on the built-in in-process runtime."""

from __future__ import annotations

import math
from pathlib import Path

import pytest

from dsm_control.nodes.path_tracker import PathTrackerNode
from dsm_control.nodes.ratio_controller import RatioControllerNode
from dsm_control.nodes.speed_controller import SpeedControllerNode
from dsm_control.nodes.vessel_planner import VesselPlannerNode
from dsm_control.path import KeyholePath, PathParams
from dsm_control.ratio import FuzzyAdaptivePidRatioController, RatioControllerParams
from dsm_control.speed import FuzzySpeedController, SpeedControllerParams
from dsm_control.tracking import PathTracker
from dsm_control.vessel_planner import VesselFollowPlanner, VesselPlannerParams
from dsm_runtime.node_support import NodeConfigError
from dsm_runtime.rclpy_compat import Context, SingleThreadedExecutor
from dsm_runtime.rclpy_compat.node import Node
from dsm_runtime.rclpy_compat.qos import DurabilityPolicy, QoSProfile
from dsm_runtime.ros import msgs

CONFIG = Path(__file__).resolve().parents[3] / 'config' / 'control.yaml'


@pytest.fixture
def context(monkeypatch):
    monkeypatch.setenv('DSM_TRANSPORT', 'inprocess')
    ctx = Context()
    ctx.init(args=['--ros-args', '--params-file', str(CONFIG)])
    yield ctx
    ctx.try_shutdown()


def odometry(sec: int, x: float, y: float, yaw: float):
    odom = msgs.nav_msgs.Odometry()
    odom.header.stamp.sec = sec
    odom.pose.pose.position.x, odom.pose.pose.position.y = x, y
    odom.pose.pose.orientation.z = math.sin(0.5 * yaw)
    odom.pose.pose.orientation.w = math.cos(0.5 * yaw)
    return odom


def test_graph_answers_each_state_with_commands_of_its_stamp(context) -> None:
    nodes = [cls(context=context) for cls in (PathTrackerNode, SpeedControllerNode,
                                              RatioControllerNode, VesselPlannerNode)]
    probe = Node('probe', context=context)
    commands, setpoints, paths = [], [], []
    probe.create_subscription(msgs.dsm_interfaces.TrackCommand, 'vehicle/track_cmd',
                              commands.append, 10)
    probe.create_subscription(msgs.geometry_msgs.PoseStamped, 'vessel/setpoint',
                              setpoints.append, 10)
    probe.create_subscription(msgs.nav_msgs.Path, 'mission/path', paths.append,
                              QoSProfile(depth=1, durability=DurabilityPolicy.TRANSIENT_LOCAL))
    odom_pub = probe.create_publisher(msgs.nav_msgs.Odometry, 'vehicle/odom', 10)
    vessel_pub = probe.create_publisher(msgs.nav_msgs.Odometry, 'vessel/odom', 10)
    executor = SingleThreadedExecutor(context=context)
    for node in [*nodes, probe]:
        executor.add_node(node)

    poses = [(k, 0.5 * k, 0.3, 0.05) for k in range(1, 6)]
    for sec, x, y, yaw in poses:
        odom_pub.publish(odometry(sec, x, y, yaw))
        vessel_pub.publish(odometry(sec, -120.0, 0.0, 0.0))
        for _ in range(20):
            executor.spin_once(timeout_sec=0.0)

    assert [c.header.stamp.sec for c in commands] == [p[0] for p in poses]
    assert [s.header.stamp.sec for s in setpoints] == [p[0] for p in poses]
    assert len(paths) == 1 and len(paths[0].poses) > 1000
    # stamped in simulation time like every other message: the mission's start
    assert (paths[0].header.stamp.sec, paths[0].header.stamp.nanosec) == (0, 0)
    # the vessel starts where it is and sets off for the path ahead (the first lane leads
    # more than 130 m away from it), as the planner library does with the same inputs
    assert (setpoints[0].pose.position.x, setpoints[0].pose.position.y) == (-120.0, 0.0)
    planner = VesselFollowPlanner(VesselPlannerParams())
    planner.set_path([(p.pose.position.x, p.pose.position.y) for p in paths[0].poses])
    for (sec, x, y, yaw), sp in zip(poses, setpoints, strict=True):
        expected = planner.update(sec, (x, y, yaw), None, (-120.0, 0.0))
        assert (sp.pose.position.x, sp.pose.position.y) == pytest.approx(expected, abs=1e-12)
    assert setpoints[-1].pose.position.x > -120.0

    # the same numbers as the libraries driven directly with the same inputs
    tracker = PathTracker(KeyholePath.from_params(PathParams()), 4.0)
    speed = FuzzySpeedController(SpeedControllerParams())
    ratio = FuzzyAdaptivePidRatioController(RatioControllerParams())
    for (sec, x, y, yaw), cmd in zip(poses, commands, strict=True):
        err = tracker.update(x, y, yaw)
        v = speed.compute(err.e, err.alpha)
        i = ratio.update(err.e, err.alpha, 1.0 if sec > 1 else 0.1, err.nominal_ratio)
        left, right = ratio.track_speeds(v, i)
        assert cmd.speed == pytest.approx(v, abs=1e-12)
        assert cmd.speed_ratio == pytest.approx(i, abs=1e-12)
        assert (cmd.left_speed, cmd.right_speed) == pytest.approx((left, right), abs=1e-12)
    # left of the path: the vehicle is steered right (V_r < V_l)
    assert commands[-1].right_speed < commands[-1].left_speed


@pytest.mark.parametrize('assignment', ['lane_length:=-5.0', 'preview_distance:=-1.0'])
def test_bad_parameter_is_a_config_error_naming_it(monkeypatch, assignment) -> None:
    monkeypatch.setenv('DSM_TRANSPORT', 'inprocess')
    ctx = Context()
    ctx.init(args=['--ros-args', '-p', f'path_tracker:{assignment}'])
    try:
        with pytest.raises(NodeConfigError, match=assignment.split(':')[0]):
            PathTrackerNode(context=ctx)
    finally:
        ctx.try_shutdown()


def test_look_ahead_planner_waits_for_the_mission_path(monkeypatch) -> None:
    monkeypatch.setenv('DSM_TRANSPORT', 'inprocess')
    ctx = Context()
    ctx.init(args=['--ros-args', '--params-file', str(CONFIG),
                   '-p', 'vessel_planner:lookahead:=150.0'])
    try:
        planner = VesselPlannerNode(context=ctx)
        probe = Node('probe', context=ctx)
        setpoints = []
        probe.create_subscription(msgs.geometry_msgs.PoseStamped, 'vessel/setpoint',
                                  setpoints.append, 10)
        latched = QoSProfile(depth=1, durability=DurabilityPolicy.TRANSIENT_LOCAL)
        path_pub = probe.create_publisher(msgs.nav_msgs.Path, 'mission/path', latched)
        odom_pub = probe.create_publisher(msgs.nav_msgs.Odometry, 'vehicle/odom', 10)
        vessel_pub = probe.create_publisher(msgs.nav_msgs.Odometry, 'vessel/odom', 10)
        executor = SingleThreadedExecutor(context=ctx)
        for node in (planner, probe):
            executor.add_node(node)

        def state(sec: int) -> None:
            odom_pub.publish(odometry(sec, 0.5 * sec, 0.0, 0.0))
            vessel_pub.publish(odometry(sec, 130.0, 0.0, 0.0))
            for _ in range(20):
                executor.spin_once(timeout_sec=0.0)

        state(1)
        bad = msgs.nav_msgs.Path()
        bad.poses.append(msgs.geometry_msgs.PoseStamped())
        path_pub.publish(bad)  # one pose: logged and ignored
        state(2)
        assert setpoints == []  # no set point without a path: the lockstep waits

        tracker = PathTrackerNode(context=ctx)  # publishes the key-hole path, latched
        executor.add_node(tracker)
        for _ in range(20):
            executor.spin_once(timeout_sec=0.0)
        assert [s.header.stamp.sec for s in setpoints] == [2]  # the waiting state answered
        for sec in (3, 4):
            state(sec)
        assert [s.header.stamp.sec for s in setpoints] == [2, 3, 4]

        # the library with the same path and inputs gives the same set points
        reference = VesselFollowPlanner(VesselPlannerParams(lookahead=150.0))
        reference.set_path(KeyholePath.from_params(PathParams()).sample(0.5))
        for s in setpoints:
            sec = s.header.stamp.sec
            x, y = reference.update(sec, (0.5 * sec, 0.0, 0.0), None, (130.0, 0.0))
            assert (s.pose.position.x, s.pose.position.y) == pytest.approx((x, y), abs=1e-9)
    finally:
        ctx.try_shutdown()
