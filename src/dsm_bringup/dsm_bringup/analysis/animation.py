"""The mission as a film: the whole system in 3-D and in plan, sped up to about a minute.

The riser's line is the simulator's ``/riser/markers`` line strip where it was recorded
(every joint, about once a second), else the chain vessel - buffer - modules - vehicle of
``/riser/state``; the buffer and the modules come from ``/riser/state``, which the film
needs. MP4 goes through matplotlib's ffmpeg writer, GIF through Pillow.
"""

from __future__ import annotations

import shutil
import sys
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import matplotlib
import numpy as np

matplotlib.use('Agg')
import matplotlib.pyplot as plt
from matplotlib import animation
from PIL import Image

from dsm_runtime.bag import BagDecoder, BagReader
from dsm_runtime.cli.common import CliError
from dsm_runtime.geometry import yaw_from_quaternion

RISER_STATE = '/riser/state'
TOPICS = ('/riser/state', '/riser/markers', '/vehicle/odom', '/vessel/odom', '/mission/path',
          '/vehicle/tracking_error')
FILM_S = 60.0  # the full mission is sped up to about this long


@dataclass(frozen=True)
class Format:
    """How one file type is written: matplotlib writer, frame rate and resolution."""

    writer: str
    fps: int
    dpi: int


FORMATS = {'.mp4': Format('ffmpeg', 15, 80), '.gif': Format('pillow', 6, 40)}
GIF_COLOURS = 64
FIGSIZE = (16.0, 9.0)


@dataclass
class FilmSeries:
    """What the film shows, each block on its own time base (s, sim time)."""

    t_riser: np.ndarray
    buffer_xyz: np.ndarray  # (n, 3)
    modules_xyz: np.ndarray  # (n, m, 3)
    t_line: np.ndarray
    lines: list[np.ndarray]  # the riser's joints (k, 3) at each t_line
    t_odom: np.ndarray
    vehicle_xyz: np.ndarray  # (n, 3)
    vehicle_yaw: np.ndarray
    t_vessel: np.ndarray
    vessel_xy: np.ndarray
    path_xy: np.ndarray
    t_tracking: np.ndarray
    e: np.ndarray


def check_output(path: Path) -> Format:
    """The format of ``path`` by its suffix; an unknown type or a missing ffmpeg is refused."""
    fmt = FORMATS.get(path.suffix.lower())
    if fmt is None:
        raise CliError(f"animation '{path}': unknown file type '{path.suffix}' (use "
                       f"{' or '.join(FORMATS)})")
    if fmt.writer == 'ffmpeg' and shutil.which('ffmpeg') is None:
        raise CliError(f"animation '{path}': MP4 needs ffmpeg, which is not installed "
                       '(or write a .gif)')
    return fmt


def check_bag(bag: Path) -> None:
    """The film needs ``/riser/state`` messages in ``bag``."""
    if not any(t.name == RISER_STATE and t.count for t in BagReader(bag).topics):
        raise CliError(f"bag '{bag}' has no {RISER_STATE} messages: nothing to animate")


def _stamp(msg: Any) -> float:
    return msg.header.stamp.sec + 1e-9 * msg.header.stamp.nanosec


