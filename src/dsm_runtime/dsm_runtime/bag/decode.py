"""Messages of a bag decoded with the definitions the bag was written with.

Every topic of a bag carries its type's definition (the MCAP schema, ros2msg text with its
dependencies). Where that differs from the definition this project now has — a bag recorded
before a message gained a field — the bag's own definition decodes the topic (rosbags'
typestore built from the schema); everywhere else the project's message classes do.
"""

from __future__ import annotations

from typing import Any

from rosbags.typesys import Stores, TypesysError, get_types_from_msg, get_typestore

from dsm_runtime import messages

from .errors import BagError
from .reader import BagReader


def _normalised(text: str) -> list[str]:
    """The definition's lines without comments, blank lines and repeated spaces."""
    lines = (line.split('#', 1)[0].split() for line in text.splitlines())
    return [' '.join(words) for words in lines if words]


def current_definition(type_name: str) -> str | None:
    """This project's definition of ``type_name`` (ros2msg with dependencies), if it has one."""
    try:
        return messages.message_definition(type_name)
    except messages.UnknownMessageTypeError:
        return None


class BagDecoder:
    """Decodes a bag's messages: with the project's classes where the bag's definition is
    the project's, with the bag's own definition where it is not."""

    def __init__(self, reader: BagReader) -> None:
        self._stores: dict[str, Any] = {}
        for topic in reader.topics:
            if topic.type in self._stores or not topic.message_definition:
                continue
            current = current_definition(topic.type)
            if current is not None and (_normalised(current)
                                        == _normalised(topic.message_definition)):
                continue
            store = get_typestore(Stores.EMPTY)
            try:
                store.register(get_types_from_msg(topic.message_definition, topic.type))
            except (TypesysError, messages.UnknownMessageTypeError):
                raise BagError(f"bag '{reader.path}': the definition of {topic.type} on "
                               f"'{topic.name}' does not parse as ros2msg") from None
            self._stores[topic.type] = store

    @property
    def own_definitions(self) -> list[str]:
        """The types decoded with the bag's own definition."""
        return sorted(self._stores)

    def decode(self, data: bytes, type_name: str) -> Any:
        """The message of type ``type_name`` in CDR ``data``."""
        store = self._stores.get(type_name)
        if store is None:
            return messages.deserialize(data, type_name)
        try:
            return store.deserialize_cdr(data, type_name)
        except Exception as exc:  # rosbags raises struct, index and serde errors alike
            raise messages.MessageDecodeError(
                f'cannot deserialize {type_name} with the definition in the bag: {exc}'
            ) from None
