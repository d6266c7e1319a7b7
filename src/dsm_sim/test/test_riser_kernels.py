"""The compiled riser kernels against the numpy reference they replace."""

import numpy as np
import pytest

from dsm_sim.errors import PhysicsDivergenceError
from dsm_sim.riser import RiserParams, RiserSystem
from dsm_sim.riser.chain import EndMotion
from dsm_sim.riser.rotation import exp_so3

VESSEL = np.array([0.0, 0.0, 0.0])
TOW = np.array([100.0, 0.0, -998.5])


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


@pytest.mark.parametrize(("waves", "lowered", "ends"), [
    (False, 0.0, True), (True, 0.0, True), (False, 5.0, True), (False, 0.0, False)])
def test_chain_forces_kernel_matches_numpy(moving_state, waves, lowered, ends):
    """With and without waves, with the hose end pressed into the seabed, without ends."""
    system, s = moving_state
    if waves:
        system = RiserSystem(RiserParams.from_dict({"ocean": {"wave_height": 3.0,
                                                              "wave_period": 9.0}}))
    s = s.copy()
    s.position[:, 2] -= lowered
    model = system.model
    assert (model.seabed.penetration(s.position[:, 2]).max() > 0.0) == (lowered > 0.0)
    top, bottom = EndMotion(VESSEL, np.array([0.1, 0.2, 0.0])), EndMotion(TOW)
    if not ends:
        top = bottom = None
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


def test_step_kernels_match_numpy(moving_state):
    """The block-tridiagonal product and the state update, including rotations below the
    small-angle switch of Rodrigues' formula."""
    system, s = moving_state
    model = system.model
    stiff, damp = model.jacobians(s, EndMotion(VESSEL), EndMotion(TOW))
    rng = np.random.default_rng(3)
    x = rng.standard_normal((model.n_bodies, 6))
    for block in (stiff, damp):
        ref = block.matvec(x)
        assert np.allclose(ref, block.matvec(x, compiled=True), rtol=1e-12,
                           atol=1e-12 * np.abs(ref).max())
    dq = 0.01 * x
    dq[::7, 3:] *= 1e-7
    ref, new = s.advanced(dq), s.advanced(dq, compiled=True)
    assert np.allclose(ref.position, new.position, rtol=0, atol=1e-12)
    assert np.allclose(ref.rotation, new.rotation, rtol=0, atol=1e-14)
    assert np.array_equal(ref.velocity, new.velocity)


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
    from dsm_sim.riser.chain import BlockMatrix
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