def read_film_series(bag: Path) -> FilmSeries:
    """The film's series out of ``bag``."""
    rows: dict[str, list[Any]] = {name: [] for name in
                                  ('riser', 'line', 'odom', 'vessel', 'tracking')}
    path_xy = np.zeros((0, 2))
    reader = BagReader(bag)
    decoder = BagDecoder(reader)
    for topic, type_name, _, data in reader.messages(topics=list(TOPICS)):
        msg = decoder.decode(data, type_name)
        if topic == '/riser/state':
            rows['riser'].append((_stamp(msg), msg.buffer_position,
                                  [(p.x, p.y, p.z) for p in msg.module_positions]))
        elif topic == '/riser/markers':
            for marker in msg.markers:
                if marker.ns == 'riser' and marker.points:
                    rows['line'].append((_stamp(marker), np.array(
                        [(p.x, p.y, p.z) for p in marker.points], dtype=float)))
        elif topic == '/vehicle/odom':
            pose = msg.pose.pose
            rows['odom'].append((_stamp(msg), pose.position.x, pose.position.y,
                                 pose.position.z, yaw_from_quaternion(pose.orientation)))
        elif topic == '/vessel/odom':
            p = msg.pose.pose.position
            rows['vessel'].append((_stamp(msg), p.x, p.y))
        elif topic == '/mission/path':
            path_xy = np.array([(ps.pose.position.x, ps.pose.position.y) for ps in msg.poses],
                               dtype=float).reshape(-1, 2)
        else:
            rows['tracking'].append((_stamp(msg), msg.e))
    riser = rows['riser']
    odom = np.array(rows['odom'], dtype=float).reshape(-1, 5)
    vessel = np.array(rows['vessel'], dtype=float).reshape(-1, 3)
    tracking = np.array(rows['tracking'], dtype=float).reshape(-1, 2)
    n_modules = len(riser[0][2]) if riser else 0
    return FilmSeries(
        t_riser=np.array([r[0] for r in riser]),
        buffer_xyz=np.array([(b.x, b.y, b.z) for _, b, _ in riser], dtype=float).reshape(-1, 3),
        modules_xyz=np.array([m for _, _, m in riser], dtype=float).reshape(-1, n_modules, 3),
        t_line=np.array([t for t, _ in rows['line']]), lines=[p for _, p in rows['line']],
        t_odom=odom[:, 0], vehicle_xyz=odom[:, 1:4], vehicle_yaw=odom[:, 4],
        t_vessel=vessel[:, 0], vessel_xy=vessel[:, 1:3], path_xy=path_xy,
        t_tracking=tracking[:, 0], e=tracking[:, 1])


def _at(t: np.ndarray, when: float) -> int:
    """Index of the last sample at or before ``when`` (the first one before the start)."""
    return max(int(np.searchsorted(t, when, side='right')) - 1, 0)


