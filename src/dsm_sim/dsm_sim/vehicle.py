"""The tracked seabed vehicle: a rigid body on sediment, driven by two tracks of contact
elements (eqs. 1-5), with fluid resistance and an external (riser) force at a tow point.

Planar motion (x, y, yaw) is dynamic; sinkage, pitch and roll follow from vertical force
and moment equilibrium at every step. Frames: world ENU (z up, seabed at z = 0), heading
frame = world rotated by the yaw, body frame x forward, y left, z up (REP-103). The body
origin is the centre of the track contact plane. Element order in every per-element array:
left track front to rear, then right track front to rear.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from . import kernels
from . import vehicle_kernel as vk
from .errors import PhysicsDivergenceError
from .hydrodynamics import (
    DirectionalDragTable,
    DragTable,
    FluidResistance,
    default_cfd_paths,
    default_table_path,
)
from .sediment import (
    SedimentParams,
    SoilMemory,
    contact_share,
    memory_energy,
    memory_pressure,
    memory_slope,
    peak_shear_stress,
    shear_stress_ratio,
)
from .track import drive_step, relaxation_factors, slip_ratio, station_distances
from .validation import ParameterError, finite
from .vehicle_params import VehicleParams

FloatArray = NDArray[np.float64]


@dataclass
class VehicleState:
    """Dynamic state. u, v: heading-frame velocity of the body origin (m/s); r: yaw rate
    (rad/s); track_speed: r_s omega of [left, right] (m/s); j: shear displacements,
    row 0 longitudinal j_x (eq. 3), row 1 lateral j_y (eq. 5), shape (2, 2N), m;
    z_max: previous maximum sinkage of the soil under each element, m. The compiled step
    keeps the state in its own arrays (j and z_max are views of them) and copies the scalars
    here after each step: the step's result, not its input."""

    x: float
    y: float
    z: float
    roll: float
    pitch: float
    yaw: float
    u: float
    v: float
    r: float
    track_speed: tuple[float, float]
    j: FloatArray
    z_max: FloatArray
    time: float = 0.0


@dataclass(frozen=True)
class TrackOutputs:
    """One track. Speeds in m/s, forces in N, sinkage in m."""

    track_speed: float          # r_s omega
    sprocket_speed: float       # omega, rad/s
    ground_speed: float         # longitudinal ground speed of the track centre line
    slip: float                 # (r_s omega - v) / (r_s omega), see track.slip_ratio
    mean_sinkage: float
    traction: float             # sum of longitudinal shear forces (eq. 2), forward +
    lateral_force: float        # sum of lateral shear forces (eq. 4), left +
    normal_force: float         # sum of normal forces (eq. 1)
    compaction_resistance: float  # Bekker rut-making resistance, opposing the motion (>= 0)


@dataclass(frozen=True)
class VehicleOutputs:
    """Forces in the heading frame (x forward, y left, z up), N; moments about z, N m."""

    left: TrackOutputs
    right: TrackOutputs
    soil_force: FloatArray      # (F_x, F_y, F_z): shear + compaction resistance, normals
    soil_yaw_moment: float
    fluid_force: FloatArray     # (F_x, F_y, 0)
    fluid_yaw_torque: float
    tow_force: FloatArray       # riser force in the heading frame
    tow_yaw_moment: float
    velocity_body: FloatArray   # (u, v, 0)
    yaw_rate: float
    element_x: FloatArray       # body-frame position of each element
    element_y: FloatArray
    sinkage: FloatArray
    normal_force: FloatArray
    shear_force_long: FloatArray
    shear_force_lat: FloatArray


def drag_table(p: VehicleParams) -> DragTable | DirectionalDragTable:
    """The fluid-resistance table ``vehicle.drag_source`` selects: the handbook grid
    (``drag_table``) or CFD's translation and turning tables (``cfd_drag_table``,
    ``cfd_turning_table``); an empty path is the packaged one."""
    if p.drag_source == "cfd":
        translation, turning = default_cfd_paths()
        return DirectionalDragTable.from_csv(p.cfd_drag_table or translation,
                                             p.cfd_turning_table or turning)
    return DragTable.from_csv(p.drag_table or default_table_path())


