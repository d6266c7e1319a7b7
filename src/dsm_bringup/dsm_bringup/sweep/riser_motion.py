"""Where the vehicle's tow point is in a riser case (``motion:`` of a riser study), and the
vessel's set point: held at the mission's start, driven along the mission's path, or
replayed from a mission's bag."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Protocol

import numpy as np

from dsm_bringup.sweep.riser_params import RiserCaseError, RiserCaseParams
from dsm_control.path import KeyholePath
from dsm_control.vessel_planner import VesselFollowPlanner
from dsm_runtime.geometry import rotation_matrix, yaw_from_quaternion
from dsm_runtime.node_support import stamp_ns
from dsm_sim.vehicle import TrackedVehicle

MOTIONS = ('held', 'path')  # or the path of a bag, whose vehicle motion is replayed


class TowMotion(Protocol):
    """Where the vehicle's tow point is at each control period, and the vessel's set point."""

    def tow(self, k: int) -> tuple[np.ndarray, float]:
        """Tow point (map frame, sea surface z = 0) and vehicle yaw at period ``k``."""
        ...

    def setpoint(self, k: int, buffer: np.ndarray, vessel: np.ndarray
                 ) -> tuple[float, float] | None:
        """The vessel set point (x, y) for period ``k`` -> ``k + 1`` from the buffer's and
        the vessel's hang-off positions (map, m) at its start; None to keep it."""
        ...


@dataclass
class Layout:
    """The vehicle at rest on the seabed at the mission's initial pose and the vessel's
    starting position (as the simulator lays them out)."""

    params: RiserCaseParams
    pose: tuple[float, float, float] = field(init=False)
    arm: np.ndarray = field(init=False)  # tow point from the body origin, heading frame
    seabed_z: float = field(init=False)  # the body origin's height, map frame

    def __post_init__(self) -> None:
        p = self.params
        x, y, yaw = p.coupling.initial_pose
        vehicle = TrackedVehicle(p.vehicle, p.sediment, x=x, y=y, yaw=yaw)
        st = vehicle.state
        c, s = math.cos(yaw), math.sin(yaw)
        dx, dy, dz = vehicle.tow_point_world() - np.array([st.x, st.y, st.z])
        self.pose = (x, y, yaw)
        self.arm = np.array([c * dx + s * dy, -s * dx + c * dy, dz])
        self.seabed_z = st.z - p.riser.ocean.water_depth

    def tow_at(self, x: float, y: float, yaw: float) -> np.ndarray:
        c, s = math.cos(yaw), math.sin(yaw)
        ax, ay, az = self.arm
        return np.array([x + c * ax - s * ay, y + s * ax + c * ay, self.seabed_z + az])

    def vessel_start(self) -> tuple[float, float, float]:
        x, y, yaw = self.pose
        ox, oy = self.params.coupling.vessel_offset
        c, s = math.cos(yaw), math.sin(yaw)
        return (x + c * ox - s * oy, y + s * ox + c * oy, yaw)


class HeldMotion:
    """The vehicle stands at its initial pose; the vessel keeps station where it starts."""

    def __init__(self, layout: Layout) -> None:
        self.position = layout.tow_at(*layout.pose)
        self.yaw = layout.pose[2]
        self.vessel = layout.vessel_start()[:2]

    def tow(self, k: int) -> tuple[np.ndarray, float]:
        return self.position, self.yaw

    def setpoint(self, k: int, buffer: np.ndarray, vessel: np.ndarray
                 ) -> tuple[float, float] | None:
        return self.vessel if k == 0 else None


