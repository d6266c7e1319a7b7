"""The tables: provenance comments, header, converged rows only, non-converged runs listed;
the simulator's own readers take them."""

import math

import pytest

from dsm_cfd.errors import CfdInputError
from dsm_cfd.reduce import Convergence, YPlus
from dsm_cfd.tables import (
    MODULE_DRAG,
    MODULE_DRAG_DEFINITION,
    PROVENANCE_COLUMNS,
    VEHICLE_DRAG,
    VEHICLE_DRAG_DEFINITION,
    VEHICLE_TURNING,
    VEHICLE_TURNING_DEFINITION,
    Provenance,
    Row,
    RunRecord,
    merge_tables,
    table_text,
    write_table,
)
from dsm_sim.hydrodynamics import DirectionalDragTable, DragTableError
from dsm_sim.riser.module_drag import read_module_table

PROVENANCE = Provenance('dsm cfd vehicle --mesh tiny', 'v1912 (OPENFOAM=1912 patch=200626)',
                        '2026-12-24', (('vehicle.length', '9.3 m'),), ('mesh tiny: ...',))


def record(label, converged=True, reason='', cells=8000, c=None):
    verdict = Convergence(converged, reason, {'U': 2e-4, 'p': 6e-4, 'k': 1e-4, 'omega': 1e-5},
                          0.004, 0.03)
    return RunRecord(label, cells, YPlus(30.0, 400.0, 2000.0), 300, verdict, c or {})


def vehicle_rows(directions=(0.0, 90.0, 180.0), bad=None):
    rows = []
    for speed in (0.5, 1.0):
        for d in directions:
            c = {'c_x': -math.cos(math.radians(d)), 'c_y': -math.sin(math.radians(d)),
                 'c_n': 0.01}
            ok = (speed, d) != bad
            rows.append(Row({'speed': speed, 'reynolds': speed * 9.3 / 1.6e-6,
                             'direction_deg': d, **c},
                            (record(f'speed {speed} direction {d}', ok,
                                    '' if ok else 'p residual 0.02 above 0.001', c=c),)))
    return rows


def test_vehicle_table_has_provenance_header_and_rows(tmp_path):
    text = table_text('Title', VEHICLE_DRAG_DEFINITION, VEHICLE_DRAG, vehicle_rows(),
                      PROVENANCE)
    lines = text.splitlines()
    comments = [ln for ln in lines if ln.startswith('#')]
    data = [ln for ln in lines if not ln.startswith('#')]
    assert lines[0] == '# Title'
    assert '# command: dsm cfd vehicle --mesh tiny' in comments
    assert '# OpenFOAM: v1912 (OPENFOAM=1912 patch=200626)' in comments
    assert '# date: 2026-12-24' in comments
    assert '# geometry: vehicle.length = 9.3 m' in comments
    assert data[0] == ','.join([*VEHICLE_DRAG, *PROVENANCE_COLUMNS])
    assert len(data) == 7
    assert data[1] == '0.5,2.90625e+06,0,-1,-0,0.01,8000,30,400,2000,300,0.0006,0.004,0.03'


def test_non_converged_runs_are_left_out_and_listed(tmp_path):
    rows = vehicle_rows(bad=(1.0, 90.0))
    text = table_text('T', VEHICLE_DRAG_DEFINITION, VEHICLE_DRAG, rows, PROVENANCE)
    assert '# not converged (rows left out):' in text
    assert '#   speed 1.0 direction 90.0: p residual 0.02 above 0.001' in text
    data = [ln for ln in text.splitlines() if not ln.startswith('#')]
    assert len(data) == 6 and not any(ln.startswith('1,') and ',90,' in ln for ln in data)


