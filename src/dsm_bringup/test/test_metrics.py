"""Mission metrics on synthetic series with known answers."""

from __future__ import annotations

import numpy as np
import pytest

from dsm_bringup.analysis.metrics import MissionSeries, mission_metrics, sag_bend
from dsm_bringup.analysis.report import check_targets, format_comparison, format_summary


def series() -> MissionSeries:
    t = np.arange(0.0, 1000.1, 0.1)
    n = t.size
    e = np.where(t < 500.0, 0.1, -0.25)  # lines first, then arcs
    segment = np.where(t < 500.0, 0, 1)
    slip = np.column_stack([np.full(n, 0.08), np.full(n, 0.12)])
    speed = np.column_stack([np.full(n, 0.5), np.full(n, 0.5)])
    speed[:10] = 0.0  # standstill at the start is not counted
    slip[:10] = 0.9
    force = np.column_stack([np.where(t < 50.0, -7500.0, -2000.0), np.full(n, 5000.0),
                             np.full(n, 20e3)])
    force[(t > 100.0) & (t <= 130.0), 1] = -9000.0  # 3 % of the settled samples
    vessel = np.column_stack([0.3 * np.minimum(t, 200.0), np.zeros(n)])  # 0.3 m/s, then still
    buffer = np.column_stack([vessel[:, 0] + 3.0, np.full(n, 4.0), np.full(n, -910.0)])
    return MissionSeries(
        t_tracking=t, e=e, segment_type=segment, t_odom=t, vehicle_xy=np.zeros((n, 2)),
        path_xy=np.zeros((0, 2)), t_slip=t, slip=slip, track_speed=speed, t_riser=t,
        rigid_angle=np.full(n, np.radians(1.5)), top_tension=np.linspace(1e5, 7e5, n),
        buffer_xyz=buffer, modules_xyz=np.zeros((n, 2, 3)), t_vessel=t,
        vessel_xy=vessel, t_wrench=t, force_body=force, t_hose=t[::10],
        hose_lowest_z=np.linspace(-990.0, -993.0, t[::10].size),
        hose_resting_m=np.linspace(0.0, 12.0, t[::10].size),
        progress=0.5 * t, path_length=520.0)


def test_metrics_of_a_known_mission() -> None:
    m = mission_metrics(series(), {'wall_s': 10.0})
    assert m['duration_s'] == pytest.approx(1000.0)
    t = m['tracking']
    assert t['e_abs_max_m'] == pytest.approx(0.25)
    assert t['e_abs_mean_line_m'] == pytest.approx(0.1)
    assert t['e_abs_mean_arc_m'] == pytest.approx(0.25)
    assert t['e_rms_m'] == pytest.approx(np.sqrt((5000 * 0.01 + 5001 * 0.0625) / 10001))
    assert t['progress_final_m'] == pytest.approx(500.0)
    assert t['path_fraction'] == pytest.approx(500.0 / 520.0)
    assert m['slip'] == pytest.approx({'left_mean': 0.08, 'right_mean': 0.12,
                                       'abs_p95': 0.12, 'abs_max': 0.12})
    assert m['buffer']['offset_max_m'] == pytest.approx(5.0)
    r = m['riser']
    assert r['rigid_angle_max_deg'] == pytest.approx(1.5)
    assert r['vehicle_force_x_initial_N'] == pytest.approx(7500.0 * 500 / 501, rel=1e-3)
    assert r['vehicle_force_x_final_N'] == pytest.approx(2000.0)
    assert r['vehicle_force_y_final_N'] == pytest.approx(5000.0)
    assert r['vehicle_force_z_mean_N'] == pytest.approx(20e3)
    assert r['top_tension_max_N'] == pytest.approx(7e5)
    # after the first 100 s: |Fx| is 2 kN throughout, |Fy| 5 kN but for 3 % at 9 kN
    assert r['vehicle_force_x_p95_N'] == pytest.approx(2000.0)
    assert r['vehicle_force_y_p95_N'] == pytest.approx(5000.0)
    assert r['hose_clearance_min_m'] == pytest.approx(7.0)
    assert r['hose_seabed_length_max_m'] == pytest.approx(12.0)
    assert m['vessel']['speed_max_mps'] == pytest.approx(0.3)
    assert m['run'] == {'wall_s': 10.0}


def test_targets_and_summary() -> None:
    m = mission_metrics(series(), {})
    failed = [target.key for target, _, ok in check_targets(m) if not ok]
    assert failed == []
    text = format_summary(m)
    assert 'tracking.e_abs_max_m' in text and 'lines tracked better than arcs' in text
    assert 'riser.vehicle_force_y_p95_N' in text and 'no band' in text
    assert 'riser.hose_seabed_length_max_m' in text and ' 12  (m of the sag bend' in text
    # the explained differences are reported, never a NO
    rows = {line.split()[0]: line for line in text.splitlines()[2:]}
    for key in ('riser.vehicle_force_x_p95_N', 'riser.hose_clearance_min_m'):
        assert ('reported' in rows[key] and '(README' in rows[key]) or 'riser.md' in rows[key]
    assert ' NO ' not in text


def test_comparison_marks_values_outside_the_band() -> None:
    good = mission_metrics(series(), {})
    bad = mission_metrics(series(), {})
    bad['tracking']['e_abs_max_m'] = 0.9
    bad['tracking']['path_fraction'] = 0.8  # a vehicle that slowed to stay on the path
    rows = format_comparison([('paper_mode', good), ('other', bad)]).splitlines()
    row = next(line for line in rows if line.startswith('tracking.e_abs_max_m'))
    assert '0.25 ' in row and '0.9*' in row
    row = next(line for line in rows if line.startswith('tracking.path_fraction'))
    assert '0.9615 ' in row and '0.8*' in row
    assert 'paper_mode' in rows[0] and 'other' in rows[0]


def test_sag_bend_lies_between_the_buffer_and_the_last_module() -> None:
    # riser from the vessel down to the buffer, a hose sagging to -995 m, a hump over the
    # modules, and the tow span down to the vehicle at -998.5 m
    down = np.column_stack([np.zeros(10), np.zeros(10), np.linspace(0.0, -900.0, 10)])
    hose_x = np.linspace(0.0, 100.0, 101)
    hose_z = -900.0 - 95.0 * np.sin(np.pi * hose_x / 60.0).clip(0.0) \
        + 60.0 * np.sin(np.pi * (hose_x - 60.0) / 40.0).clip(0.0) * (hose_x > 60.0)
    hose_z[-10:] = np.linspace(hose_z[-11], -998.5, 10)
    line = np.vstack([down, np.column_stack([hose_x, np.zeros(101), hose_z])])
    modules = np.array([[75.0, 0.0, -850.0], [80.0, 0.0, -845.0]])
    lowest, resting = sag_bend(line, down[-1], modules)
    assert lowest == pytest.approx(-995.0, abs=0.1) and resting == 0.0
    assert sag_bend(line, down[-1], np.zeros((0, 3)))[0] == pytest.approx(-998.5)
    # the sag bend flattened onto the seabed from x = 20 to 40 m: 20 m resting
    flat = line.copy()
    on_bed = (flat[:, 0] >= 20.0) & (flat[:, 0] <= 40.0) & (np.arange(len(flat)) >= 10)
    flat[on_bed, 2] = -999.9
    assert sag_bend(flat, down[-1], modules)[1] == pytest.approx(20.0)
