"""Every benchmark in one command: plain-text figures, and all of them as JSON.

Runs each bench script of this directory in its own process (their plain text is passed
through; each ends with a JSON line of its figures), then two figures of the whole system:

- the real-time factor of the mission, ``dsm run --duration D --no-analysis --quiet``, in
  process and over DDS (wall time and RTF read from the bag's ``dsm.run.*`` metadata);
- the analysis of that mission's bag (``bench_analysis.py``): ``dsm analyze`` with the JSON,
  Figs. 15-18 and the HTML page, as a command and in process, and its animation (MP4).

Each figure is the median and the spread (min..max) over repeats.

``--baseline DIR`` runs every benchmark also on another checkout of the project (a git
worktree with its own ``.venv``, e.g. of the last release), interleaved with this one —
each script baseline first, then this tree; the missions alternate run by run — so that
both sets of figures come from the same machine under the same load, and reports the
ratio of each figure (this tree / baseline). A script the baseline does not have is run
on this tree only.

    .venv/bin/python bench/run_all.py [--quick] [--duration 1100] [--mission-repeats 2]
                                      [--only NAME ...] [--baseline DIR]
                                      [--ros-install DIR [--baseline-ros-install DIR]]
                                      [--scenario FILE ...]
                                      [--json FILE]

``--ros-install DIR`` (a colcon install directory of this tree, ROS 2 Jazzy at /opt/ros/jazzy)
runs the mission on rclpy too, beside the in-process and DDS runs; with
``--baseline-ros-install DIR`` (the baseline's install) the baseline's rclpy missions alternate
with this tree's. ``--scenario FILE`` (a parameter file such as
config/scenarios/moderate.yaml) adds in-process missions of this tree in that scenario
(``dsm run --config FILE``), figures ``mission_rtf_inprocess_<name>``.
"""

from __future__ import annotations

import argparse
import datetime
import json
import os
import platform
import random
import shlex
import statistics
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from commands import dsm_command
from figures import figure

from dsm_runtime.bag import BagReader

BENCH = Path(__file__).resolve().parent
REPO = BENCH.parent
# script -> (full arguments, --quick arguments)
SCRIPTS: dict[str, tuple[list[str], list[str]]] = {
    'bench_runtime_inprocess': ([], []),
    'bench_dds': ([], ['--round-trips', '400', '--repeats', '2', '--odometry', '2000']),
    'bench_recorder': ([], ['--messages', '5000', '--repeats', '2']),
    'bench_vehicle': ([], ['--repeats', '2', '--steps', '500', '--run-repeats', '1']),
    'bench_riser': ([], ['--repeats', '1', '--duration', '20', '--scaling-steps', '20']),
    'bench_waves': ([], ['--repeats', '2']),
    'bench_control': ([], ['--repeats', '2', '--steps', '500']),
    'bench_compile': ([], ['--repeats', '1']),
    'bench_sweep': ([], ['--cases', '4', '--duration', '10']),
    'bench_riser_case': ([], ['--repeats', '1', '--duration', '60']),
    'bench_startup': ([], ['--repeats', '2']),
}
MISSION = 'mission'
ROS_SETUP = Path('/opt/ros/jazzy/env.sh')
QUICK_DURATION = 10.0


class BenchError(RuntimeError):
    """A benchmark that did not run to the end; the message names it."""


@dataclass(frozen=True)
class Tree:
    """A checkout the benchmarks run on: its name in the output, its root and its Python."""

    label: str
    root: Path
    python: str
    ros_install: Path | None = None  # its colcon install directory, for the rclpy missions


def baseline_tree(directory: Path, ros_install: Path | None) -> Tree:
    root = directory.resolve()
    python = root / '.venv' / 'bin' / 'python'
    if not (root / 'bench').is_dir() or not python.is_file():
        raise SystemExit(f'run_all: --baseline {directory}: expected a checkout with bench/ '
                         f'and its own .venv (no {python})')
    return Tree('baseline', root, str(python), ros_install)


