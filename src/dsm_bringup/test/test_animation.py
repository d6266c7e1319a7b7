"""The mission film: frame times, GIF and MP4 of a small synthetic bag, refusals."""

from __future__ import annotations

import json
import math
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from dsm_bringup.analysis import animation
from dsm_runtime import messages
from dsm_runtime.bag import BagWriter
from dsm_runtime.cli.common import CliError

SECONDS = 12.0
PERIOD = 0.1


def _message(type_name: str, t: float) -> object:
    msg = messages.get_message(type_name)()
    msg.header.stamp.sec, nanosec = divmod(round(t * 1e9), 1_000_000_000)
    msg.header.stamp.nanosec = nanosec
    msg.header.frame_id = 'map'
    return msg


def write_bag(path: Path, with_riser: bool = True) -> Path:
    """A vehicle driving along x at 0.5 m/s, its riser, vessel, path and tracking error."""
    types = {'/vehicle/odom': 'nav_msgs/msg/Odometry', '/vessel/odom': 'nav_msgs/msg/Odometry',
             '/mission/path': 'nav_msgs/msg/Path',
             '/vehicle/tracking_error': 'dsm_interfaces/msg/TrackingError'}
    if with_riser:
        types['/riser/state'] = 'dsm_interfaces/msg/RiserState'
    with BagWriter(path) as writer:
        handles = {topic: writer.add_topic(topic, name) for topic, name in types.items()}

        def write(topic: str, t: float, msg: object) -> None:
            writer.write(handles[topic], round(t * 1e9), messages.serialize(msg))

        path_msg = _message('nav_msgs/msg/Path', 0.0)
        for x in range(0, 10):
            pose = messages.get_message('geometry_msgs/msg/PoseStamped')()
            pose.pose.position.x = float(x)
            path_msg.poses.append(pose)
        write('/mission/path', 0.0, path_msg)
        for t in np.arange(0.0, SECONDS + 1e-9, PERIOD):
            odom = _message('nav_msgs/msg/Odometry', t)
            odom.pose.pose.position.x, odom.pose.pose.position.z = 0.5 * t, -1000.0
            odom.pose.pose.orientation.w = 1.0
            write('/vehicle/odom', t, odom)
            vessel = _message('nav_msgs/msg/Odometry', t)
            vessel.pose.pose.position.x, vessel.pose.pose.position.y = 0.5 * t - 40.0, -60.0
            write('/vessel/odom', t, vessel)
            error = _message('dsm_interfaces/msg/TrackingError', t)
            error.e = 0.1 * math.sin(t)
            write('/vehicle/tracking_error', t, error)
            if with_riser:
                state = _message('dsm_interfaces/msg/RiserState', t)
                state.buffer_position.x, state.buffer_position.z = 0.5 * t - 38.0, -905.0
                for k in range(2):
                    module = messages.get_message('geometry_msgs/msg/Point')()
                    module.x, module.y, module.z = 0.5 * t - 20.0 + 5 * k, -30.0, -960.0
                    state.module_positions.append(module)
                write('/riser/state', t, state)
    return path


def test_the_full_mission_is_sped_up_to_a_minute_a_short_one_is_not_slowed() -> None:
    empty = np.zeros(0)
    long = animation.FilmSeries(np.array([0.0, 1100.0]), *([empty] * 3), [], *([empty] * 8))
    assert len(animation.frame_times(long, 15)) == 15 * 60
    long.t_riser = np.array([0.0, 10.0])
    times = animation.frame_times(long, 15)
    assert len(times) == 150 and times[0] == 0.0 and times[-1] == 10.0


def test_a_gif_of_every_frame(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    bag = write_bag(tmp_path / 'bag')
    out = animation.animate_bag(bag, tmp_path / 'film' / 'mission.gif')
    frames = round(SECONDS * animation.FORMATS['.gif'].fps)
    with Image.open(out) as gif:
        assert gif.n_frames == frames
        assert gif.size == (640, 360)
    assert f'animation: {frames}/{frames} frames' in capsys.readouterr().err


def test_an_mp4_with_ffmpeg(tmp_path: Path) -> None:
    if shutil.which('ffprobe') is None:
        pytest.skip('ffmpeg is not installed (Debian package ffmpeg)')
    out = animation.animate_bag(write_bag(tmp_path / 'bag'), tmp_path / 'mission.mp4')
    probe = subprocess.run(['ffprobe', '-v', 'error', '-of', 'json', '-show_entries',
                            'stream=width,height,nb_frames,codec_name', str(out)],
                           capture_output=True, text=True, check=True)
    stream = json.loads(probe.stdout)['streams'][0]
    assert stream == {'codec_name': 'h264', 'width': 1280, 'height': 720,
                      'nb_frames': str(round(SECONDS * animation.FORMATS['.mp4'].fps))}


def test_the_riser_line_is_the_chain_of_the_state_without_markers(tmp_path: Path) -> None:
    series = animation.read_film_series(write_bag(tmp_path / 'bag'))
    film = animation.Film(series, 40)
    try:
        film.draw(10.0)
        x, y, z = film.riser3.get_data_3d()
    finally:
        film.close()
    assert list(z) == [0.0, -905.0, -960.0, -960.0, -1000.0]  # vessel, buffer, modules, vehicle
    assert x[-1] == pytest.approx(5.0) and y[0] == pytest.approx(-60.0)


def test_refusals_write_nothing(tmp_path: Path) -> None:
    bag = write_bag(tmp_path / 'bag', with_riser=False)
    with pytest.raises(CliError, match=r"has no /riser/state messages"):
        animation.animate_bag(bag, tmp_path / 'film.gif')
    with pytest.raises(CliError, match=r"unknown file type '\.avi'"):
        animation.animate_bag(bag, tmp_path / 'film.avi')
    assert sorted(p.name for p in tmp_path.iterdir()) == ['bag']
