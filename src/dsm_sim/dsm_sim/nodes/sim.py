"""sim: the coupled vehicle-riser-vessel simulator node.

Lockstep (default): once the nodes of ``lockstep.wait_for_nodes`` are up and each writer has
the readers ``lockstep.wait_subscribers`` gives it (dsm_runtime.reader_wait; meanwhile, with
``lockstep.start_clock``, ``/clock`` at 1 ns), and ``lockstep.settle_time`` later, the state
stamped t_k is published, then the node waits for
``vehicle/track_cmd`` and ``vessel/setpoint`` stamped t_k, integrates to t_{k+1} and publishes
``/clock`` and the next state. A command missing for ``lockstep.timeout`` s of wall time (for
the first state ``lockstep.start_timeout``) is an error event: tracks stopped, the event
recorded, the run ended with status 3 naming the silent node. Realtime: the physics steps
on the wall clock with the latest commands (zero-order hold); without a command for
``realtime.command_timeout`` s the tracks stop. Physics divergence ends the run with status 4
and an event naming the subsystem.
"""

from __future__ import annotations

import math
import time

from dsm_runtime.node_support import NodeConfigError, declare_dataclass, run_node, stamp_ns
from dsm_runtime.reader_wait import declare_reader_counts
from dsm_runtime.ros import QUIET_PUBLISHER_EVENTS, msgs, rclpy
from dsm_runtime.startup_cache import memo
from dsm_sim.driver_contract import DriverContract
from dsm_sim.errors import PhysicsDivergenceError
from dsm_sim.nodes import sim_messages as build
from dsm_sim.nodes.lockstep import LockstepGate
from dsm_sim.riser import RiserParams
from dsm_sim.riser.stress import CompressionWatch
from dsm_sim.sediment import SedimentParams
from dsm_sim.system import CouplingParams, MiningSystem
from dsm_sim.vehicle_params import VehicleParams
from dsm_sim.vessel import VesselParams

SimEvent = msgs.dsm_interfaces.SimEvent
TRACK_CMD = 'vehicle/track_cmd'
VESSEL_SETPOINT = 'vessel/setpoint'
# Who answers each lockstep input, upstream first: the first link without the awaited stamp
# is the silent node.
ANSWER_CHAIN = {
    TRACK_CMD: (('vehicle/tracking_error', 'path_tracker'),
                ('vehicle/speed_setpoint', 'speed_controller'),
                (TRACK_CMD, 'ratio_controller')),
    VESSEL_SETPOINT: ((VESSEL_SETPOINT, 'vessel_planner'),),
}
EXIT_TIMEOUT = 3
EXIT_DIVERGED = 4
NS_PER_S = 1_000_000_000
WATCH_PERIOD = 0.05  # s of wall time between looks at the lockstep's start, answers and end
NO_WAIT = rclpy.duration.Duration(nanoseconds=0)