class TrackedVehicle:
    """Seabed mining vehicle on sediment; advance it with ``step``."""

    MAX_SPEED = 20.0         # m/s: faster is a runaway
    MAX_YAW_RATE = 10.0      # rad/s
    MAX_TILT = 0.5           # rad of pitch or roll: beyond, the vehicle has tipped over
    NEWTON_TOLERANCE = 1e-4  # vertical equilibrium residual, fraction of the wet weight
    NEWTON_ITERATIONS = 60

    def __init__(
        self, params: VehicleParams, sediment: SedimentParams, *,
        x: float = 0.0, y: float = 0.0, yaw: float = 0.0, compiled: bool | None = None,
    ) -> None:
        """``compiled``: the step by ``vehicle_kernel.step_kernel`` or (False) by the numpy
        reference; None: as ``dsm_sim.kernels`` selects. Both settle the vehicle on the soil
        at construction with the numpy code."""
        self.compiled = kernels.compiled() if compiled is None else compiled
        self.params = params
        self.sediment = sediment
        p = params
        n_el = p.elements_per_track
        self._n = n_el
        self._modulus = sediment.modulus(p.track_width)
        self._tan_phi = sediment.tan_phi
        self._damping = sediment.shear_damping_time * sediment.initial_shear_slope
        self._link_area = p.contact_length / n_el * p.track_width
        self._m11, self._m22, self._m33 = p.inertia
        self.fluid = FluidResistance(drag_table(p), p.length, p.width, p.height,
                                     p.water_density)

        xi = station_distances(p.contact_length, n_el)
        self._half_gauge = 0.5 * p.track_gauge
        x_station = 0.5 * p.contact_length - xi
        ex = np.concatenate([x_station, x_station])
        ey = np.concatenate([np.full(n_el, self._half_gauge), np.full(n_el, -self._half_gauge)])
        self._x, self._y = ex, ey
        self._inv_xi_fwd = 1.0 / xi
        self._inv_xi_rev = 1.0 / (p.contact_length - xi)
        self._sink_map = np.column_stack([-np.ones_like(ex), ex, -ey])
        self._moment_map = np.column_stack([np.ones_like(ex), ey, ex, ex * ey, ex * ex, ey * ey])
        self._force_map = np.ascontiguousarray(self._moment_map[:, :3])
        self._shear_map = np.column_stack([np.ones_like(ex), ex, ey])
        self._rate = np.empty(2 * n_el)
        self._energy_pad = np.zeros((2, n_el + 1))
        self._b = np.empty((2, 2 * n_el))

        self._command = (0.0, 0.0)
        self.state = VehicleState(
            x=finite("x", x), y=finite("y", y), z=0.0, roll=0.0, pitch=0.0,
            yaw=finite("yaw", yaw), u=0.0, v=0.0, r=0.0, track_speed=(0.0, 0.0),
            j=np.zeros((2, 2 * n_el)), z_max=np.zeros(2 * n_el),
        )
        level_sinkage = (p.wet_weight / (2 * n_el * self._link_area * self._modulus)) ** (
            1.0 / sediment.n)
        self._tangent_floor = sediment.unloading_fraction * level_sinkage
        self._q = np.array([-level_sinkage, 0.0, 0.0])
        self._q_last = (float(self._q[0]), 0.0, 0.0)
        self._unloading = np.zeros(2 * n_el, dtype=bool)
        self._shear = np.zeros((2, 2 * n_el))
        self._tow_arm = _tilt(0.0, 0.0, p.tow_point)
        # initial static equilibrium on virgin soil under the wet weight alone
        self._area = self._link_area
        memory = self._solve_vertical(self._load_targets(0.0, 0.0, 0.0, 0.0, 0.0))
        self._compaction = (*self._compaction_resistance(memory), 0.0, 0.0)
        self._forces = (0.0,) * 11
        self.max_stable_dt = self._stable_dt()
        if self.compiled:
            self._compiled_arrays()

    # ----------------------------------------------------------------- inputs
    def set_track_command(self, left: float, right: float) -> None:
        """Commanded track speeds r_s omega (m/s); clamped to +-max_track_speed."""
        self._command = (finite("left track command", left),
                         finite("right track command", right))

    def step(
        self, dt: float, *, tow_force_world: ArrayLike | None = None,
        current_world: ArrayLike | None = None,
    ) -> None:
        """Advance by ``dt`` seconds under a world-frame tow force (N, acting at the tow
        point; None = 0) and a world-frame water current (m/s; its vertical component is
        ignored; None = still water)."""
        self._check_dt(dt)
        tfx, tfy, tfz = _vector3("tow_force_world", tow_force_world)
        cur_x, cur_y, _ = _vector3("current_world", current_world)
        if self.compiled:
            s = self._scalars
            status = vk.step_kernel(float(dt), *self._command, tfx, tfy, tfz, cur_x, cur_y, s,
                                    self._constants, self._elements, self._sink_map,
                                    self._unloading, *self._drag)
            self._after_compiled(status, tfz)
            return
        st = self.state
        p = self.params
        cy, sy = math.cos(st.yaw), math.sin(st.yaw)
        tow_x, tow_y = cy * tfx + sy * tfy, -sy * tfx + cy * tfy
        u, v, r = st.u, st.v, st.r

        # sprocket drives (lag and limits); the shear equations use the mid-step speed
        old_l, old_r = st.track_speed
        new_l = drive_step(old_l, self._command[0], dt, p.drive_time_constant,
                           p.max_track_speed, p.max_track_accel)
        new_r = drive_step(old_r, self._command[1], dt, p.drive_time_constant,
                           p.max_track_speed, p.max_track_accel)
        st.track_speed = (new_l, new_r)
        vt_l, vt_r = 0.5 * (old_l + new_l), 0.5 * (old_r + new_r)
        ground_l = u - r * self._half_gauge
        ground_r = u + r * self._half_gauge

        # soil renewal under the tracks, then sinkage / pitch / roll (eq. 1)
        self._renew_memory(ground_l * dt, ground_r * dt)
        fluid_x, fluid_y, fluid_n = self.fluid.forces(
            u - (cy * cur_x + sy * cur_y), v - (cy * cur_y - sy * cur_x), r)
        self._area = self._link_area * abs(math.cos(st.pitch) * math.cos(st.roll))
        memory = self._solve_vertical(self._load_targets(tow_x, tow_y, tfz, fluid_x, fluid_y))

        soil_x, soil_y, soil_n = self._shear_forces(memory, vt_l, vt_r, u, v, r, dt)

        res_l, res_r = self._compaction_resistance(memory)
        eps = p.resistance_speed_epsilon
        comp_l = -res_l * min(max(ground_l / eps, -1.0), 1.0)
        comp_r = -res_r * min(max(ground_r / eps, -1.0), 1.0)
        self._compaction = (res_l, res_r, comp_l, comp_r)
        comp_n = self._half_gauge * (comp_r - comp_l)
        tow_n = self._tow_arm[0] * tow_y - self._tow_arm[1] * tow_x
        force_x = soil_x + comp_l + comp_r + fluid_x + tow_x
        force_y = soil_y + fluid_y + tow_y
        moment = soil_n + comp_n + fluid_n + tow_n
        self._forces = (soil_x, soil_y, soil_n, comp_n, fluid_x, fluid_y, fluid_n,
                        tow_x, tow_y, tfz, tow_n)

        # rigid body in the plane, M nu' + C(nu) nu = tau, symplectic Euler
        m11, m22, m33 = self._m11, self._m22, self._m33
        u_new = u + dt * (force_x + m22 * v * r) / m11
        v_new = v + dt * (force_y - m11 * u * r) / m22
        r_new = r + dt * (moment - (m22 - m11) * u * v) / m33
        yaw_mid = st.yaw + 0.5 * dt * r_new
        cm, sm = math.cos(yaw_mid), math.sin(yaw_mid)
        st.x += dt * (cm * u_new - sm * v_new)
        st.y += dt * (sm * u_new + cm * v_new)
        st.yaw += dt * r_new
        st.u, st.v, st.r = u_new, v_new, r_new
        st.time += dt
        self.check_finite()

    # ---------------------------------------------------------------- outputs
    @property
    def pose(self) -> tuple[float, float, float, float, float, float]:
        """(x, y, z, roll, pitch, yaw) of the body origin, world frame."""
        st = self.state
        return (st.x, st.y, st.z, st.roll, st.pitch, st.yaw)

    @property
    def yaw_rate(self) -> float:
        return self.state.r

    @property
    def velocity_body(self) -> FloatArray:
        """(u, v, 0): heading-frame velocity (the body frame to first order in pitch, roll)."""
        return np.array([self.state.u, self.state.v, 0.0])

    @property
    def velocity_world(self) -> FloatArray:
        st = self.state
        cy, sy = math.cos(st.yaw), math.sin(st.yaw)
        return np.array([cy * st.u - sy * st.v, sy * st.u + cy * st.v, 0.0])

    def tow_point_world(self) -> FloatArray:
        """World position of the tow point."""
        st = self.state
        hx, hy, hz = _tilt(st.pitch, st.roll, self.params.tow_point)
        cy, sy = math.cos(st.yaw), math.sin(st.yaw)
        return np.array([st.x + cy * hx - sy * hy, st.y + sy * hx + cy * hy, st.z + hz])

    def tow_point_velocity_world(self) -> FloatArray:
        """World velocity of the tow point (planar motion; pitch and roll rates neglected)."""
        st = self.state
        hx, hy, _ = _tilt(st.pitch, st.roll, self.params.tow_point)
        vx, vy = st.u - st.r * hy, st.v + st.r * hx
        cy, sy = math.cos(st.yaw), math.sin(st.yaw)
        return np.array([cy * vx - sy * vy, sy * vx + cy * vy, 0.0])

    def track_outputs(self) -> tuple[TrackOutputs, TrackOutputs]:
        """The left and the right track's outputs of the last step (those of ``outputs``
        without the vehicle's totals and element arrays)."""
        area, compaction = self._contact()
        return self._tracks(self._pressure * area, compaction)

    def _contact(self) -> tuple[float, tuple[float, ...]]:
        """Contact area per element and the compaction terms (left and right resistance,
        their moments) of the last step."""
        if self.compiled:
            s = self._scalars
            return float(s[vk.AREA]), tuple(s[vk.COMPACTION:vk.COMPACTION + 4].tolist())
        return self._area, tuple(self._compaction)

    def _tracks(self, normal: FloatArray, compaction: tuple[float, ...]
                ) -> tuple[TrackOutputs, TrackOutputs]:
        """Both tracks' outputs from the elements' normal forces and the compaction terms."""
        st = self.state
        n_el = self._n
        long_f, lat_f = self._shear[0], self._shear[1]
        ground = (st.u - st.r * self._half_gauge, st.u + st.r * self._half_gauge)
        # per track (rows: sinkage, traction, lateral and normal force): one reduction
        sums = np.vstack((self._sinkage, long_f, lat_f, normal)).reshape(4, 2, n_el).sum(
            axis=2).tolist()
        tracks = []
        for k in range(2):
            speed = st.track_speed[k]
            tracks.append(TrackOutputs(
                track_speed=speed, sprocket_speed=speed / self.params.sprocket_radius,
                ground_speed=ground[k],
                slip=slip_ratio(speed, ground[k], self.params.slip_speed_epsilon),
                mean_sinkage=sums[0][k] / n_el, traction=sums[1][k], lateral_force=sums[2][k],
                normal_force=sums[3][k], compaction_resistance=compaction[k],
            ))
        return tracks[0], tracks[1]

    def outputs(self) -> VehicleOutputs:
        """Per-track and total forces of the last step (of the initial settling before any)."""
        st = self.state
        area, compaction = self._contact()
        normal = self._pressure * area
        left, right = self._tracks(normal, compaction)
        comp_l, comp_r = compaction[2], compaction[3]
        forces = (tuple(self._scalars[vk.FORCES:vk.COMPACTION].tolist()) if self.compiled
                  else self._forces)
        long_f, lat_f = self._shear[0], self._shear[1]
        (soil_x, soil_y, soil_n, comp_n, fluid_x, fluid_y, fluid_n,
         tow_x, tow_y, tow_z, tow_n) = forces
        return VehicleOutputs(
            left=left, right=right,
            soil_force=np.array([soil_x + comp_l + comp_r, soil_y, float(np.sum(normal))]),
            soil_yaw_moment=soil_n + comp_n,
            fluid_force=np.array([fluid_x, fluid_y, 0.0]), fluid_yaw_torque=fluid_n,
            tow_force=np.array([tow_x, tow_y, tow_z]), tow_yaw_moment=tow_n,
            velocity_body=self.velocity_body, yaw_rate=st.r,
            element_x=self._x.copy(), element_y=self._y.copy(),
            sinkage=self._sinkage.copy(), normal_force=normal,
            shear_force_long=long_f.copy(), shear_force_lat=lat_f.copy(),
        )

    def check_finite(self) -> None:
        """Raise PhysicsDivergenceError if the state is NaN / inf or has run away."""
        st = self.state
        if not math.isfinite(st.x + st.y + st.z + st.roll + st.pitch + st.yaw + st.u + st.v
                             + st.r):
            values = (st.x, st.y, st.z, st.roll, st.pitch, st.yaw, st.u, st.v, st.r)
            raise PhysicsDivergenceError(
                "vehicle", f"non-finite state at t={st.time:.3f} s: pose/velocity {values}")
        if math.hypot(st.u, st.v) > self.MAX_SPEED or abs(st.r) > self.MAX_YAW_RATE:
            raise PhysicsDivergenceError(
                "vehicle", f"runaway at t={st.time:.3f} s: u={st.u:.3g} m/s, "
                f"v={st.v:.3g} m/s, r={st.r:.3g} rad/s")
        if max(abs(st.pitch), abs(st.roll)) > self.MAX_TILT:
            raise PhysicsDivergenceError(
                "vehicle", f"tipped over at t={st.time:.3f} s: pitch={st.pitch:.3g} rad, "
                f"roll={st.roll:.3g} rad")
        if -st.z > self.params.height:
            raise PhysicsDivergenceError(
                "vehicle", f"sank deeper than its height at t={st.time:.3f} s: z={st.z:.3g} m")

    # ---------------------------------------------------------------- internals
    def _compiled_arrays(self) -> None:
        """The compiled step's arrays, from the settled state: scalars, constants and the
        per-element rows, which state.j, state.z_max, _sinkage, _pressure and _shear then
        view."""
        st = self.state
        p = self.params
        sed = self.sediment
        n_el = self._n
        s = self._scalars = np.zeros(vk.SCALARS)
        s[:vk.TIME + 1] = (st.x, st.y, st.z, st.roll, st.pitch, st.yaw, st.u, st.v, st.r,
                           *st.track_speed, st.time)
        s[vk.Q:vk.Q + 3] = self._q
        s[vk.Q_LAST:vk.Q_LAST + 3] = self._q_last
        s[vk.AREA] = self._area
        s[vk.FORCES:vk.COMPACTION] = self._forces
        s[vk.COMPACTION:vk.COMPACTION + 4] = self._compaction
        k = self._constants = np.empty(vk.CONSTANTS)
        tol = self.NEWTON_TOLERANCE * p.wet_weight
        for slot, value in (
            (vk.HALF_GAUGE, self._half_gauge), (vk.DRIVE_TIME, p.drive_time_constant),
            (vk.MAX_TRACK_SPEED, p.max_track_speed), (vk.MAX_TRACK_ACCEL, p.max_track_accel),
            (vk.LINK_AREA, self._link_area), (vk.MODULUS, self._modulus), (vk.SOIL_N, sed.n),
            (vk.FRACTION, sed.unloading_fraction), (vk.TANGENT_FLOOR, self._tangent_floor),
            (vk.FULL_CONTACT, sed.full_contact_pressure), (vk.COHESION, sed.c),
            (vk.TAN_PHI, self._tan_phi), (vk.K_OMEGA, sed.K_omega), (vk.K_R, sed.K_r),
            (vk.DAMPING, self._damping),
            (vk.COMPACTION_SCALE, p.track_width / (sed.n + 1.0)),
            (vk.RESISTANCE_EPS, p.resistance_speed_epsilon),
            (vk.M11, self._m11), (vk.M22, self._m22), (vk.M33, self._m33),
            (vk.WET_WEIGHT, p.wet_weight), (vk.CG_HEIGHT, p.cg_height), (vk.HEIGHT, p.height),
            (vk.TOW_X, p.tow_point[0]), (vk.TOW_Y, p.tow_point[1]),
            (vk.TOW_Z, p.tow_point[2]),
            (vk.DRAG_Q, 0.5 * self.fluid.water_density * self.fluid.height),
            (vk.LENGTH, self.fluid.length), (vk.WIDTH, self.fluid.width),
            (vk.TOL, tol), (vk.TOL_M, tol * 0.5 * p.contact_length),
            (vk.ITERATIONS, self.NEWTON_ITERATIONS), (vk.MAX_SPEED, self.MAX_SPEED),
            (vk.MAX_YAW_RATE, self.MAX_YAW_RATE), (vk.MAX_TILT, self.MAX_TILT),
        ):
            k[slot] = value
        e = self._elements = np.zeros((vk.ELEMENT_ROWS, 2 * n_el))
        e[vk.EX], e[vk.EY] = self._x, self._y
        e[vk.INV_XI_FWD, :n_el], e[vk.INV_XI_REV, :n_el] = self._inv_xi_fwd, self._inv_xi_rev
        e[vk.Z_MAX], e[vk.SINKAGE], e[vk.PRESSURE] = st.z_max, self._sinkage, self._pressure
        e[vk.J_LONG:vk.J_LAT + 1] = st.j
        st.j, st.z_max = e[vk.J_LONG:vk.J_LAT + 1], e[vk.Z_MAX]
        self._sinkage, self._pressure = e[vk.SINKAGE], e[vk.PRESSURE]
        self._shear = e[vk.SHEAR_LONG:vk.SHEAR_LAT + 1]
        table = self.fluid.table
        if isinstance(table, DirectionalDragTable):
            k[vk.DRAG_MODEL] = vk.DIRECTIONAL
            self._drag = (np.array(table.speeds), np.array(table.directions),
                          np.array([table.c_x, table.c_y, table.c_n]),
                          np.array(table.turn_rates), np.array(table.c_turn))
        else:
            k[vk.DRAG_MODEL] = vk.HANDBOOK
            self._drag = (np.array(table.speeds), np.array(table.turn_rates),
                          np.array([table.c_x, table.c_y, table.c_n]), np.zeros(1),
                          np.zeros(1))

    def advance(self, steps: int, dt: float, *, tow_force_world: np.ndarray,
                tow_force_target: ArrayLike, relax: float,
                current_world: ArrayLike | None = None) -> None:
        """``steps`` steps of ``dt`` under a tow force that lags behind a held target: before
        each step ``tow_force_world`` (updated in place) moves by ``relax`` of its gap to
        ``tow_force_target``, a first-order filter of the force the vehicle feels. The same
        as that loop of ``step``; compiled, one call for all of them."""
        if not self.compiled:
            for _ in range(steps):
                tow_force_world += relax * (np.asarray(tow_force_target) - tow_force_world)
                self.step(dt, tow_force_world=tow_force_world, current_world=current_world)
            return
        self._check_dt(dt)
        target = np.array(_vector3("tow_force_target", tow_force_target))
        _vector3("tow_force_world", tow_force_world)
        if not (isinstance(tow_force_world, np.ndarray) and tow_force_world.dtype == np.float64
                and tow_force_world.shape == (3,)):
            raise ParameterError("input 'tow_force_world' must be a float64 array of 3, "
                                 "updated in place")
        cur_x, cur_y, _ = _vector3("current_world", current_world)
        status = vk.advance_kernel(
            steps, float(dt), *self._command, tow_force_world, target, float(relax), cur_x,
            cur_y, self._scalars, self._constants, self._elements, self._sink_map,
            self._unloading, *self._drag)
        self._after_compiled(status, float(tow_force_world[2]))

    def _check_dt(self, dt: float) -> None:
        if not (isinstance(dt, (int, float)) and 0.0 < dt <= self.max_stable_dt):
            raise ParameterError(
                f"parameter 'dt' must be in (0, {self.max_stable_dt:.4g}] s "
                f"(stability limit of the soil shear stiffness), got {dt!r}")

    def _after_compiled(self, status: int, tfz: float) -> None:
        """The state of ``vehicle_kernel``'s scalars published after a compiled step; a
        failed step (``status``, under the vertical tow force ``tfz``) raises the numpy
        path's PhysicsDivergenceError."""
        s = self._scalars
        st = self.state
        (st.x, st.y, st.z, st.roll, st.pitch, st.yaw, st.u, st.v, st.r, left, right,
         st.time) = s[:vk.TIME + 1].tolist()
        st.track_speed = (left, right)
        if status == vk.CONVERGED:
            return
        if status == vk.LIFT_OFF:
            load = self.params.wet_weight - tfz
            raise PhysicsDivergenceError(
                "vehicle", f"lift-off at t={st.time:.3f} s: net downward load "
                f"{load:.4g} N <= 0")
        if status == vk.SINGULAR:
            raise PhysicsDivergenceError(
                "vehicle", f"vertical equilibrium singular at t={st.time:.3f} s (contact lost)")
        if status == vk.NOT_CONVERGED:
            raise PhysicsDivergenceError(
                "vehicle", f"no vertical equilibrium at t={st.time:.3f} s "
                f"(force residual {s[vk.RESIDUAL]:.3g} N after {self.NEWTON_ITERATIONS} "
                "iterations)")
        self.check_finite()

    def _stable_dt(self) -> float:
        """Step limit of the explicit body update against the soil shear stiffness at j = 0
        (the stiffest point of eqs. 2, 4), surge / sway and yaw, with the shear damping:
        omega dt <= 2 (sqrt(1 + zeta^2) - zeta), zeta = beta omega / 2."""
        sed = self.sediment
        slope = sed.initial_shear_slope
        strength = sed.c + self._tan_phi * float(np.max(self._pressure))
        k_lin = slope * strength * self._area * 2 * self._n
        k_yaw = slope * strength * self._area * float(np.sum(self._x ** 2 + self._y ** 2))
        omega = math.sqrt(max(k_lin / min(self._m11, self._m22), k_yaw / self._m33))
        zeta = 0.5 * sed.shear_damping_time * omega
        return 2.0 * (math.sqrt(1.0 + zeta * zeta) - zeta) / omega

    def _shear_forces(self, memory: SoilMemory, vt_l: float, vt_r: float, u: float, v: float,
                      r: float, dt: float) -> tuple[float, float, float]:
        """Shear displacements of eqs. (3), (5) over the step and the shear forces of eqs.
        (2), (4), the numpy reference of ``vehicle_kernel.shear_kernel``; their sums (F_x,
        F_y, yaw moment)."""
        n_el = self._n
        sed = self.sediment
        st = self.state
        # shear displacements, eqs. (3), (5), integrated exactly over the step
        rate = self._rate
        np.multiply(self._inv_xi_fwd if vt_l >= 0.0 else self._inv_xi_rev, abs(vt_l) * dt,
                    out=rate[:n_el])
        np.multiply(self._inv_xi_fwd if vt_r >= 0.0 else self._inv_xi_rev, abs(vt_r) * dt,
                    out=rate[n_el:])
        relax, weight = relaxation_factors(rate)
        b = self._b
        np.multiply(self._y, r * dt, out=b[0])
        b[0, :n_el] += (vt_l - u) * dt
        b[0, n_el:] += (vt_r - u) * dt
        np.multiply(self._x, r * dt, out=b[1])
        b[1] += v * dt
        b *= weight
        j = st.j
        b += j * relax  # b is now the step's change of j
        j += b

        # shear forces, eqs. (2), (4): Mohr-Coulomb strength times the hump curve
        contact = contact_share(self._pressure, memory, sed.full_contact_pressure)
        tau_area = peak_shear_stress(self._pressure, contact, sed.c, self._tan_phi)
        tau_area *= self._area
        shear = shear_stress_ratio(j, sed.K_omega, sed.K_r)
        shear *= np.sign(j)
        b *= self._damping / dt  # Kelvin-Voigt term beta k0 dj/dt (soil hysteresis)
        shear += b
        shear *= tau_area
        shear[1] *= -1.0
        self._shear = shear
        sums = shear @ self._shear_map
        soil_x, soil_y = float(sums[0, 0]), float(sums[1, 0])
        return soil_x, soil_y, float(sums[1, 1] - sums[0, 2])

    def _renew_memory(self, travel_l: float, travel_r: float) -> None:
        """Renew the soil memory z_max as the ground moves under the tracks, with the same
        first-order Eulerian approximation as eq. (3): dz_max/dt = -(|v| / x_i) z_max, x_i
        counted from the end where virgin soil enters (the front when driving forward)."""
        if travel_l == 0.0 and travel_r == 0.0:
            return
        n_el = self._n
        rate = self._rate
        np.multiply(self._inv_xi_fwd if travel_l >= 0.0 else self._inv_xi_rev, -abs(travel_l),
                    out=rate[:n_el])
        np.multiply(self._inv_xi_fwd if travel_r >= 0.0 else self._inv_xi_rev, -abs(travel_r),
                    out=rate[n_el:])
        np.exp(rate, out=rate)
        self.state.z_max *= rate

    def _load_targets(self, tow_x: float, tow_y: float, tow_z: float, fluid_x: float,
                      fluid_y: float) -> tuple[float, float, float]:
        """(sum F_n, sum F_n y_i, sum F_n x_i) that balance the external loads about the
        body origin: wet weight at the centre of gravity, tow force at the tow point and
        fluid force at mid-height (heading frame, start-of-step attitude). The load
        transfer from the body's own acceleration is left out (see doc/vehicle.md)."""
        st = self.state
        p = self.params
        arm = self._tow_arm = _tilt(st.pitch, st.roll, p.tow_point)
        # the centre of gravity and the centre of the box lie on the body z axis
        axis_x, axis_y, axis_z = _tilt(st.pitch, st.roll, (0.0, 0.0, 1.0))
        weight = p.wet_weight
        mid = 0.5 * p.height
        mx = (-weight * p.cg_height * axis_y + arm[1] * tow_z - arm[2] * tow_y
              - mid * axis_z * fluid_y)
        my = (weight * p.cg_height * axis_x + arm[2] * tow_x - arm[0] * tow_z
              + mid * axis_z * fluid_x)
        if weight - tow_z <= 0.0:
            raise PhysicsDivergenceError(
                "vehicle", f"lift-off at t={st.time:.3f} s: net downward load "
                f"{weight - tow_z:.4g} N <= 0")
        return (weight - tow_z, -mx, my)

    def _solve_vertical(self, target: tuple[float, float, float]) -> SoilMemory:
        """Sinkage, pitch and roll from force and moment equilibrium with the memory law
        of eq. (1): Newton on q = (z, sin pitch, cos pitch sin roll), element sinkage
        s_i = -z + q1 x_i - q2 y_i, with backtracking on the problem's convex potential.
        Sets pressures and sinkages, updates z_max and returns the memory used."""
        st = self.state
        sed = self.sediment
        memory = SoilMemory.of(st.z_max, self._modulus, sed.n, sed.unloading_fraction)
        tol = self.NEWTON_TOLERANCE * self.params.wet_weight
        tol_m = tol * 0.5 * self.params.contact_length
        q = self._q
        (z0, a0, b0), (z1, a1, b1) = self._q_last, q
        self._q_last = (z1, a1, b1)
        # first guess: damped extrapolation of the last two solutions, unless that is far
        # off (after a jump in the loads), then the last solution
        q[0], q[1], q[2] = 1.8 * z1 - 0.8 * z0, 1.8 * a1 - 0.8 * a0, 1.8 * b1 - 0.8 * b0
        res = self._residual(q, memory, target)
        if _norm(res, tol, tol_m) > 1e3:
            q[0], q[1], q[2] = z1, a1, b1
            res = self._residual(q, memory, target)
        # warm-start the active set: links that ended the last step unloading are taken to
        # stay on that branch (their memory has relaxed only slightly)
        warm = self._unloading if self._unloading.any() else None
        phi = math.nan
        for _ in range(self.NEWTON_ITERATIONS):
            r0, r1, r2 = res
            if abs(r0) < tol and abs(r1) < tol_m and abs(r2) < tol_m:
                break
            d0, d1, d2, dxy, dxx, dyy = self._jacobian_sums(memory, warm)
            warm = None
            # Jacobian rows: d(r0, r1, r2) / d(z, q1, q2)
            jac = ((-d0, d2, -d1), (-d1, dxy, -dyy), (-d2, dxx, -dxy))
            delta = np.array(_solve3(jac, (-r0, -r1, -r2), st.time))
            # Armijo backtracking on the convex potential of the problem
            if math.isnan(phi):
                phi = self._potential(q, memory, target)
            descent = -r0 * delta[0] + r2 * delta[1] - r1 * delta[2]
            step = 1.0
            while True:
                q_try = q + step * delta
                phi_try = self._potential(q_try, memory, target)
                if phi_try <= phi + 1e-4 * step * descent + 1e-13 * abs(phi) or step < 1e-3:
                    break
                step *= 0.5
            q[:] = q_try
            phi = phi_try
            res = self._residual(q, memory, target)
        else:
            raise PhysicsDivergenceError(
                "vehicle", f"no vertical equilibrium at t={st.time:.3f} s "
                f"(force residual {res[0]:.3g} N after {self.NEWTON_ITERATIONS} iterations)")
        sinkage = self._sinkage
        self._unloading = (sinkage < memory.z_max) & (sinkage > memory.z_low)
        # the new memory (memory.z_max is this same array; its p_at_max stays the old one,
        # which the contact share of this step needs)
        np.maximum(st.z_max, sinkage, out=st.z_max)
        st.z = float(q[0])
        st.pitch = math.asin(min(max(float(q[1]), -1.0), 1.0))
        st.roll = math.asin(min(max(float(q[2]) / math.cos(st.pitch), -1.0), 1.0))
        return memory

    def _residual(self, q: FloatArray, memory: SoilMemory, target: tuple[float, float, float]
                  ) -> tuple[float, float, float]:
        """Force / moment residual of the vertical equilibrium at q (sum F_n - load, sum
        F_n y_i, sum F_n x_i against their targets). Leaves sinkage and pressure in
        self._sinkage, self._pressure."""
        s = self._sink_map @ q
        self._sinkage = s
        self._pressure = memory_pressure(s, memory, self._modulus, self.sediment.n)
        f0, f1, f2 = self._pressure @ self._force_map
        area = self._area
        return (area * f0 - target[0], area * f1 - target[1], area * f2 - target[2])

    def _jacobian_sums(self, memory: SoilMemory, unloading: NDArray[np.bool_] | None
                       ) -> FloatArray:
        """Sums of dF_n/ds times (1, y, x, xy, x^2, y^2) at the last residual's sinkage;
        links flagged ``unloading`` use the unloading slope."""
        slope = memory_slope(self._sinkage, memory, self._modulus, self.sediment.n,
                             self._tangent_floor)
        if unloading is not None:
            slope = np.where(unloading, memory.unload_slope, slope)
        return (slope @ self._moment_map) * self._area

    def _potential(self, q: FloatArray, memory: SoilMemory,
                   target: tuple[float, float, float]) -> float:
        """Convex potential whose gradient in q is the (signed, permuted) residual."""
        energy = memory_energy(self._sink_map @ q, memory, self._modulus, self.sediment.n)
        return (self._area * float(energy.sum()) + target[0] * q[0] - target[2] * q[1]
                + target[1] * q[2])

    def _compaction_resistance(self, memory: SoilMemory) -> tuple[float, float]:
        """Per-track compaction (rut-making) resistance, Bekker: b times the work per unit
        area to press the soil from its entry state to its memory z_max, summed over the
        rises of the memory profile along the track (b k z^(n+1) / (n+1) when level).
        The work k z^(n+1) / (n+1) is formed as p(z_max) z_max / (n+1), with p(z_max) the
        larger of this step's pressure and the pressure at the old memory."""
        scale = self.params.track_width / (self.sediment.n + 1.0)
        pad = self._energy_pad
        rows = pad[:, 1:]
        np.maximum(self._pressure.reshape(2, self._n), memory.p_at_max.reshape(2, self._n),
                   out=rows)
        rows *= self.state.z_max.reshape(2, self._n)
        rises = rows - pad[:, :-1]
        np.maximum(rises, 0.0, out=rises)
        total = rises.sum(axis=1)
        return scale * float(total[0]), scale * float(total[1])


