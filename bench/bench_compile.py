"""First-run compile time of the compiled physics kernels (numba, ``cache=True``).

In a fresh process with an empty numba cache (``NUMBA_CACHE_DIR`` set to a new directory),
then again with the cache that run filled: the wall time to import ``dsm_sim`` and run
every kernel once (a vehicle step; the riser's loads, connector Jacobians and one
integrator step). The difference is the one-off compile time a first start pays; every
later start loads the kernels from the cache.

    .venv/bin/python bench/bench_compile.py [--repeats 2]
"""

from __future__ import annotations

import argparse
import os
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
riser = RiserSystem(RiserParams())
vessel, tow = np.zeros(3), np.array([100.0, 0.0, -998.5])
state = riser.initial_shape(vessel, tow)
ends = (EndMotion(vessel), EndMotion(tow))
riser.integrator.step(state, 0.05, 0.0, ends, ends)
"""


def timed_run(cache: str) -> float:
    env = dict(os.environ, NUMBA_CACHE_DIR=cache, DSM_SIM_KERNELS='numba')
    start = time.perf_counter()
    subprocess.run([sys.executable, '-c', TOUCH_EVERY_KERNEL], check=True, env=env)
    return time.perf_counter() - start


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--repeats', type=int, default=2)
    args = parser.parse_args()
    cold, warm = [], []
    for _ in range(args.repeats):
        with tempfile.TemporaryDirectory(prefix='numba_cache_') as cache:
            cold.append(timed_run(cache))
            warm.append(timed_run(cache))
    compile_s = [c - w for c, w in zip(cold, warm, strict=True)]
    print(f'  import and first run of every kernel, empty cache: median '
          f'{statistics.median(cold):.2f} s ({min(cold):.2f}..{max(cold):.2f})')
    print(f'  the same, cache filled (a normal start): median {statistics.median(warm):.2f} s '
          f'({min(warm):.2f}..{max(warm):.2f})')
    print(f'  first-run compile time: median {statistics.median(compile_s):.2f} s '
          f'({min(compile_s):.2f}..{max(compile_s):.2f}, {args.repeats} repeats)')
    print_figures({'kernels_first_run': figure(cold, 's'),
                   'kernels_cached_start': figure(warm, 's'),
                   'kernels_compile': figure(compile_s, 's')})


if __name__ == '__main__':
    main()
