"""The compiled riser kernels against the numpy reference they replace."""

import copy
import dataclasses

import numpy as np
import pytest

from dsm_sim.errors import PhysicsDivergenceError
from dsm_sim.riser import RiserParams, RiserSystem
from dsm_sim.riser.chain import BlockMatrix, EndMotion
from dsm_sim.riser.rotation import exp_so3
from dsm_sim.riser.step_kernel import advance_kernel, block_matvec_kernel

VESSEL = np.array([0.0, 0.0, 0.0])
TOW = np.array([100.0, 0.0, -998.5])
DRIFT = np.array([0.0, 0.5, 0.0])  # vessel and tow point, m/s


@pytest.fixture(scope="module")
def moving_state():
    """The Table-1 system's initial shape with random velocities and a little twist."""
    system = RiserSystem(RiserParams())
    state = system.initial_shape(VESSEL, TOW)
    rng = np.random.default_rng(7)
    n = system.model.n_bodies
    state.rotation = np.matmul(state.rotation, exp_so3(0.02 * rng.standard_normal((n, 3))))
    state.position += 0.01 * rng.standard_normal((n, 3))
    state.velocity = 0.3 * rng.standard_normal((n, 3))
    state.angular_velocity = 0.05 * rng.standard_normal((n, 3))
    return system, state


@pytest.fixture(scope="module")
def static_state():
    """The Table-1 system's static shape (its hose end on the seabed)."""
    system = RiserSystem(RiserParams())
    system.solve_static(VESSEL, TOW)
    return system.state


def drifting_ends(t: float, vehicle: bool = True) -> tuple[EndMotion, EndMotion | None]:
    """Vessel and (``vehicle``: else none) tow point drifting at DRIFT, at time t."""
    return (EndMotion(VESSEL + DRIFT * t, DRIFT),
            EndMotion(TOW + DRIFT * t, DRIFT) if vehicle else None)


# (ocean, metres the state is lowered, end joints): no waves, waves, the hose end pressed
# into the seabed, no ends, a current towards 30 degrees
LOAD_CASES = [({}, 0.0, True), ({"waves": {"type": "airy", "height": 3.0, "period": 9.0,
                                           "ramp_time": 0.0}}, 0.0, True),
              ({}, 5.0, True), ({}, 0.0, False), ({"current_direction_deg": 30.0}, 0.0, True)]


def load_case(moving_state, ocean, lowered, ends):
    """The model of the ocean, the moving state lowered by ``lowered`` m and the end
    motions (None without ``ends``) of one of LOAD_CASES."""
    system, s = moving_state
    if ocean:
        system = RiserSystem(RiserParams.from_dict({"ocean": ocean}))
    s = s.copy()
    s.position[:, 2] -= lowered
    model = system.model
    assert (model.seabed.penetration(s.position[:, 2]).max() > 0.0) == (lowered > 0.0)
    if not ends:
        return model, s, None, None
    return model, s, EndMotion(VESSEL, np.array([0.1, 0.2, 0.0])), EndMotion(TOW)


def test_connector_jacobian_kernel_matches_numpy(moving_state):
    system, s = moving_state
    model = system.model
    model.compiled = False
    ref = model.connector_jacobians(s)
    ref_sub = model.connector_jacobians(s, np.array([3, 100, 200]))
    model.compiled = True
    new = model.connector_jacobians(s)
    new_sub = model.connector_jacobians(s, np.array([3, 100, 200]))
    for a, b in zip((*ref, *ref_sub), (*new, *new_sub), strict=True):
        assert a.shape == b.shape
        assert np.allclose(a, b, rtol=1e-6, atol=1e-7 * np.abs(a).max())


