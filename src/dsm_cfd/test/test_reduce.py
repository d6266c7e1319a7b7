"""The reduction: v1912's function-object files, known force histories to coefficients
(rotation back into the body frame, the coefficient definitions) and the verdicts."""

import math

import numpy as np
import pytest

from dsm_cfd.errors import CfdError
from dsm_cfd.reduce import (
    ConvergenceLimits,
    ForceHistory,
    ResidualHistory,
    body_frame,
    drag_coefficient,
    read_forces,
    read_residuals,
    read_yplus,
    reduce,
    translation_coefficients,
    turning_coefficient,
)
from dsm_cfd.stl import rotation_z

RHO, SPEED, L, W, H = 1025.0, 0.5, 9.3, 5.2, 3.0
Q = 0.5 * RHO * SPEED**2


def vehicle_coefficients():
    return translation_coefficients(RHO, SPEED, L, W * H, L * H)


def residuals(n, final=1e-5):
    """Residuals decaying from 1 to ``final`` over the first third of n iterations, then
    level."""
    decay = np.concatenate([np.geomspace(1.0, final, n // 3), np.full(n - n // 3, final)])
    return ResidualHistory(np.arange(1.0, n + 1), {'U': decay, 'p': decay, 'k': decay,
                                                   'omega': decay})


def history(force, moment):
    force, moment = np.asarray(force, float), np.asarray(moment, float)
    return ForceHistory(np.arange(1.0, len(force) + 1), force, moment)


def test_v1912_force_moment_solver_info_and_yplus_files_are_read(tmp_path):
    head = ('# Force         \n# CofR          : (0.00000000e+00 0.00000000e+00 '
            '0.00000000e+00)\n#\n# Time          \t(total_x total_y total_z)\t(pressure_x '
            'pressure_y pressure_z)\t(viscous_x viscous_y viscous_z)\n')
    rows = ''.join(f'{n}               \t({n}.0e+00 2.0e+00 3.0e+00)\t(9 9 9)\t(8 8 8)\n'
                   for n in range(1, 4))
    (tmp_path / 'force.dat').write_text(head + rows)
    (tmp_path / 'moment.dat').write_text(head.replace('Force', 'Moment') + rows)
    forces = read_forces(tmp_path)
    assert forces.iterations.tolist() == [1, 2, 3]
    assert forces.force[:, 0].tolist() == [1, 2, 3] and forces.moment[0].tolist() == [1, 2, 3]
    info = ('# Solver information\n# Time          \tU_solver        \tUx_initial      \t'
            'Ux_final        \tUx_iters        \tUy_initial      \tUy_final        \t'
            'Uy_iters        \tUz_initial      \tUz_final        \tUz_iters        \t'
            'U_converged     \tk_solver        \tk_initial       \tk_final         \t'
            'k_iters         \tk_converged     \tp_solver        \tp_initial       \t'
            'p_final         \tp_iters         \tp_converged     \n'
            '1               \tsmoothSolver\t1.0e+00\t7.6e-02\t15\t9.9e-01\t9.7e-02\t3\t'
            '9.9e-01\t9.3e-02\t3\tfalse\tsmoothSolver\t1.0e+00\t7.6e-02\t2\ttrue\tGAMG\t'
            '1.0e+00\t4.8e-03\t8\ttrue\n'
            '2               \tsmoothSolver\t4.1e-01\t2.8e-02\t4\t5.9e-01\t4.5e-02\t4\t'
            '5.8e-01\t4.2e-02\t4\tfalse\tsmoothSolver\t1.8e-01\t1.3e-02\t2\ttrue\tGAMG\t'
            '1.8e-01\t1.4e-03\t4\ttrue\n')
    (tmp_path / 'solverInfo.dat').write_text(info)
    res = read_residuals(tmp_path / 'solverInfo.dat')
    assert res.final() == {'U': 0.59, 'k': 0.18, 'p': 0.18}  # U: the largest component
    (tmp_path / 'yPlus.dat').write_text(
        '# y+ ()         \n# Time          \tpatch           \tmin             \tmax     '
        '        \taverage         \n50              \tseabed\t2.0e+02\t3.1e+03\t9.9e+02\n'
        '50              \tbody\t3.4e+01\t2.0e+03\t4.9e+02\n')
    y = read_yplus(tmp_path / 'yPlus.dat', 'body')
    assert (y.min, y.mean, y.max) == (34.0, 490.0, 2000.0)
    with pytest.raises(CfdError, match="no y\\+ of patch 'hull'"):
        read_yplus(tmp_path / 'yPlus.dat', 'hull')


def test_converging_history_gives_the_known_coefficients():
    n = 800
    target = np.array([-0.95 * Q * W * H, 0.02 * Q * L * H, 0.0])
    approach = np.exp(-np.arange(n) / 30.0)[:, None]
    force = target * (1.0 + 2.0 * approach)
    moment = np.array([0.0, 0.0, 0.004 * Q * L * H * L]) * (1.0 - approach)
    result = reduce(history(force, moment), residuals(n), 0.0, vehicle_coefficients())
    assert result.coefficients == pytest.approx({'c_x': -0.95, 'c_y': 0.02, 'c_n': 0.004},
                                                rel=1e-4)
    assert result.convergence.converged and result.convergence.reason == ''
    assert result.iterations == n


def test_forces_in_the_domain_are_turned_back_into_the_body_frame():
    beta = 30.0
    rotation = 180.0 - beta  # the case's turn of the body into the domain
    body_force = np.array([-0.9 * Q * W * H, -0.4 * Q * L * H, 0.0])
    body_moment = np.array([0.0, 0.0, -0.05 * Q * L * H * L])
    turn = rotation_z(rotation)
    n = 200
    domain_force = np.tile(turn @ body_force, (n, 1))
    domain_moment = np.tile(turn @ body_moment, (n, 1))
    force, moment = body_frame(history(domain_force, domain_moment), rotation)
    assert force[0] == pytest.approx(body_force) and moment[0] == pytest.approx(body_moment)
    result = reduce(history(domain_force, domain_moment), residuals(n), rotation,
                    vehicle_coefficients())
    assert result.coefficients == pytest.approx({'c_x': -0.9, 'c_y': -0.4, 'c_n': -0.05})
    # the drag along the motion of the same force: F . -(cos beta, sin beta) / (q A)
    drag = drag_coefficient('c_d', RHO, SPEED, 10.0, beta)
    along = reduce(history(domain_force, domain_moment), residuals(n), rotation, [drag])
    b = math.radians(beta)
    expected = -(body_force[0] * math.cos(b) + body_force[1] * math.sin(b)) / (Q * 10.0)
    assert along.coefficients['c_d'] == pytest.approx(expected) and expected > 0


def test_turning_moment_against_the_turn_is_a_positive_coefficient():
    rate = 0.1
    end = rate * L / 2
    c_n = 0.15
    moment_z = -0.5 * RHO * (L * H) * L * c_n * end * abs(end)
    n = 150
    result = reduce(history(np.zeros((n, 3)), np.tile([0, 0, moment_z], (n, 1))),
                    residuals(n), 0.0, [turning_coefficient(RHO, rate, L, L * H)])
    assert result.coefficients['c_n'] == pytest.approx(c_n)


def test_a_steady_oscillation_about_its_mean_converges_and_is_reported():
    """A wake's pseudo-shedding: +-5 % about a steady mean, whole periods in each block."""
    n = 600
    wave = 1.0 + 0.05 * np.sin(2 * np.pi * np.arange(n) / 20.0)
    force = np.outer(wave, [-Q * W * H, 0.0, 0.0])
    result = reduce(history(force, np.zeros((n, 3))), residuals(n), 0.0,
                    vehicle_coefficients())
    assert result.coefficients['c_x'] == pytest.approx(-1.0, abs=1e-3)
    assert result.convergence.converged
    assert result.convergence.oscillation == pytest.approx(0.1, rel=0.02)
    assert result.spreads['c_x'] < 1e-3
    # c_y and c_n are zero: their spread is measured against a quarter of |c_x|, here 0
    assert result.spreads['c_y'] == 0.0


def test_a_drifting_mean_is_not_converged_and_says_why():
    n = 600
    drift = 1.0 + 0.1 * np.arange(n) / n  # the mean still moving: 5 % over the window
    force = np.outer(drift, [-Q * W * H, 0.0, 0.0])
    result = reduce(history(force, np.zeros((n, 3))), residuals(n), 0.0,
                    vehicle_coefficients())
    assert not result.convergence.converged
    assert result.convergence.reason.startswith('c_x block means 3.')
    assert 'apart, above 2 % over the last 300 iterations' in result.convergence.reason
    # block means of 1 + 0.1 (250..550) / 600 in three blocks of 100: 0.0333 apart
    assert result.spreads['c_x'] == pytest.approx(0.2 / 6 / 1.075, rel=0.01)


def test_near_zero_coefficients_are_judged_against_the_largest():
    n = 300
    noise = 1e-4 * np.sin(np.arange(n))
    force = np.column_stack([np.full(n, -Q * W * H), noise * Q * L * H, np.zeros(n)])
    result = reduce(history(force, np.zeros((n, 3))), residuals(n), 0.0,
                    vehicle_coefficients())
    assert result.convergence.converged  # 2e-4 of a coefficient near 0 against 0.25 x 1
    assert result.spreads['c_y'] < 2e-4 / 0.25


def test_diverging_history_and_high_residuals_are_not_converged():
    n = 300
    growth = np.exp(np.arange(n) / 60.0)
    force = np.outer(growth, [-Q * W * H, 0.0, 0.0])
    result = reduce(history(force, np.zeros((n, 3))), residuals(n, final=0.2), 0.0,
                    vehicle_coefficients())
    reason = result.convergence.reason
    assert not result.convergence.converged
    assert 'U residual 0.299 above 0.1' in reason and 'c_x block means' in reason
    blown = force.copy()
    blown[-1, 0] = np.nan
    nan = reduce(history(blown, np.zeros((n, 3))), residuals(n), 0.0, vehicle_coefficients())
    assert 'forces are not finite' in nan.convergence.reason


def test_too_short_a_run_is_not_converged():
    n = 50
    result = reduce(history(np.ones((n, 3)), np.ones((n, 3))), residuals(n), 0.0,
                    vehicle_coefficients(), ConvergenceLimits(window=100))
    assert 'ran 50 iterations, fewer than the window of 100' in result.convergence.reason
    with pytest.raises(CfdError):
        ConvergenceLimits(window=2)
