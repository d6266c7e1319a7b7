"""The mission report as one self-contained HTML page (figures embedded, no network)."""

from __future__ import annotations

import base64
import html
import math
import re
from collections.abc import Iterator
from pathlib import Path
from typing import Any

from dsm_bringup.analysis.report import check_targets, lines_are_better, reported_values
from dsm_runtime.arguments import ros_yaml_load

NOT_METRICS = ('run', 'events', 'plots', 'bag_warnings', 'analysis_s')
# set by `dsm run` on every mission (the mode, shown under Run; what the nodes wait for at
# start)
MISSION_PLUMBING = ('mode', 'lockstep.wait_for_nodes', 'lockstep.wait_subscribers',
                    'lockstep.settle_time')
EVENT_LEVELS = ('info', 'warn', 'error')
SECTION_HEADER = re.compile(r'^# (\S+\.ya?ml)$', re.MULTILINE)

STYLE = """
body { font-family: sans-serif; margin: 1.5em auto; max-width: 1200px; color: #222; }
h1 { font-size: 1.5em; } h2 { font-size: 1.2em; margin-top: 1.6em; }
table { border-collapse: collapse; margin: 0.5em 0; }
th, td { border: 1px solid #ccc; padding: 0.25em 0.6em; text-align: left; }
td.num { text-align: right; font-family: monospace; }
tr.ok td.verdict { color: #1a7f37; } tr.out td.verdict { color: #cf222e; font-weight: bold; }
tr.reported td.verdict { color: #57606a; }
tr.error td { background: #ffebe9; } tr.warn td { background: #fff8c5; }
figure { margin: 1em 0; } figure img { max-width: 100%; border: 1px solid #ddd; }
p.note { color: #555; }
"""


def number_html(value: Any) -> str:
    """A table cell's text: four significant digits, n/a for NaN and infinities."""
    if isinstance(value, bool) or not isinstance(value, int | float):
        return html.escape(str(value))
    if not math.isfinite(value):
        return 'n/a'
    return f'{value:.4g}'


def flat_metrics(metrics: dict[str, Any], prefix: str = '') -> Iterator[tuple[str, Any]]:
    """Every numeric leaf of the metrics as (dotted key, value), run data left out."""
    for key, value in metrics.items():
        if not prefix and key in NOT_METRICS:
            continue
        if isinstance(value, dict):
            yield from flat_metrics(value, f'{prefix}{key}.')
        elif isinstance(value, int | float) and not isinstance(value, bool):
            yield f'{prefix}{key}', value


def _flatten(values: dict[str, Any], prefix: str, out: dict[str, Any]) -> None:
    for key, value in values.items():
        if isinstance(value, dict):
            _flatten(value, f'{prefix}{key}.', out)
        else:
            out[f'{prefix}{key}'] = value


def parameters_of(text: str) -> dict[str, Any]:
    """``{'node.param': value}`` of ROS 2 parameter files (later files win)."""
    out: dict[str, Any] = {}
    for node, body in (ros_yaml_load(text) or {}).items():
        if isinstance(body, dict) and isinstance(body.get('ros__parameters'), dict):
            _flatten(body['ros__parameters'], f"{str(node).strip('/')}.", out)
    return out


def files_parameters(text: str) -> dict[str, Any]:
    """Parameters of the ``dsm.parameters`` metadata: each file under its ``# path`` line."""
    parts = SECTION_HEADER.split(text)
    out: dict[str, Any] = {}
    for body in parts[2::2] if len(parts) > 1 else [text]:
        out.update(parameters_of(body))
    return out


def configuration_rows(custom: dict[str, str],
                       defaults: dict[str, Any]) -> list[tuple[str, str, str, str]]:
    """(parameter, value in this run, shipped default, where it was set) for each parameter
    that differs from the shipped configuration."""
    rows: list[tuple[str, str, str, str]] = []
    files = files_parameters(custom.get('dsm.parameters', ''))
    for key in sorted(files):
        if key not in defaults or defaults[key] != files[key]:
            rows.append((key, repr(files[key]), repr(defaults.get(key, '-')),
                         'parameter file'))
    overrides = ros_yaml_load(custom.get('dsm.overrides', '') or '{}') or {}
    for node, values in overrides.items():
        for name, value in (values or {}).items():
            key = f'{node}.{name}'
            if name in MISSION_PLUMBING or defaults.get(key) == value:
                continue
            rows.append((key, repr(value), repr(defaults.get(key, '-')), 'command line'))
    return rows


def table_html(header: tuple[str, ...], rows: list[str]) -> str:
    """A table of ``header`` and the ``<tr>`` texts ``rows``."""
    head = ''.join(f'<th>{html.escape(h)}</th>' for h in header)
    return f'<table>\n<tr>{head}</tr>\n' + '\n'.join(rows) + '\n</table>'


