"""rosbag2 bags in MCAP: writer, reader, and (in submodules) the recorder and player nodes."""

from .decode import BagDecoder
from .errors import BagError
from .qos import OfferedQos, qos_profiles_yaml
from .reader import BagReader, TopicInfo
from .writer import BagWriter

__all__ = ['BagDecoder', 'BagError', 'BagReader', 'BagWriter', 'OfferedQos', 'TopicInfo',
           'qos_profiles_yaml']