def test_connector_blocks_in_closed_form_match_the_differences(moving_state):
    """``connector_tangent_kernel`` against the numpy reference's central differences, to
    their truncation and rounding error (a few 1e-8 of a block's largest entry); the
    dampers' blocks exactly."""
    system, s = moving_state
    model = system.model
    model.compiled = False
    ref = model.connector_jacobians(s, closed_form=True)
    ref_sub = model.connector_jacobians(s, np.array([3, 100, 200]), closed_form=True)
    model.compiled = True
    new = model.connector_jacobians(s, closed_form=True)
    new_sub = model.connector_jacobians(s, np.array([3, 100, 200]), closed_form=True)
    for a, b, rtol in zip((*ref, *ref_sub), (*new, *new_sub), (1e-6, 1e-12, 1e-6, 1e-12),
                          strict=True):
        assert a.shape == b.shape
        scale = np.abs(a).max(axis=(1, 2), keepdims=True)
        assert np.all(np.abs(a - b) <= rtol * scale)


@pytest.mark.parametrize(("ocean", "lowered", "ends"), LOAD_CASES)
def test_load_stiffness_kernel_matches_numpy(moving_state, ocean, lowered, ends):
    model, s, _, _ = load_case(moving_state, ocean, lowered, ends)
    model.compiled = False
    ref = model.load_stiffness(s)
    model.compiled = True
    new = model.load_stiffness(s)
    assert np.abs(ref).max() > 0.0
    assert np.allclose(ref, new, rtol=1e-12, atol=1e-12 * np.abs(ref).max())


@pytest.mark.parametrize(("ocean", "lowered", "ends"), LOAD_CASES)
def test_chain_forces_kernel_matches_numpy(moving_state, ocean, lowered, ends):
    """With and without waves, with the hose end pressed into the seabed, without ends, with
    a current towards 30 degrees."""
    model, s, top, bottom = load_case(moving_state, ocean, lowered, ends)
    model.compiled = False
    ref = model.forces(s, 3.0, top, bottom)
    static_ref = model.forces(s, 3.0, top, bottom, waves=False)
    model.compiled = True
    new = model.forces(s, 3.0, top, bottom)
    static_new = model.forces(s, 3.0, top, bottom, waves=False)
    assert np.allclose(static_ref.generalized, static_new.generalized, rtol=1e-12,
                       atol=1e-9 * np.abs(static_ref.generalized).max())
    for name in ("generalized", "tension", "top_force", "bottom_force", "connector_local_force",
                 "connector_local_moment"):
        a, b = getattr(ref, name), getattr(new, name)
        assert np.allclose(a, b, rtol=1e-12, atol=1e-9 * np.abs(a).max()), name


def assert_blocks_close(ref, new, rtol):
    """Each 6 x 6 block of two BlockMatrix within rtol of the reference block's largest entry."""
    for name in ("diag", "upper", "lower"):
        a, b = getattr(ref, name), getattr(new, name)
        assert a.shape == b.shape, name
        scale = np.abs(a).max(axis=(1, 2), keepdims=True)
        assert np.all(np.abs(a - b) <= rtol * scale), name


@pytest.mark.parametrize(("ocean", "lowered", "ends"), LOAD_CASES)
def test_iteration_matrix_kernel_matches_numpy(moving_state, ocean, lowered, ends):
    """The compiled assembly M - a D - b K and K against ``mass_matrix`` and ``jacobians``
    on the same connector blocks, for the integrator's a, b at h = 0.1 s and for M - D and
    M alone; the torques from the loads with waves (``jacobians`` takes them without)."""
    model, s, top, bottom = load_case(moving_state, ocean, lowered, ends)
    model.compiled = False
    blocks = model.connector_jacobians(s)
    mass = model.mass_matrix(s)
    stiff, damp = model.jacobians(s, top, bottom, blocks)
    model.compiled = True
    generalized = model.forces(s, 3.0, top, bottom).generalized
    for a, b in ((0.06, 0.06**2), (1.0, 0.0), (0.0, 0.0)):
        ref = BlockMatrix(mass - a * damp.diag - b * stiff.diag,
                          -a * damp.upper - b * stiff.upper, -a * damp.lower - b * stiff.lower)
        matrix, new_stiff = model.compiled_iteration_matrix(s, top, bottom, blocks, generalized,
                                                            a, b)
        assert_blocks_close(ref, matrix, 1e-12)
        assert_blocks_close(stiff, new_stiff, 1e-12)