def machine() -> dict[str, Any]:
    """What the figures ran on."""
    cpu = platform.processor() or platform.machine()
    cpuinfo = Path('/proc/cpuinfo')
    if cpuinfo.is_file():
        for line in cpuinfo.read_text().splitlines():
            if line.startswith('model name'):
                cpu = line.split(':', 1)[1].strip()
                break
    return {'cpu': cpu, 'cores': os.cpu_count(), 'system': platform.platform(),
            'python': platform.python_version()}


def run_script(name: str, arguments: list[str], tree: Tree) -> dict[str, Any]:
    """Run one bench script, echo its text, return the figures of its final JSON line."""
    print(f'\n== {name} {" ".join(arguments)} [{tree.label}]', flush=True)
    result = subprocess.run([tree.python, str(tree.root / 'bench' / f'{name}.py'), *arguments],
                            capture_output=True, text=True, cwd=tree.root)
    lines = result.stdout.rstrip().splitlines()
    if result.returncode != 0 or not lines:
        sys.stdout.write(result.stdout)
        raise BenchError(f'{name} failed with exit status {result.returncode}: '
                         f'{result.stderr.strip().splitlines()[-1:] or "no output"}')
    print('\n'.join(lines[:-1]), flush=True)
    try:
        return json.loads(lines[-1])['figures']
    except (json.JSONDecodeError, KeyError, TypeError):
        raise BenchError(f'{name}: the last line of its output is not its figures JSON') from None


def mission_command(out: Path, duration: float, transport: str, tree: Tree,
                    scenario: Path | None = None) -> list[str]:
    """`dsm run` in process, over DDS, or on rclpy (in a shell with ROS and the tree's
    ``ros_install`` sourced: ros2 run nodes, ros2 bag record), in the sea of ``scenario`` if
    given; the tree's own `dsm` console script where its venv has one, as a user runs it."""
    arguments = ['run', '--duration', str(duration), '--out', str(out), '--no-analysis',
                 '--quiet', *(['--inprocess'] if transport == 'inprocess' else []),
                 *(['--config', str(scenario)] if scenario is not None else [])]
    if transport == 'rclpy':
        assert tree.ros_install is not None
        return ['bash', '-c', f'source {shlex.quote(str(ROS_SETUP))} && source '
                f'{shlex.quote(str(tree.ros_install / "setup.bash"))} && exec dsm '
                f'{shlex.join(arguments)}']
    return [*dsm_command(tree.python), *arguments]


