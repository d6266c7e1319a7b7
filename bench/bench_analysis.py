"""The analysis of a mission bag: `dsm analyze` with the HTML page, and the animation.

1. ``dsm analyze BAG --json FILE --plots DIR`` (with the report page beside the JSON) run as
   a command, start-up included: what a user waits for. Target: <= 5 s for the full mission.
2. The same work in this process (``analyze_bag`` with JSON, Figs. 15-18 and the HTML page).
3. ``animate_bag`` of the bag into an MP4 (matplotlib and ffmpeg). Target: <= 60 s for the
   full mission.

Without ``--bag``, a mission of ``--duration`` s is run first (``dsm run --inprocess``).
Prints median and spread (min..max) over repeats, of wall time and of CPU time (user + system,
this process and its children: the figure a loaded machine changes least).
Usage: python bench/bench_analysis.py [--bag BAG | --duration S] [--repeats R]
                                      [--animation-repeats R]
"""

from __future__ import annotations

import argparse
import os
import resource
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

from commands import dsm_command
from figures import figure, print_figures

REPO = Path(__file__).resolve().parent.parent


def _dsm(*arguments: str) -> None:
    result = subprocess.run([*dsm_command(sys.executable), *arguments],
                            capture_output=True, text=True, cwd=REPO)
    if result.returncode != 0:
        lines = result.stderr.strip().splitlines() or ['no output']
        raise SystemExit(f'dsm {arguments[0]} failed ({result.returncode}): {lines[-1]}')


def _cpu_s() -> float:
    """CPU time so far of this process and its waited-for children, s."""
    own, children = (resource.getrusage(who) for who in
                     (resource.RUSAGE_SELF, resource.RUSAGE_CHILDREN))
    return own.ru_utime + own.ru_stime + children.ru_utime + children.ru_stime


def _report(label: str, times: list[float], cpu: list[float]) -> None:
    print(f'  {label}: median {statistics.median(times):.2f} s '
          f'({min(times):.2f}..{max(times):.2f}, {len(times)} repeats), CPU median '
          f'{statistics.median(cpu):.2f} s', flush=True)


def analysis_figures(bag: Path, repeats: int, directory: Path) -> dict[str, Any]:
    """`dsm analyze` as a command and ``analyze_bag`` in process, both with the HTML page."""
    from dsm_bringup.analysis import analyze_bag

    command, inprocess, command_cpu, inprocess_cpu = [], [], [], []
    for k in range(repeats):
        out = directory / f'cli_{k}'
        start, cpu = time.perf_counter(), _cpu_s()
        _dsm('analyze', str(bag), '--json', str(out / 'analysis.json'), '--plots',
             str(out / 'plots'))
        command.append(time.perf_counter() - start)
        command_cpu.append(_cpu_s() - cpu)
        assert (out / 'analysis.html').is_file()
        out = directory / f'inprocess_{k}'
        start, cpu = time.perf_counter(), _cpu_s()
        analyze_bag(bag, out / 'analysis.json', out / 'plots', out / 'analysis.html')
        inprocess.append(time.perf_counter() - start)
        inprocess_cpu.append(_cpu_s() - cpu)
    size = sum(f.stat().st_size for f in bag.iterdir()) / 2**20
    _report(f'dsm analyze of a {size:.1f} MiB bag (JSON, Figs. 15-18, HTML page)', command,
            command_cpu)
    _report('the same in this process (analyze_bag)', inprocess, inprocess_cpu)
    return {'analyze_command_html': figure(command, 's'),
            'analyze_command_html_cpu': figure(command_cpu, 's'),
            'analysis_with_plots_html': figure(inprocess, 's'),
            'analysis_with_plots_html_cpu': figure(inprocess_cpu, 's')}


def animation_figures(bag: Path, repeats: int, directory: Path) -> dict[str, Any]:
    """``animate_bag`` into an MP4; nothing when ffmpeg is missing."""
    from dsm_bringup.analysis.animation import animate_bag

    if repeats < 1:
        return {}
    if shutil.which('ffmpeg') is None:
        print('  animation: skipped, ffmpeg is not installed', flush=True)
        return {}
    times, cpu_times = [], []
    for k in range(repeats):
        start, cpu = time.perf_counter(), _cpu_s()
        animate_bag(bag, directory / f'mission_{k}.mp4')
        times.append(time.perf_counter() - start)
        cpu_times.append(_cpu_s() - cpu)
    _report('animation of the bag into an MP4 (about 60 s of film)', times, cpu_times)
    return {'animation_mp4': figure(times, 's'), 'animation_mp4_cpu': figure(cpu_times, 's')}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--bag', type=Path, default=None, help='a mission bag to analyse')
    parser.add_argument('--duration', type=float, default=1100.0,
                        help='without --bag: simulated time of the mission run first, s')
    parser.add_argument('--repeats', type=int, default=3)
    parser.add_argument('--animation-repeats', type=int, default=1,
                        help='animations of the bag (0: none)')
    args = parser.parse_args()
    os.environ.setdefault('OMP_NUM_THREADS', '1')
    with tempfile.TemporaryDirectory(prefix='bench_analysis_') as tmp:
        directory = Path(tmp)
        bag = args.bag
        if bag is None:
            bag = directory / 'mission'
            print(f'mission: dsm run --inprocess --duration {args.duration:g}', flush=True)
            _dsm('run', '--inprocess', '--duration', str(args.duration), '--out', str(bag),
                 '--no-analysis', '--quiet')
        figures = analysis_figures(bag, args.repeats, directory)
        figures.update(animation_figures(bag, args.animation_repeats, directory))
    print_figures(figures)


if __name__ == '__main__':
    main()