def refreshed(integrators, state, ends, monkeypatch, partial=False):
    """The matrices the integrators' ``_refresh`` at the state hands their solvers (which
    do not factor them), the loads and (``partial``) the bodies' turns computed first as
    ``step`` does."""
    matrices = []
    for integrator in integrators:
        monkeypatch.setattr(integrator.solver, "factor", matrices.append)
        integrator.reset()
        forces = integrator.forces(state, 0.0, *ends)
        if partial:
            integrator._staleness(forces.tension, state.rotation)
        integrator._refresh(state, 0.1, *ends, partial=partial)
    return matrices


def test_compiled_refresh_matches_numpy(moving_state, monkeypatch):
    """A full refresh of the iteration matrix, then a partial one (the bodies at both ends
    and two in the middle turned), compiled and by the numpy reference of the same
    integrator, both with the connector blocks of the compiled kernel (its own test compares
    them): the matrices factored, the stiffness the step uses, the connector blocks."""
    monkeypatch.setenv("DSM_SIM_KERNELS", "numba")
    _, s = moving_state
    integrator = RiserSystem(RiserParams()).integrator
    reference = copy.deepcopy(integrator)
    reference.model.compiled = False
    monkeypatch.setattr(reference.model, "connector_jacobians",
                        integrator.model.connector_jacobians)
    ends = EndMotion(VESSEL, np.array([0.1, 0.2, 0.0])), EndMotion(TOW)
    ref, new = refreshed((reference, integrator), s, ends, monkeypatch)
    assert_blocks_close(ref, new, 1e-12)
    assert_blocks_close(reference._stiffness, integrator._stiffness, 1e-12)
    full = [a.copy() for a in integrator._blocks]

    n = integrator.model.n_bodies
    turned = np.zeros(n, dtype=bool)
    turned[[0, 100, 101, n - 1]] = True
    moved = s.copy()
    moved.rotation[turned] = np.matmul(s.rotation[turned], exp_so3(np.full((4, 3), 0.01)))
    ref, new = refreshed((reference, integrator), moved, ends, monkeypatch, partial=True)
    assert_blocks_close(ref, new, 1e-12)
    assert_blocks_close(reference._stiffness, integrator._stiffness, 1e-12)
    assert integrator.partial_refreshes == reference.partial_refreshes == 1
    at_turned = np.zeros(n - 1, dtype=bool)  # the connectors of the turned bodies
    at_turned[[0, 99, 100, 101, n - 2]] = True
    for old, fresh, blocks, ref_blocks in zip(full, integrator.model.connector_jacobians(moved),
                                              integrator._blocks, reference._blocks,
                                              strict=True):
        assert np.array_equal(blocks, ref_blocks)
        assert np.array_equal(blocks[at_turned], fresh[at_turned])
        assert np.array_equal(blocks[~at_turned], old[~at_turned])


def test_step_kernels_match_numpy(moving_state):
    """The block-tridiagonal product and the state update, including rotations below the
    small-angle switch of Rodrigues' formula."""
    system, s = moving_state
    model = system.model
    stiff, damp = model.jacobians(s, EndMotion(VESSEL), EndMotion(TOW))
    rng = np.random.default_rng(3)
    x = rng.standard_normal((model.n_bodies, 6))
    for block in (stiff, damp):
        ref, new = block.matvec(x), np.empty_like(x)
        block_matvec_kernel(block.diag, block.upper, block.lower, x, new)
        assert np.allclose(ref, new, rtol=1e-12, atol=1e-12 * np.abs(ref).max())
    dq = 0.01 * x
    dq[::7, 3:] *= 1e-7
    ref = s.advanced(dq)
    position, rotation = np.empty_like(s.position), np.empty_like(s.rotation)
    advance_kernel(s.position, s.rotation, dq, position, rotation)
    assert np.allclose(ref.position, position, rtol=0, atol=1e-12)
    assert np.allclose(ref.rotation, rotation, rtol=0, atol=1e-14)