class SimNode(rclpy.node.Node):
    """Publishes the system state and advances it on commands (lockstep) or the clock."""

    def __init__(self, **kwargs) -> None:
        super().__init__('sim', **kwargs)
        self.exit_status = 0
        self.mode = self.declare_parameter('mode', 'lockstep').value
        if self.mode not in ('lockstep', 'realtime'):
            raise NodeConfigError(f"parameter 'mode' must be lockstep or realtime, got "
                                  f"'{self.mode}'")
        self.duration = self.declare_parameter('duration', 1100.0).value
        period = self.declare_parameter('control_period', 0.1).value
        if not (math.isfinite(self.duration) and self.duration > 0):
            raise NodeConfigError(f"parameter 'duration' must be > 0, got {self.duration}")
        if not (math.isfinite(period) and period > 0):
            raise NodeConfigError(f"parameter 'control_period' must be > 0, got {period}")
        self.period = period
        self.period_ns = round(period * NS_PER_S)
        self.timeout = self.declare_parameter('lockstep.timeout', 10.0).value
        self.start_timeout = self.declare_parameter('lockstep.start_timeout', 60.0).value
        for name, value in (('lockstep.timeout', self.timeout),
                            ('lockstep.start_timeout', self.start_timeout)):
            if not (math.isfinite(value) and value > 0):
                raise NodeConfigError(f"parameter '{name}' must be > 0, got {value}")
        self.peers = list(self.declare_parameter(
            'lockstep.wait_for_nodes',
            ['path_tracker', 'speed_controller', 'ratio_controller', 'vessel_planner']).value)
        self.wait_subscribers = declare_reader_counts(self)
        self.settle_time = self.declare_parameter('lockstep.settle_time', 0.5).value
        # /clock at 1 ns while the start waits: a recorder on sim time that subscribes once its
        # clock has started (ros2 bag record --use-sim-time) is then up for the first state
        self.start_clock = self.declare_parameter('lockstep.start_clock', False).value
        self.command_timeout = self.declare_parameter('realtime.command_timeout', 1.0).value
        self.markers_period = self.declare_parameter('markers_period', 1.0).value
        self.linger = self.declare_parameter('linger', 0.5).value
        vehicle = declare_dataclass(self, 'vehicle', VehicleParams)
        try:
            self.system = MiningSystem(
                vehicle, declare_dataclass(self, 'sediment', SedimentParams),
                declare_dataclass(self, 'riser', RiserParams),
                declare_dataclass(self, 'vessel', VesselParams),
                declare_dataclass(self, 'coupling', CouplingParams), memo())
        except PhysicsDivergenceError as exc:
            raise NodeConfigError(f'initial state: {exc}') from None
        except ValueError as exc:
            raise NodeConfigError(str(exc)) from None
        self.vehicle_size = (vehicle.length, vehicle.width, vehicle.height)
        buffer = self.system.riser.params.buffer
        self.buffer_size = (buffer.width, buffer.breadth, buffer.height)

        self.pub = {name: self.create_publisher(kind, topic, 10,
                                                event_callbacks=QUIET_PUBLISHER_EVENTS)
                    for name, kind, topic in (*build.VEHICLE_OUTPUTS, *build.RISER_OUTPUTS)}
        self.publishers_by_topic = {pub.topic_name: pub for pub in self.pub.values()}
        self.gate = LockstepGate((TRACK_CMD, VESSEL_SETPOINT))
        self.compression = CompressionWatch()  # effective tension below zero: events
        self.last_seen: dict[str, int] = {}
        self.latest = {TRACK_CMD: None, VESSEL_SETPOINT: None}
        self.latest_wall = {TRACK_CMD: -math.inf, VESSEL_SETPOINT: -math.inf}
        self.rejected = 0
        for topic, kind in ((TRACK_CMD, msgs.dsm_interfaces.TrackCommand),
                            (VESSEL_SETPOINT, msgs.geometry_msgs.PoseStamped)):
            self.create_subscription(kind, topic, self._input_callback(topic), 10)
        for topic, kind in (('vehicle/tracking_error', msgs.dsm_interfaces.TrackingError),
                            ('vehicle/speed_setpoint', msgs.dsm_interfaces.SpeedSetpoint)):
            self.create_subscription(kind, topic, self._monitor_callback(topic), 10)

        self.step = 0
        self.next_markers_ns = 0
        self.phase = 'peers' if self.mode == 'lockstep' else 'start'
        self.phase_since = time.monotonic()
        self.wall_start = time.monotonic()
        self.finished_at: float | None = None
        if self.mode == 'lockstep':
            self.create_timer(WATCH_PERIOD, self._lockstep_watch)
        else:
            self.create_timer(self.period, self._realtime_tick)
        self.get_logger().info(
            f'{self.mode} simulation of {self.duration:.1f} s, control period {self.period} s, '
            f'riser of {len(self.system.riser.lengths)} bodies')

    # -- inputs ---------------------------------------------------------------------------
    def _input_callback(self, topic: str):
        def callback(msg) -> None:
            self.last_seen[topic] = stamp_ns(msg)
            if not self._valid(topic, msg):
                self.rejected += 1
                self.event(SimEvent.WARN, 'sim', 'command_rejected',
                           f'rejected a non-finite or absurd {topic} message')
                return
            self.latest[topic] = msg
            self.latest_wall[topic] = time.monotonic()
            if self.phase == 'waiting' and self.gate.offer(topic, stamp_ns(msg), msg):
                self._advance_lockstep()
        return callback

    def _monitor_callback(self, topic: str):
        def callback(msg) -> None:
            self.last_seen[topic] = stamp_ns(msg)
        return callback

    @staticmethod
    def _valid(topic: str, msg) -> bool:
        if topic == TRACK_CMD:
            values = (msg.left_speed, msg.right_speed)
            if not all(abs(v) <= DriverContract.reject_speed for v in values):
                return False  # NaN fails this test too
        else:
            values = (msg.pose.position.x, msg.pose.position.y)
        return all(math.isfinite(v) for v in values)

    # -- stepping -------------------------------------------------------------------------
    def now_ns(self) -> int:
        return self.step * self.period_ns

    def _lockstep_watch(self) -> None:
        wall = time.monotonic()
        if self._finishing(wall):
            return
        if self.phase == 'peers':
            if self.start_clock:
                self.pub['clock'].publish(build.clock(build.stamp_of(1)))
            present = set(self.get_node_names())
            readers = {topic: self._readers(topic) for topic in self.wait_subscribers}
            missing = [p for p in self.peers if p not in present] + [
                f'{topic} ({readers[topic]}/{count} subscribers)'
                for topic, count in self.wait_subscribers.items() if readers[topic] < count]
            if not missing:
                self.phase, self.phase_since = 'settle', wall
            elif wall - self.phase_since > self.start_timeout:
                self.fail(EXIT_TIMEOUT, 'lockstep', 'start_timeout',
                          f'not ready after {self.start_timeout:.0f} s: {", ".join(missing)}')
        elif self.phase == 'settle' and wall - self.phase_since >= self.settle_time:
            self.wall_start = wall
            self.publish_state()
            self._await()
        elif self.phase == 'waiting' and wall - self.phase_since > self._answer_limit()[0]:
            self._lockstep_timeout()

    def _answer_limit(self) -> tuple[float, str]:
        """How long the answers to the current state may take, and the parameter: the first
        state's answers may wait on the controllers' own discovery (the planner waits for
        the path, a controller for its readers), so as long as the start; every later one
        ``lockstep.timeout``."""
        return ((self.start_timeout, 'lockstep.start_timeout') if self.step == 0
                else (self.timeout, 'lockstep.timeout'))

    def _readers(self, topic: str) -> int:
        """Readers matched with this node's writer of ``topic``; for a topic it does not
        publish, the subscribers of the graph."""
        publisher = self.publishers_by_topic.get(topic)
        return (self.count_subscribers(topic) if publisher is None
                else publisher.get_subscription_count())

    def _await(self) -> None:
        self.phase, self.phase_since = 'waiting', time.monotonic()
        self.gate.await_stamp(self.now_ns())

    def _advance_lockstep(self) -> None:
        cmd = self.gate.received[TRACK_CMD]
        setpoint = self.gate.received[VESSEL_SETPOINT]
        self.phase = 'stepping'
        if self._advance(cmd.left_speed, cmd.right_speed,
                         setpoint.pose.position.x, setpoint.pose.position.y):
            self._await()

    def _realtime_tick(self) -> None:
        wall = time.monotonic()
        if self._finishing(wall):
            return
        if self.phase == 'start':
            # the initial state goes out on the first tick, once the executor spins
            self.phase = 'running'
            self.publish_state()
            return
        cmd, setpoint = self.latest[TRACK_CMD], self.latest[VESSEL_SETPOINT]
        fresh = wall - self.latest_wall[TRACK_CMD] <= self.command_timeout
        left, right = (cmd.left_speed, cmd.right_speed) if cmd is not None and fresh else (0, 0)
        if setpoint is None:
            vx, vy = self.system.vessel.dp_position()[:2]
        else:
            vx, vy = setpoint.pose.position.x, setpoint.pose.position.y
        self._advance(left, right, vx, vy)

    def _advance(self, left: float, right: float, vessel_x: float, vessel_y: float) -> bool:
        """Integrate one control period; publish; return False once the run has ended."""
        self.system.set_commands(left, right, vessel_x, vessel_y)
        try:
            self.system.advance(self.period)
        except PhysicsDivergenceError as exc:
            self.step += 1
            self.system.set_commands(0.0, 0.0, vessel_x, vessel_y)
            self.fail(EXIT_DIVERGED, exc.subsystem, 'physics_divergence',
                      f'{exc} (the run stops; the bag keeps the state before it)')
            return False
        self.step += 1
        self.publish_state()
        if self.now_ns() >= round(self.duration * NS_PER_S):
            self.finish()
            return False
        return True

    def _lockstep_timeout(self) -> None:
        awaited = self.gate.awaited
        limit, name = self._answer_limit()
        silent = []
        for topic in self.gate.missing:
            for link_topic, node in ANSWER_CHAIN[topic]:
                if self.last_seen.get(link_topic, -1) < awaited:
                    silent.append(f'{node} (no /{link_topic})')
                    break
        self.system.set_commands(0.0, 0.0, *self.system.vessel.dp_position()[:2])
        self.fail(EXIT_TIMEOUT, silent[0].split(' ')[0] if silent else 'lockstep',
                  'lockstep_timeout',
                  f'no answer to the state at t={awaited / NS_PER_S:.3f} s within '
                  f'{limit:.1f} s ({name}): silent: {", ".join(silent)}; tracks stopped')

    # -- ending ---------------------------------------------------------------------------
    def finish(self) -> None:
        wall = time.monotonic() - self.wall_start
        sim = self.now_ns() / NS_PER_S
        self.event(SimEvent.INFO, 'sim', 'mission_complete',
                   f'{sim:.1f} s simulated in {wall:.1f} s wall (real-time factor '
                   f'{sim / max(wall, 1e-9):.1f}); {self.rejected} commands rejected, '
                   f'{self.gate.stale} stale')
        self.get_logger().info(f'mission complete: {sim:.1f} s simulated in {wall:.1f} s')
        self._end()

    def fail(self, status: int, source: str, code: str, text: str) -> None:
        self.exit_status = status
        self.event(SimEvent.ERROR, source, code, text)
        self.get_logger().error(f'{code}: {text}')
        self._end()

    def _end(self) -> None:
        self.phase = 'finished'
        self.finished_at = time.monotonic()

    def _finishing(self, wall: float) -> bool:
        """After the end: shut down once every reader has acknowledged the last messages and
        a watch period has passed (in one process the executor runs the recorder's callbacks
        for them meanwhile), or ``linger`` s of wall time have."""
        if self.finished_at is None:
            return False
        if self.finished_at != math.inf and wall - self.finished_at >= WATCH_PERIOD and (
                wall - self.finished_at >= self.linger or all(
                    publisher.wait_for_all_acked(NO_WAIT) for publisher in self.pub.values())):
            self.finished_at = math.inf
            rclpy.try_shutdown(context=self.context)
        return True

    # -- output ---------------------------------------------------------------------------
    def event(self, level: int, source: str, code: str, text: str) -> None:
        self.pub['events'].publish(build.sim_event(build.stamp_of(self.now_ns()), level,
                                                   source, code, text))

    def publish_state(self) -> None:
        ns = self.now_ns()
        stamp = build.stamp_of(ns)
        s = self.system.snapshot()
        self.pub['clock'].publish(build.clock(stamp))
        # what the controllers answer first: over DDS they work on it while the rest goes out
        odom = build.vehicle_odometry(s, stamp)
        self.pub['odom'].publish(odom)
        vessel = build.vessel_odometry(s, stamp)
        self.pub['vessel'].publish(vessel)
        self.pub['elevation'].publish(build.sea_elevation(s, stamp))
        buffer = build.buffer_pose(s, stamp)
        self.pub['buffer'].publish(buffer)
        self.pub['slip'].publish(build.track_slip(s, stamp))
        self.pub['riser'].publish(build.riser_state(s, stamp))
        change = self.compression.update(s.riser.arc_length, s.riser.tension)
        if change is not None:
            self.event(SimEvent.WARN if change.entered else SimEvent.INFO, 'riser', change.code,
                       change.text)
        self.pub['wrench'].publish(build.vehicle_wrench(s, stamp))
        self.pub['tf'].publish(build.transforms(s, odom, buffer, vessel))
        if ns >= self.next_markers_ns:
            self.pub['markers'].publish(build.markers(s, stamp, odom, buffer,
                                                      self.buffer_size, self.vehicle_size))
            self.next_markers_ns = ns + round(self.markers_period * NS_PER_S)


def main(args=None) -> int:
    return run_node(SimNode, args)
