"""The riser's stress metrics: from a synthetic series with known answers, from a bag of
today's RiserState and from one recorded before it had the stresses."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from rosbags.typesys import Stores, get_types_from_msg, get_typestore

from dsm_bringup.analysis import analyze_bag
from dsm_bringup.analysis.metrics import MissionSeries, mission_metrics
from dsm_bringup.analysis.report import check_targets, format_comparison, reported_values
from dsm_runtime import messages
from dsm_runtime.bag import BagWriter

RISER = 'dsm_interfaces/msg/RiserState'
ARC = np.array([0.0, 10.0, 20.0, 25.0, 30.0, 32.0])  # 3 pipe joints, the hose's last 3


def series(stresses: bool = True, events: list | None = None) -> MissionSeries:
    t = np.arange(0.0, 10.05, 0.1)
    n = t.size
    tension = np.tile([7e5, 5e5, 3e5, 2e4, 1e4, 5e3], (n, 1))
    tension[50, 0] = 7.7e5  # a peak at the top: amplification 1.1
    tension[60, 4] = -300.0  # compression on the hose
    extra = {}
    if stresses:
        moment = np.zeros((n, 6))
        moment[70, 2] = 4e4
        utilisation = np.full((n, 3), 0.2)
        utilisation[80, 1] = 0.6
        radius = np.full((n, 3), 50.0)
        radius[90, 1] = 2.0
        radius[:, 2] = np.inf
        extra = dict(bending_moment=moment, utilisation=utilisation, hose_bend_radius=radius,
                     hose_minimum_bend_radius=1.33)
    zeros = np.zeros(n)
    return MissionSeries(
        t_tracking=t, e=zeros, segment_type=zeros.astype(int), t_odom=t,
        vehicle_xy=np.zeros((n, 2)), path_xy=np.zeros((0, 2)), t_slip=t,
        slip=np.zeros((n, 2)), track_speed=np.full((n, 2), 0.5), t_riser=t, rigid_angle=zeros,
        top_tension=tension[:, 0], buffer_xyz=np.zeros((n, 3)), modules_xyz=np.zeros((n, 0, 3)),
        t_vessel=t, vessel_xy=np.zeros((n, 2)), t_wrench=t, force_body=np.zeros((n, 3)),
        riser_arc=ARC, effective_tension=tension, events=events or [], **extra)


COMPRESSION = [{'t': 6.0, 'level': 1, 'source': 'riser', 'code': 'riser_compression',
                'text': 'effective tension -300 N at arc length 30.0 m'},
               {'t': 6.1, 'level': 0, 'source': 'riser', 'code': 'riser_compression_end',
                'text': 'out of compression'}]


def test_stress_metrics_of_a_known_series() -> None:
    r = mission_metrics(series(events=COMPRESSION), {})['riser']
    assert r['effective_tension_max_N'] == 7.7e5 and r['effective_tension_max_arc_m'] == 0.0
    assert r['effective_tension_min_N'] == -300.0 and r['effective_tension_min_arc_m'] == 30.0
    # the steel pipe (the 3 joints the utilisation covers) stays in tension: least 3e5 at 20 m
    assert r['effective_tension_min_rigid_N'] == 3e5
    assert r['effective_tension_min_rigid_arc_m'] == 20.0
    assert r['top_tension_dynamic_amplification'] == pytest.approx(1.1)
    assert r['bending_moment_max_Nm'] == 4e4 and r['bending_moment_max_arc_m'] == 20.0
    assert r['von_mises_utilisation_max'] == 0.6 and r['von_mises_utilisation_max_arc_m'] == 10.0
    assert r['hose_bend_radius_min_m'] == 2.0 and r['hose_bend_radius_min_arc_m'] == 30.0
    assert r['hose_bend_radius_min_to_mbr'] == pytest.approx(2.0 / 1.33)
    assert r['compression_events'] == 1.0
    m = mission_metrics(series(events=COMPRESSION), {})
    failed = {target.key for target, _, ok in check_targets(m) if not ok}
    assert not failed & {'riser.von_mises_utilisation_max', 'riser.hose_bend_radius_min_to_mbr',
                         'riser.effective_tension_min_rigid_N'}
    # the hose's compression episodes are reported beside their explanation, not judged
    assert ('riser.compression_events', 1.0) in {
        (row.key, value) for row, value in reported_values(m)}
    assert 'riser.compression_events' not in {t.key for t, _, _ in check_targets(m)}


def test_limits_fail_outside_and_are_left_out_without_the_stresses() -> None:
    m = mission_metrics(series(), {})
    m['riser']['hose_bend_radius_min_to_mbr'] = 0.8
    m['riser']['von_mises_utilisation_max'] = 1.2
    m['riser']['effective_tension_min_rigid_N'] = -10.0  # the steel pipe in compression
    failed = {t.key for t, _, ok in check_targets(m) if not ok}
    assert {'riser.hose_bend_radius_min_to_mbr', 'riser.von_mises_utilisation_max',
            'riser.effective_tension_min_rigid_N'} <= failed
    old = mission_metrics(series(stresses=False), {})
    r = old['riser']
    assert r['effective_tension_min_N'] == -300.0  # the tension was always recorded
    for key in ('bending_moment_max_Nm', 'von_mises_utilisation_max', 'hose_bend_radius_min_m',
                'compression_events'):
        assert math.isnan(r[key])
    keys = {t.key for t, _, _ in check_targets(old)}
    assert 'riser.von_mises_utilisation_max' not in keys and 'riser.compression_events' not in keys
    row = next(line for line in format_comparison([('old', old)]).splitlines()
               if line.startswith('riser.compression_events'))
    assert 'n/a' in row and '*' not in row


def _riser_message(t: float, n: int) -> object:
    msg = messages.get_message(RISER)()
    msg.header.stamp.sec, msg.header.stamp.nanosec = int(t), round((t % 1) * 1e9)
    msg.arc_length = np.arange(n, dtype=float)
    msg.tension = np.linspace(2e5, -10.0 if t > 0.5 else 10.0, n)
    msg.top_tension = 2e5
    msg.bending_moment = np.full(n, 1e3)
    msg.von_mises = np.full(3, 1e8)
    msg.von_mises_allowable = 3.7e8
    msg.hose_bend_radius = np.full(2, 5.0)
    msg.hose_minimum_bend_radius = 1.33
    return msg


def test_a_bag_of_today_and_one_of_the_old_riser_state(tmp_path: Path) -> None:
    n = 6
    new_bag, old_bag = tmp_path / 'new', tmp_path / 'old'
    with BagWriter(new_bag) as writer:
        handle = writer.add_topic('/riser/state', RISER)
        for k in range(10):
            writer.write(handle, k * 100_000_000, messages.serialize(_riser_message(0.1 * k, n)))
    r = analyze_bag(new_bag)['riser']
    assert r['von_mises_utilisation_max'] == pytest.approx(1e8 / 3.7e8)
    assert r['hose_bend_radius_min_m'] == 5.0 and r['bending_moment_max_Nm'] == 1e3
    assert r['effective_tension_min_N'] == -10.0 and r['effective_tension_min_arc_m'] == 5.0
    assert r['compression_events'] == 0.0  # no /sim/events in this bag
    # the same messages under RiserState's definition before the stresses were appended
    new_fields = {'bending_moment', 'von_mises', 'von_mises_allowable', 'hose_bend_radius',
                  'hose_minimum_bend_radius'}
    old_fields = '\n'.join(line for line in messages.message_definition(RISER).split('\n')
                           if not (len(line.split()) == 2 and line.split()[1] in new_fields))
    store = get_typestore(Stores.EMPTY)
    types = {}
    for block in old_fields.split('=' * 80):
        lines = block.strip().splitlines()
        if lines and lines[0].startswith('MSG: '):
            types.update(get_types_from_msg('\n'.join(lines[1:]), lines[0][5:].strip()))
        elif lines:
            types.update(get_types_from_msg(block, RISER))
    store.register(types)
    Old = store.types[RISER]
    with BagWriter(old_bag) as writer:
        handle = writer.add_topic('/riser/state', RISER, message_definition=old_fields,
                                  type_hash='RIHS01_' + '0' * 64)
        for k in range(10):
            new = _riser_message(0.1 * k, n)
            kwargs = {name: getattr(new, name) for name in Old.__dataclass_fields__
                      if name not in ('header', 'top_force', 'vehicle_force',
                                      'vehicle_force_body', 'buffer_position', 'module_positions')}
            msg = Old(header=store.types['std_msgs/msg/Header'](
                stamp=store.types['builtin_interfaces/msg/Time'](sec=0, nanosec=k * 100_000_000),
                frame_id='map'), top_force=store.types['geometry_msgs/msg/Vector3'](0, 0, 0),
                vehicle_force=store.types['geometry_msgs/msg/Vector3'](0, 0, 0),
                vehicle_force_body=store.types['geometry_msgs/msg/Vector3'](0, 0, 0),
                buffer_position=store.types['geometry_msgs/msg/Point'](0, 0, 0),
                module_positions=[], **kwargs)
            writer.write(handle, k * 100_000_000, store.serialize_cdr(msg, RISER))
    old = analyze_bag(old_bag)['riser']
    assert old['effective_tension_min_N'] == -10.0
    assert math.isnan(old['von_mises_utilisation_max'])
    assert math.isnan(old['compression_events'])


def test_vessel_motions_at_the_hang_off_of_a_known_series() -> None:
    """Heave from the first sample (the calm equilibrium), its range, roll and pitch peaks."""
    s = series()
    t = s.t_vessel
    s.vessel_z = -8.0 + 0.5 * np.sin(2 * np.pi * t / 10.0) - 0.1 * (t > 9.0)
    s.vessel_rpy = np.column_stack([0.02 * np.sin(t), -0.05 * np.cos(t), np.zeros_like(t)])
    v = mission_metrics(s, {})['vessel']
    heave = s.vessel_z - s.vessel_z[0]
    assert v['hangoff_heave_max_m'] == pytest.approx(np.max(np.abs(heave)))
    assert v['hangoff_heave_range_m'] == pytest.approx(np.ptp(s.vessel_z))
    assert v['roll_max_deg'] == pytest.approx(np.degrees(np.max(np.abs(0.02 * np.sin(t)))))
    assert v['pitch_max_deg'] == pytest.approx(np.degrees(0.05))
    assert math.isnan(mission_metrics(series(), {})['vessel']['hangoff_heave_max_m'])