def _norm(res: tuple[float, float, float], tol: float, tol_m: float) -> float:
    return abs(res[0]) / tol + (abs(res[1]) + abs(res[2])) / tol_m


def _tilt(pitch: float, roll: float, point: tuple[float, float, float]
          ) -> tuple[float, float, float]:
    """Body point in the heading frame: Ry(pitch) Rx(roll) point."""
    a, b, c = point
    cp, sp, cr, sr = math.cos(pitch), math.sin(pitch), math.cos(roll), math.sin(roll)
    up = b * sr + c * cr
    return (a * cp + up * sp, b * cr - c * sr, -a * sp + up * cp)


def _solve3(m: tuple[tuple[float, float, float], ...], rhs: tuple[float, float, float],
            time: float) -> tuple[float, float, float]:
    """Cramer's rule for a 3 x 3 system."""
    (a, b, c), (d, e, f), (g, h, i) = m
    co0, co1, co2 = e * i - f * h, f * g - d * i, d * h - e * g
    det = a * co0 + b * co1 + c * co2
    if det == 0.0 or not math.isfinite(det):
        raise PhysicsDivergenceError(
            "vehicle", f"vertical equilibrium singular at t={time:.3f} s (contact lost)")
    r0, r1, r2 = rhs
    x0 = (r0 * co0 + b * (f * r2 - r1 * i) + c * (r1 * h - e * r2)) / det
    x1 = (a * (r1 * i - f * r2) + r0 * co1 + c * (d * r2 - r1 * g)) / det
    x2 = (a * (e * r2 - r1 * h) + b * (r1 * g - d * r2) + r0 * co2) / det
    return x0, x1, x2


def _vector3(name: str, value: ArrayLike | None) -> tuple[float, float, float]:
    """Three finite floats from an optional 3-vector input (None = zero)."""
    if value is None:
        return 0.0, 0.0, 0.0
    try:
        # a 1-d array's tolist: its numbers as Python objects, at a third of the unpacking cost
        items = value.tolist() if isinstance(value, np.ndarray) and value.ndim == 1 else value
        x, y, z = items  # type: ignore[misc]
        x, y, z = float(x), float(y), float(z)
    except (TypeError, ValueError):
        raise ParameterError(f"input '{name}' must be 3 finite numbers, got {value!r}") from None
    if not (math.isfinite(x) and math.isfinite(y) and math.isfinite(z)):
        raise ParameterError(f"input '{name}' must be 3 finite numbers, got {value!r}")
    return x, y, z
