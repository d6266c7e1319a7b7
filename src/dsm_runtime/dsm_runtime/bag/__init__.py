"""rosbag2 bags in MCAP: writer, reader, and (in submodules) the recorder and player nodes.

The names below are imported on first use, so that a process that needs only the writer
(``writer_process``) does not load the message classes the reader and decoder build on.
"""

from __future__ import annotations

from importlib import import_module
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from .decode import BagDecoder
    from .errors import BagError
    from .qos import OfferedQos, qos_profiles_yaml
    from .reader import BagReader, TopicInfo
    from .writer import BagWriter

_MODULES = {'BagDecoder': 'decode', 'BagError': 'errors', 'BagReader': 'reader',
            'BagWriter': 'writer', 'OfferedQos': 'qos', 'TopicInfo': 'reader',
            'qos_profiles_yaml': 'qos'}

__all__ = ['BagDecoder', 'BagError', 'BagReader', 'BagWriter', 'OfferedQos', 'TopicInfo',
           'qos_profiles_yaml']


def __getattr__(name: str) -> object:
    module = _MODULES.get(name)
    if module is None:
        raise AttributeError(f"module '{__name__}' has no attribute '{name}'")
    value = getattr(import_module(f'.{module}', __name__), name)
    globals()[name] = value
    return value
