"""Step-size study of the coupled mission: the same lockstep mission at several riser steps,
each compared with the finest one.

Runs ``dsm run --inprocess -p sim.coupling.riser_dt:=H`` for every ``--riser-dt`` H (the
vehicle step stays at its default; H must be a whole multiple of it) and reports, for each
run against the run at the smallest H:

- the largest and the 99th-percentile distance between the vehicle positions (/vehicle/odom)
  and the buffer positions (/buffer/pose) at equal stamps;
- the riser's force on the vehicle (/riser/vehicle_wrench, x y z): largest and RMS
  difference, and the RMS difference relative to the RMS force;
- every ``dsm analyze`` metric, with the largest relative difference;
- the wall time of the run.

    .venv/bin/python bench/step_size_study.py [--riser-dt 0.02 0.05 0.1] [--duration 1100]
                                              [--keep DIR]
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np
from compare_metrics import numbers
from figures import print_figures

from dsm_runtime.bag import BagReader
from dsm_runtime.messages import deserialize
from dsm_runtime.node_support import stamp_ns

SERIES = {
    '/vehicle/odom': lambda m: (m.pose.pose.position.x, m.pose.pose.position.y,
                                m.pose.pose.position.z),
    '/buffer/pose': lambda m: (m.pose.position.x, m.pose.position.y, m.pose.position.z),
    '/riser/vehicle_wrench': lambda m: (m.wrench.force.x, m.wrench.force.y, m.wrench.force.z),
}
NOT_METRICS = ('run.', 'analysis_s', 'duration_s')


def run(bag: Path, riser_dt: float, duration: float) -> float:
    """One in-process mission into ``bag``; its wall time (s) from the bag's metadata."""
    command = [sys.executable, '-m', 'dsm_runtime.cli.main', 'run', '--inprocess', '--quiet',
               '--out', str(bag), '--duration', str(duration),
               '-p', f'sim.coupling.riser_dt:={riser_dt}']
    result = subprocess.run(command, capture_output=True, text=True)
    if result.returncode != 0:
        sys.exit(f'step_size_study: riser_dt {riser_dt}: dsm run failed:\n'
                 f'{result.stderr[-2000:]}')
    return float(BagReader(bag).custom_data['dsm.run.wall_s'])


def series(bag: Path) -> dict[str, np.ndarray]:
    """Each compared topic's vectors, ordered by header stamp."""
    by_stamp: dict[str, dict[int, tuple[float, ...]]] = {topic: {} for topic in SERIES}
    for topic, type_name, _, data in BagReader(bag).messages(list(SERIES)):
        msg = deserialize(data, type_name)
        by_stamp[topic][stamp_ns(msg)] = SERIES[topic](msg)
    return {topic: np.array([values[k] for k in sorted(values)])
            for topic, values in by_stamp.items()}


def metrics(bag: Path) -> dict[str, float]:
    data = json.loads((bag / 'analysis.json').read_text())
    return {k: v for k, v in numbers(data).items() if not k.startswith(NOT_METRICS)}


def compare(reference: Path, other: Path) -> dict[str, float]:
    ref, new = series(reference), series(other)
    out: dict[str, float] = {}
    for topic, name in (('/vehicle/odom', 'vehicle'), ('/buffer/pose', 'buffer')):
        distance = np.linalg.norm(new[topic] - ref[topic], axis=1)
        out[f'{name}_position_max_m'] = float(distance.max())
        out[f'{name}_position_p99_m'] = float(np.percentile(distance, 99))
    force, ref_force = new['/riser/vehicle_wrench'], ref['/riser/vehicle_wrench']
    diff = force - ref_force
    for k, axis in enumerate('xyz'):
        rms = float(np.sqrt(np.mean(ref_force[:, k] ** 2)))
        rms_diff = float(np.sqrt(np.mean(diff[:, k] ** 2)))
        out[f'force_{axis}_max_diff_N'] = float(np.abs(diff[:, k]).max())
        out[f'force_{axis}_rms_diff_N'] = rms_diff
        out[f'force_{axis}_rms_diff_rel'] = rms_diff / rms
    ref_metrics, new_metrics = metrics(reference), metrics(other)
    worst, worst_name = 0.0, ''
    for key, value in ref_metrics.items():
        scale = max(abs(value), 1e-12)
        rel = abs(new_metrics.get(key, np.nan) - value) / scale
        if not rel <= worst:
            worst, worst_name = rel, key
    out['metric_max_rel_diff'] = worst
    out['metric_max_rel_diff_name'] = worst_name
    return out


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--riser-dt', type=float, nargs='+', default=[0.02, 0.05, 0.1])
    parser.add_argument('--duration', type=float, default=1100.0)
    parser.add_argument('--keep', type=Path, help='keep the bags in this new directory')
    args = parser.parse_args()
    steps = sorted(args.riser_dt)
    if len(steps) < 2:
        parser.error('--riser-dt needs at least two steps')
    with tempfile.TemporaryDirectory(prefix='dsm_step_study_') as scratch:
        base = args.keep or Path(scratch)
        base.mkdir(parents=True, exist_ok=True)
        bags = {h: base / f'riser_dt_{h:g}' for h in steps}
        walls = {h: run(bags[h], h, args.duration) for h in steps}
        reference = steps[0]
        print(f'mission of {args.duration:g} s, in process; reference riser_dt {reference:g} s '
              f'({walls[reference]:.1f} s wall)')
        figures = {}
        for h in steps[1:]:
            c = compare(bags[reference], bags[h])
            figures[f'riser_dt_{h:g}'] = {**c, 'wall_s': walls[h]}
            print(f'riser_dt {h:g} s: {walls[h]:.1f} s wall')
            print(f"  vehicle position: max {c['vehicle_position_max_m'] * 100:.2f} cm, "
                  f"p99 {c['vehicle_position_p99_m'] * 100:.2f} cm; buffer position: max "
                  f"{c['buffer_position_max_m'] * 100:.2f} cm")
            for axis in 'xyz':
                print(f"  F{axis} on the vehicle: max diff {c[f'force_{axis}_max_diff_N']:.0f} N,"
                      f" RMS diff {c[f'force_{axis}_rms_diff_N']:.1f} N "
                      f"({c[f'force_{axis}_rms_diff_rel'] * 100:.2f} % of the RMS force)")
            print(f"  analysis metrics: largest difference "
                  f"{c['metric_max_rel_diff'] * 100:.3f} % ({c['metric_max_rel_diff_name']})")
    print_figures(figures)
    return 0


if __name__ == '__main__':
    sys.exit(main())
