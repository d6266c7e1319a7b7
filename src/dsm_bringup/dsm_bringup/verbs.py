"""The ``dsm run`` and ``dsm analyze`` verbs."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

ANIMATION_NAME = 'mission.mp4'


class AnalyzeVerb:
    """Analyse a mission bag: metrics against the paper, JSON, Figs. 15-18, an HTML page."""

    def add_arguments(self, parser: argparse.ArgumentParser) -> None:
        parser.add_argument('bag', type=Path, help='rosbag2 directory of a mission')
        parser.add_argument('--json', type=Path, default=None, help='write the metrics here')
        parser.add_argument('--plots', type=Path, default=None,
                            help='write fig15..fig18 PNG files into this directory')
        parser.add_argument('--html', type=Path, default=None,
                            help='write the report page here (default with --json: '
                                 'analysis.html beside the JSON)')
        parser.add_argument('--animate', nargs='?', const='', default=None,
                            metavar='FILE.mp4|.gif',
                            help='film the mission in 3-D and in plan, sped up to about '
                                 f'60 s (default file: BAG/{ANIMATION_NAME})')
        parser.add_argument('--compare', type=Path, nargs='+', default=[], metavar='BAG',
                            help='other mission bags to tabulate beside this one')

    def main(self, args: argparse.Namespace) -> int:
        from dsm_bringup.analysis import analyze_bag
        from dsm_bringup.analysis.report import format_comparison, format_summary

        film = None
        if args.animate is not None:
            from dsm_bringup.analysis import animation

            film = Path(args.animate) if args.animate else args.bag / ANIMATION_NAME
            animation.check_output(film)  # a bad request is refused before anything is written
            animation.check_bag(args.bag)
        html = args.html
        if html is None and args.json is not None:
            html = args.json.with_name('analysis.html')
        metrics = analyze_bag(args.bag, args.json, args.plots, html)
        for warning in metrics['bag_warnings']:
            print(f'dsm: warning: {warning}', file=sys.stderr)
        print(format_summary(metrics))
        if args.compare:
            runs = [(args.bag.name, metrics)]
            runs += [(bag.name, analyze_bag(bag)) for bag in args.compare]
            print(format_comparison(runs))
        if args.json is not None:
            print(f'metrics written to {args.json}', file=sys.stderr)
        if html is not None:
            print(f'report page written to {html}', file=sys.stderr)
        if film is not None:
            animation.animate_bag(args.bag, film)
            print(f'animation written to {film}', file=sys.stderr)
        return 0


class RunVerb:
    """Simulate, record and analyse the coordinated mining mission."""

    def add_arguments(self, parser: argparse.ArgumentParser) -> None:
        from dsm_bringup.mission import add_mission_arguments

        add_mission_arguments(parser)

    def main(self, args: argparse.Namespace) -> int:
        from dsm_bringup.mission import run_mission

        return run_mission(args)