class Film:
    """The figure and its artists; ``draw(t)`` blits the moving ones for sim time ``t`` onto
    the still background (axes, path, error curve), rendered once."""

    def __init__(self, s: FilmSeries, dpi: int) -> None:
        self.s = s
        self.fig = plt.figure(figsize=FIGSIZE, dpi=dpi)
        grid = self.fig.add_gridspec(3, 2, width_ratios=(1.1, 1.0), height_ratios=(1, 1, 0.6))
        self.ax3 = self.fig.add_subplot(grid[:, 0], projection='3d')
        self.plan = self.fig.add_subplot(grid[:2, 1])
        self.err = self.fig.add_subplot(grid[2, 1])
        self._static()
        self.riser3, = self.ax3.plot([], [], [], color='tab:orange', lw=1.5, label='riser')
        self.buffer3, = self.ax3.plot([], [], [], 's', color='tab:blue', ms=6, label='buffer')
        self.modules3, = self.ax3.plot([], [], [], 'o', color='gold', mec='k', ms=6,
                                       label='buoyancy modules')
        self.vessel3, = self.ax3.plot([], [], [], 'v', color='dimgray', ms=10, label='vessel')
        self.vehicle3, = self.ax3.plot([], [], [], 'o', color='tab:red', ms=5, label='vehicle')
        self.trail3, = self.ax3.plot([], [], [], color='tab:red', lw=0.8)
        self.ax3.legend(loc='upper left', fontsize=8)
        self.riser_plan, = self.plan.plot([], [], color='tab:orange', lw=1.0, label='riser')
        self.trail, = self.plan.plot([], [], color='tab:red', lw=1.2, label='vehicle path')
        self.vehicle, = self.plan.plot([], [], marker=(3, 0, 0), color='tab:red', ms=12, ls='')
        self.vessel, = self.plan.plot([], [], 'v', color='dimgray', ms=10, label='vessel')
        self.vessel_trail, = self.plan.plot([], [], color='dimgray', lw=0.6, ls=':')
        self.buffer, = self.plan.plot([], [], 's', color='tab:blue', ms=6, label='buffer')
        self.modules, = self.plan.plot([], [], 'o', color='gold', mec='k', ms=6,
                                       label='buoyancy modules')
        self.plan.legend(loc='upper right', fontsize=8, ncols=2)
        self.cursor = self.err.axvline(0.0, color='tab:red', lw=1.0)
        self.title = self.fig.suptitle('')
        self.moving = [self.riser3, self.buffer3, self.modules3, self.vessel3, self.vehicle3,
                       self.trail3, self.riser_plan, self.trail, self.vehicle, self.vessel,
                       self.vessel_trail, self.buffer, self.modules, self.cursor, self.title]
        for artist in self.moving:
            artist.set_animated(True)
        self.fig.tight_layout(rect=(0.0, 0.0, 1.0, 0.95))
        self.fig.canvas.draw()
        self.background = self.fig.canvas.copy_from_bbox(self.fig.bbox)

    def _static(self) -> None:
        s = self.s
        xy = [a for a in (s.path_xy, s.vehicle_xyz[:, :2], s.vessel_xy, s.buffer_xyz[:, :2])
              if a.size]
        everything = np.concatenate(xy)
        low, high = everything.min(axis=0) - 10.0, everything.max(axis=0) + 10.0
        if s.path_xy.size:
            self.plan.plot(s.path_xy[:, 0], s.path_xy[:, 1], 'k--', lw=0.8,
                           label='key-hole path')
            self.ax3.plot(s.path_xy[:, 0], s.path_xy[:, 1], np.full(len(s.path_xy),
                          self._seabed()), 'k--', lw=0.6)
        self.plan.set(xlim=(low[0], high[0]), ylim=(low[1], high[1]), aspect='equal',
                      xlabel='x (m)', ylabel='y (m)', title='plan')
        self.ax3.set(xlim=(low[0], high[0]), ylim=(low[1], high[1]),
                     zlim=(self._seabed() - 20.0, 20.0), xlabel='x (m)', ylabel='y (m)',
                     zlabel='z (m)')
        self.ax3.set_box_aspect((1.0, 1.0, 1.6))
        self.ax3.view_init(elev=18.0, azim=-60.0)
        self.err.plot(s.t_tracking, s.e, color='tab:blue', lw=0.8)
        self.err.axhline(0.0, color='k', lw=0.5)
        self.err.set(xlabel='time (s)', ylabel='e (m)', title='tracking error')

    def _seabed(self) -> float:
        return float(np.min(self.s.vehicle_xyz[:, 2])) if self.s.vehicle_xyz.size else -1000.0

    def _riser_line(self, t: float, vessel_xy: np.ndarray, vehicle: np.ndarray) -> np.ndarray:
        s = self.s
        if s.lines:
            return s.lines[_at(s.t_line, t)]
        k = _at(s.t_riser, t)
        return np.vstack([(*vessel_xy, 0.0), s.buffer_xyz[k], s.modules_xyz[k], vehicle])

    def draw(self, t: float) -> None:
        """Every moving artist at sim time ``t``."""
        s = self.s
        k_odom = _at(s.t_odom, t)
        vehicle = s.vehicle_xyz[k_odom]
        vessel_xy = s.vessel_xy[_at(s.t_vessel, t)] if s.vessel_xy.size else np.zeros(2)
        k = _at(s.t_riser, t)
        buffer, modules = s.buffer_xyz[k], s.modules_xyz[k]
        line = self._riser_line(t, vessel_xy, vehicle)
        trail = s.vehicle_xyz[:k_odom + 1]
        self.riser3.set_data_3d(line[:, 0], line[:, 1], line[:, 2])
        self.buffer3.set_data_3d([buffer[0]], [buffer[1]], [buffer[2]])
        self.modules3.set_data_3d(modules[:, 0], modules[:, 1], modules[:, 2])
        self.vessel3.set_data_3d([vessel_xy[0]], [vessel_xy[1]], [0.0])
        self.vehicle3.set_data_3d([vehicle[0]], [vehicle[1]], [vehicle[2]])
        self.trail3.set_data_3d(trail[:, 0], trail[:, 1], trail[:, 2])
        self.riser_plan.set_data(line[:, 0], line[:, 1])
        self.trail.set_data(trail[:, 0], trail[:, 1])
        heading = np.degrees(s.vehicle_yaw[k_odom]) - 90.0  # the triangle points up at 0
        self.vehicle.set_data([vehicle[0]], [vehicle[1]])
        self.vehicle.set_marker((3, 0, heading))
        self.vessel.set_data([vessel_xy[0]], [vessel_xy[1]])
        done = s.vessel_xy[:_at(s.t_vessel, t) + 1]
        self.vessel_trail.set_data(done[:, 0], done[:, 1])
        self.buffer.set_data([buffer[0]], [buffer[1]])
        self.modules.set_data(modules[:, 0], modules[:, 1])
        self.cursor.set_xdata([t, t])
        e = s.e[_at(s.t_tracking, t)] if s.e.size else float('nan')
        self.title.set_text(f't = {t:7.1f} s    tracking error e = {e:+.3f} m')
        self.fig.canvas.restore_region(self.background)
        for artist in self.moving:
            self.fig.draw_artist(artist)

    def close(self) -> None:
        plt.close(self.fig)


