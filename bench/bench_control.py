"""Cost of one controller step (tracking error + fuzzy speed + fuzzy-adaptive PID ratio) and
of one vessel-planner re-plan.

Runs the closed loop on the kinematic vehicle along the default key-hole path, timing only
the controller step, for full Mamdani inference, for the precomputed surfaces and for the
enhanced controller mode (curvature feed-forward); prints median and p90 per step
(microseconds) and the spread of the per-repeat medians, then the differences between
surface and full inference (random inputs, and a closed-loop run), then the cost of the
planner's look-ahead goal (hose-force plan with config/control.yaml's map) at every
re-plan along the path.

    .venv/bin/python bench/bench_control.py [--repeats 5] [--steps 3000]
"""

from __future__ import annotations

import argparse
import time

import numpy as np
from figures import figure, print_figures

from dsm_control.kinematic import KinematicTrackedVehicle, KinematicVehicleState
from dsm_control.path import KeyholePath, PathParams
from dsm_control.ratio import (
    CurvatureFeedforwardRatioController,
    FuzzyAdaptivePidRatioController,
    RatioControllerParams,
)
from dsm_control.speed import FuzzySpeedController, SpeedControllerParams
from dsm_control.tracking import PathTracker
from dsm_control.vessel_planner import VesselFollowPlanner, VesselPlannerParams

DT = 0.1


def time_steps(use_surface: bool, steps: int, seed: int, enhanced: bool = False) -> np.ndarray:
    path = KeyholePath.from_params(PathParams())
    tracker = PathTracker(path)
    speed_ctl = FuzzySpeedController(SpeedControllerParams(use_surface=use_surface))
    if enhanced:
        ratio_ctl = CurvatureFeedforwardRatioController(
            RatioControllerParams(controller_mode="enhanced"))
    else:
        ratio_ctl = FuzzyAdaptivePidRatioController(
            RatioControllerParams(use_surface=use_surface))
    vehicle = KinematicTrackedVehicle(state=KinematicVehicleState(y=-0.5, yaw=0.1))
    rng = np.random.default_rng(seed)
    out = np.empty(steps)
    clock = time.perf_counter_ns
    for k in range(steps):
        st = vehicle.state
        start = clock()
        err = tracker.update(st.x, st.y, st.yaw)
        speed = speed_ctl.compute(err.e, err.alpha)
        if enhanced:
            ratio = ratio_ctl.update(err.e, err.alpha, DT, speed, err.radius)
        else:
            ratio = ratio_ctl.update(err.e, err.alpha, DT, err.nominal_ratio)
        left, right = ratio_ctl.track_speeds(speed, ratio)
        out[k] = (clock() - start) * 1e-3
        slip = rng.uniform(0.05, 0.15, 2)
        vehicle.step(left, right, DT, slip[0], slip[1], 0.002 * rng.standard_normal())
    return out


def time_replans(stride: int = 10) -> np.ndarray:
    """Milliseconds per look-ahead goal of the default planner, the vehicle on the path and
    the buffer 70 m to its right, at every ``stride``-th 5 m station."""
    path = KeyholePath.from_params(PathParams())
    points = path.sample(1.0)
    planner = VesselFollowPlanner(VesselPlannerParams(plan="hose_force"))
    planner.set_path(points)
    out = []
    clock = time.perf_counter_ns
    for k in range(0, len(points) - 1, 5 * stride):
        x, y = points[k]
        start = clock()
        planner._plan((float(x), float(y)), (float(x), float(y) - 70.0))
        out.append((clock() - start) * 1e-6)
    return np.array(out)


def surface_errors(points: int) -> None:
    """Largest |surface - full| over random inputs (23 % outside the universes), per output,
    absolute and relative to the output universe width; then along a closed-loop run, the
    largest difference in the commanded V and i between the two controller variants."""
    rng = np.random.default_rng(0)
    speed, ratio = FuzzySpeedController(), FuzzyAdaptivePidRatioController()
    assert speed.surface is not None and ratio.surface is not None
    x = np.column_stack([rng.uniform(-1.3, 1.3, points), rng.uniform(-0.65, 0.65, points)])
    print(f"surface ({speed.params.surface_resolution}^2) vs full inference, "
          f"{points} random inputs: max |difference|")
    for system, surface in ((speed.system, speed.surface), (ratio.system, ratio.surface)):
        diff = np.abs(surface.evaluate_batch(x) - system.evaluate(x)).max(axis=0)
        for var, d in zip(system.outputs, diff, strict=True):
            print(f"  {var.name:4s} {d:.2e} absolute, {d / (var.high - var.low):.2e} of width")
    full_speed = FuzzySpeedController(SpeedControllerParams(use_surface=False))
    full_ratio = FuzzyAdaptivePidRatioController(RatioControllerParams(use_surface=False))
    path = KeyholePath.from_params(PathParams())
    tracker = PathTracker(path)
    vehicle = KinematicTrackedVehicle(state=KinematicVehicleState(y=-0.5, yaw=0.1))
    dv = di = 0.0
    while True:
        st = vehicle.state
        err = tracker.update(st.x, st.y, st.yaw)
        if err.finished:
            break
        v = speed.compute(err.e, err.alpha)
        i = ratio.update(err.e, err.alpha, DT, err.nominal_ratio)
        dv = max(dv, abs(v - full_speed.compute(err.e, err.alpha)))
        di = max(di, abs(i - full_ratio.update(err.e, err.alpha, DT, err.nominal_ratio)))
        left, right = ratio.track_speeds(v, i)
        slip = rng.uniform(0.05, 0.15, 2)
        vehicle.step(left, right, DT, slip[0], slip[1], 0.002 * rng.standard_normal())
    print(f"  closed loop over the whole path, surface vs full controllers in lockstep: "
          f"max |dV| {dv:.2e} m/s, max |di| {di:.2e}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--steps", type=int, default=3000)
    args = parser.parse_args()
    print(f"controller step, {args.repeats} repeats x {args.steps} steps (us per step)")
    figures = {}
    for label, use_surface, enhanced in (("full inference", False, False),
                                         ("precomputed surface", True, False),
                                         ("enhanced mode", True, True)):
        runs = [time_steps(use_surface, args.steps, seed, enhanced)
                for seed in range(args.repeats)]
        every = np.concatenate(runs)
        medians = [np.median(r) for r in runs]
        print(f"  {label:20s} median {np.median(every):7.1f}  p90 {np.percentile(every, 90):7.1f}"
              f"  repeat medians {min(medians):.1f}..{max(medians):.1f}")
        key = 'enhanced' if enhanced else 'surface' if use_surface else 'full'
        figures[f'controller_step_{key}'] = figure(medians, 'us', float(np.median(every)))
    replans = [time_replans() for _ in range(args.repeats)]
    every = np.concatenate(replans)
    print(f"vessel planner re-plan (hose force), {every.size} goals: median "
          f"{np.median(every):.1f} ms, p90 {np.percentile(every, 90):.1f} ms, "
          f"max {every.max():.1f} ms")
    figures['planner_replan'] = figure([np.median(r) for r in replans], 'ms',
                                       float(np.median(every)))
    surface_errors(20000)
    print_figures(figures)


if __name__ == "__main__":
    main()