def assert_states_close(ref, new, rtol, atol):
    """Each array of the states within rtol and atol times its largest reference value."""
    for name in ("position", "rotation", "velocity", "angular_velocity"):
        a, b = getattr(ref, name), getattr(new, name)
        assert np.allclose(a, b, rtol=rtol, atol=atol * np.abs(a).max()), name


@pytest.mark.parametrize("vehicle", [True, False])
def test_compiled_theta_step_matches_numpy(static_state, vehicle, monkeypatch):
    """The compiled step (``theta_step_kernel`` and the new state's loads) against the numpy
    step of the same integrator, with its iteration matrix and cached loads, from the static
    shape with the ends drifting (``vehicle``: else the hose end free): the new state, its
    loads and the decisions to refresh the matrix."""
    monkeypatch.setenv("DSM_SIM_KERNELS", "numba")
    integrator = RiserSystem(RiserParams()).integrator
    state, h, reused = static_state, 0.1, 0
    for k in range(6):
        start, end = drifting_ends(k * h, vehicle), drifting_ends((k + 1) * h, vehicle)
        reference = copy.deepcopy(integrator)
        reference.model.compiled = False
        ref = reference.step(state, h, k * h, start, end)
        before = integrator.factorizations
        new = integrator.step(state, h, k * h, start, end)
        reused += integrator.factorizations == before
        assert (integrator.factorizations, integrator.partial_refreshes) == (
            reference.factorizations, reference.partial_refreshes)
        assert_states_close(ref, new, 1e-12, 1e-9)
        ref_forces = reference.forces(ref, (k + 1) * h, *end)
        new_forces = integrator.forces(new, (k + 1) * h, *end)
        for name in ("generalized", "tension", "top_force", "bottom_force"):
            a, b = getattr(ref_forces, name), getattr(new_forces, name)
            assert np.allclose(a, b, rtol=1e-12, atol=1e-9 * np.abs(a).max()), name
        state = new
    assert reused > 0 or not vehicle  # the common path: the matrix reused, not refreshed


def test_compiled_integrator_follows_numpy(static_state, monkeypatch):
    """The compiled integrator and the numpy reference (LAPACK banded solver) on their own,
    20 steps of 0.1 s from the static shape with the ends drifting: their Jacobian blocks and
    solves differ in rounding, which the steps carry on."""
    monkeypatch.setenv("DSM_SIM_KERNELS", "numba")
    compiled = RiserSystem(RiserParams()).integrator
    monkeypatch.setenv("DSM_SIM_KERNELS", "numpy")
    reference = RiserSystem(RiserParams()).integrator
    assert compiled.model.compiled and not reference.model.compiled
    new = ref = static_state
    for k in range(20):
        start, end = drifting_ends(0.1 * k), drifting_ends(0.1 * (k + 1))
        new = compiled.step(new, 0.1, 0.1 * k, start, end)
        ref = reference.step(ref, 0.1, 0.1 * k, start, end)
    assert compiled.factorizations == reference.factorizations < 20
    assert_states_close(ref, new, 1e-6, 1e-6)
    a = reference.forces(ref, 2.0, *end).bottom_force
    b = compiled.forces(new, 2.0, *end).bottom_force
    assert np.allclose(a, b, rtol=1e-6, atol=1e-6 * np.abs(a).max())


