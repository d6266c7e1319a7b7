"""First-run compile time of the compiled physics kernels (numba, ``cache=True``).

In a fresh process with an empty numba cache (``NUMBA_CACHE_DIR`` set to a new directory),
then again with the cache that run filled: the wall time to import ``dsm_sim`` and run
every kernel once (a vehicle step and a control period's steps in one call; the riser's
loads, connector Jacobians, the matrix assembly, two integrator steps, the second past the
refresh checks, and the connectors' gaps), as wall time and as the child's CPU time (which
the load of a shared machine does not inflate). The difference is the one-off compile time
a first start pays; every later start loads the kernels from the cache.

    .venv/bin/python bench/bench_compile.py [--repeats 2]
"""

from __future__ import annotations

import argparse
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time

from figures import figure, print_figures

TOUCH_EVERY_KERNEL = """
import numpy as np
from dsm_sim.riser import RiserParams, RiserSystem
from dsm_sim.riser.chain import EndMotion
from dsm_sim.sediment import SedimentParams
from dsm_sim.vehicle import TrackedVehicle
from dsm_sim.vehicle_params import VehicleParams

vehicle = TrackedVehicle(VehicleParams(), SedimentParams())
vehicle.set_track_command(0.5, 0.4)
vehicle.step(0.01, tow_force_world=np.array([-7500.0, 0.0, 20000.0]))
vehicle.advance(10, 0.01, tow_force_world=np.array([-7500.0, 0.0, 20000.0]),
                tow_force_target=np.array([-7000.0, 0.0, 20000.0]), relax=0.1)
riser = RiserSystem(RiserParams())
vessel, tow = np.zeros(3), np.array([100.0, 0.0, -998.5])
state = riser.initial_shape(vessel, tow)
ends = (EndMotion(vessel), EndMotion(tow))
state = riser.integrator.step(state, 0.05, 0.0, ends, ends)
riser.integrator.step(state, 0.05, 0.05, ends, ends)
riser.model.joint_gaps(state)
"""


def timed_run(cache: str) -> tuple[float, float]:
    """Wall time and CPU time (user + system, of the child: what the load of a shared
    machine does not inflate) of one run."""
    env = dict(os.environ, NUMBA_CACHE_DIR=cache, DSM_SIM_KERNELS='numba')
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    start = time.perf_counter()
    subprocess.run([sys.executable, '-c', TOUCH_EVERY_KERNEL], check=True, env=env)
    wall = time.perf_counter() - start
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    return wall, (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)


def spread(values: list[float]) -> str:
    return (f'median {statistics.median(values):.2f} s ({min(values):.2f}..{max(values):.2f})')


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--repeats', type=int, default=2)
    args = parser.parse_args()
    cold, warm = [], []
    for _ in range(args.repeats):
        with tempfile.TemporaryDirectory(prefix='numba_cache_') as cache:
            cold.append(timed_run(cache))
            warm.append(timed_run(cache))
    figures = {}
    for k, kind in enumerate(('wall', 'cpu')):
        first = [c[k] for c in cold]
        cached = [w[k] for w in warm]
        compile_s = [c - w for c, w in zip(first, cached, strict=True)]
        print(f'  {kind} time: import and first run of every kernel, empty cache: '
              f'{spread(first)}; cache filled (a normal start): {spread(cached)}; '
              f'first-run compile time: {spread(compile_s)}')
        figures[f'kernels_first_run_{kind}'] = figure(first, 's')
        figures[f'kernels_cached_start_{kind}'] = figure(cached, 's')
        figures[f'kernels_compile_{kind}'] = figure(compile_s, 's')
    print_figures(figures)

if __name__ == '__main__':
    main()