def _metrics_section(metrics: dict[str, Any]) -> str:
    rows = []
    banded = set()
    for target, value, ok in check_targets(metrics):
        banded.add(target.key)
        rows.append(
            f'<tr class="{"ok" if ok else "out"}"><td>{html.escape(target.key)}</td>'
            f'<td class="num">{number_html(value)}</td>'
            f'<td class="num">[{target.low:g}, {target.high:g}]</td>'
            f'<td class="verdict">{"yes" if ok else "no"}</td>'
            f'<td>{html.escape(target.paper)}</td></tr>')
    for row, value in reported_values(metrics):
        banded.add(row.key)
        rows.append(
            f'<tr class="reported"><td>{html.escape(row.key)}</td>'
            f'<td class="num">{number_html(value)}</td><td class="num">reported</td>'
            f'<td class="verdict">&ndash;</td>'
            f'<td>{html.escape(row.paper)}; {html.escape(row.explained)}</td></tr>')
    better = lines_are_better(metrics)
    rows.append(f'<tr class="{"ok" if better else "out"}"><td>lines tracked better than arcs'
                f'</td><td class="num">{"yes" if better else "no"}</td><td></td>'
                f'<td class="verdict">{"yes" if better else "no"}</td><td>yes</td></tr>')
    for key, value in flat_metrics(metrics):
        if key not in banded:
            rows.append(f'<tr><td>{html.escape(key)}</td><td class="num">{number_html(value)}'
                        '</td><td></td><td></td><td></td></tr>')
    return ('<h2>Metrics against the paper (Section V)</h2>\n'
            + table_html(('metric', 'value', 'band', 'in band', 'paper'), rows))


def _run_section(metrics: dict[str, Any], custom: dict[str, str],
                 defaults: dict[str, Any]) -> str:
    run = metrics.get('run', {})
    facts = [('simulated', f"{metrics.get('duration_s', 0.0):.1f} s")]
    facts += [(key, number_html(value)) for key, value in run.items()]
    facts += [(key.removeprefix('dsm.run.'), html.escape(value)) for key, value in custom.items()
              if key.startswith('dsm.run.') and value and key.removeprefix('dsm.run.') not in run]
    rows = [f'<tr><td>{html.escape(k)}</td><td>{v}</td></tr>' for k, v in facts]
    config = configuration_rows(custom, defaults)
    config_rows = [f'<tr><td>{html.escape(k)}</td><td class="num">{html.escape(v)}</td>'
                   f'<td class="num">{html.escape(d)}</td><td>{html.escape(w)}</td></tr>'
                   for k, v, d, w in config]
    return ('<h2>Run</h2>\n' + table_html(('run', 'value'), rows)
            + '\n<h2>Configuration: parameters that differ from the defaults</h2>\n'
            + (table_html(('parameter', 'this run', 'default', 'set by'), config_rows)
               if config_rows else '<p class="note">none: the shipped config/ as it is.</p>'))


def _events_section(metrics: dict[str, Any]) -> str:
    rows = []
    for event in metrics.get('events', []):
        level = int(event.get('level', 0))
        name = EVENT_LEVELS[level] if 0 <= level < len(EVENT_LEVELS) else str(level)
        rows.append(f'<tr class="{name}"><td class="num">{event["t"]:.2f}</td><td>{name}</td>'
                    f'<td>{html.escape(event["source"])}</td><td>{html.escape(event["code"])}'
                    f'</td><td>{html.escape(event["text"])}</td></tr>')
    warnings = ''.join(f'<p class="note">bag warning: {html.escape(w)}</p>'
                       for w in metrics.get('bag_warnings', []))
    return ('<h2>Simulation events (/sim/events)</h2>\n' + warnings
            + (table_html(('t (s)', 'level', 'source', 'code', 'text'), rows)
               if rows else '<p class="note">no events recorded.</p>'))


def _figures_section(pngs: dict[str, bytes]) -> str:
    items = [f'<figure><img alt="{html.escape(name)}" src="data:image/png;base64,'
             f'{base64.b64encode(data).decode("ascii")}"><figcaption>{html.escape(name)}'
             '</figcaption></figure>' for name, data in pngs.items()]
    return '<h2>Figures 15-18 and the riser\'s stresses</h2>\n' + '\n'.join(items)


def report_html(bag: Path, metrics: dict[str, Any], custom: dict[str, str],
                pngs: dict[str, bytes], defaults: dict[str, Any]) -> str:
    """The page: metrics against the bands, the run and its configuration, figures, events."""
    title = f'Mission {html.escape(bag.name)}'
    return (f'<!DOCTYPE html>\n<html lang="en">\n<head>\n<meta charset="utf-8">\n'
            f'<title>{title}</title>\n<link rel="icon" href="data:,">\n'
            f'<style>{STYLE}</style>\n</head>\n<body>\n<h1>{title}</h1>\n'
            f'<p class="note">bag: {html.escape(str(bag))}</p>\n'
            + _metrics_section(metrics) + '\n' + _run_section(metrics, custom, defaults)
            + '\n' + _figures_section(pngs) + '\n' + _events_section(metrics)
            + '\n</body>\n</html>\n')


def default_parameters(files: list[Path]) -> dict[str, Any]:
    """The shipped configuration's parameters, ``{'node.param': value}``."""
    out: dict[str, Any] = {}
    for path in files:
        out.update(parameters_of(path.read_text()))
    return out
