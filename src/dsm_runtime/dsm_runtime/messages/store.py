"""Where message definitions come from.

The project's own ``.msg`` files (found through ``DSM_INTERFACES_PATH``, then each
``AMENT_PREFIX_PATH`` entry's ``share/<pkg>/msg``, then the source tree) are parsed with
rosbags' msg parser and added to a private copy of rosbags' ROS 2 Jazzy typestore, which
provides the standard types (std_msgs, geometry_msgs, nav_msgs, ...).
"""

from __future__ import annotations

import os
import threading
from pathlib import Path

from rosbags.typesys import Stores, get_types_from_msg, get_typestore
from rosbags.typesys.store import Typestore

from dsm_runtime.arguments import ros_yaml_load

from .errors import UnknownMessageTypeError

# Default values written in Jazzy's standard .msg files. The rosbags typestore keeps field
# types only, so the non-zero defaults are listed here (rosidl honours them).
JAZZY_DEFAULTS: dict[str, dict[str, object]] = {
    'geometry_msgs/msg/Quaternion': {'w': 1.0},
}

# <repo>/src: this file is <repo>/src/dsm_runtime/dsm_runtime/messages/store.py
SOURCE_TREE = Path(__file__).resolve().parents[3]


def normalize_type_name(type_name: str) -> str:
    """'nav_msgs/Odometry' or 'nav_msgs/msg/Odometry' -> 'nav_msgs/msg/Odometry'."""
    if not isinstance(type_name, str):
        raise UnknownMessageTypeError(f'message type name must be a string, got {type_name!r}')
    parts = type_name.strip().split('/')
    if len(parts) == 2:
        parts = [parts[0], 'msg', parts[1]]
    if len(parts) != 3 or parts[1] != 'msg' or not all(parts):
        raise UnknownMessageTypeError(
            f"unknown message type '{type_name}' (expected 'pkg/msg/Type')")
    return '/'.join(parts)


def interface_search_path() -> list[Path]:
    """Directories each holding ``<pkg>/msg/*.msg``, in search order."""
    dirs = [Path(d) for d in os.environ.get('DSM_INTERFACES_PATH', '').split(os.pathsep) if d]
    dirs += [Path(p) / 'share'
             for p in os.environ.get('AMENT_PREFIX_PATH', '').split(os.pathsep) if p]
    dirs.append(SOURCE_TREE)
    return dirs


def _default_value(field_type: str, text: str) -> object:
    text = text.strip()
    if field_type.startswith('string') and '[' not in field_type:
        if len(text) >= 2 and text[0] == text[-1] and text[0] in '"\'':
            return text[1:-1]
        return text
    value = ros_yaml_load(text)
    if field_type.startswith('float'):
        return float(value)
    return value


def parse_defaults(text: str) -> dict[str, object]:
    """Field default values of one .msg text ('float64 w 1.0' -> {'w': 1.0})."""
    defaults: dict[str, object] = {}
    for raw in text.splitlines():
        line = raw.split('#', 1)[0].strip()
        parts = line.split(None, 2)
        if len(parts) < 3 or '=' in parts[1] or parts[2].startswith('='):
            continue
        defaults[parts[1]] = _default_value(parts[0], parts[2])
    return defaults


class MessageStore:
    """A typestore with the Jazzy standard types plus the .msg packages found on disk."""

    def __init__(self) -> None:
        base = get_typestore(Stores.ROS2_JAZZY)
        self.typestore = Typestore()
        self.typestore.fielddefs.update(base.fielddefs)
        self.typestore.types.update(base.types)
        self.defaults: dict[str, dict[str, object]] = {k: dict(v)
                                                       for k, v in JAZZY_DEFAULTS.items()}
        self.lock = threading.RLock()
        self._standard_packages = {name.split('/')[0] for name in base.fielddefs}
        self._package_dirs: dict[str, Path] | None = None
        self._loaded: set[str] = set()

    def package_dirs(self) -> dict[str, Path]:
        """Non-standard packages on the search path -> their msg directory (first wins)."""
        if self._package_dirs is None:
            found: dict[str, Path] = {}
            for root in interface_search_path():
                if not root.is_dir():
                    continue
                for msg_dir in sorted(root.glob('*/msg')):
                    pkg = msg_dir.parent.name
                    if (pkg not in found and pkg not in self._standard_packages
                            and any(msg_dir.glob('*.msg'))):
                        found[pkg] = msg_dir
            self._package_dirs = found
        return self._package_dirs

    def packages(self) -> set[str]:
        """Every message package this store can build classes of."""
        return self._standard_packages | set(self.package_dirs())

    def _load_package(self, pkg: str) -> None:
        msg_dir = self.package_dirs().get(pkg)
        self._loaded.add(pkg)
        if msg_dir is None:
            return
        typedefs: dict = {}
        for path in sorted(msg_dir.glob('*.msg')):
            name = f'{pkg}/msg/{path.stem}'
            try:
                text = path.read_text(encoding='utf-8')
                typedefs.update(get_types_from_msg(text, name))
            except (OSError, UnicodeDecodeError) as exc:
                raise UnknownMessageTypeError(f'cannot read {path}: {exc}') from exc
            except Exception as exc:  # rosbags raises its own parse error types
                raise UnknownMessageTypeError(f'cannot parse {path}: {exc}') from exc
            defaults = parse_defaults(text)
            if defaults:
                self.defaults[name] = defaults
        self.typestore.register(typedefs)

    def fielddefs(self, type_name: str) -> tuple[list, list]:
        """(constants, fields) of a normalized type name; loads its package on first use."""
        with self.lock:
            defs = self.typestore.fielddefs.get(type_name)
            if defs is None:
                pkg = type_name.split('/')[0]
                if pkg not in self._loaded:
                    self._load_package(pkg)
                defs = self.typestore.fielddefs.get(type_name)
            if defs is None:
                raise UnknownMessageTypeError(f"unknown message type '{type_name}'")
            return defs