def test_joint_gaps_kernel_matches_numpy(moving_state):
    """The connectors' gaps of the divergence check; one connector torn open by 2 m."""
    system, s = moving_state
    model = system.model
    s = s.copy()
    s.position[120:] += np.array([2.0, 0.0, 0.0])
    model.compiled = False
    ref = model.joint_gaps(s)
    model.compiled = True
    new = model.joint_gaps(s)
    assert ref.shape == (model.n_bodies - 1,)
    assert np.allclose(ref, new, rtol=1e-12, atol=1e-12)
    assert int(np.argmax(new)) == 119 and new[119] == pytest.approx(2.0, abs=0.1)


def test_the_environment_selects_the_numpy_reference(monkeypatch):
    monkeypatch.setenv("DSM_SIM_KERNELS", "numpy")
    assert not RiserSystem(RiserParams()).model.compiled
    monkeypatch.setenv("DSM_SIM_KERNELS", "numba")
    assert RiserSystem(RiserParams()).model.compiled
    monkeypatch.setenv("DSM_SIM_KERNELS", "fortran")
    with pytest.raises(ValueError, match="DSM_SIM_KERNELS"):
        RiserSystem(RiserParams())


def test_block_thomas_solver_matches_lapack_on_the_iteration_matrix(moving_state):
    """The integrator's matrix M - h theta D - (h theta)^2 K of the moving state, h = 0.05 s:
    the compiled block elimination solves it as the banded LAPACK solver does."""
    from dsm_sim.riser.integrator import BandedBlockSolver, BlockThomasSolver

    system, s = moving_state
    model = system.model
    stiff, damp = model.jacobians(s, EndMotion(VESSEL), EndMotion(TOW))
    mass = model.mass_matrix(s)
    a, b = 0.05 * 0.6, (0.05 * 0.6) ** 2
    mat = BlockMatrix(mass - a * damp.diag - b * stiff.diag, -a * damp.upper - b * stiff.upper,
                      -a * damp.lower - b * stiff.lower)
    rhs = np.random.default_rng(5).standard_normal((model.n_bodies, 6)) * 1e3
    lapack, thomas = BandedBlockSolver(model.n_bodies), BlockThomasSolver(model.n_bodies)
    lapack.factor(mat)
    thomas.factor(mat)
    ref, new = lapack.solve(rhs), thomas.solve(rhs)
    assert np.allclose(ref, new, rtol=1e-8, atol=1e-10 * np.abs(ref).max())
    assert np.allclose(mat.matvec(new), rhs, rtol=0, atol=1e-7 * np.abs(rhs).max())
    singular = BlockMatrix(np.zeros_like(mat.diag), mat.upper, mat.lower)
    with pytest.raises(PhysicsDivergenceError, match="singular"):
        thomas.factor(singular)


def test_block_thomas_solver_pivots_within_its_blocks():
    """Diagonal blocks whose rows are permuted (every pivot off the diagonal): the inverses
    the elimination keeps are numpy's, and the solve is LAPACK's."""
    from dsm_sim.riser.integrator import BandedBlockSolver, BlockThomasSolver

    rng = np.random.default_rng(11)
    n = 7
    dominant = np.eye(6) * 50.0 + rng.standard_normal((n, 6, 6))
    diag = np.stack([block[rng.permutation(6)] for block in dominant])
    upper, lower = rng.standard_normal((2, n - 1, 6, 6))
    mat = BlockMatrix(diag, upper, lower)
    lapack, thomas = BandedBlockSolver(n), BlockThomasSolver(n)
    lapack.factor(mat)
    thomas.factor(mat)
    inverse, _, _ = thomas.factors
    assert np.allclose(inverse[0], np.linalg.inv(diag[0]), rtol=0, atol=1e-14)
    rhs = rng.standard_normal((n, 6))
    assert np.allclose(thomas.solve(rhs), lapack.solve(rhs), rtol=1e-10, atol=1e-13)


