"""Every analysis metric of two missions side by side: ``analysis.json`` of a reference run
(e.g. of the baseline checkout) against one or more others, with the relative difference;
exit status 1 if any metric differs by more than ``--tolerance`` (default 1 %).

    dsm run --inprocess --out /tmp/ref        # in the reference checkout
    dsm run --inprocess --out /tmp/new        # here
    .venv/bin/python bench/compare_metrics.py /tmp/ref/analysis.json /tmp/new/analysis.json

Timings (``run.*``, ``analysis_s``) are not metrics and are left out.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import Any

NOT_METRICS = ('run.', 'analysis_s')


def numbers(data: dict[str, Any], prefix: str = '') -> dict[str, float]:
    """The numeric leaves of a nested mapping, by dotted key."""
    out: dict[str, float] = {}
    for key, value in data.items():
        name = f'{prefix}{key}'
        if isinstance(value, dict):
            out.update(numbers(value, f'{name}.'))
        elif isinstance(value, (int, float)) and not isinstance(value, bool):
            out[name] = float(value)
    return out


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('reference', type=Path)
    parser.add_argument('others', type=Path, nargs='+')
    parser.add_argument('--tolerance', type=float, default=0.01, help='relative, default 0.01')
    args = parser.parse_args()
    reference = numbers(json.loads(args.reference.read_text()))
    failed = False
    for path in args.others:
        other = numbers(json.loads(path.read_text()))
        print(f'== {path} against {args.reference}')
        print(f'   {"metric":42s} {"reference":>13s} {"this":>13s} {"difference":>11s}')
        worst = 0.0
        for key in sorted(reference):
            if key.startswith(NOT_METRICS):
                continue
            if key not in other:
                print(f'!! {key:42s} missing')
                failed = True
                continue
            ref, new = reference[key], other[key]
            rel = abs(new - ref) / abs(ref) if ref else abs(new - ref)
            worst = max(worst, rel)
            flag = '!!' if rel > args.tolerance else '  '
            print(f'{flag} {key:42s} {ref:13.6g} {new:13.6g} {100 * rel:10.3f} %')
        print(f'   largest difference {100 * worst:.3f} % (tolerance {100 * args.tolerance:g} %)')
        failed = failed or worst > args.tolerance
    return 1 if failed else 0


if __name__ == '__main__':
    sys.exit(main())
