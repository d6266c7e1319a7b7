"""Offered QoS profiles as rosbag2 stores them (metadata version 9).

rosbag2 keeps, per topic, the list of QoS profiles the publishers offered. In metadata.yaml
(version 9) the list is a YAML sequence; in the MCAP channel metadata key
`offered_qos_profiles` the same sequence is stored as YAML text. Policies are the rmw strings
('reliable', 'transient_local', 'keep_last', ...); durations are `{sec, nsec}` and an infinite
duration is rmw's RMW_DURATION_INFINITE (9223372036 s, 854775807 ns), as a Jazzy recorder
writes them for DDS publishers.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass
from typing import Any

import yaml

from dsm_runtime.params_file import YAML_DUMPER, YAML_LOADER

from .errors import BagError

INFINITE_DURATION: dict[str, int] = {'sec': 9223372036, 'nsec': 854775807}

# In rmw enum order, so that the integers of version <= 8 metadata index them.
_RELIABILITY = ('system_default', 'reliable', 'best_effort', 'unknown', 'best_available')
_DURABILITY = ('system_default', 'transient_local', 'volatile', 'unknown', 'best_available')
_HISTORY = ('system_default', 'keep_last', 'keep_all', 'unknown')


@dataclass(frozen=True)
class OfferedQos:
    """The policies of one offered profile that matter for matching and replay."""

    reliability: str = 'reliable'
    durability: str = 'volatile'
    history: str = 'keep_last'
    depth: int = 10

    def to_dict(self) -> dict[str, Any]:
        """The profile as one rosbag2 v9 metadata entry."""
        return {
            'history': self.history,
            'depth': self.depth,
            'reliability': self.reliability,
            'durability': self.durability,
            'deadline': dict(INFINITE_DURATION),
            'lifespan': dict(INFINITE_DURATION),
            'liveliness': 'automatic',
            'liveliness_lease_duration': dict(INFINITE_DURATION),
            'avoid_ros_namespace_conventions': False,
        }


def _policy_name(value: object, allowed: tuple[str, ...], policy: str) -> str:
    """'RELIABLE', ReliabilityPolicy.RELIABLE or 'reliable' -> 'reliable'."""
    name = getattr(value, 'name', value)
    if not isinstance(name, str) or name.lower() not in allowed:
        raise BagError(f"QoS {policy} {value!r} is not one of {', '.join(allowed)}")
    return name.lower()


def offered_qos_from_profile(profile: Any) -> OfferedQos:
    """An OfferedQos from an rclpy (or compatible) QoSProfile."""
    return OfferedQos(
        reliability=_policy_name(profile.reliability, _RELIABILITY, 'reliability'),
        durability=_policy_name(profile.durability, _DURABILITY, 'durability'),
        history=_policy_name(profile.history, _HISTORY, 'history'),
        depth=int(profile.depth),
    )


def qos_profiles_yaml(profiles: Iterable[object]) -> str:
    """YAML text of offered profiles (OfferedQos or QoSProfile objects), as in MCAP channels."""
    entries = [
        (p if isinstance(p, OfferedQos) else offered_qos_from_profile(p)).to_dict()
        for p in profiles
    ]
    if not entries:
        return ''
    return yaml.dump(entries, Dumper=YAML_DUMPER, default_flow_style=False, sort_keys=False).strip()


def parse_qos_profiles(text: str | list | None, *, source: str) -> list[dict[str, Any]]:
    """The list of profile dicts from YAML text (v9 channel metadata) or an already parsed list."""
    if text is None or text == '':
        return []
    if isinstance(text, str):
        try:
            loaded = yaml.load(text, Loader=YAML_LOADER)
        except yaml.YAMLError as err:
            raise BagError(f'{source}: offered_qos_profiles is not valid YAML ({err})') from None
    else:
        loaded = text
    if loaded is None:
        return []
    if not isinstance(loaded, list) or not all(isinstance(x, dict) for x in loaded):
        raise BagError(f'{source}: offered_qos_profiles is not a list of profiles')
    return loaded


def offered_qos_from_dict(entry: dict[str, Any]) -> OfferedQos:
    """The matching policies of one profile dict (v9 strings, or the integers of older bags)."""

    def policy(key: str, allowed: tuple[str, ...], default: str) -> str:
        value = entry.get(key, default)
        if isinstance(value, int):
            return allowed[value] if 0 <= value < len(allowed) else default
        return value.lower() if isinstance(value, str) and value.lower() in allowed else default

    return OfferedQos(
        reliability=policy('reliability', _RELIABILITY, 'reliable'),
        durability=policy('durability', _DURABILITY, 'volatile'),
        history=policy('history', _HISTORY, 'keep_last'),
        depth=int(entry.get('depth', 10) or 10),
    )
