"""The Table-1 lifting system: static saddle shape, global equilibrium, dynamics, outputs."""

import numpy as np
import pytest

from dsm_sim.errors import PhysicsDivergenceError
from dsm_sim.riser import RiserParams, RiserSystem
from dsm_sim.riser.loads import CurrentProfile, morison_drag
from dsm_sim.validation import ParameterError

VESSEL = np.array([0.0, 0.0, 0.0])
TOW = np.array([100.0, 0.0, -998.5])
TOL = 0.05  # N, static residual per body and DOF


# modules at 180/200 m keep the whole hose off the seabed (riser.md, layouts): no seabed
# reaction enters the balance below (the default 210/230 m rests ~40 m of the sag bend on it)
OFF_SEABED = [{"arc_position": 180.0}, {"arc_position": 200.0}]


@pytest.fixture(scope="module")
def static_system():
    system = RiserSystem(RiserParams.from_dict({"integrator": {"static_tolerance": TOL},
                                                "modules": OFF_SEABED}))
    system.solve_static(VESSEL, TOW)
    return system


def test_static_shape_is_a_saddle_above_the_seabed(static_system):
    s = static_system
    out = s.outputs()
    hose = out.positions[s.flexible_slice]
    z = hose[:, 2]
    assert np.all(z > -1000.0)
    low = int(np.argmin(z[: s.module_hosts[0]]))
    # from the buffer down into a sag, up over the modules, down to the vehicle
    assert z[low] < out.buffer_position[2] - 20.0
    assert np.all(out.module_positions[:, 2] > z[low] + 30.0)
    assert z[-1] < out.module_positions[1, 2] - 30.0
    assert out.buffer_position[2] == pytest.approx(-909.6, abs=0.5)
    assert np.degrees(out.rigid_angle) < 2.0


def test_static_loads_balance_the_external_loads(static_system):
    """Riser on vessel + riser on vehicle = the sum of all external loads on the riser (wet
    weight, current drag of eq. 9, slurry friction of eq. 10 and its reaction along the
    pump's axis): the connectors are internal."""
    s = static_system
    out = s.outputs()
    b = s.model.bodies
    st = s.state
    axis = st.rotation[:, :, 0]
    current = CurrentProfile(depth=1000.0).velocity(st.position[:, 2])
    external = morison_drag(current, axis, b.drag_normal, b.drag_axial)
    external[:, 2] -= b.wet_weight
    friction = b.axial_load[:, None] * axis
    pump_axis = axis[s.pump_index]
    external -= friction
    external[s.pump_index] += (friction.sum(axis=0) @ pump_axis) * pump_axis
    total = external.sum(axis=0)
    # each body's force residual is below TOL: their sum bounds the imbalance
    assert np.allclose(out.top_force + out.vehicle_force, total, rtol=0, atol=b.count * TOL)
    assert abs(total[2]) > 6e5
    assert out.tension[0] == pytest.approx(out.top_tension, rel=1e-3)
    assert np.all(out.tension[s.rigid_slice] > 0.0)


def _still_water(reaction: str) -> RiserParams:
    return RiserParams.from_dict({
        "ocean": {"current_base": 0.0, "current_amplitude": 0.0},
        "slurry": {"friction_reaction": reaction},
        "integrator": {"static_tolerance": TOL},
        "modules": OFF_SEABED,
    })


