"""`dsm`: ros2cli-shaped commands for machines without ROS.

Verbs are plugins, as ros2cli's verb extensions: every package registers objects in the
entry-point group 'dsm.verbs' (name = module:Class). A verb has `add_arguments(parser)` and
`main(args) -> int`, and optionally `description`. dsm_runtime registers topic, bag, exec
and launch the same way.
"""

from __future__ import annotations

import argparse
import sys
from importlib import metadata
from typing import Any

from dsm_runtime.bag import BagError
from dsm_runtime.errors import RuntimeConfigError
from dsm_runtime.launch import LaunchError
from dsm_runtime.messages import MessageDecodeError, MessageFieldError, UnknownMessageTypeError
from dsm_runtime.node_support import NodeConfigError

from .common import CliError

VERB_GROUP = 'dsm.verbs'
# Errors that mean bad input: reported as one line, no traceback.
KNOWN_ERRORS = (UnknownMessageTypeError, MessageFieldError, MessageDecodeError,
                RuntimeConfigError, BagError, LaunchError, CliError, NodeConfigError)


class VerbLoadError(Exception):
    """A registered verb that cannot be imported or is not a verb object."""


def verb_entry_points() -> dict[str, metadata.EntryPoint]:
    """Registered verbs by name (the first registration of a name wins)."""
    found: dict[str, metadata.EntryPoint] = {}
    for entry_point in metadata.entry_points(group=VERB_GROUP):
        found.setdefault(entry_point.name, entry_point)
    return found


def load_verb(entry_point: metadata.EntryPoint) -> Any:
    """The verb object of an entry point (a class is instantiated, as ros2cli does)."""
    try:
        verb = entry_point.load()
    except Exception as err:
        raise VerbLoadError(f'{type(err).__name__}: {err}') from None
    if isinstance(verb, type):
        verb = verb()
    if not (callable(getattr(verb, 'add_arguments', None)) and callable(getattr(verb, 'main',
                                                                                  None))):
        raise VerbLoadError(f'{entry_point.value} has no add_arguments(parser) and main(args)')
    return verb


def describe(verb: Any) -> str:
    text = getattr(verb, 'description', None) or (verb.__doc__ or '').strip()
    return text.splitlines()[0] if text else ''


def verbs_text() -> str:
    """The list of verbs with their descriptions (broken ones say why)."""
    lines = ['usage: dsm VERB [arguments ...]   (dsm VERB -h for help on a verb)', '',
             'verbs:']
    for name, entry_point in sorted(verb_entry_points().items()):
        try:
            text = describe(load_verb(entry_point))
        except VerbLoadError as err:
            text = f'(cannot be loaded: {err})'
        lines.append(f'  {name:<14}{text}')
    return '\n'.join(lines)


def main(argv: list[str] | None = None) -> int:
    args = sys.argv[1:] if argv is None else list(argv)
    if not args or args[0] in ('-h', '--help'):
        print(verbs_text(), file=sys.stdout if args else sys.stderr)
        return 0 if args else 2
    name = args[0]
    entry_point = verb_entry_points().get(name)
    if entry_point is None:
        print(f"dsm: error: unknown verb '{name}'\n{verbs_text()}", file=sys.stderr)
        return 2
    try:
        verb = load_verb(entry_point)
    except VerbLoadError as err:
        print(f"dsm: error: verb '{name}' cannot be loaded: {err}\n{verbs_text()}",
              file=sys.stderr)
        return 2
    parser = argparse.ArgumentParser(prog=f'dsm {name}', description=describe(verb))
    verb.add_arguments(parser)
    parsed = parser.parse_args(args[1:])
    try:
        status = verb.main(parsed)
    except KNOWN_ERRORS as err:
        print(f'dsm: error: {err}', file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        return 130
    return int(status or 0)


if __name__ == '__main__':
    sys.exit(main())