class BlitFFMpegWriter(animation.FFMpegWriter):
    """matplotlib's ffmpeg writer fed the canvas as the film blitted it (raw RGBA), where
    its own grab_frame would render the whole figure again."""

    frame_format = 'rgba'

    def grab_frame(self, **savefig_kwargs: Any) -> None:
        self._proc.stdin.write(self.fig.canvas.buffer_rgba())


class BlitPillowWriter(animation.PillowWriter):
    """matplotlib's Pillow writer fed the blitted canvas, each frame reduced to a palette."""

    def grab_frame(self, **savefig_kwargs: Any) -> None:
        frame = Image.frombuffer('RGBA', self.fig.canvas.get_width_height(),
                                 self.fig.canvas.buffer_rgba(), 'raw', 'RGBA', 0, 1)
        self._frames.append(frame.convert('RGB').quantize(GIF_COLOURS))


def progress_bar(total: int) -> Callable[[int, int], None]:
    """A progress callback for matplotlib's ``Animation.save``: a bar on a terminal, a line
    every tenth otherwise (stderr)."""
    tty = sys.stderr.isatty()
    deciles = {round(total * k / 10) for k in range(1, 11)}

    def show(frame: int, _total: int) -> None:
        done = frame + 1
        if tty:
            bar = '#' * (30 * done // total)
            end = '\n' if done == total else ''
            print(f'\ranimation [{bar:30s}] {done}/{total} frames', end=end, file=sys.stderr,
                  flush=True)
        elif done in deciles:
            print(f'animation: {done}/{total} frames', file=sys.stderr, flush=True)

    return show


def frame_times(s: FilmSeries, fps: int) -> np.ndarray:
    """Sim times of the frames: the mission at most ``FILM_S`` long, never slowed down."""
    start, stop = float(s.t_riser[0]), float(s.t_riser[-1])
    length = min(FILM_S, stop - start)
    return np.linspace(start, stop, max(round(length * fps), 2))


def animate_bag(bag: Path, out: Path) -> Path:
    """Write the film of ``bag`` to ``out`` (.mp4 or .gif); nothing is left on failure."""
    fmt = check_output(out)
    check_bag(bag)
    s = read_film_series(bag)
    film = Film(s, fmt.dpi)
    times = frame_times(s, fmt.fps)
    writer = (BlitFFMpegWriter(fps=fmt.fps, codec='libx264',
                               extra_args=['-pix_fmt', 'yuv420p', '-preset', 'veryfast'])
              if fmt.writer == 'ffmpeg' else BlitPillowWriter(fps=fmt.fps))
    show = progress_bar(len(times))
    out.parent.mkdir(parents=True, exist_ok=True)
    try:
        with writer.saving(film.fig, out, fmt.dpi):
            for k, t in enumerate(times):
                film.draw(float(t))
                writer.grab_frame()
                show(k, len(times))
    except BaseException:
        out.unlink(missing_ok=True)
        raise
    finally:
        film.close()
    return out