def test_the_pump_takes_the_reaction_of_the_slurry_friction():
    """In still water the statics hold the weights alone: with the pump's reaction the
    vertical riser on vessel + riser on vehicle is the sum of the wet weights (modules' net
    buoyancy included), no net friction along the (vertical) riser; without it (the paper's
    way) the eq.-(10) friction of every pipe element lifts the riser, and the top carries
    less by its vertical sum."""
    pumped, paper = RiserSystem(_still_water("pump")), RiserSystem(_still_water("none"))
    for system in (pumped, paper):
        system.solve_static(VESSEL, TOW)
    b = pumped.model.bodies
    assert pumped.model.friction_reaction == pumped.pump_index
    weight = -float(np.sum(b.wet_weight))
    out = pumped.outputs()
    axis = pumped.state.rotation[:, :, 0]
    friction = -(b.axial_load[:, None] * axis).sum(axis=0)
    pump_axis = axis[pumped.pump_index]
    reaction = -(friction @ pump_axis) * pump_axis
    assert abs(pump_axis[2]) > 0.9999  # the pump hangs vertically: the reaction is vertical
    total = out.top_force + out.vehicle_force
    # exact: weights, friction and its reaction; the hose's horizontal friction is left to
    # the hose (its bends carry it), and vertically the friction is gone to within the
    # pump's tilt (0.5 deg: 16 N of 28.9 kN)
    assert np.allclose(total, np.array([0.0, 0.0, weight]) + friction + reaction, rtol=0,
                       atol=b.count * TOL)
    assert abs(total[2] - weight) < 1e-3 * friction[2]
    ref = paper.outputs()
    axis = paper.state.rotation[:, :, 0]
    friction = -(paper.model.bodies.axial_load[:, None] * axis).sum(axis=0)
    assert friction[2] > 2.5e4  # 900 m x 29.9 N/m + 300 m x 23.2 N/m, nearly all upward
    assert np.allclose(ref.top_force + ref.vehicle_force,
                       np.array([0.0, 0.0, weight]) + friction, rtol=0, atol=b.count * TOL)
    # the riser hangs nearly straight from the vessel: the top loses the friction's lift
    assert out.top_tension - ref.top_tension == pytest.approx(friction[2], rel=0.01)


def test_a_friction_reaction_other_than_pump_or_none_is_refused():
    with pytest.raises(ParameterError, match=r"riser\.slurry\.friction_reaction"):
        RiserParams.from_dict({"slurry": {"friction_reaction": "vessel"}})


def test_outputs_have_the_documented_shapes(static_system):
    out = static_system.outputs()
    n = static_system.model.n_bodies
    assert n == 90 + 2 + 150
    assert out.positions.shape == (n, 3) and out.orientations.shape == (n, 4)
    assert out.joint_positions.shape == (n + 1, 3) and out.tension.shape == (n + 1,)
    assert out.arc_length[-1] == pytest.approx(900 + 6.4 + 6 + 300)
    assert np.allclose(out.joint_positions[0], VESSEL, atol=1e-2)
    assert np.allclose(out.joint_positions[-1], TOW, atol=1e-2)
    assert np.allclose(np.linalg.norm(out.orientations, axis=1), 1.0)
    assert out.module_positions.shape == (2, 3)


@pytest.mark.parametrize("compiled", [True, False])
def test_a_sample_holds_the_outputs_numbers(compiled):
    """``RiserSystem.sample`` writes, row by row, what ``outputs`` gives, to the bit, with
    the compiled kernels and with the numpy reference."""
    system = RiserSystem(RiserParams.from_dict({"modules": OFF_SEABED}))
    system.model.compiled = compiled
    system.stress_model.compiled = compiled
    system.solve_static(VESSEL, TOW)
    samples = system.samples(3)
    for row in range(3):
        end = TOW + np.array([0.05 * (row + 1), 0.0, 0.0])
        system.step(0.1, vessel_position=VESSEL, vessel_velocity=np.zeros(3),
                    tow_position=end, tow_velocity=np.array([0.5, 0.0, 0.0]), t=0.1 * row)
        system.sample(samples, row)
        out = system.outputs()
        assert np.array_equal(samples.joint_positions, out.joint_positions)
        for name, expected in (("tension", out.tension), ("top_tension", out.top_tension),
                               ("rigid_angle", out.rigid_angle),
                               ("buffer_position", out.buffer_position),
                               ("module_positions", out.module_positions),
                               ("vehicle_force", out.vehicle_force),
                               ("bending_moment", out.stresses.bending_moment),
                               ("utilisation", out.stresses.utilisation),
                               ("hose_bend_radius", out.stresses.hose_bend_radius)):
            assert np.array_equal(getattr(samples, name)[row], expected), name
    assert not np.array_equal(samples.tension[0], samples.tension[2])


