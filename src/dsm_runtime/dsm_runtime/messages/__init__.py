"""ROS 2 message classes and CDR serialisation without ROS.

Classes are generated from the project's ``.msg`` files and the ROS 2 Jazzy standard types
of rosbags' typestore, and look like rosidl's: keyword constructor with nested defaults,
value equality, ``__slots__``, ``get_fields_and_field_types()``, constants as class
attributes, numeric arrays as numpy arrays. Serialisation is little-endian CDR with the
4-byte encapsulation header, as ROS 2 writes it: code generated per class (cdr.py), byte-equal
to rosbags' CDR code, which still reads big-endian input.
"""

from __future__ import annotations

import struct

from rosbags.serde import SerdeError

from .cdr import CdrCodecs
from .classes import field_specs, make_class
from .errors import MessageFieldError, UnknownMessageTypeError
from .fields import find_invalid_field
from .fields import set_fields as _set_fields
from .fields import to_dict as _to_dict
from .store import MessageStore, normalize_type_name

__all__ = [
    'MessageDecodeError',
    'MessageFieldError',
    'MessagePackage',
    'MessagePackages',
    'UnknownMessageTypeError',
    'dds_type_name',
    'deserialize',
    'field_types',
    'get_message',
    'is_message',
    'message_definition',
    'message_packages',
    'serialize',
    'set_fields',
    'to_dict',
    'type_hash',
    'type_name_of',
]


class MessageDecodeError(ValueError):
    """Bytes that are not a valid CDR encoding of the named type."""


_STORE = MessageStore()
_CLASSES: dict[str, type] = {}
# what the generated code raises on a field value it cannot encode
_ENCODE_ERRORS = (struct.error, AttributeError, TypeError, ValueError, OverflowError)


def _build(type_name: str) -> type:
    with _STORE.lock:
        cls = _CLASSES.get(type_name)
        if cls is None:
            constants, fields = _STORE.fielddefs(type_name)
            cls = make_class(type_name, constants, field_specs(fields),
                             _STORE.defaults.get(type_name, {}), _build)
            _STORE.typestore.types[type_name] = cls
            _CLASSES[type_name] = cls
        return cls


def get_message(type_name: str) -> type:
    """The class of 'pkg/msg/Type' (or 'pkg/Type'); UnknownMessageTypeError if undefined."""
    cls = _CLASSES.get(type_name)
    if cls is None:
        cls = _build(normalize_type_name(type_name))
        _CLASSES[type_name] = cls
    return cls


_CODECS = CdrCodecs(get_message)


def message_packages() -> set[str]:
    """The names of the message packages the built-in classes cover."""
    return _STORE.packages()


def type_name_of(msg_or_cls: object) -> str:
    """'nav_msgs/msg/Odometry' for an Odometry instance or class."""
    cls = msg_or_cls if isinstance(msg_or_cls, type) else msg_or_cls.__class__
    name = getattr(cls, '__msgtype__', None)
    if name is None or name not in _CLASSES:
        raise UnknownMessageTypeError(f'{cls.__qualname__} is not a message class')
    return name


def serialize(msg: object) -> bytes:
    """Little-endian CDR with the 4-byte encapsulation header (as rmw writes it)."""
    cls = msg.__class__
    try:
        func = _CODECS.serializers[cls]
    except KeyError:
        type_name_of(msg)  # not a message class: UnknownMessageTypeError
        func = _CODECS.serializer(cls)
    try:
        return func(msg)
    except _ENCODE_ERRORS as exc:
        problem = find_invalid_field(msg)
        short = cls.__msgtype__.rsplit('/', 1)[-1]
        raise MessageFieldError(f'cannot serialize {short}: {problem or exc}') from None


def deserialize(data: bytes, type_name: str) -> object:
    """A message object from CDR bytes of the given type."""
    cls = get_message(type_name)
    try:
        func = _CODECS.deserializers[cls]
    except KeyError:
        func = _CODECS.deserializer(cls)
    try:
        if data[:2] == b'\x00\x01':  # little-endian CDR; rosbags reads the rest or rejects it
            return func(data)
        return _STORE.typestore.deserialize_cdr(data, cls.__msgtype__)
    except (SerdeError, struct.error, ValueError) as exc:
        raise MessageDecodeError(
            f'cannot deserialize {cls.__msgtype__}: {exc}') from None


def message_definition(type_name: str) -> str:
    """ros2msg text of the type with its dependencies (MCAP 'ros2msg' schema encoding)."""
    name = get_message(type_name).__msgtype__
    return _STORE.typestore.generate_msgdef(name, ros_version=2)[0]


def type_hash(type_name: str) -> str:
    """REP-2011 type hash 'RIHS01_<sha256 hex>'."""
    name = get_message(type_name).__msgtype__
    return _STORE.typestore.hash_rihs01(name)


def dds_type_name(type_name: str) -> str:
    """'nav_msgs/msg/Odometry' -> 'nav_msgs::msg::dds_::Odometry_'."""
    pkg, sub, short = get_message(type_name).__msgtype__.split('/')
    return f'{pkg}::{sub}::dds_::{short}_'


def field_types(type_name: str) -> dict[str, str]:
    """Field name -> rosidl type name, like ``get_fields_and_field_types()``."""
    return get_message(type_name).get_fields_and_field_types()


def set_fields(msg: object, values: dict) -> None:
    """Assign nested plain values (from YAML) to a message; errors name the field path."""
    _set_fields(msg, values, get_message)


def to_dict(msg: object) -> dict:
    """Plain Python values of a message (lists, not numpy), for echo and YAML."""
    return _to_dict(msg)


class MessagePackage:
    """``msgs.nav_msgs``: attribute access to the classes of one package."""

    def __init__(self, package: str) -> None:
        self._package = package

    def __getattr__(self, name: str) -> type:
        if name.startswith('__'):
            raise AttributeError(name)
        try:
            cls = get_message(f'{self._package}/msg/{name}')
        except UnknownMessageTypeError:
            raise AttributeError(
                f"message package '{self._package}' has no message '{name}'") from None
        setattr(self, name, cls)  # found: later look-ups are plain attribute reads
        return cls

    def __repr__(self) -> str:
        return f'<message package {self._package}>'


class MessagePackages:
    """``msgs``: attribute access to message packages (``msgs.dsm_interfaces.TrackCommand``)."""

    def __getattr__(self, package: str) -> MessagePackage:
        if package.startswith('__'):
            raise AttributeError(package)
        found = MessagePackage(package)
        setattr(self, package, found)  # later look-ups are plain attribute reads
        return found
