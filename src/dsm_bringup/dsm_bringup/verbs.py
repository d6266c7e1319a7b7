"""The ``dsm run`` and ``dsm analyze`` verbs."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path


class AnalyzeVerb:
    """Analyse a mission bag: metrics against the paper, JSON, and Figs. 15-18."""

    def add_arguments(self, parser: argparse.ArgumentParser) -> None:
        parser.add_argument('bag', type=Path, help='rosbag2 directory of a mission')
        parser.add_argument('--json', type=Path, default=None, help='write the metrics here')
        parser.add_argument('--plots', type=Path, default=None,
                            help='write fig15..fig18 PNG files into this directory')
        parser.add_argument('--compare', type=Path, nargs='+', default=[], metavar='BAG',
                            help='other mission bags to tabulate beside this one')

    def main(self, args: argparse.Namespace) -> int:
        from dsm_bringup.analysis import analyze_bag
        from dsm_bringup.analysis.report import format_comparison, format_summary

        metrics = analyze_bag(args.bag, args.json, args.plots)
        for warning in metrics['bag_warnings']:
            print(f'dsm: warning: {warning}', file=sys.stderr)
        print(format_summary(metrics))
        if args.compare:
            runs = [(args.bag.name, metrics)]
            runs += [(bag.name, analyze_bag(bag)) for bag in args.compare]
            print(format_comparison(runs))
        if args.json is not None:
            print(f'metrics written to {args.json}', file=sys.stderr)
        return 0


class RunVerb:
    """Simulate, record and analyse the coordinated mining mission."""

    def add_arguments(self, parser: argparse.ArgumentParser) -> None:
        from dsm_bringup.mission import add_mission_arguments

        add_mission_arguments(parser)

    def main(self, args: argparse.Namespace) -> int:
        from dsm_bringup.mission import run_mission

        return run_mission(args)
