"""The riser case of a study (``kind: riser``): the vessel in waves towing the riser, pump,
buffer, hose and modules, with the vehicle's tow point held, moved along the mission's path
or replayed from a bag (:mod:`.riser_motion`); no vehicle dynamics, controllers, nodes or
bag.

It steps what the simulator steps (``dsm_sim.system.TowedRiser``, the riser half of the
coupled system) with the parameters the mission's nodes would read from the same parameter
files (:mod:`.riser_params`), records every control period the numbers the simulator
publishes (of the riser state, the vessel's odometry and the riser force on the vehicle, into
rows by ``TowedRiser.sample``; the riser line's sag bend every ``markers_period``) and
computes `dsm analyze`'s buffer, riser and vessel metrics from those samples
(:mod:`dsm_bringup.analysis.metrics`). Within one control period the tow point moves
evenly to its next position (``TowedRiser.advance``, the hardware-in-the-loop step).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from dsm_bringup.analysis.metrics import MissionSeries, mission_metrics, sag_bend
from dsm_bringup.sweep.results import flatten_metrics
from dsm_bringup.sweep.riser_motion import Layout, RecordedMotion, motion_for
from dsm_bringup.sweep.riser_params import RiserCaseError, RiserCaseParams
from dsm_sim.riser.stress import CompressionChange, CompressionWatch
from dsm_sim.system import TowedRiser, whole_steps

# the riser's static solution (dsm_sim.riser.statics): continuation, a quarter of the cost
# of the mission's relaxation, to a tighter residual (3e-5 N against its 0.1 N)
STATIC_METHOD = 'continuation'


class RiserRecord:
    """The samples `dsm analyze` would read from the simulator's messages: up to ``count``
    rows of ``TowedRiser.sample``, the riser's compression events and, every
    ``markers_period``, the sag bend of its line."""

    def __init__(self, towed: TowedRiser, count: int, markers_period: float) -> None:
        self.samples = towed.samples(count)
        self.t = np.empty(count)
        self.count = 0
        self.markers_period = markers_period
        self.next_markers = 0.0
        self.hose: dict[str, list[float]] = {'t': [], 'lowest': [], 'resting': []}
        self.arc = towed.riser.arc_length
        self.minimum_bend_radius = towed.riser.stress_model.minimum_bend_radius
        self.events: list[dict[str, Any]] = []
        self.compression = CompressionWatch()

    def add(self, t: float, towed: TowedRiser, vehicle_yaw: float
            ) -> tuple[bool, CompressionChange | None]:
        """Record the sample at ``t``; (whether it is a markers sample, a compression change)."""
        k = self.count
        towed.sample(self.samples, k, vehicle_yaw)
        self.t[k] = t
        self.count = k + 1
        r = self.samples.riser
        change = self.compression.update(self.arc, r.tension[k])
        if change is not None:
            self.events.append({'t': t, 'source': 'riser', 'code': change.code,
                                'text': change.text})
        markers = t >= self.next_markers - 1e-9
        if markers:
            lowest, resting = sag_bend(r.joint_positions, r.buffer_position[k],
                                       r.module_positions[k])
            self.hose['t'].append(t)
            self.hose['lowest'].append(lowest)
            self.hose['resting'].append(resting)
            self.next_markers = t + self.markers_period
        return markers, change

    def series(self) -> MissionSeries:
        k, s, hose = self.count, self.samples, self.hose
        r = s.riser
        t = self.t[:k]
        vessel = s.vessel_position[:k]
        empty = np.zeros(0)
        return MissionSeries(
            t_tracking=empty, e=empty, segment_type=empty.astype(int), t_odom=empty,
            vehicle_xy=np.zeros((0, 2)), path_xy=np.zeros((0, 2)), t_slip=empty,
            slip=np.zeros((0, 2)), track_speed=np.zeros((0, 2)),
            t_riser=t, rigid_angle=r.rigid_angle[:k], top_tension=r.top_tension[:k],
            buffer_xyz=r.buffer_position[:k], modules_xyz=r.module_positions[:k],
            t_vessel=t, vessel_xy=vessel[:, :2], vessel_z=vessel[:, 2],
            vessel_rpy=s.vessel_rpy[:k], t_wrench=t, force_body=s.vehicle_force_body[:k],
            riser_arc=self.arc, effective_tension=r.tension[:k],
            bending_moment=r.bending_moment[:k], utilisation=r.utilisation[:k],
            hose_bend_radius=r.hose_bend_radius[:k],
            hose_minimum_bend_radius=self.minimum_bend_radius,
            t_hose=np.array(hose['t'], dtype=float),
            hose_lowest_z=np.array(hose['lowest'], dtype=float),
            hose_resting_m=np.array(hose['resting'], dtype=float), events=self.events)


def section_metrics(series: MissionSeries) -> dict[str, dict[str, float]]:
    """`dsm analyze`'s buffer, riser and vessel metrics of ``series``."""
    metrics = mission_metrics(series, {})
    return {section: metrics[section] for section in ('buffer', 'riser', 'vessel')}


@dataclass
class RiserCaseRun:
    """A riser case as it ran: its samples, and how it ended (None, or the divergence)."""

    record: RiserRecord
    periods: int
    divergence: str | None = None

    def metrics(self) -> dict[str, float]:
        """The flat metric columns (``riser.effective_tension_max_N`` ...)."""
        return flatten_metrics(section_metrics(self.record.series()))


def run_riser_case(params: RiserCaseParams, motion: str | Path, duration: float,
                   bag: Path | None = None, static_method: str = STATIC_METHOD
                   ) -> RiserCaseRun:
    """The ramp-in and ``duration`` s of sea (a recorded motion: as long as it lasts); with
    ``bag``, every sample also written there (:mod:`.riser_bag`; closed however the run ends);
    ``static_method`` relaxation: the mission's static solution."""
    from dsm_sim.errors import PhysicsDivergenceError

    layout = Layout(params)
    tow_motion = motion_for(params, layout, motion)
    periods = (tow_motion.periods if isinstance(tow_motion, RecordedMotion)
               else params.periods(duration))
    dt = params.coupling.riser_dt
    tow, yaw = tow_motion.tow(0)
    try:
        steps = whole_steps(params.control_period, dt)
        towed = TowedRiser(params.riser, params.vessel, layout.vessel_start(), tow, dt,
                           static_method=static_method)
    except ValueError as exc:
        raise RiserCaseError(str(exc)) from None
    record = RiserRecord(towed, periods + 1, params.markers_period)
    run = RiserCaseRun(record, periods)
    writer = None
    if bag is not None:
        from dsm_bringup.sweep.riser_bag import RiserBag

        b = params.riser.buffer
        writer = RiserBag(bag, (b.width, b.breadth, b.height))
    samples = record.samples
    try:
        for k in range(periods + 1):
            t = k * params.control_period
            markers, change = record.add(t, towed, yaw)
            if writer is not None:
                writer.add(t, towed.snapshot(yaw), markers, change)
            if k == periods:
                break
            setpoint = tow_motion.setpoint(k, samples.riser.buffer_position[k],
                                           samples.vessel_position[k])
            if setpoint is not None:
                towed.set_vessel_setpoint(*setpoint)
            tow, yaw = tow_motion.tow(k + 1)
            try:
                towed.advance(steps, tow)
            except PhysicsDivergenceError as exc:
                run.divergence = str(exc)
                break
    finally:
        if writer is not None:
            writer.close()
    return run
