"""The coupled mining system: vehicle, riser and vessel advanced by one integrator loop.

The subsystems exchange boundary values at the riser step (staggered, explicit coupling):
within one riser step the vehicle takes ``vehicle_dt`` steps under the riser force of the
previous riser step; then the vessel moves; then the riser takes its step to the new vessel
hang-off and vehicle tow point. The force handed to the vehicle relaxes towards the riser's
end force with the time constant ``tow_force_time_constant`` (a first-order filter integrated
exactly per vehicle step): the riser's end joint is axially stiff (2 EA / l of the half hose
element) while the vehicle's sinkage, pitch and roll follow their load quasi-statically, and
an unrelaxed exchange of the two lets a jolt of the hose lift the vehicle off the soil (the
default mission did so 19.6 s in without it). The vehicle lives on a local seabed plane
(z = 0 at the undisturbed seabed); the riser's world has the sea surface at z = 0 and the
seabed at z = -water_depth, which is the frame every output here uses.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from dsm_sim.errors import PhysicsDivergenceError
from dsm_sim.rao import default_rao_path, read_rao
from dsm_sim.riser import RiserOutputs, RiserParams, RiserSamples, RiserSystem
from dsm_sim.riser.statics import Memo
from dsm_sim.sediment import SedimentParams
from dsm_sim.validation import ParameterError, finite, positive
from dsm_sim.vehicle import TrackedVehicle, TrackOutputs
from dsm_sim.vehicle_params import VehicleParams
from dsm_sim.vessel import Vessel, VesselParams
from dsm_sim.vessel_motion import WaveFrequencyMotion, body_rates
from dsm_sim.waves import WaveField


@dataclass(frozen=True)
class CouplingParams:
    """Steps and the initial layout.

    vehicle_dt, riser_dt: physics steps (s); riser_dt must be a whole multiple of vehicle_dt.
    initial_pose: vehicle (x, y, yaw) on the seabed (m, m, rad). vessel_offset: the vessel's
    initial position relative to the vehicle, in the vehicle's heading frame (x forward,
    y left), m: the riser's static equilibrium is solved for that layout.
    tow_force_time_constant: relaxation of the riser force handed to the vehicle, s.
    """

    vehicle_dt: float = 0.01
    riser_dt: float = 0.05
    initial_pose: tuple[float, float, float] = (0.0, 0.0, 0.0)
    vessel_offset: tuple[float, float] = (-30.0, 0.0)
    tow_force_time_constant: float = 1.0

    def __post_init__(self) -> None:
        positive('vehicle_dt', self.vehicle_dt)
        positive('tow_force_time_constant', self.tow_force_time_constant)
        positive('riser_dt', self.riser_dt)
        substeps = self.riser_dt / self.vehicle_dt
        if abs(substeps - round(substeps)) > 1e-9 or round(substeps) < 1:
            raise ParameterError(
                f"parameter 'riser_dt' ({self.riser_dt}) must be a whole multiple of "
                f"'vehicle_dt' ({self.vehicle_dt})")
        if len(self.initial_pose) != 3:
            raise ParameterError(
                f"parameter 'initial_pose' must be [x, y, yaw], got {self.initial_pose!r}")
        if len(self.vessel_offset) != 2:
            raise ParameterError(
                f"parameter 'vessel_offset' must be [x, y], got {self.vessel_offset!r}")
        for k, value in enumerate(self.initial_pose):
            finite(f'initial_pose[{k}]', value)
        for k, value in enumerate(self.vessel_offset):
            finite(f'vessel_offset[{k}]', value)


@dataclass(frozen=True)
class RiserSnapshot:
    """The riser and vessel at one instant (map frame: ENU, sea surface 0). The vessel's
    position and velocity are the hang-off point's (the DP point plus the wave motion), its
    heading the DP's (low-frequency) one; rpy the full attitude (fixed-axis roll, pitch, yaw),
    angular velocity in the vessel frame; the reference point the RAO's, with the sea
    surface's elevation there (0 without waves)."""

    time: float
    riser: RiserOutputs
    vehicle_force_body: np.ndarray  # riser force on the vehicle in its heading frame, N
    vessel_position: np.ndarray
    vessel_velocity: np.ndarray
    vessel_heading: float
    vessel_rpy: np.ndarray
    vessel_angular_velocity: np.ndarray
    vessel_reference: np.ndarray
    sea_elevation: float


@dataclass(frozen=True)
class SystemSnapshot(RiserSnapshot):
    """Everything the simulator publishes at one instant: the riser's and the vehicle's."""

    vehicle_position: np.ndarray   # body origin (x, y, z), m
    vehicle_rpy: tuple[float, float, float]
    vehicle_velocity_body: np.ndarray  # (u, v, 0), m/s
    vehicle_yaw_rate: float
    tracks: tuple[TrackOutputs, TrackOutputs]  # left, right


