"""Every benchmark in one command: plain-text figures, and all of them as JSON.

Runs each bench script of this directory in its own process (their plain text is passed
through; each ends with a JSON line of its figures), then two figures of the whole system:

- the real-time factor of the mission, ``dsm run --duration D --no-analysis --quiet``, in
  process and over DDS (wall time and RTF read from the bag's ``dsm.run.*`` metadata);
- the analysis of that mission's bag (``bench_analysis.py``): ``dsm analyze`` with the JSON,
  Figs. 15-18 and the HTML page, as a command and in process, and its animation (MP4).

Each figure is the median and the spread (min..max) over repeats.

    .venv/bin/python bench/run_all.py [--quick] [--duration 1100] [--mission-repeats 2]
                                      [--only NAME ...] [--json FILE]
"""

from __future__ import annotations

import argparse
import datetime
import json
import os
import platform
import random
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path
from typing import Any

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
    'bench_control': ([], ['--repeats', '2', '--steps', '500']),
    'bench_sweep': ([], ['--cases', '4', '--duration', '10']),
}
MISSION = 'mission'
QUICK_DURATION = 10.0


class BenchError(RuntimeError):
    """A benchmark that did not run to the end; the message names it."""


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


def run_script(name: str, arguments: list[str]) -> dict[str, Any]:
    """Run one bench script, echo its text, return the figures of its final JSON line."""
    print(f'\n== {name} {" ".join(arguments)}'.rstrip(), flush=True)
    result = subprocess.run([sys.executable, str(BENCH / f'{name}.py'), *arguments],
                            capture_output=True, text=True, cwd=REPO)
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


def run_mission(out: Path, duration: float, inprocess: bool) -> dict[str, float]:
    """One `dsm run`; its wall time and real-time factor from the bag's metadata."""
    command = [sys.executable, '-m', 'dsm_runtime.cli.main', 'run', '--duration',
               str(duration), '--out', str(out), '--no-analysis', '--quiet']
    if inprocess:
        command.append('--inprocess')
    env = dict(os.environ, ROS_DOMAIN_ID=str(random.randint(100, 200)))
    result = subprocess.run(command, capture_output=True, text=True, cwd=REPO, env=env)
    if result.returncode != 0:
        lines = result.stderr.strip().splitlines() or ['no output']
        errors = [line for line in lines if 'error' in line.lower()] or lines
        raise BenchError(f'dsm run ({"inprocess" if inprocess else "dds"}) failed with exit '
                         f'status {result.returncode}: {errors[-1]}')
    custom = BagReader(out).custom_data or {}
    return {key: float(custom[f'dsm.run.{key}']) for key in ('wall_s', 'rtf', 'sim_s')}


def mission_figures(duration: float, repeats: int, analysis_repeats: int,
                    directory: Path) -> dict[str, Any]:
    """RTF in process and over DDS, then the analysis and the animation of the first
    in-process bag."""
    figures: dict[str, Any] = {}
    first_bag: Path | None = None
    print(f'\n== mission: dsm run --duration {duration:g}, {repeats} repeats per transport',
          flush=True)
    for transport in ('inprocess', 'dds'):
        runs = []
        for k in range(repeats):
            out = directory / f'{transport}_{k}'
            runs.append(run_mission(out, duration, transport == 'inprocess'))
            first_bag = first_bag or out
        rtf = [r['rtf'] for r in runs]
        wall = [r['wall_s'] for r in runs]
        figures[f'mission_rtf_{transport}'] = figure(rtf, 'x real time')
        figures[f'mission_wall_{transport}'] = figure(wall, 's')
        print(f'  {transport:9s} {duration:g} s simulated: RTF median {statistics.median(rtf):.1f}'
              f' ({min(rtf):.1f}..{max(rtf):.1f}), wall median {statistics.median(wall):.1f} s '
              f'({min(wall):.1f}..{max(wall):.1f})', flush=True)
    assert first_bag is not None
    from bench_analysis import analysis_figures, animation_figures

    figures.update(analysis_figures(first_bag, analysis_repeats, directory))
    figures.update(animation_figures(first_bag, 1, directory))
    return figures


def summary_lines(results: dict[str, dict[str, Any]]) -> list[str]:
    lines = ['', '== summary (median, min..max over n repeats or samples)']
    for script, figures in results.items():
        for name, f in figures.items():
            lines.append(f'  {script:24s} {name:34s} {f["median"]:12.4g} {f["unit"]:12s} '
                         f'{f["min"]:.4g}..{f["max"]:.4g} (n={f["n"]})')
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
    results: dict[str, dict[str, Any]] = {}
    failures: list[str] = []
    for name in selected:
        try:
            if name == MISSION:
                with tempfile.TemporaryDirectory(prefix='bench_mission_') as tmp:
                    results[name] = mission_figures(duration, mission_repeats,
                                                    analysis_repeats, Path(tmp))
            else:
                full, quick = SCRIPTS[name]
                results[name] = run_script(name, quick if args.quick else full)
        except BenchError as exc:
            print(f'run_all: {exc}', file=sys.stderr, flush=True)
            failures.append(name)
    print('\n'.join(summary_lines(results)))
    if args.json is not None:
        args.json.write_text(json.dumps({
            'command': ' '.join(['bench/run_all.py', *sys.argv[1:]]), 'started': started,
            'machine': info, 'quick': args.quick, 'mission_duration_s': duration,
            'failed': failures, 'figures': results}, indent=2) + '\n')
        print(f'figures written to {args.json}')
    return 1 if failures else 0


if __name__ == '__main__':
    sys.exit(main())