def test_the_simulator_reads_the_vehicle_tables(tmp_path):
    drag, turning = tmp_path / 'vehicle_drag_cfd.csv', tmp_path / 'vehicle_turning_cfd.csv'
    write_table(drag, 'T', VEHICLE_DRAG_DEFINITION, VEHICLE_DRAG, vehicle_rows(), PROVENANCE)
    turn_rows = [Row({'turn_rate': r, 'c_n': 0.2}, (record(f'r {r}', c={'c_n': 0.2}),))
                 for r in (0.05, 0.1)]
    write_table(turning, 'T', VEHICLE_TURNING_DEFINITION, VEHICLE_TURNING, turn_rows,
                PROVENANCE)
    table = DirectionalDragTable.from_csv(drag, turning)
    assert table.coefficients(0.5, 90.0) == pytest.approx((-math.cos(math.pi / 2), -1.0, 0.01))
    assert table.turning(0.07) == pytest.approx(0.2)


def test_module_table_combines_two_runs_and_the_simulator_reads_it(tmp_path):
    path = tmp_path / 'module_drag_cfd.csv'
    normal = record('modules[0] normal', cells=9000, c={'c_d_normal': 0.7})
    axial = record('modules[0] axial', cells=9500, c={'c_d_axial': 0.9})
    rows = [Row({'module': 'modules[0]', 'diameter': 1.33, 'length': 3.0,
                 'c_d_normal': 0.7, 'c_d_axial': 0.9}, (normal, axial))]
    write_table(path, 'T', MODULE_DRAG_DEFINITION, MODULE_DRAG, rows, PROVENANCE)
    assert read_module_table(path) == [(1.33, 3.0, 0.7, 0.9)]
    text = path.read_text()
    assert '#   modules[0] normal: cells 9000,' in text
    assert 'modules[0],1.33,3,0.7,0.9,9000,' in text  # the fewer cells of the two runs


def test_merged_tables_take_the_later_rows_and_keep_every_provenance(tmp_path):
    first, second = tmp_path / 'all.csv', tmp_path / 'again.csv'
    write_table(first, 'All', VEHICLE_DRAG_DEFINITION, VEHICLE_DRAG,
                vehicle_rows(bad=(1.0, 90.0)), PROVENANCE)
    again = [row for row in vehicle_rows(directions=(90.0,)) if row.values['speed'] == 1.0]
    write_table(second, 'Again', VEHICLE_DRAG_DEFINITION, VEHICLE_DRAG, again,
                Provenance('dsm cfd vehicle --directions 90 --iterations 1600', 'v1912',
                           '2026-12-25', (), ()))
    with pytest.raises(DragTableError):  # the first table alone lacks a grid point
        DirectionalDragTable.from_csv(first, first)
    text = merge_tables([first, second])
    lines = text.splitlines()
    assert lines[1] == f'# table 1 of 2: {first}' and '#   All' in lines
    assert f'# table 2 of 2: {second}' in lines
    assert '#   command: dsm cfd vehicle --directions 90 --iterations 1600' in lines
    assert '#   speed 1.0 direction 90.0: p residual 0.02 above 0.001' in lines
    assert '#   table 2 adds speed 1, reynolds 5.8125e+06, direction_deg 90' in lines
    data = [ln.split(',') for ln in lines if not ln.startswith('#')]
    assert [(float(r[0]), float(r[2])) for r in data[1:]] == [
        (v, d) for v in (0.5, 1.0) for d in (0.0, 90.0, 180.0)]
    merged = tmp_path / 'merged.csv'
    merged.write_text(text)
    turning = tmp_path / 'turn.csv'
    turning.write_text('turn_rate,c_n\n0.1,0.2\n')
    assert DirectionalDragTable.from_csv(merged, turning).coefficients(1.0, 90.0)[1] == (
        pytest.approx(-1.0))


def test_merging_a_table_of_other_columns_is_refused(tmp_path):
    first, second = tmp_path / 'a.csv', tmp_path / 'b.csv'
    write_table(first, 'A', VEHICLE_DRAG_DEFINITION, VEHICLE_DRAG, vehicle_rows(), PROVENANCE)
    second.write_text('turn_rate,c_n\n0.1,0.2\n')
    with pytest.raises(CfdInputError, match=r"table '.*b\.csv': its columns differ from those "
                       r"of '.*a\.csv' \(turn_rate,c_n\)"):
        merge_tables([first, second])
    with pytest.raises(CfdInputError, match='give two tables or more'):
        merge_tables([first])