@dataclass(frozen=True)
class TowedSamples:
    """The riser's samples (``RiserSamples``) with, a row each, the vessel's hang-off
    position and attitude and the riser force on the vehicle in its heading frame: the
    ``RiserSnapshot`` fields of the same names (``TowedRiser.sample``)."""

    riser: RiserSamples
    vessel_position: np.ndarray
    vessel_rpy: np.ndarray
    vehicle_force_body: np.ndarray


def heading_frame(vector: np.ndarray, yaw: float) -> tuple[float, float, float]:
    """A map-frame vector in the frame turned by ``yaw`` about z."""
    c, s = math.cos(yaw), math.sin(yaw)
    x, y, z = vector.tolist()
    return c * x + s * y, -s * x + c * y, z


def whole_steps(span: float, dt: float) -> int:
    """The riser steps of ``dt`` in a control period ``span``, refused unless whole."""
    steps = span / dt
    if abs(steps - round(steps)) > 1e-9 or round(steps) < 1:
        raise ParameterError(
            f"'control_period' ({span} s) must be a whole multiple of 'riser_dt' ({dt} s)")
    return round(steps)


def wave_motion(vessel: VesselParams, field: WaveField | None) -> WaveFrequencyMotion | None:
    """The vessel's first-order motion in ``field`` from the RAO of ``vessel.rao_file`` ('':
    the shipped one), read here and refused (naming the file) if it does not cover the field's
    spectrum; None in calm water or with ``vessel.wave_motion`` off."""
    if field is None or not vessel.wave_motion:
        return None
    rao = read_rao(vessel.rao_file or default_rao_path())
    rao.check_covers(field)
    return WaveFrequencyMotion(rao, field)


class TowedRiser:
    """Vessel + riser with the vehicle's tow point given from outside: the riser half of the
    coupled system, and on its own the hardware-in-the-loop model (a real vehicle's reported
    pose moves the tow point)."""

    def __init__(self, riser: RiserParams, vessel: VesselParams, vessel_xy_heading:
                 tuple[float, float, float], tow_position: np.ndarray, riser_dt: float,
                 memo: Memo | None = None, static_method: str = "relaxation") -> None:
        """``static_method``: of the static solution (``RiserSystem.solve_static``)."""
        self.riser_dt = riser_dt
        self.riser = RiserSystem(riser)
        self.wave: WaveField | None = self.riser.model.sea.wave
        self.vessel = Vessel(vessel, *vessel_xy_heading, motion=wave_motion(vessel, self.wave))
        try:
            self.riser.solve_static(self.vessel.position(), tow_position, memo,
                                    method=static_method)
        except PhysicsDivergenceError as exc:
            modules = ", ".join(f"{m.arc_position:g} m / {m.buoyancy:g} N" for m in riser.modules)
            raise ParameterError(
                f"parameter 'riser.modules' (arc_position / buoyancy: {modules}): the riser "
                f"has no static equilibrium for this layout ({exc.detail})") from None
        self.tow_position = np.array(tow_position, dtype=float)
        self.time = 0.0

    def set_vessel_setpoint(self, x: float, y: float) -> None:
        self.vessel.set_setpoint(x, y)

    def step(self, tow_position: np.ndarray, tow_velocity: np.ndarray) -> None:
        """One riser step: the vessel moves, the riser follows it and the tow point."""
        dt = self.riser_dt
        self.vessel.step(dt)
        self.riser.step(dt, vessel_position=self.vessel.position(),
                        vessel_velocity=self.vessel.velocity(), tow_position=tow_position,
                        tow_velocity=tow_velocity, t=self.time)
        self.tow_position = np.array(tow_position, dtype=float)
        self.time += dt

    def advance(self, steps: int, tow_position: np.ndarray) -> None:
        """``steps`` riser steps with the tow point moving at constant velocity from where it
        was last to ``tow_position`` (the hardware-in-the-loop step: the reported pose, however
        far it moved since the last report, is reached without a jump)."""
        if steps < 1:
            raise ValueError(f'steps must be >= 1, got {steps}')
        start = self.tow_position
        velocity = (tow_position - start) / (steps * self.riser_dt)
        for k in range(1, steps + 1):
            self.step(start + (k / steps) * (tow_position - start), velocity)
        self.riser.check_finite()

    def snapshot(self, vehicle_yaw: float) -> RiserSnapshot:
        riser = self.riser.outputs()
        reference, rpy = self.vessel.pose()
        _, rpy_rate = self.vessel.twist()
        return RiserSnapshot(
            time=self.time, riser=riser,
            vehicle_force_body=np.array(heading_frame(riser.vehicle_force, vehicle_yaw)),
            vessel_position=self.vessel.position(), vessel_velocity=self.vessel.velocity(),
            vessel_heading=self.vessel.heading, vessel_rpy=rpy,
            vessel_angular_velocity=body_rates(rpy, rpy_rate), vessel_reference=reference,
            sea_elevation=0.0 if self.wave is None else float(
                self.wave.elevation(reference[0], reference[1], self.time)),
        )

    def samples(self, count: int) -> TowedSamples:
        """Rows for ``count`` samples of ``sample``."""
        return TowedSamples(self.riser.samples(count), np.empty((count, 3)),
                            np.empty((count, 3)), np.empty((count, 3)))

    def sample(self, samples: TowedSamples, row: int, vehicle_yaw: float) -> None:
        """Row ``row`` of ``samples``: what a study records of ``snapshot``, the same
        numbers, without building the rest (``RiserSystem.sample``)."""
        self.riser.sample(samples.riser, row)
        samples.vehicle_force_body[row] = heading_frame(samples.riser.vehicle_force[row],
                                                        vehicle_yaw)
        samples.vessel_position[row] = self.vessel.position()
        samples.vessel_rpy[row] = self.vessel.pose()[1]


