"""The lifting system of Table 1 as one DEM chain: vessel hang-off (ball joint), 900 m rigid
riser, lift pump, buffer, 300 m flexible riser with buoyancy modules, vehicle tow point
(ball joint). World frame ENU, z up, sea surface z = 0."""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property

import numpy as np

from dsm_sim.errors import PhysicsDivergenceError
from dsm_sim.riser.bodies import add_module, buffer_body, pipe_bodies, pump_body
from dsm_sim.riser.chain import (
    BodyTable,
    ChainForces,
    ChainModel,
    ChainState,
    EndJoint,
    EndMotion,
)
from dsm_sim.riser.connector import ConnectorTable
from dsm_sim.riser.integrator import ThetaIntegrator
from dsm_sim.riser.loads import CurrentProfile, SeabedContact, SeaState
from dsm_sim.riser.module_drag import module_drag_coefficients
from dsm_sim.riser.params import RiserParams
from dsm_sim.riser.rotation import frame_from_axis, quaternion_xyzw, transported_frames
from dsm_sim.riser.statics import Memo, solve_static
from dsm_sim.riser.step_kernel import (
    output_geometry_kernel,
    state_sum_kernel,
    worst_gap_kernel,
)
from dsm_sim.riser.stress import RiserStresses, StressModel
from dsm_sim.validation import ParameterError
from dsm_sim.waves import WaveField

# rad a body may turn before its connectors' blocks are recomputed, at most, in waves
WAVE_ROTATION_LIMIT = 0.001


@dataclass
class RiserOutputs:
    """The riser's state after the last step (world frame, SI).

    positions / orientations: body centres (n, 3) and quaternions (n, 4) x, y, z, w;
    rotations (n, 3, 3) the same orientations as matrices (columns: body axes, x along the
    riser towards the vehicle); joint_positions (n + 1, 3) from the hang-off to the tow point;
    arc_length (n + 1) unstretched distance of each joint from the hang-off; tension (n + 1)
    axial force at each joint (positive in tension), the effective tension (stress.py: the
    bodies carry their wet weight); stresses the wall tension, bending, von Mises stress and
    hose bend radius at the joints with their limits (``stress.RiserStresses``);
    top_force / vehicle_force
    the forces of the riser on the vessel / vehicle; rigid_angle the angle of the chord
    hang-off -> buffer centre from vertical, rigid_max_tilt the largest tilt of a rigid
    element, top_angle the tilt of the top element (rad).
    """

    time: float
    positions: np.ndarray
    rotations: np.ndarray
    joint_positions: np.ndarray
    arc_length: np.ndarray
    tension: np.ndarray
    top_tension: float
    top_force: np.ndarray
    vehicle_force: np.ndarray
    buffer_position: np.ndarray
    buffer_orientation: np.ndarray
    module_positions: np.ndarray
    rigid_angle: float
    rigid_max_tilt: float
    top_angle: float
    stresses: RiserStresses

    @property
    def orientations(self) -> np.ndarray:
        return quaternion_xyzw(self.rotations)

    @property
    def effective_tension(self) -> np.ndarray:
        """The axial force ``tension``: T_e = T_w - p_i A_i + p_e A_e (stress.py)."""
        return self.tension


@dataclass
class RiserSamples:
    """The riser's outputs at successive samples, a row each, as ``RiserSystem.sample``
    writes them (``RiserOutputs``' fields of the same names: tension (effective, at the
    joints), bending_moment, utilisation (the steel pipe's von Mises / allowable),
    hose_bend_radius, top_tension, rigid_angle, buffer_position, module_positions;
    vehicle_force its ``vehicle_force``); joint_positions (n + 1, 3) those of the last
    sample."""

    tension: np.ndarray
    bending_moment: np.ndarray
    utilisation: np.ndarray
    hose_bend_radius: np.ndarray
    top_tension: np.ndarray
    rigid_angle: np.ndarray
    buffer_position: np.ndarray
    module_positions: np.ndarray
    vehicle_force: np.ndarray
    joint_positions: np.ndarray
    _axes: np.ndarray
    _stresses: RiserStresses  # of the last sample: the arrays ``sample`` does not keep


