"""Riser iteration-matrix benchmark: the riser case's integrator (its matrix refreshed when a
body has turned by ``WAVE_ROTATION_LIMIT``, riser.md) against the same case with the matrix
rebuilt and refactored at every step, the reference any faster refresh rule has to stay
near.

Four sea states of config/studies/riser_risk.yaml's box (a median, a steep, a long and a
light sea), each a riser case of the study (60 s ramp, ``--duration`` s of sea, held). Prints
per case the wall time of both and how far the shipped integrator's samples lie from the
every-step reference: the largest difference of the top tension, of the effective tension
along the steel pipe and along the hose, and of the bending moment. Run:

    .venv/bin/python bench/bench_riser_matrix.py [--duration 600] [--cases median heavy]
"""

from __future__ import annotations

import argparse
import dataclasses
import os
import sys
import time

import numpy as np
from figures import figure, print_figures

os.environ.setdefault('OMP_NUM_THREADS', '1')

from dsm_bringup.config_files import CONFIG_FILES, default_config_dir
from dsm_bringup.sweep.riser_case import run_riser_case
from dsm_bringup.sweep.riser_params import RiserCaseParams, case_parameters

SEA = {'sim.riser.ocean.waves.type': 'jonswap', 'sim.riser.ocean.waves.gamma': 3.3,
       'sim.riser.ocean.waves.spreading_s': 10.0, 'sim.riser.ocean.waves.ramp_time': 60.0}
# Hs (m), Tp (s), wave direction (deg), current amplitude (m/s), its direction (deg), seed
CASES = {'median': (3.32, 12.46, 97.93, 0.12, 260.22, 966316),
         'heavy': (4.94, 10.84, 284.13, 0.74, 121.19, 236667),
         'long': (4.36, 14.64, 289.9, 0.16, 231.19, 268408),
         'light': (0.75, 8.35, 356.38, 0.52, 290.11, 860405)}


def parameters(case: tuple[float, ...]) -> RiserCaseParams:
    hs, tp, direction, current, current_direction, seed = case
    overrides = dict(SEA)
    overrides.update({'sim.riser.ocean.waves.hs': hs, 'sim.riser.ocean.waves.tp': tp,
                      'sim.riser.ocean.waves.direction_deg': direction,
                      'sim.riser.ocean.current_amplitude': current,
                      'sim.riser.ocean.current_direction_deg': current_direction,
                      'sim.riser.ocean.waves.seed': int(seed)})
    files = [default_config_dir() / name for name in CONFIG_FILES]
    return case_parameters(files, overrides)


def every_step(params: RiserCaseParams) -> RiserCaseParams:
    """The same case with the iteration matrix rebuilt at every step."""
    integrator = dataclasses.replace(params.riser.integrator, jacobian_interval=1)
    return dataclasses.replace(params, riser=dataclasses.replace(params.riser,
                                                                 integrator=integrator))


def run(params: RiserCaseParams, duration: float) -> tuple[float, object]:
    start = time.perf_counter()
    result = run_riser_case(params, 'held', duration)
    wall = time.perf_counter() - start
    if result.divergence is not None:
        raise SystemExit(f'bench_riser_matrix: the case diverged: {result.divergence}')
    return wall, result.record.series()


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--duration', type=float, default=600.0, help='s of sea after the ramp')
    parser.add_argument('--cases', nargs='+', choices=tuple(CASES), default=list(CASES))
    args = parser.parse_args()
    run(parameters(CASES['light']), 5.0)  # numba's caches and the imports
    figures = {}
    for name in args.cases:
        params = parameters(CASES[name])
        wall, shipped = run(params, args.duration)
        wall_ref, reference = run(every_step(params), args.duration)
        steel = shipped.utilisation.shape[1]
        tension = np.abs(shipped.effective_tension - reference.effective_tension)
        top = float(np.max(np.abs(shipped.top_tension - reference.top_tension)))
        moment = float(np.max(np.abs(shipped.bending_moment - reference.bending_moment)))
        print(f'{name}: {wall:.2f} s (every step {wall_ref:.2f} s); off the every-step '
              f'reference by top tension {top:.0f} N, effective tension steel '
              f'{tension[:, :steel].max():.0f} N / hose {tension[:, steel:].max():.0f} N, '
              f'bending moment {moment:.0f} N m', flush=True)
        figures[f'riser_matrix_{name}_wall'] = figure([wall], 's')
        figures[f'riser_matrix_{name}_top_tension_error'] = figure([top], 'N')
    print_figures(figures)
    return 0


if __name__ == '__main__':
    sys.exit(main())
