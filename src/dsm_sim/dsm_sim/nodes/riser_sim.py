"""riser_sim: the simulated riser, buffer and vessel towed by a real (external) vehicle.

The node is named ``sim`` (it is the simulator of a hardware-in-the-loop run) and so reads
the simulator's sections of the parameter files: ``riser.*``, ``vessel.*``, ``coupling.*``
(``riser_dt``, ``vessel_offset``) and ``vehicle.tow_point``.

Hardware in the loop: the vehicle driver publishes ``vehicle/odom`` (docs/vehicle_interface.md);
this node moves the riser's tow point with that pose, steps the riser and vessel on the wall
clock every ``control_period`` and publishes what the real vehicle would feel,
``riser/vehicle_wrench`` (base_link), with ``riser/state``, ``buffer/pose``, ``vessel/odom``,
``sea/elevation``, ``/tf`` (map -> buffer, map -> vessel), ``riser/markers`` and
``sim/events``; it follows
``vessel/setpoint``. The static riser is solved for the first reported pose. Without
odometry for ``odom_timeout`` s the tow point is held where it was last reported.

The riser keeps to the wall clock: each tick advances it by the whole riser steps of wall
time since the state it is at, the tow point moving evenly to the reported pose, so a late
tick (or the static solution, while the vehicle drove on) is caught up without a jump of the
riser end. A lag beyond ``max_lag`` s is dropped with a warning event.
"""

from __future__ import annotations

import math
import time

import numpy as np

from dsm_runtime.geometry import rotation_matrix, yaw_from_quaternion
from dsm_runtime.node_support import NodeConfigError, declare_dataclass, run_node, stamp_ns
from dsm_runtime.ros import QUIET_PUBLISHER_EVENTS, msgs, rclpy
from dsm_sim.errors import PhysicsDivergenceError
from dsm_sim.nodes import sim_messages as build
from dsm_sim.riser import RiserParams
from dsm_sim.riser.stress import CompressionWatch
from dsm_sim.system import CouplingParams, TowedRiser, wave_motion
from dsm_sim.vessel import VesselParams
from dsm_sim.waves import WaveField

SimEvent = msgs.dsm_interfaces.SimEvent
EXIT_DIVERGED = 4


