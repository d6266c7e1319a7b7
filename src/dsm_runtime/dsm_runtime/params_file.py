"""ROS 2 parameter YAML files and the parameter overrides of one node.

    /**:                       # every node
      ros__parameters:
        use_sim_time: true
    sim:                       # the node /sim ('/vehicle/sim' or '/**/sim' when namespaced)
      ros__parameters:
        vehicle:
          mass: 9.5e4          # -> parameter 'vehicle.mass'

Node keys may be nested (``/vehicle: {sim: {ros__parameters: ...}}``); ``*`` matches one
name token and ``**`` any number of them. Overrides apply in order: each parameter file in
command-line order (its matching node sections in file order), then the ``-p``
assignments; the node's own arguments come after the global ones.
"""

from __future__ import annotations

import re
from pathlib import Path

import yaml

from dsm_runtime.arguments import (
    RosArguments,
    RuntimeConfigError,
    check_param_value,
    ros_yaml_load,
)

PARAMS_KEY = 'ros__parameters'
# libyaml's safe loader and emitter where PyYAML has them (the same data, a fifth of the time)
YAML_LOADER = getattr(yaml, 'CSafeLoader', yaml.SafeLoader)
YAML_DUMPER = getattr(yaml, 'CSafeDumper', yaml.SafeDumper)



def yaml_error_line(exc: yaml.YAMLError) -> str:
    """' line N' where a YAML error has its position, else ''."""
    mark = getattr(exc, 'problem_mark', None)
    return f' line {mark.line + 1}' if mark is not None else ''

def _flatten(values: object, prefix: str, path: Path, node: str,
             out: dict[str, object]) -> None:
    if not isinstance(values, dict):
        raise RuntimeConfigError(
            f"parameter file '{path}': {PARAMS_KEY} of '{node}' must be a mapping")
    for key, value in values.items():
        name = f'{prefix}{key}'
        if isinstance(value, dict):
            _flatten(value, name + '.', path, node, out)
        elif value is None:
            raise RuntimeConfigError(
                f"parameter file '{path}': parameter '{name}' of '{node}' has no value")
        else:
            out[name] = check_param_value(value, name, f"parameter file '{path}'")


def _walk(section: dict, prefix: str, path: Path,
          out: list[tuple[str, dict[str, object]]]) -> None:
    for key, value in section.items():
        if key == PARAMS_KEY:
            if not prefix:
                raise RuntimeConfigError(
                    f"parameter file '{path}': {PARAMS_KEY} must be under a node name")
            params: dict[str, object] = {}
            _flatten(value, '', path, prefix, params)
            out.append((prefix, params))
        elif isinstance(value, dict):
            name = str(key).strip('/')
            _walk(value, f'{prefix}/{name}' if name else prefix, path, out)
        else:
            raise RuntimeConfigError(
                f"parameter file '{path}': '{prefix}/{key}' is neither a node section nor "
                f'under {PARAMS_KEY}')


def load_params_file(path: str | Path) -> list[tuple[str, dict[str, object]]]:
    """[(node pattern, {dotted parameter name: value}), ...] in file order."""
    path = Path(path)
    try:
        text = path.read_text(encoding='utf-8')
    except FileNotFoundError:
        raise RuntimeConfigError(f"parameter file '{path}' not found") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise RuntimeConfigError(f"cannot read parameter file '{path}': {exc}") from None
    try:
        data = ros_yaml_load(text)
    except yaml.YAMLError as exc:
        problem = getattr(exc, 'problem', None) or 'invalid YAML'
        raise RuntimeConfigError(
            f"malformed YAML in parameter file '{path}'{yaml_error_line(exc)}: {problem}"
        ) from None
    if data is None:
        return []
    if not isinstance(data, dict):
        raise RuntimeConfigError(
            f"parameter file '{path}' must map node names to {PARAMS_KEY}")
    sections: list[tuple[str, dict[str, object]]] = []
    _walk(data, '', path, sections)
    return sections


def _pattern_regex(pattern: str) -> re.Pattern[str]:
    parts = []
    for token in pattern.strip('/').split('/'):
        if token == '**':
            parts.append(r'(?:/[^/]+)*')
        else:
            parts.append('/' + '[^/]*'.join(re.escape(piece) for piece in token.split('*')))
    return re.compile(''.join(parts))


def node_matches(pattern: str, fully_qualified_name: str) -> bool:
    """Does a parameter-file node key ('/**', 'sim', '/ns/*') select this node?"""
    return _pattern_regex(pattern).fullmatch(fully_qualified_name) is not None


def file_parameter(paths: list[str] | list[Path], node_name: str, name: str,
                   default: object) -> object:
    """The value the parameter files give parameter ``name`` of the node ``/node_name``
    (the later file wins), or ``default``."""
    value = default
    for path in paths:
        for pattern, params in load_params_file(path):
            if name in params and node_matches(pattern, f'/{node_name}'):
                value = params[name]
    return value


def parameter_overrides(arguments: list[RosArguments], node_name: str,
                        namespace: str) -> dict[str, object]:
    """The override values for one node from parameter files and ``-p``, later wins."""
    fqn = f"{namespace.rstrip('/')}/{node_name}"
    values: dict[str, object] = {}
    for args in arguments:
        for path in args.params_files:
            for pattern, params in load_params_file(path):
                if node_matches(pattern, fqn):
                    values.update(params)
        for assignment in args.params:
            if assignment.node in (None, node_name, fqn):
                values[assignment.name] = assignment.value
    return values
