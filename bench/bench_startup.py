"""A command's fixed cost: the whole `dsm run` of a short in-process mission, and its exit.

1. ``dsm run --inprocess --no-analysis --quiet --duration D`` (1 s by default: ten control
   steps), run by each ``--dsm`` console script in turn (this tree's by default; give another
   tree's, e.g. ../wt/baseline/.venv/bin/dsm, to compare them run by run): the interpreter's
   start, the imports, the nodes, the run, the bag's closing and the exit.
2. The exit alone, for this tree: the time from the end of the console script's work (the
   verb returned, the collector frozen, :mod:`dsm_runtime.process`) to the process's end,
   the interpreter's finalisation.

Prints median and spread (min..max) over repeats. Run:

    .venv/bin/python bench/bench_startup.py [--repeats 5] [--duration 1] [--dsm PATH ...]
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from commands import dsm_command
from figures import figure, print_figures

os.environ.setdefault('OMP_NUM_THREADS', '1')

# this tree's console script, reporting when its work has ended
EXIT_PROBE = '''
import sys, time
from dsm_runtime.cli.command import run
sys.argv = ['dsm', *sys.argv[1:]]
status = run()
print(time.time(), flush=True)
sys.exit(status)
'''


def mission(command: list[str], out: Path, duration: float) -> list[str]:
    return [*command, 'run', '--inprocess', '--no-analysis', '--quiet', '--duration',
            f'{duration:g}', '--out', str(out)]


def timed(argv: list[str]) -> tuple[float, str]:
    """The wall time of a command, and its standard output (it must succeed)."""
    start = time.time()
    result = subprocess.run(argv, capture_output=True, text=True)
    end = time.time()
    if result.returncode != 0:
        lines = result.stderr.strip().splitlines() or ['no output']
        raise SystemExit(f'bench_startup: {argv[0]} failed ({result.returncode}): {lines[-1]}')
    return end - start, result.stdout


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--repeats', type=int, default=5)
    parser.add_argument('--duration', type=float, default=1.0, help='s of mission')
    parser.add_argument('--dsm', type=Path, nargs='+', default=None, metavar='PATH',
                        help="console scripts to time in turn (default: this tree's)")
    args = parser.parse_args()
    commands = ([[str(path)] for path in args.dsm] if args.dsm
                else [dsm_command(sys.executable)])
    names = [' '.join(command) for command in commands]
    whole: dict[str, list[float]] = {name: [] for name in names}
    exits: list[float] = []
    with tempfile.TemporaryDirectory(prefix='bench_startup_') as tmp:
        for k in range(args.repeats + 1):  # the first round loads the caches: not counted
            for index, (name, command) in enumerate(zip(names, commands, strict=True)):
                wall, _ = timed(mission(command, Path(tmp) / f'{index}_{k}', args.duration))
                if k:
                    whole[name].append(wall)
            _, stdout = timed(mission([sys.executable, '-c', EXIT_PROBE],
                                      Path(tmp) / f'exit_{k}', args.duration))
            if k:
                exits.append(time.time() - float(stdout.strip().splitlines()[-1]))
    figures = {}
    for index, name in enumerate(names):
        values = whole[name]
        print(f'{args.duration:g} s in-process mission, the whole command, {name}: '
              f'{min(values):.2f}..{max(values):.2f} s', flush=True)
        figures[f'startup_command_{index}'] = figure(values, 's')
    print(f'the exit after the work, this tree: {min(exits):.3f}..{max(exits):.3f} s',
          flush=True)
    figures['startup_exit'] = figure(exits, 's')
    print_figures(figures)
    return 0


if __name__ == '__main__':
    sys.exit(main())