class RiserSimNode(rclpy.node.Node):
    """Riser and vessel on the wall clock, towed by the reported vehicle pose."""

    def __init__(self, **kwargs) -> None:
        super().__init__('sim', **kwargs)
        self.exit_status = 0
        self.period = self.declare_parameter('control_period', 0.1).value
        self.duration = self.declare_parameter('duration', 1100.0).value
        self.odom_timeout = self.declare_parameter('odom_timeout', 1.0).value
        self.max_lag = self.declare_parameter('max_lag', 5.0).value
        self.markers_period = self.declare_parameter('markers_period', 1.0).value
        self.tow_point = np.array(self.declare_parameter(
            'vehicle.tow_point', [-4.65, 0.0, 1.5]).value, dtype=float)
        if self.tow_point.shape != (3,):
            raise NodeConfigError("parameter 'vehicle.tow_point' must be [x, y, z]")
        try:
            self.riser_params = declare_dataclass(self, 'riser', RiserParams)
            self.vessel_params = declare_dataclass(self, 'vessel', VesselParams)
            self.coupling = declare_dataclass(self, 'coupling', CouplingParams)
            ocean = self.riser_params.ocean  # the RAO is refused now, not at the first odometry
            wave_motion(self.vessel_params,
                        WaveField.from_params(ocean.waves, ocean.water_depth, ocean.gravity))
        except ValueError as exc:
            raise NodeConfigError(str(exc)) from None
        self.towed: TowedRiser | None = None
        self.compression = CompressionWatch()  # effective tension below zero: events
        self.odom = None
        self.odom_wall = -math.inf
        self.held_tow: np.ndarray | None = None
        self.setpoint = None
        self.next_markers = 0.0
        self.riser_wall = 0.0  # the wall time the riser state stands for
        self.pub = {name: self.create_publisher(kind, topic, 10,
                                                event_callbacks=QUIET_PUBLISHER_EVENTS)
                    for name, kind, topic in build.RISER_OUTPUTS}
        self.create_subscription(msgs.nav_msgs.Odometry, 'vehicle/odom', self.on_odom, 10)
        self.create_subscription(msgs.geometry_msgs.PoseStamped, 'vessel/setpoint',
                                 self.on_setpoint, 10)
        self.create_timer(self.period, self.tick)
        self.get_logger().info('waiting for vehicle/odom from the vehicle driver')

    def on_odom(self, odom) -> None:
        self.odom, self.odom_wall = odom, time.monotonic()

    def on_setpoint(self, setpoint) -> None:
        self.setpoint = setpoint

    def tow_position(self) -> np.ndarray:
        """Tow point in the map frame from the last odometry."""
        pose = self.odom.pose.pose
        origin = np.array([pose.position.x, pose.position.y, pose.position.z])
        return origin + rotation_matrix(pose.orientation) @ self.tow_point

    def tick(self) -> None:
        if self.odom is None:
            return
        now = time.monotonic()
        position = self.tow_position()
        if now - self.odom_wall > self.odom_timeout and self.held_tow is not None:
            position = self.held_tow
        self.held_tow = position
        if self.towed is None:
            self.start(position, now)
            return
        dt = self.coupling.riser_dt
        steps = int((now - self.riser_wall) / dt + 1e-9)
        if steps < 1:
            return
        if steps * dt > self.max_lag:
            dropped = steps * dt - self.max_lag
            steps = max(1, int(self.max_lag / dt))
            self.event(SimEvent.WARN, 'riser', 'behind_wall_clock',
                       f'the riser fell {dropped:.1f} s more than max_lag behind the wall '
                       'clock; that time is dropped')
            self.get_logger().warning('the riser fell behind the wall clock: '
                                      f'{dropped:.1f} s dropped')
            self.riser_wall = now
        else:
            self.riser_wall += steps * dt
        if self.setpoint is not None:
            self.towed.set_vessel_setpoint(self.setpoint.pose.position.x,
                                           self.setpoint.pose.position.y)
        try:
            self.towed.advance(steps, position)
        except PhysicsDivergenceError as exc:
            self.exit_status = EXIT_DIVERGED
            self.event(SimEvent.ERROR, exc.subsystem, 'physics_divergence', str(exc))
            self.get_logger().error(f'physics_divergence: {exc}')
            rclpy.try_shutdown(context=self.context)
            return
        self.publish()
        if self.towed.time >= self.duration:
            self.event(SimEvent.INFO, 'riser_sim', 'mission_complete',
                       f'{self.towed.time:.1f} s towed by the external vehicle')
            rclpy.try_shutdown(context=self.context)

    def start(self, tow: np.ndarray, now: float) -> None:
        yaw = yaw_from_quaternion(self.odom.pose.pose.orientation)
        ox, oy = self.coupling.vessel_offset
        x, y = tow[0] + math.cos(yaw) * ox - math.sin(yaw) * oy, tow[1] + (
            math.sin(yaw) * ox + math.cos(yaw) * oy)
        self.get_logger().info(f'vehicle at ({tow[0]:.1f}, {tow[1]:.1f}) m: solving the riser')
        self.towed = TowedRiser(self.riser_params, self.vessel_params, (x, y, yaw), tow,
                                self.coupling.riser_dt)
        self.riser_wall = now  # the vehicle drives on during the solution: caught up next
        self.publish()

    def event(self, level: int, source: str, code: str, text: str) -> None:
        self.pub['events'].publish(build.sim_event(self.get_clock().now().to_msg(), level,
                                                   source, code, text))

    def publish(self) -> None:
        stamp = self.get_clock().now().to_msg()
        s = self.towed.snapshot(yaw_from_quaternion(self.odom.pose.pose.orientation))
        buffer = build.buffer_pose(s, stamp)
        vessel = build.vessel_odometry(s, stamp)
        self.pub['riser'].publish(build.riser_state(s, stamp))
        change = self.compression.update(s.riser.arc_length, s.riser.tension)
        if change is not None:
            self.event(SimEvent.WARN if change.entered else SimEvent.INFO, 'riser', change.code,
                       change.text)
        self.pub['wrench'].publish(build.vehicle_wrench(s, stamp))
        self.pub['vessel'].publish(vessel)
        self.pub['elevation'].publish(build.sea_elevation(s, stamp))
        self.pub['buffer'].publish(buffer)
        tf = build.transforms_riser(s, buffer, vessel)
        self.pub['tf'].publish(tf)
        if stamp_ns(buffer) * 1e-9 >= self.next_markers:
            self.pub['markers'].publish(build.riser_markers(s, stamp, buffer, self.buffer_size))
            self.next_markers = stamp_ns(buffer) * 1e-9 + self.markers_period

    @property
    def buffer_size(self) -> tuple[float, float, float]:
        b = self.riser_params.buffer
        return (b.width, b.breadth, b.height)


def main(args=None) -> int:
    return run_node(RiserSimNode, args)