def test_outputs_compiled_are_the_numpy_reference_s_bits(static_state):
    """``output_geometry_kernel`` does the reference's arithmetic: every output the same to
    the bit, after a few steps with the ends drifting."""
    system = RiserSystem(RiserParams())
    system.solve_static(VESSEL, TOW)
    for k in range(3):
        _, end = drifting_ends(0.1 * k), drifting_ends(0.1 * (k + 1))
        system.step(0.1, vessel_position=end[0].position, vessel_velocity=end[0].velocity,
                    tow_position=end[1].position, tow_velocity=end[1].velocity, t=0.1 * k)
    new = system.outputs()
    system.model.compiled = False
    ref = system.outputs()
    for field in dataclasses.fields(ref):
        a, b = getattr(ref, field.name), getattr(new, field.name)
        if field.name == "stresses":
            for part in dataclasses.fields(a):
                assert np.array_equal(getattr(a, part.name), getattr(b, part.name)), part.name
        else:
            assert np.array_equal(a, b), field.name


def corrupt_position(state):
    state.position[100] += 5.0  # connectors 99 and 100 torn apart


def corrupt_rotation(state):
    state.rotation[7, 1, 2] = np.inf


def corrupt_range(state):
    state.velocity[:, 0] = 1e308  # each finite, their sum not


@pytest.mark.parametrize(("corrupt", "message"), [
    (corrupt_position, r"connector (99|100) opened by 8.66 m"),
    (corrupt_rotation, "non-finite rotation"),
    (corrupt_range, "beyond the floating-point range"),
    (None, "non-finite loads")])
def test_check_finite_compiled_and_numpy_name_the_same_divergence(static_state, corrupt,
                                                                   message):
    """A torn connector, a non-finite rotation, a state beyond the floating-point range and
    non-finite loads: the same message from the compiled tests and their numpy reference."""
    messages = []
    for compiled in (True, False):
        system = RiserSystem(RiserParams())
        system.model.compiled = compiled
        system.solve_static(VESSEL, TOW, start=static_state)
        system.check_finite()
        if corrupt is None:
            system.integrator.forces(system.state, 0.0, None, None).generalized[3, 4] = np.nan
        else:
            corrupt(system.state)
            system.integrator.reset()
        with pytest.raises(PhysicsDivergenceError, match=message) as raised, \
                np.errstate(over="ignore"):  # the reference's sum overflows
            system.check_finite()
        messages.append(str(raised.value))
    assert messages[0] == messages[1]


def test_in_waves_the_integrator_takes_the_closed_form_blocks_at_no_cost_in_accuracy(
        static_state):
    """Calm water keeps the differences (and its bits); in waves the closed-form blocks,
    whose run of 10 s with the hang-off heaving follows the differences' one to 1e-8 of the
    top tension (the blocks differ by the differences' truncation error, a few 1e-8)."""
    assert not RiserSystem(RiserParams()).integrator.closed_form
    waves = RiserParams.from_dict({"ocean": {"waves": {"type": "airy", "height": 3.0,
                                                       "period": 9.0, "ramp_time": 0.0}}})
    runs = []
    for closed_form in (True, False):
        system = RiserSystem(waves)
        assert system.integrator.closed_form
        system.integrator.closed_form = closed_form
        system.solve_static(VESSEL, TOW, start=static_state)
        tensions = []
        for k in range(100):
            t = 0.1 * (k + 1)
            omega = 2 * np.pi / 9.0  # heaving by 1.5 m from rest
            heave = np.array([0.0, 0.0, 0.75 * (1.0 - np.cos(omega * t))])
            rate = np.array([0.0, 0.0, 0.75 * omega * np.sin(omega * t)])
            system.step(0.1, vessel_position=VESSEL + heave, vessel_velocity=rate,
                        tow_position=TOW, tow_velocity=np.zeros(3), t=t - 0.1)
            tensions.append(system.outputs().top_tension)
        assert system.integrator.partial_refreshes > 10
        runs.append(np.array(tensions))
    assert np.ptp(runs[1]) > 1e4  # the heave moves the top tension by tens of kN
    assert np.abs(runs[0] - runs[1]).max() < 1e-8 * runs[1].max()