def test_coordinated_motion_stays_smooth(static_system):
    s = static_system
    system = RiserSystem(s.params)
    system.state = s.state.copy()
    system.solve_static(VESSEL, TOW)  # from the converged state: immediate
    vel = np.array([0.0, 0.5, 0.0])
    t, dt = 0.0, 0.05
    buffer0 = system.outputs().buffer_position
    for _ in range(int(40.0 / dt)):
        system.step(dt, vessel_position=VESSEL + vel * (t + dt), vessel_velocity=vel,
                    tow_position=TOW + vel * (t + dt), tow_velocity=vel, t=t)
        t += dt
    system.check_finite()
    out = system.outputs()
    assert out.time == pytest.approx(40.0)
    assert 0.0 < out.buffer_position[1] - buffer0[1] < 20.0  # follows, lagging the vessel
    assert np.degrees(out.rigid_angle) < 2.0
    assert out.vehicle_force[1] < -1e3  # the hose dragged through the water holds it back
    assert np.allclose(out.joint_positions[-1], TOW + vel * t, atol=0.05)


def test_time_step_refinement_converges(static_system):
    s = static_system
    results = []
    for dt in (0.1, 0.05, 0.025):
        system = RiserSystem(s.params)
        system.state = s.state.copy()
        system.solve_static(VESSEL, TOW)
        vel = np.array([0.5, 0.0, 0.0])
        t = 0.0
        for _ in range(round(10.0 / dt)):
            system.step(dt, vessel_position=VESSEL + vel * (t + dt), vessel_velocity=vel,
                        tow_position=TOW, tow_velocity=np.zeros(3), t=t)
            t += dt
        results.append(system.outputs())
    d1 = np.linalg.norm(results[0].module_positions - results[2].module_positions)
    d2 = np.linalg.norm(results[1].module_positions - results[2].module_positions)
    assert d2 < d1
    assert d2 < 0.05


def test_usage_errors_are_clear():
    system = RiserSystem(RiserParams())
    with pytest.raises(RuntimeError, match="solve_static"):
        system.step(0.05, vessel_position=VESSEL, vessel_velocity=np.zeros(3),
                    tow_position=TOW, tow_velocity=np.zeros(3), t=0.0)
    with pytest.raises(ParameterError, match="tow_position"):
        system.solve_static(VESSEL, np.array([1.0, 2.0]))
    with pytest.raises(ParameterError, match="tow_position"):
        system.solve_static(VESSEL, np.array([500.0, 0.0, -998.5]))
    with pytest.raises(ParameterError, match="params"):
        RiserSystem({"rigid": {}})


def test_check_finite_reports_divergence(static_system):
    system = RiserSystem(static_system.params)
    system.state = static_system.state.copy()
    system.solve_static(VESSEL, TOW)
    system.state.position[100] += 5.0
    system.integrator.reset()
    with pytest.raises(PhysicsDivergenceError, match=r"connector (99|100) opened by 8.66 m"):
        system.check_finite()
    system.state.position[100, 0] = np.nan
    with pytest.raises(PhysicsDivergenceError, match="non-finite position"):
        system.check_finite()


def test_sea_water_density_changes_the_drag_and_added_mass():
    p = RiserParams.from_dict({"ocean": {"water_density": 1037.0}})
    a = RiserSystem(RiserParams()).model.bodies
    b = RiserSystem(p).model.bodies
    assert np.allclose(b.drag_normal / a.drag_normal, 1037.0 / 1025.0)
    assert np.allclose(b.added_mass[:90, 1] / a.added_mass[:90, 1], 1037.0 / 1025.0)
    assert np.allclose(b.wet_weight[:90], a.wet_weight[:90])  # Table-1 weights in water