class PathMotion:
    """The vehicle drives the mission's key-hole path at the speed controller's operating
    speed from its start, exactly on it (and stops at its end); the vessel planner places
    the vessel as in the mission."""

    def __init__(self, layout: Layout) -> None:
        p = layout.params
        self.layout = layout
        self.path = KeyholePath.from_params(p.path)
        self.period, self.speed = p.control_period, p.speed
        self.planner = VesselFollowPlanner(p.planner)
        if self.planner.wants_path:
            self.planner.set_path(self.path.sample(p.path_sample_spacing))
        self.use_buffer = p.use_buffer_feedback

    def vehicle(self, k: int) -> tuple[float, float, float]:
        s = min(k * self.period * self.speed, self.path.length)
        x, y = self.path.point_at(s)
        return x, y, self.path.heading_at(s)

    def tow(self, k: int) -> tuple[np.ndarray, float]:
        x, y, yaw = self.vehicle(k)
        return self.layout.tow_at(x, y, yaw), yaw

    def setpoint(self, k: int, buffer: np.ndarray, vessel: np.ndarray
                 ) -> tuple[float, float] | None:
        return self.planner.update(
            k * self.period, self.vehicle(k),
            (float(buffer[0]), float(buffer[1])) if self.use_buffer else None,
            (float(vessel[0]), float(vessel[1])))


@dataclass(frozen=True)
class RecordedMotion:
    """The vehicle's tow point and the vessel's set points of a recorded mission, one per
    control period (``tow`` (n, 3), ``yaw`` (n,), ``setpoints`` (n, 2))."""

    tow_positions: np.ndarray
    yaw: np.ndarray
    setpoints: np.ndarray

    @property
    def periods(self) -> int:
        return len(self.yaw) - 1

    def tow(self, k: int) -> tuple[np.ndarray, float]:
        return self.tow_positions[k], float(self.yaw[k])

    def setpoint(self, k: int, buffer: np.ndarray, vessel: np.ndarray
                 ) -> tuple[float, float] | None:
        x, y = self.setpoints[k]
        return float(x), float(y)


def recorded_motion(bag: Path, tow_point: tuple[float, float, float]) -> RecordedMotion:
    """The motion of a mission's bag: ``/vehicle/odom`` (the tow point ``tow_point`` of
    base_link) and ``/vessel/setpoint``, paired by stamp, from the first odometry on."""
    from dsm_runtime.bag import BagDecoder, BagError, BagReader

    try:
        reader = BagReader(bag)
    except BagError as exc:
        raise RiserCaseError(f"motion bag '{bag}': {exc}") from None
    decoder = BagDecoder(reader)
    odom: dict[int, tuple[np.ndarray, float]] = {}
    setpoints: dict[int, tuple[float, float]] = {}
    arm = np.asarray(tow_point, dtype=float)
    for topic, type_name, _, data in reader.messages(topics=['/vehicle/odom',
                                                             '/vessel/setpoint']):
        msg = decoder.decode(data, type_name)
        stamp = stamp_ns(msg)
        if topic == '/vehicle/odom':
            pose = msg.pose.pose
            origin = np.array([pose.position.x, pose.position.y, pose.position.z])
            odom[stamp] = (origin + rotation_matrix(pose.orientation) @ arm,
                           yaw_from_quaternion(pose.orientation))
        else:
            setpoints[stamp] = (msg.pose.position.x, msg.pose.position.y)
    stamps = sorted(odom)
    answered = next((k for k, s in enumerate(stamps) if s not in setpoints), len(stamps))
    stamps = stamps[:answered + 1]  # up to the first state the planner did not answer
    if len(stamps) < 2:
        raise RiserCaseError(f"motion bag '{bag}': fewer than two /vehicle/odom messages, "
                             "the first with a /vessel/setpoint of its stamp")
    return RecordedMotion(np.array([odom[s][0] for s in stamps]),
                          np.array([odom[s][1] for s in stamps]),
                          np.array([setpoints.get(s, (math.nan, math.nan)) for s in stamps]))


def motion_for(params: RiserCaseParams, layout: Layout, motion: str | Path) -> TowMotion:
    """The motion named ``motion`` (held, path) or replayed from the bag at that path."""
    if motion == 'held':
        return HeldMotion(layout)
    if motion == 'path':
        return PathMotion(layout)
    return recorded_motion(Path(motion), params.vehicle.tow_point)