def run_mission(out: Path, duration: float, transport: str, tree: Tree,
                scenario: Path | None = None) -> dict[str, float]:
    """One `dsm run`: its wall time and real-time factor from the bag's metadata, and the
    wall time of the whole command (``command_s``: the interpreter's start and the imports
    before the run's clock starts included)."""
    env = dict(os.environ, ROS_DOMAIN_ID=str(random.randint(100, 200)))
    if transport == 'rclpy':
        env = {k: v for k, v in env.items() if k != 'DSM_RUNTIME'}
        env.update(ROS_DOMAIN_ID=str(random.randint(1, 100)),
                   ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST')
    start = time.monotonic()
    result = subprocess.run(mission_command(out, duration, transport, tree, scenario),
                            capture_output=True, text=True, cwd=tree.root, env=env)
    command_s = time.monotonic() - start
    if result.returncode != 0:
        lines = result.stderr.strip().splitlines() or ['no output']
        errors = [line for line in lines if 'error' in line.lower()] or lines
        raise BenchError(f'dsm run ({transport}) failed with exit status '
                         f'{result.returncode}: {errors[-1]}')
    custom = BagReader(out).custom_data or {}
    return {**{key: float(custom[f'dsm.run.{key}']) for key in ('wall_s', 'rtf', 'sim_s')},
            'command_s': command_s}


def mission_figures(duration: float, repeats: int, analysis_repeats: int,
                    directory: Path, trees: list[Tree],
                    scenarios: tuple[Path, ...] = ()) -> dict[str, dict[str, Any]]:
    """RTF in process and over DDS of every tree (runs alternating between the trees), and on
    rclpy of every tree with a colcon install (``Tree.ros_install``) if this tree has one;
    then the analysis and the animation of this tree's first in-process bag; figures per tree
    label."""
    figures: dict[str, dict[str, Any]] = {tree.label: {} for tree in trees}
    first_bag: Path | None = None
    print(f'\n== mission: dsm run --duration {duration:g}, {repeats} repeats per transport'
          f'{" and tree" if len(trees) > 1 else ""}', flush=True)
    for transport in ('inprocess', 'dds', *(['rclpy'] if trees[-1].ros_install else [])):
        on = trees if transport != 'rclpy' else [t for t in trees if t.ros_install]
        runs: dict[str, list[dict[str, float]]] = {tree.label: [] for tree in on}
        for k in range(repeats):
            for tree in on:
                out = directory / f'{tree.label}_{transport}_{k}'
                runs[tree.label].append(run_mission(out, duration, transport, tree))
                if tree is trees[-1]:
                    first_bag = first_bag or out
        for tree in on:
            rtf = [r['rtf'] for r in runs[tree.label]]
            wall = [r['wall_s'] for r in runs[tree.label]]
            figures[tree.label][f'mission_rtf_{transport}'] = figure(rtf, 'x real time')
            figures[tree.label][f'mission_wall_{transport}'] = figure(wall, 's')
            figures[tree.label][f'mission_command_{transport}'] = figure(
                [r['command_s'] for r in runs[tree.label]], 's')
            print(f'  {tree.label:8s} {transport:9s} {duration:g} s simulated: RTF median '
                  f'{statistics.median(rtf):.1f} ({min(rtf):.1f}..{max(rtf):.1f}), wall median '
                  f'{statistics.median(wall):.1f} s ({min(wall):.1f}..{max(wall):.1f})',
                  flush=True)
    for scenario in scenarios:
        runs_in_sea = [run_mission(directory / f'{scenario.stem}_{k}', duration, 'inprocess',
                                   trees[-1], scenario=scenario) for k in range(repeats)]
        rtf = [r['rtf'] for r in runs_in_sea]
        wall = [r['wall_s'] for r in runs_in_sea]
        figures[trees[-1].label][f'mission_rtf_inprocess_{scenario.stem}'] = figure(
            rtf, 'x real time')
        figures[trees[-1].label][f'mission_wall_inprocess_{scenario.stem}'] = figure(wall, 's')
        print(f'  {trees[-1].label:8s} {scenario.stem:9s} {duration:g} s simulated in process: '
              f'RTF median {statistics.median(rtf):.1f} ({min(rtf):.1f}..{max(rtf):.1f}), '
              f'wall median {statistics.median(wall):.1f} s', flush=True)
    assert first_bag is not None
    from bench_analysis import analysis_figures, animation_figures

    figures[trees[-1].label].update(analysis_figures(first_bag, analysis_repeats, directory))
    figures[trees[-1].label].update(animation_figures(first_bag, 1, directory))
    return figures


def summary_lines(results: dict[str, dict[str, Any]],
                  baseline: dict[str, dict[str, Any]] | None = None) -> list[str]:
    """The figures of this tree, each with the baseline's and the ratio if there is one."""
    lines = ['', '== summary (median, min..max over n repeats or samples)'
             + ('; baseline, and this tree / baseline' if baseline is not None else '')]
    for script, figures in results.items():
        for name, f in figures.items():
            line = (f'  {script:24s} {name:34s} {f["median"]:12.4g} {f["unit"]:12s} '
                    f'{f["min"]:.4g}..{f["max"]:.4g} (n={f["n"]})')
            b = (baseline or {}).get(script, {}).get(name)
            if b is not None:
                ratio = f['median'] / b['median'] if b['median'] else float('nan')
                line += (f'  | baseline {b["median"]:.4g} ({b["min"]:.4g}..{b["max"]:.4g}), '
                         f'ratio {ratio:.3g}')
            lines.append(line)
    return lines


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--quick', action='store_true',
                        help='a fast smoke pass: few repeats, short runs '
                             f'(mission {QUICK_DURATION:g} s unless --duration is given)')
    parser.add_argument('--duration', type=float, default=None,
                        help='simulated mission time of the RTF runs, s (default 1100)')
    parser.add_argument('--mission-repeats', type=int, default=None,
                        help='missions per transport (default 2, --quick 1)')
    parser.add_argument('--analysis-repeats', type=int, default=None,
                        help='analyses of the mission bag (default 3, --quick 1)')
    parser.add_argument('--only', nargs='+', choices=[*SCRIPTS, MISSION], default=None,
                        help='run only these benchmarks')
    parser.add_argument('--baseline', type=Path, default=None, metavar='DIR',
                        help='also run every benchmark on this checkout (with its own .venv), '
                             'interleaved, and report the ratios')
    parser.add_argument('--ros-install', type=Path, default=None, metavar='DIR',
                        help='a colcon install directory of this tree: the mission also runs '
                             'on rclpy (ROS 2 Jazzy, ros2 run nodes, ros2 bag record)')
    parser.add_argument('--baseline-ros-install', type=Path, default=None, metavar='DIR',
                        help="the baseline's colcon install directory: its mission runs on "
                             'rclpy too, alternating with this tree\'s (needs --ros-install)')
    parser.add_argument('--scenario', type=Path, nargs='+', default=[], metavar='FILE',
                        help='also run the in-process mission of this tree with each of these '
                             'parameter files (dsm run --config FILE)')
    parser.add_argument('--json', type=Path, default=None, metavar='FILE',
                        help='write every figure, the machine and the command here')
    args = parser.parse_args()
    duration = args.duration or (QUICK_DURATION if args.quick else 1100.0)
    if not duration > 0:
        parser.error(f'--duration must be > 0, got {duration}')
    mission_repeats = args.mission_repeats or (1 if args.quick else 2)
    analysis_repeats = args.analysis_repeats or (1 if args.quick else 3)
    selected = args.only or [*SCRIPTS, MISSION]
    info = machine()
    started = datetime.datetime.now(datetime.timezone.utc).isoformat(timespec='seconds')
    print(f'machine: {info["cpu"]}, {info["cores"]} cores, {info["system"]}, '
          f'Python {info["python"]}; started {started}', flush=True)
    if args.baseline_ros_install is not None and args.ros_install is None:
        parser.error('--baseline-ros-install needs --ros-install')
    trees = [Tree('new', REPO, sys.executable, args.ros_install)]
    if args.baseline is not None:
        trees.insert(0, baseline_tree(args.baseline, args.baseline_ros_install))
    results: dict[str, dict[str, dict[str, Any]]] = {tree.label: {} for tree in trees}
    failures: list[str] = []
    for name in selected:
        try:
            if name == MISSION:
                with tempfile.TemporaryDirectory(prefix='bench_mission_') as tmp:
                    scenarios = tuple(path.resolve() for path in args.scenario)
                    for label, figures in mission_figures(duration, mission_repeats,
                                                          analysis_repeats, Path(tmp), trees,
                                                          scenarios).items():
                        results[label][name] = figures
                continue
            full, quick = SCRIPTS[name]
            for tree in trees:
                if (tree.root / 'bench' / f'{name}.py').is_file():
                    results[tree.label][name] = run_script(name, quick if args.quick else full,
                                                           tree)
        except BenchError as exc:
            print(f'run_all: {exc}', file=sys.stderr, flush=True)
            failures.append(name)
    print('\n'.join(summary_lines(results['new'], results.get('baseline'))))
    if args.json is not None:
        args.json.write_text(json.dumps({
            'command': ' '.join(['bench/run_all.py', *sys.argv[1:]]), 'started': started,
            'machine': info, 'quick': args.quick, 'mission_duration_s': duration,
            'failed': failures, 'figures': results['new'],
            **({'baseline': {'directory': str(trees[0].root), 'figures': results['baseline']}}
               if args.baseline is not None else {})}, indent=2) + '\n')
        print(f'figures written to {args.json}')
    return 1 if failures else 0


if __name__ == '__main__':
    sys.exit(main())