class MiningSystem:
    """Vehicle + riser + vessel; ``advance`` integrates a span under held commands."""

    def __init__(self, vehicle: VehicleParams, sediment: SedimentParams, riser: RiserParams,
                 vessel: VesselParams, coupling: CouplingParams,
                 memo: Memo | None = None) -> None:
        """``memo``: a caching decorator for the riser's static solution."""
        self.coupling = coupling
        self.depth = riser.ocean.water_depth
        x, y, yaw = coupling.initial_pose
        self.vehicle = TrackedVehicle(vehicle, sediment, x=x, y=y, yaw=yaw)
        if coupling.vehicle_dt > self.vehicle.max_stable_dt:
            raise ParameterError(
                f"parameter 'vehicle_dt' ({coupling.vehicle_dt} s) exceeds the vehicle's "
                f"stability limit {self.vehicle.max_stable_dt:.4g} s")
        ox, oy = coupling.vessel_offset
        c, s = math.cos(yaw), math.sin(yaw)
        self.towed = TowedRiser(riser, vessel, (x + c * ox - s * oy, y + s * ox + c * oy, yaw),
                                self._tow_position(), coupling.riser_dt, memo)
        self.vessel, self.riser = self.towed.vessel, self.towed.riser
        self._substeps = round(coupling.riser_dt / coupling.vehicle_dt)
        self._riser_force = self.riser.vehicle_force()
        self._tow_force = self._riser_force.copy()
        self._relax = 1.0 - math.exp(-coupling.vehicle_dt / coupling.tow_force_time_constant)

    @property
    def time(self) -> float:
        return self.towed.time

    def _tow_position(self) -> np.ndarray:
        return self.vehicle.tow_point_world() - np.array([0.0, 0.0, self.depth])

    def _current_at_vehicle(self) -> tuple[float, float, float]:
        return self.riser.model.sea.current.velocity_at(float(self._tow_position()[2]))

    def set_commands(self, track_left: float, track_right: float,
                     vessel_x: float, vessel_y: float) -> None:
        """Track speed commands (m/s) and the vessel set point (m), held until changed."""
        self.vehicle.set_track_command(track_left, track_right)
        self.towed.set_vessel_setpoint(vessel_x, vessel_y)

    def advance(self, span: float) -> None:
        """Integrate ``span`` seconds (a whole number of riser steps) under held commands."""
        steps = whole_steps(span, self.coupling.riser_dt)
        dt_v = self.coupling.vehicle_dt
        current = self._current_at_vehicle()
        for _ in range(steps):
            self.vehicle.advance(self._substeps, dt_v, tow_force_world=self._tow_force,
                                 tow_force_target=self._riser_force, relax=self._relax,
                                 current_world=current)
            self.towed.step(self._tow_position(), self.vehicle.tow_point_velocity_world())
            self._riser_force = self.riser.vehicle_force()
        self.riser.check_finite()
        self.vehicle.check_finite()

    def snapshot(self) -> SystemSnapshot:
        """The current state of all subsystems."""
        x, y, z, roll, pitch, yaw = self.vehicle.pose
        towed = self.towed.snapshot(yaw)
        return SystemSnapshot(
            **vars(towed),  # the riser snapshot's fields
            vehicle_position=np.array([x, y, z - self.depth]),
            vehicle_rpy=(roll, pitch, yaw),
            vehicle_velocity_body=self.vehicle.velocity_body,
            vehicle_yaw_rate=self.vehicle.yaw_rate,
            tracks=self.vehicle.track_outputs(),
        )


__all__ = ['CouplingParams', 'MiningSystem', 'PhysicsDivergenceError', 'RiserSnapshot',
           'SystemSnapshot', 'TowedRiser', 'TowedSamples', 'heading_frame', 'wave_motion',
           'whole_steps']