def test_waves_move_the_top_of_the_riser_only():
    base = RiserParams()
    p = RiserParams.from_dict({"ocean": {"waves": {"type": "airy", "height": 3.0,
                                                   "period": 9.0, "ramp_time": 0.0}}})
    system = RiserSystem(p)
    calm = RiserSystem(base)
    state = system.initial_shape(VESSEL, TOW)
    f_wave = system.model.forces(state, 1.0, None, None).generalized
    f_calm = calm.model.forces(state, 1.0, None, None).generalized
    diff = np.abs(f_wave - f_calm)[:, :3].max(axis=1)
    assert diff[0] > 10.0
    assert np.all(diff[50:] < 1e-3)


def test_a_hose_laid_on_the_seabed_stays_on_it_while_towed():
    """Modules far along the hose: its sag bend rests on the seabed. Towed sideways at
    0.5 m/s for 20 s (0.05 s steps) the resting part carries its weight and the run stays
    finite; nothing sinks more than the touchdown body (2.4 kN of the bending hose's
    reaction on 2e4 N/m: 12 cm at rest)."""
    params = RiserParams.from_dict({"modules": [{"arc_position": 210.0},
                                                {"arc_position": 230.0}]})
    system = RiserSystem(params)
    vessel, tow = np.array([0.0, 0.0, 0.0]), np.array([50.0, 0.0, -998.5])
    system.solve_static(vessel, tow)
    seabed = system.model.seabed
    vel = np.array([0.0, 0.5, 0.0])
    t, dt = 0.0, 0.05
    for _ in range(int(20.0 / dt)):
        system.step(dt, vessel_position=vessel + vel * (t + dt), vessel_velocity=vel,
                    tow_position=tow + vel * (t + dt), tow_velocity=vel, t=t)
        t += dt
        system.check_finite()
        bottom = system.state.position[:, 2] - seabed.clearance
        assert bottom.min() > -1000.0 - 0.25
    push, resting = seabed.force(system.state.position[:, 2], system.state.velocity[:, 2])
    assert resting.sum() >= 10  # at least 20 m of hose on the seabed
    # the resting stretch carries its own weight, plus the bending hose's reactions where
    # it lifts off towards the buffer and towards the modules
    weight = system.model.bodies.wet_weight[resting].sum()
    assert weight < push[resting].sum() < 2.0 * weight


def test_vehicle_force_is_smooth_under_a_steady_tow():
    """The hose end towed at 0.5 m/s with a gentle sway: the force on the vehicle (about
    10 kN) changes by at most a few hundred N per step. With the tow joint as stiff as the
    hang-off (2 EA / l) the hose end rang against the reused matrix with 20-50 kN spikes."""
    system = RiserSystem(RiserParams())
    tow = np.array([0.0, 0.0, -998.5])
    vessel = np.array([-40.0, -60.0, 0.0])
    system.solve_static(vessel, tow)
    forces = []
    t, dt = 0.0, 0.05
    for _ in range(int(30.0 / dt)):
        sway = np.array([0.0, 0.3 * np.sin(0.2 * (t + dt)), 0.0])
        vel = np.array([0.5, 0.06 * np.cos(0.2 * (t + dt)), 0.0])
        system.step(dt, vessel_position=vessel, vessel_velocity=np.zeros(3),
                    tow_position=tow + np.array([0.5 * (t + dt), 0.0, 0.0]) + sway,
                    tow_velocity=vel, t=t)
        t += dt
        forces.append(system.vehicle_force())
    change = np.abs(np.diff(np.array(forces)[40:], axis=0)).max(axis=1)
    assert change.max() < 500.0
    assert np.median(change) < 50.0
