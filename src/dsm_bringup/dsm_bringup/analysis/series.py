"""Read the mission's time series out of a rosbag2 directory."""

from __future__ import annotations

from collections import defaultdict
from collections.abc import Callable, Iterable
from pathlib import Path
from typing import Any

import numpy as np

from dsm_bringup.analysis.metrics import MissionSeries, sag_bend
from dsm_bringup.analysis.two_cores import can_fork, split
from dsm_runtime.bag import BagDecoder, BagReader
from dsm_runtime.geometry import rpy_from_quaternion

TOPICS = {
    'tracking_error': '/vehicle/tracking_error',
    'odom': '/vehicle/odom',
    'path': '/mission/path',
    'slip': '/vehicle/track_slip',
    'riser': '/riser/state',
    'vessel': '/vessel/odom',
    'wrench': '/riser/vehicle_wrench',
    'events': '/sim/events',
    'markers': '/riser/markers',
}


def _stamp(msg: Any) -> float:
    return msg.header.stamp.sec + 1e-9 * msg.header.stamp.nanosec


def _xyz(p: Any) -> tuple[float, float, float]:
    return (p.x, p.y, p.z)


def _sag_from_markers(msg: Any) -> tuple[float, float] | None:
    """Lowest z and resting length of the hose's sag bend from a ``/riser/markers`` array
    (riser line, buffer box, module spheres), or None when it lacks the line or the buffer."""
    by_ns: dict[str, list[Any]] = defaultdict(list)
    for marker in msg.markers:
        by_ns[marker.ns].append(marker)
    if not by_ns.get('riser') or not by_ns.get('buffer') or not by_ns['riser'][0].points:
        return None
    line = np.array([(p.x, p.y, p.z) for p in by_ns['riser'][0].points], dtype=float)
    buffer = np.array(_xyz(by_ns['buffer'][0].pose.position), dtype=float)
    modules = np.array([_xyz(m.pose.position) for m in by_ns.get('buoyancy_modules', [])],
                       dtype=float).reshape(-1, 3)
    return sag_bend(line, buffer, modules)


class _Columns:
    """Rows appended per message, turned into arrays at the end."""

    def __init__(self) -> None:
        self.rows: dict[str, list] = defaultdict(list)

    def add(self, **values: Any) -> None:
        for key, value in values.items():
            self.rows[key].append(value)

    def array(self, key: str, width: int | None = None) -> np.ndarray:
        values = self.rows.get(key, [])
        if values:
            return np.asarray(values, dtype=float)
        return np.zeros((0,) if width is None else (0, width))


def _stacked(rows: list) -> np.ndarray:
    """Per-message arrays of one length as a (messages, length) array; (0, 0) if none."""
    return np.vstack(rows).astype(float, copy=False) if rows else np.zeros((0, 0))


# the topics a forked child reads (``two_cores``) while this process reads the others: the
# larger share of the decoding, as this process also does its ``meanwhile`` work
CHILD_TOPICS = ('markers', 'vessel', 'odom', 'wrench', 'path', 'events')


def read_series(bag: Path, meanwhile: Callable[[], object] | None = None
                ) -> tuple[MissionSeries, dict[str, Any]]:
    """Return the mission series and the bag's custom metadata (run information).
    ``meanwhile``: other work of this process (`dsm analyze` imports the figures' modules),
    done while a child reads ``CHILD_TOPICS`` where one can be forked."""
    reader = BagReader(bag)

    def here(names: Iterable[str]) -> dict[str, Any]:
        if meanwhile is not None:
            meanwhile()
        return _read_fields(reader, names)

    if can_fork():
        fields, theirs = split(lambda: here([n for n in TOPICS if n not in CHILD_TOPICS]),
                               lambda: _read_fields(reader, CHILD_TOPICS))
        fields.update(theirs)
    else:  # one pass over the bag
        fields = here(TOPICS)
    series = MissionSeries(**fields, bag_warnings=list(reader.warnings))
    return series, dict(reader.custom_data or {})


