"""The mesh study on synthetic sequences: a known order recovered, oscillatory and divergent
behaviour detected, changes above 5 % flagged."""

import math

import pytest

from dsm_cfd.study import CHANGE_LIMIT, grid_convergence, mesh_study, observed_order, study_text

SIZES = (1.0, 1.5, 2.25)  # fine, medium, coarse: refinement ratio 1.5


def sequence(exact, constant, order, sizes=SIZES):
    return [exact + constant * h**order for h in sizes]


@pytest.mark.parametrize('order', [1.0, 2.0, 3.0])
def test_known_order_and_exact_value_are_recovered(order):
    values = sequence(-0.95, 0.02, order)
    result = grid_convergence('c_x', values, SIZES)
    assert result.behaviour == 'monotonic'
    assert result.order == pytest.approx(order, rel=1e-9)
    assert result.extrapolated == pytest.approx(-0.95, rel=1e-9)
    e_a = abs((values[0] - values[1]) / values[0])
    assert result.gci == pytest.approx(1.25 * e_a / (1.5**order - 1.0))


def test_unequal_refinement_ratios_recover_the_order():
    sizes = (1.0, 1.4, 2.3)
    values = sequence(1.2, -0.3, 2.0, sizes)
    assert grid_convergence('c', values, sizes).order == pytest.approx(2.0, rel=1e-6)
    e21, e32 = values[1] - values[0], values[2] - values[1]
    assert observed_order(e21, e32, 1.4, 2.3 / 1.4) == pytest.approx(2.0, rel=1e-6)


def test_oscillatory_and_divergent_sequences_get_no_order():
    oscillatory = grid_convergence('c_y', [1.00, 1.10, 0.95], SIZES)
    assert oscillatory.behaviour == 'oscillatory'
    assert oscillatory.order is None and oscillatory.extrapolated is None
    divergent = grid_convergence('c_n', [1.0, 1.2, 1.25], SIZES)
    assert divergent.behaviour == 'divergent' and divergent.gci is None
    still = grid_convergence('c', [0.5, 0.5, 0.5], SIZES)
    assert still.behaviour == 'converged' and still.change == 0.0


def test_changes_above_five_percent_are_flagged_with_a_floor_near_zero():
    assert CHANGE_LIMIT == 0.05
    assert grid_convergence('c', [1.00, 1.06, 1.10], SIZES).flagged
    assert not grid_convergence('c', [1.00, 1.04, 1.10], SIZES).flagged
    results = mesh_study({'c_x': [-1.0, -1.02, -1.05], 'c_y': [0.01, 0.03, 0.06]}, SIZES)
    # c_y changes by 0.02, 200 % of itself, but only 2 % of the drag |c_x| it is judged by
    assert results[1].change == pytest.approx(0.02) and not results[1].flagged
    assert mesh_study({'c_x': [-1.0, -1.02, -1.05], 'c_y': [0.01, 0.07, 0.1]},
                      SIZES)[1].flagged  # 6 % of the drag
    text = study_text(results, ['fine', 'medium', 'coarse'])
    assert text.splitlines()[3].startswith('coefficient,phi_1,')
    assert text.splitlines()[4].startswith('c_x,-1,-1.02,-1.05,1,1.5,2.25,0.02,no,monotonic,')


def test_cell_sizes_must_grow_from_fine_to_coarse():
    with pytest.raises(ValueError):
        grid_convergence('c', [1, 2, 3], (2.0, 1.5, 1.0))
    assert math.isfinite(grid_convergence('c', [1.0, 1.1, 1.3], SIZES).order)