def _vector(name: str, value: object) -> np.ndarray:
    arr = np.asarray(value, dtype=float)
    if arr.shape == (3,):
        x, y, z = arr.tolist()
        if math.isfinite(x) and math.isfinite(y) and math.isfinite(z):
            return arr
    raise ParameterError(f"'{name}' must be a finite 3-vector, got {value!r}")


def _tilt_of(downward: float) -> float:
    """Angle from the downward vertical of a unit axis whose downward component is given."""
    return math.acos(min(max(downward, -1.0), 1.0))


class RiserSystem:
    """Table-1 riser: build, static equilibrium, dynamics, outputs."""

    def __init__(self, params: RiserParams) -> None:
        if not isinstance(params, RiserParams):
            raise ParameterError(f"'params' must be RiserParams, got {type(params).__name__}")
        self.params = params
        p = params
        rigid, flex = p.rigid, p.flexible
        n_r, n_f = rigid.n_elements, flex.n_elements
        hose = pipe_bodies(flex, p.ocean, p.slurry)
        self.module_hosts = [min(int(m.arc_position // flex.element_length), n_f - 1)
                             for m in p.modules]
        drags = module_drag_coefficients(p.modules, p.module_drag)
        for module, host, drag in zip(p.modules, self.module_hosts, drags, strict=True):
            hose = add_module(hose, host, module, p.ocean, drag)
        bodies = BodyTable.concatenate([
            pipe_bodies(rigid, p.ocean, p.slurry), pump_body(p.pump, p.ocean),
            buffer_body(p.buffer, p.ocean), hose,
        ])
        self.lengths = np.concatenate([
            np.full(n_r, rigid.element_length), [p.pump.length, p.buffer.height],
            np.full(n_f, flex.element_length),
        ])
        self._gap_limits = 0.25 * self.lengths[:-1]  # a connector open wider is torn apart
        self.rigid_slice = slice(0, n_r)
        self.pump_index = n_r
        self.buffer_index = n_r + 1
        self.flexible_slice = slice(n_r + 2, n_r + 2 + n_f)
        self._module_index = np.array([n_r + 2 + host for host in self.module_hosts], dtype=int)
        self._half_lengths = 0.5 * self.lengths[:, None]

        k_r, c_r = rigid.stiffness(), rigid.damping()
        k_f, c_f = flex.stiffness(), flex.damping()
        n_c = len(self.lengths) - 1
        stiffness = np.array([k_r] * (n_r + 1) + [k_f] * (n_c - n_r - 1))
        damping = np.array([c_r] * (n_r + 1) + [c_f] * (n_c - n_r - 1))
        half = 0.5 * self.lengths
        anchor_prev = np.zeros((n_c, 3))
        anchor_next = np.zeros((n_c, 3))
        anchor_prev[:, 0] = half[:-1]
        anchor_next[:, 0] = -half[1:]
        connectors = ConnectorTable(stiffness, damping, anchor_prev, anchor_next)
        # End joints, isotropic springs: ball joints. The hang-off is a connector to a
        # zero-length body, the half element's axial stiffness 2 EA / l (and damping); it also
        # holds the riser in twist (2 GJ / l about the vertical): without it the whole string
        # would be free to spin about its own axis. The tow joint has its own, softer spring
        # (riser.tow_joint, riser.md): 2 EA / l of the hose (3.6e7 N/m) on the swaying last
        # body rang against the reused iteration matrix.
        top = EndJoint(np.array([-half[0], 0.0, 0.0]), 2.0 * k_r[0], 2.0 * c_r[0],
                       rotational_stiffness=np.array([2.0 * k_r[3], 0.0, 0.0]),
                       rotational_damping=np.array([2.0 * c_r[3], 0.0, 0.0]),
                       reference=frame_from_axis(np.array([0.0, 0.0, -1.0])))
        bottom = EndJoint(np.array([half[-1], 0.0, 0.0]), p.tow_joint.stiffness,
                          p.tow_joint.damping)
        o = p.ocean
        sea = SeaState(
            CurrentProfile(o.current_base, o.current_amplitude, o.current_exponent,
                           o.water_depth, o.current_direction_deg),
            WaveField.from_params(o.waves, o.water_depth, o.gravity),
        )
        reaction = self.pump_index if p.slurry.friction_reaction == "pump" else None
        self.model = ChainModel(bodies, connectors, sea, top, bottom, self._seabed(),
                                friction_reaction=reaction)
        rotation = p.integrator.jacobian_rotation
        if sea.wave is not None:  # a vessel heaving in waves rings a laxer matrix (riser.md)
            rotation = min(rotation, WAVE_ROTATION_LIMIT)
        # in waves, where the matrix is refreshed on every other step, the connectors'
        # blocks in closed form (calm water keeps the differences, and its bits)
        self.integrator = ThetaIntegrator(self.model, p.integrator.theta,
                                          p.integrator.jacobian_interval, rotation,
                                          closed_form=sea.wave is not None)
        self.arc_length = np.concatenate([[0.0], np.cumsum(self.lengths)])
        self.state: ChainState | None = None
        self.static_iterations = 0
        self.time = 0.0
        self._top: EndMotion | None = None
        self._bottom: EndMotion | None = None

    def _seabed(self) -> SeabedContact | None:
        """The seabed under every body: clearance the outer radius (a module's on its host)."""
        p = self.params
        if p.ocean.seabed_stiffness == 0.0:
            return None
        n_r, n_f = p.rigid.n_elements, p.flexible.n_elements
        clearance = np.concatenate([
            np.full(n_r, 0.5 * p.rigid.outer_diameter),
            [0.5 * p.pump.diameter, 0.5 * max(p.buffer.width, p.buffer.breadth)],
            np.full(n_f, 0.5 * p.flexible.outer_diameter),
        ])
        for module, host in zip(p.modules, self.module_hosts, strict=True):
            k = self.flexible_slice.start + host
            clearance[k] = max(clearance[k], 0.5 * module.diameter)
        return SeabedContact(-p.ocean.water_depth, p.ocean.seabed_stiffness * self.lengths,
                             p.ocean.seabed_damping * self.lengths, clearance)

    # -- initial shape and statics ----------------------------------------------------------
    def initial_shape(self, vessel_position: np.ndarray, tow_position: np.ndarray) -> ChainState:
        """A first guess: rigid riser, pump and buffer hanging vertically from the vessel, the
        hose as one sine wave (sag, then hump) of its own length to the tow point."""
        n_top = self.flexible_slice.start
        joints = np.empty((len(self.lengths) + 1, 3))
        joints[: n_top + 1] = vessel_position - np.outer(self.arc_length[: n_top + 1],
                                                         [0.0, 0.0, 1.0])
        start = joints[n_top]
        hose_arc = self.arc_length[n_top:] - self.arc_length[n_top]
        joints[n_top:] = _wave_curve(start, tow_position, hose_arc)
        return self.state_from_joints(joints)

    def state_from_joints(self, joints: np.ndarray) -> ChainState:
        """A state at rest whose joints (n + 1, 3) are the given points."""
        centres = 0.5 * (joints[:-1] + joints[1:])
        zeros = np.zeros_like(centres)
        return ChainState(centres, transported_frames(joints[1:] - joints[:-1]), zeros,
                          zeros.copy())

    def solve_static(self, vessel_position: np.ndarray, tow_position: np.ndarray,
                     memo: Memo | None = None, *, method: str = "relaxation",
                     start: ChainState | None = None) -> None:
        """Static equilibrium (current, no waves) for the given hang-off and tow points,
        starting from ``start`` if given, else from the current state if there is one, else
        from ``initial_shape``. ``memo``: a caching decorator (as dsm_runtime.startup_cache
        gives) for the solution. ``method``: ``statics.solve_static``'s, "continuation" at
        about a quarter of the default's cost (another point within the same tolerance).
        ``start``: e.g. the equilibrium of another current for the same hang-off and tow
        points, which a study's cases can share (a case's solution then depends on the
        start it is given, not on which case ran before)."""
        vp = _vector("vessel_position", vessel_position)
        tp = _vector("tow_position", tow_position)
        self._top, self._bottom = EndMotion(vp), EndMotion(tp)
        if start is not None:
            if start.position.shape != (self.model.n_bodies, 3):
                raise ParameterError(f"'start' must be a state of {self.model.n_bodies} "
                                     f"bodies, got {start.position.shape[0]}")
            guess = start
        else:
            guess = self.state if self.state is not None else self.initial_shape(vp, tp)
        solve = solve_static if memo is None else memo(solve_static)
        result = solve(self.model, guess, self._top, self._bottom,
                       tolerance=self.params.integrator.static_tolerance,
                       max_iterations=self.params.integrator.static_max_iterations,
                       method=method)
        self.state = result.state
        self.static_iterations = result.iterations
        self.integrator.reset()
        self.check_finite()

    # -- dynamics -----------------------------------------------------------------------------
    def step(self, dt: float, *, vessel_position: np.ndarray, vessel_velocity: np.ndarray,
             tow_position: np.ndarray, tow_velocity: np.ndarray, t: float) -> None:
        """Advance from time t to t + dt. The boundary arguments are the hang-off and tow-point
        states at the end of the step (t + dt); those at t are kept from the previous call."""
        if self.state is None:
            raise RuntimeError("RiserSystem.step called before solve_static")
        top = EndMotion(_vector("vessel_position", vessel_position),
                        _vector("vessel_velocity", vessel_velocity))
        bottom = EndMotion(_vector("tow_position", tow_position),
                           _vector("tow_velocity", tow_velocity))
        self.state = self.integrator.step(self.state, float(dt), float(t),
                                          (self._top, self._bottom), (top, bottom))
        self._top, self._bottom = top, bottom
        self.time = float(t) + float(dt)

    def check_finite(self) -> None:
        """Raise PhysicsDivergenceError('riser', ...) on non-finite or torn-apart states
        (compiled: the tests by ``step_kernel.state_sum_kernel`` and ``worst_gap_kernel``)."""
        if self.state is None:
            return
        s = self.state
        # a sum is finite only if every term is: one test, then the name of the culprit
        compiled = self.model.compiled
        if compiled:  # one memory layout for the kernels
            position, rotation, velocity, rate = (np.ascontiguousarray(a) for a in (
                s.position, s.rotation, s.velocity, s.angular_velocity))
            total = state_sum_kernel(position, rotation, velocity, rate)
        else:
            total = float(s.position.sum() + s.rotation.sum() + s.velocity.sum()
                          + s.angular_velocity.sum())
        if not math.isfinite(total):
            for name in ("position", "rotation", "velocity", "angular_velocity"):
                if not np.all(np.isfinite(getattr(s, name))):
                    raise PhysicsDivergenceError("riser", f"non-finite {name}")
            raise PhysicsDivergenceError("riser", "state beyond the floating-point range")
        forces = self.integrator.forces(s, self.time, self._top, self._bottom)
        if compiled:
            c = self.model.connectors
            worst, largest, loads = worst_gap_kernel(position, rotation, c.anchor_prev,
                                                     c.anchor_next, self._gap_limits,
                                                     forces.generalized)
        else:
            ratio = self.model.joint_gaps(s) / self._gap_limits
            worst = int(np.argmax(ratio))
            largest, loads = float(ratio[worst]), float(forces.generalized.sum())
        if largest > 1.0:
            gap = largest * self._gap_limits[worst]
            raise PhysicsDivergenceError("riser", f"connector {worst} opened by {gap:.3g} m")
        if not math.isfinite(loads):
            raise PhysicsDivergenceError("riser", "non-finite loads")

    # -- outputs ------------------------------------------------------------------------------
    def vehicle_force(self) -> np.ndarray:
        """Force of the riser on the vehicle (world frame, N) from the loads cached at the end
        of the last step: the one output the coupling needs every step."""
        if self.state is None:
            raise RuntimeError("RiserSystem.vehicle_force called before solve_static")
        forces = self.integrator.forces(self.state, self.time, self._top, self._bottom)
        return forces.bottom_force.copy()

    @cached_property
    def stress_model(self) -> StressModel:
        """Sections, pressures and limits of the stresses in ``outputs``."""
        return StressModel(self.params, self.lengths)

    def outputs(self) -> RiserOutputs:
        """The outputs of the last step (its cached loads); compiled, the geometry by
        ``step_kernel.output_geometry_kernel``."""
        s, forces = self._last_step("outputs")
        n = len(self.lengths)
        joints, axes, tension = np.empty((n + 1, 3)), np.empty((n, 3)), np.empty(n + 1)
        top_tension, highest, chord, stresses = self._evaluate(s, forces, joints, axes,
                                                               tension)
        return RiserOutputs(
            time=self.time,
            positions=s.position.copy(),
            rotations=s.rotation.copy(),
            joint_positions=joints,
            arc_length=self.arc_length.copy(),
            tension=tension,
            top_tension=top_tension,
            top_force=forces.top_force.copy(),
            vehicle_force=forces.bottom_force.copy(),
            buffer_position=s.position[self.buffer_index].copy(),
            buffer_orientation=quaternion_xyzw(s.rotation[self.buffer_index]),
            module_positions=s.position[self._module_index],
            rigid_angle=_tilt_of(chord),
            # the largest tilt is that of the least downward axis
            rigid_max_tilt=_tilt_of(-highest),
            top_angle=_tilt_of(-axes[0, 2]),
            stresses=stresses,
        )

    def samples(self, count: int) -> RiserSamples:
        """Rows for ``count`` samples of ``sample``."""
        n, stress = len(self.lengths), self.stress_model
        return RiserSamples(
            tension=np.empty((count, n + 1)), bending_moment=np.empty((count, n + 1)),
            utilisation=np.empty((count, stress.pipe_joints)),
            hose_bend_radius=np.empty((count, n + 1 - stress.hose_start)),
            top_tension=np.empty(count), rigid_angle=np.empty(count),
            buffer_position=np.empty((count, 3)),
            module_positions=np.empty((count, len(self._module_index), 3)),
            vehicle_force=np.empty((count, 3)), joint_positions=np.empty((n + 1, 3)),
            _axes=np.empty((n, 3)), _stresses=stress.empty())

    def sample(self, samples: RiserSamples, row: int) -> None:
        """Row ``row`` of ``samples``: of the outputs of the last step, what a study records,
        the same numbers as ``outputs`` gives, without copying the state;
        ``samples.joint_positions`` this sample's joints."""
        s, forces = self._last_step("sample")
        spare = samples._stresses  # the stresses a study does not record: written over
        stresses = RiserStresses(spare.wall_tension, samples.bending_moment[row],
                                 spare.curvature, spare.von_mises, samples.utilisation[row],
                                 samples.hose_bend_radius[row], spare.von_mises_allowable,
                                 spare.hose_minimum_bend_radius)
        top_tension, _, chord, _ = self._evaluate(s, forces, samples.joint_positions,
                                                  samples._axes, samples.tension[row],
                                                  stresses)
        samples.top_tension[row] = top_tension
        samples.rigid_angle[row] = _tilt_of(chord)
        samples.buffer_position[row] = s.position[self.buffer_index]
        samples.module_positions[row] = s.position[self._module_index]
        samples.vehicle_force[row] = forces.bottom_force

    def _last_step(self, caller: str) -> tuple[ChainState, ChainForces]:
        """The state and the loads cached at the end of the last step."""
        if self.state is None:
            raise RuntimeError(f"RiserSystem.{caller} called before solve_static")
        return self.state, self.integrator.forces(self.state, self.time, self._top,
                                                  self._bottom)

    def _evaluate(self, s: ChainState, forces: ChainForces, joints: np.ndarray,
                  axes: np.ndarray, tension: np.ndarray, stresses: RiserStresses | None = None
                  ) -> tuple[float, float, float, RiserStresses]:
        """The joints, body axes and tensions of ``outputs`` into the arrays given and its
        stresses (into ``stresses`` if given); returns the top tension, the largest vertical
        component of a rigid element's axis, the cosine of the rigid riser's chord with the
        downward vertical and the stresses."""
        if self.model.compiled:
            top_tension, highest, chord = output_geometry_kernel(
                np.ascontiguousarray(s.position), np.ascontiguousarray(s.rotation),
                self._half_lengths, forces.tension, forces.top_force, forces.bottom_force,
                self.rigid_slice.stop, self.buffer_index, joints, axes, tension)
        else:
            top_tension, highest, chord = self._output_geometry(s, forces, joints, tension)
            axes[:] = s.rotation[:, :, 0]
        return top_tension, highest, chord, self.stress_model.evaluate(
            joints[:, 2], tension, forces.connector_local_moment, axes, stresses)

    def _output_geometry(self, s: ChainState, forces: ChainForces, joints: np.ndarray,
                         tension: np.ndarray) -> tuple[float, float, float]:
        """``step_kernel.output_geometry_kernel`` in numpy (its reference)."""
        axis = s.rotation[:, :, 0]
        offset = self._half_lengths * axis
        np.subtract(s.position, offset, out=joints[:-1])
        np.add(s.position[-1], offset[-1], out=joints[-1])
        top, bottom = forces.top_force.tolist(), forces.bottom_force.tolist()
        first, last = axis[0].tolist(), axis[-1].tolist()
        tension[1:-1] = forces.tension
        tension[0] = top[0] * first[0] + top[1] * first[1] + top[2] * first[2]
        tension[-1] = -(bottom[0] * last[0] + bottom[1] * last[1] + bottom[2] * last[2])
        cx, cy, cz = (s.position[self.buffer_index] - joints[0]).tolist()
        return (math.sqrt(top[0] * top[0] + top[1] * top[1] + top[2] * top[2]),
                float(axis[self.rigid_slice, 2].max()),
                -cz / math.sqrt(cx * cx + cy * cy + cz * cz))


def _wave_curve(start: np.ndarray, end: np.ndarray, arc: np.ndarray) -> np.ndarray:
    """Points at arc lengths ``arc`` (0..L) on start + s (end - start) - A sin(2 pi s) n, with n
    the upward normal of the chord in its vertical plane and A such that the length is L."""
    chord = end - start
    length = arc[-1]
    horizontal = chord.copy()
    horizontal[2] = 0.0
    h_norm = np.linalg.norm(horizontal)
    e_h = horizontal / h_norm if h_norm > 1e-9 else np.array([1.0, 0.0, 0.0])
    normal = np.array([0.0, 0.0, 1.0]) - (chord[2] / max(chord @ chord, 1e-300)) * chord \
        if np.linalg.norm(chord) > 1e-9 else np.array([0.0, 0.0, 1.0])
    if np.linalg.norm(normal) < 1e-9:
        normal = e_h
    normal = normal / np.linalg.norm(normal)
    s = np.linspace(0.0, 1.0, 4001)
    line, wave = start + np.outer(s, chord), np.sin(2 * np.pi * s)

    def curve(amplitude: float) -> np.ndarray:
        return line - np.outer(amplitude * wave, normal)

    def curve_length(amplitude: float) -> float:
        return float(np.sum(np.linalg.norm(np.diff(curve(amplitude), axis=0), axis=1)))

    if curve_length(0.0) >= length:
        raise ParameterError(
            f"'tow_position' is {np.linalg.norm(chord):.1f} m from the buffer, farther than the "
            f"flexible riser's length {length:.1f} m")
    lo, hi = 0.0, length
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if curve_length(mid) < length else (lo, mid)
    pts = curve(0.5 * (lo + hi))
    cum = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(pts, axis=0), axis=1))])
    cum *= length / cum[-1]
    return np.stack([np.interp(arc, cum, pts[:, i]) for i in range(3)], axis=1)