def _read_fields(reader: BagReader, names: Iterable[str]) -> dict[str, Any]:
    """The ``MissionSeries`` fields of the topics ``names`` (keys of ``TOPICS``)."""
    decoder = BagDecoder(reader)
    cols = {name: _Columns() for name in names}
    by_topic = {TOPICS[name]: name for name in cols}
    for topic, type_name, _, data in reader.messages(topics=list(by_topic)):
        name = by_topic[topic]
        msg = decoder.decode(data, type_name)
        c = cols[name]
        if name == 'tracking_error':
            c.add(t=_stamp(msg), e=msg.e, segment_type=msg.segment_type, progress=msg.progress,
                  path_length=msg.path_length)
        elif name == 'odom':
            p = msg.pose.pose.position
            c.add(t=_stamp(msg), xy=(p.x, p.y))
        elif name == 'path':
            c.add(xy=np.array(
                [(ps.pose.position.x, ps.pose.position.y) for ps in msg.poses], dtype=float
            ).reshape(-1, 2))
        elif name == 'slip':
            c.add(
                t=_stamp(msg),
                slip=(msg.left_slip, msg.right_slip),
                speed=(msg.left_track_speed, msg.right_track_speed),
            )
        elif name == 'riser':
            c.add(
                t=_stamp(msg),
                rigid_angle=msg.rigid_angle,
                top_tension=msg.top_tension,
                buffer=_xyz(msg.buffer_position),
                modules=[_xyz(m) for m in msg.module_positions],
                tension=msg.tension,
            )
            if not c.rows.get('arc'):
                c.add(arc=msg.arc_length)
            # the stresses, in bags recorded since RiserState has them
            moment = getattr(msg, 'bending_moment', None)
            if moment is not None and len(moment):
                c.add(moment=moment, utilisation=msg.von_mises / msg.von_mises_allowable,
                      bend_radius=msg.hose_bend_radius,
                      minimum_bend_radius=msg.hose_minimum_bend_radius)
        elif name == 'vessel':
            p = msg.pose.pose.position
            c.add(t=_stamp(msg), xy=(p.x, p.y), z=p.z, rpy=rpy_from_quaternion(
                msg.pose.pose.orientation))
        elif name == 'wrench':
            f = msg.wrench.force
            c.add(t=_stamp(msg), force=_xyz(f))
        elif name == 'markers':
            sag = _sag_from_markers(msg)
            if sag is not None:
                c.add(t=_stamp(msg.markers[0]), lowest=sag[0], resting=sag[1])
        elif name == 'events':
            c.add(event={'t': _stamp(msg), 'level': int(msg.level), 'source': msg.source,
                         'code': msg.code, 'text': msg.text})
    fields: dict[str, Any] = {}
    for name, c in cols.items():
        fields.update(_fields(name, c))
    return fields


def _fields(name: str, c: _Columns) -> dict[str, Any]:
    """The ``MissionSeries`` fields of topic ``name`` from its columns."""
    rows = c.rows
    if name == 'tracking_error':
        lengths = rows.get('path_length')
        return {'t_tracking': c.array('t'), 'e': c.array('e'),
                'segment_type': c.array('segment_type').astype(int),
                'progress': c.array('progress'),
                'path_length': lengths[-1] if lengths else float('nan')}  # m, as tracked
    if name == 'odom':
        return {'t_odom': c.array('t'), 'vehicle_xy': c.array('xy', 2)}
    if name == 'path':
        return {'path_xy': rows['xy'][-1] if rows.get('xy') else np.zeros((0, 2))}
    if name == 'slip':
        return {'t_slip': c.array('t'), 'slip': c.array('slip', 2),
                'track_speed': c.array('speed', 2)}
    if name == 'riser':
        modules = rows.get('modules', [])
        n_modules = len(modules[0]) if modules else 0
        return {
            't_riser': c.array('t'), 'rigid_angle': c.array('rigid_angle'),
            'top_tension': c.array('top_tension'), 'buffer_xyz': c.array('buffer', 3),
            'modules_xyz': (np.asarray(modules, dtype=float) if modules
                            else np.zeros((0, n_modules, 3))),
            'riser_arc': (np.asarray(rows['arc'][0], dtype=float) if rows.get('arc')
                          else np.zeros(0)),
            'effective_tension': _stacked(rows.get('tension', [])),
            'bending_moment': _stacked(rows.get('moment', [])),
            'utilisation': _stacked(rows.get('utilisation', [])),
            'hose_bend_radius': _stacked(rows.get('bend_radius', [])),
            'hose_minimum_bend_radius': (float(rows['minimum_bend_radius'][0])
                                         if rows.get('minimum_bend_radius') else float('nan')),
        }
    if name == 'vessel':
        return {'t_vessel': c.array('t'), 'vessel_xy': c.array('xy', 2),
                'vessel_z': c.array('z'), 'vessel_rpy': c.array('rpy', 3)}
    if name == 'wrench':
        return {'t_wrench': c.array('t'), 'force_body': c.array('force', 3)}
    if name == 'markers':
        return {'t_hose': c.array('t'), 'hose_lowest_z': c.array('lowest'),
                'hose_resting_m': c.array('resting')}
    return {'events': rows.get('event', [])}
